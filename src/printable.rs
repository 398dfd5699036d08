//! Text from the user's files, made safe to show on a terminal.
//!
//! A `.syn` file, a scene's class name, a file name or a sentence can hold control
//! characters: an ESC sequence that recolours, moves the cursor or retitles the terminal, a
//! lone carriage return that overwrites what was printed, a bidirectional override that
//! shows code in another order than it runs. Everything synapse prints for a person passes
//! through [`escape`]: such characters are shown as `\u{1b}`, visible and inert. Newlines
//! and tabs stay; so does a carriage return that ends a line (`\r\n`). JSON output needs
//! none of this (serde escapes control characters); data written to a file is unchanged.
//!
//! Diagnostics show snippets of a source by byte offset, so a source is escaped with
//! [`escape_source`], which also maps the offsets of the original text onto the escaped one.

use std::borrow::Cow;

/// Whether `c` must not reach a terminal as itself. `next` is the character after it (a
/// carriage return before a newline is a line end, not an overwrite).
fn needs_escape(c: char, next: Option<char>) -> bool {
    match c {
        '\n' | '\t' => false,
        '\r' => next != Some('\n'),
        // Bidirectional embeddings, overrides and isolates ("Trojan source").
        '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' => true,
        c => c.is_control(),
    }
}

fn escaped(c: char) -> String {
    format!("\\u{{{:x}}}", c as u32)
}

/// `text` with every control character shown as `\u{…}`; borrowed when there is none.
pub fn escape(text: &str) -> Cow<'_, str> {
    let mut chars = text.chars().peekable();
    let mut clean = true;
    while let Some(c) = chars.next() {
        if needs_escape(c, chars.peek().copied()) {
            clean = false;
            break;
        }
    }
    if clean {
        return Cow::Borrowed(text);
    }
    Cow::Owned(escape_source(text).text)
}

/// [`escape`] when `to_terminal`, else `text` as it is (data piped to a file or program).
pub fn escape_if(text: &str, to_terminal: bool) -> Cow<'_, str> {
    if to_terminal {
        escape(text)
    } else {
        Cow::Borrowed(text)
    }
}

/// A source text with its control characters escaped, and where each original byte
/// offset went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EscapedSource {
    pub text: String,
    /// `(original offset, growth)` at every escaped character, in order: an offset at or
    /// after the character's end moves by `growth` bytes.
    shifts: Vec<(usize, usize)>,
}

impl EscapedSource {
    /// Whether anything was escaped.
    pub fn changed(&self) -> bool {
        !self.shifts.is_empty()
    }

    /// The offset in the escaped text of byte `offset` of the original. An offset inside
    /// an escaped character maps to the start of its escape.
    pub fn offset(&self, offset: usize) -> usize {
        let before = self.shifts.partition_point(|&(end, _)| end <= offset);
        let growth = if before == 0 {
            0
        } else {
            self.shifts[before - 1].1
        };
        offset + growth
    }
}

/// Escapes `text` as [`escape`] does and records how offsets move.
pub fn escape_source(text: &str) -> EscapedSource {
    let mut out = String::with_capacity(text.len());
    let mut shifts = Vec::new();
    let mut chars = text.char_indices().peekable();
    while let Some((at, c)) = chars.next() {
        let next = chars.peek().map(|&(_, n)| n);
        if needs_escape(c, next) {
            let e = escaped(c);
            let end = at + c.len_utf8();
            let growth = out.len() + e.len() - end;
            out.push_str(&e);
            shifts.push((end, growth));
        } else {
            out.push(c);
        }
    }
    EscapedSource { text: out, shifts }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_shown_not_sent() {
        assert_eq!(escape("a\x1b[31mred"), "a\\u{1b}[31mred");
        assert_eq!(escape("over\rwrite"), "over\\u{d}write");
        assert_eq!(escape("line\r\nnext\ttab"), "line\r\nnext\ttab");
        assert_eq!(
            escape("bell\x07 del\x7f c1\u{9b}"),
            "bell\\u{7} del\\u{7f} c1\\u{9b}"
        );
        assert_eq!(escape("x\u{202e}y"), "x\\u{202e}y");
        assert!(matches!(escape("plain é ✓"), Cow::Borrowed(_)));
    }

    #[test]
    fn offsets_follow_the_escapes() {
        let s = escape_source("ab\x1bcd\u{9b}e");
        assert_eq!(s.text, "ab\\u{1b}cd\\u{9b}e");
        assert_eq!(s.offset(0), 0);
        assert_eq!(s.offset(2), 2); // the ESC itself: the escape's start
        assert_eq!(&s.text[s.offset(3)..s.offset(5)], "cd");
        assert_eq!(&s.text[s.offset(7)..], "e");
        assert_eq!(s.offset(8), s.text.len());
    }
}
