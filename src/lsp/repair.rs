//! Closing what the user has not closed yet, so a half-typed file still has a tree.
//!
//! The parser recovers from errors inside a definition, but text that simply stops in
//! the middle of one (the usual state while typing at the end of a file) leaves it no
//! tree at all. For the editor's questions — which preference am I in, what is this
//! name — the server also checks the text with the missing `)` and `}` appended. Only
//! characters are appended, so every offset before the end means the same in both
//! texts; the diagnostics always come from the text as written.

/// `text` with its unclosed brackets closed, or `None` when nothing is open.
pub fn close_brackets(text: &str) -> Option<String> {
    let mut open: Vec<char> = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                // A comment runs to the end of the line.
                for c in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '"' => {
                for c in chars.by_ref() {
                    if c == '"' || c == '\n' {
                        break;
                    }
                }
            }
            '(' => open.push(')'),
            '{' => open.push('}'),
            // A stray closer is the parser's problem to report, not one to repair.
            ')' | '}' if open.last() == Some(&c) => {
                open.pop();
            }
            _ => {}
        }
    }
    if open.is_empty() {
        return None;
    }
    let mut repaired = text.to_string();
    repaired.push('\n');
    repaired.extend(open.iter().rev());
    repaired.push('\n');
    Some(repaired)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closes_in_reverse_order_ignoring_comments_and_strings() {
        assert_eq!(
            close_brackets("p -> {a} {\n a when f(x, // (\n"),
            Some("p -> {a} {\n a when f(x, // (\n\n)}\n".to_string())
        );
        assert_eq!(
            close_brackets("learned from \"(\" {"),
            Some("learned from \"(\" {\n}\n".into())
        );
        assert_eq!(close_brackets("concept a = (b)"), None);
    }
}
