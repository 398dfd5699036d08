//! Syntax highlighting of typed input: keywords, holes, numbers, strings, comments and
//! REPL commands get ANSI colours; everything else is left as typed.
//!
//! Works on any text, finished or not (it is called on every keystroke), and only adds
//! escape sequences: removing them gives back the input exactly, so the cursor position
//! the line editor computes stays right.

const KEYWORDS: &[&str] = &[
    "domain",
    "objects",
    "terrains",
    "concept",
    "builtin",
    "preference",
    "learned",
    "from",
    "optimal",
    "within",
    "import",
    "when",
    "otherwise",
    "and",
    "or",
    "not",
    "if",
    "then",
    "else",
    "in",
    "true",
    "false",
    "at",
    "learn",
    "explain",
    "demos",
];

const KEYWORD: &str = "\x1b[1;34m";
const HOLE: &str = "\x1b[35m";
const NUMBER: &str = "\x1b[36m";
const STRING: &str = "\x1b[32m";
const COMMENT: &str = "\x1b[90m";
const COMMAND: &str = "\x1b[1;33m";
const RESET: &str = "\x1b[0m";

/// `text` with ANSI colours around its tokens.
pub fn highlight(text: &str) -> String {
    let mut out = String::with_capacity(text.len() * 2);
    let bytes = text.as_bytes();
    let mut i = 0;
    let paint = |out: &mut String, colour: &str, s: &str| {
        out.push_str(colour);
        out.push_str(s);
        out.push_str(RESET);
    };
    while i < bytes.len() {
        let rest = &text[i..];
        let c = bytes[i];
        let end = if rest.starts_with("//") {
            let n = rest.find('\n').unwrap_or(rest.len());
            paint(&mut out, COMMENT, &rest[..n]);
            n
        } else if c == b'"' {
            let mut n = 1;
            let mut escaped = false;
            for (k, ch) in rest.char_indices().skip(1) {
                n = k + ch.len_utf8();
                if escaped {
                    escaped = false;
                } else if ch == '\\' {
                    escaped = true;
                } else if ch == '"' || ch == '\n' {
                    break;
                }
            }
            paint(&mut out, STRING, &rest[..n]);
            n
        } else if c == b'?' {
            let n = 1 + word_len(&rest[1..]);
            paint(&mut out, HOLE, &rest[..n]);
            n
        } else if c == b':' && text[..i].trim().is_empty() {
            let n = 1 + word_len(&rest[1..]) + usize::from(rest[1..].starts_with('!'));
            let n = n.min(rest.len());
            paint(&mut out, COMMAND, &rest[..n]);
            n
        } else if c.is_ascii_digit() {
            let n = rest
                .find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '.'))
                .unwrap_or(rest.len());
            paint(&mut out, NUMBER, &rest[..n]);
            n
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let n = word_len(rest);
            let word = &rest[..n];
            if KEYWORDS.contains(&word) {
                paint(&mut out, KEYWORD, word);
            } else {
                out.push_str(word);
            }
            n
        } else {
            let n = rest.chars().next().map(char::len_utf8).unwrap_or(1);
            out.push_str(&rest[..n]);
            n
        };
        i += end.max(1);
    }
    out
}

fn word_len(s: &str) -> usize {
    s.find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_'))
        .unwrap_or(s.len())
}

/// The text with ANSI escape sequences removed (for tests and width computations).
pub fn strip_ansi(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\x1b' {
            for c in chars.by_ref() {
                if c.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_keywords_holes_numbers_and_comments() {
        let h = highlight("good when distance_to(car) > ?d and 2.5 m // far");
        assert!(h.contains(&format!("{KEYWORD}when{RESET}")));
        assert!(h.contains(&format!("{HOLE}?d{RESET}")));
        assert!(h.contains(&format!("{NUMBER}2.5{RESET}")));
        assert!(h.contains(&format!("{COMMENT}// far{RESET}")));
        assert!(!h.contains(&format!("{KEYWORD}distance_to")));
    }

    #[test]
    fn only_adds_escapes() {
        for text in [
            ":demo 3 4 good \"by the door\"",
            "preference p -> {a, b} {\n a when ?x < 3 cm\n}",
            "\"unterminated",
            "héllo ?ü 12é // ünïcode",
            "?",
            ":",
        ] {
            assert_eq!(strip_ansi(&highlight(text)), text);
        }
    }
}
