//! Formatting: the document in the canonical layout of `synapse fmt`, as one edit.
//!
//! The same [`format::format`] as the command line, so the editor and CI agree. A file
//! with syntax errors gets no edit (`None`): the formatter does not guess what broken
//! text meant. An already canonical file gets an empty list of edits.

use lsp_types::TextEdit;

use super::position::TextLines;
use crate::format;
use crate::syntax::parse_file;

pub fn format_document(text: &str) -> Option<Vec<TextEdit>> {
    let parsed = parse_file(0, text);
    let formatted = format::format(&parsed, text)?;
    if formatted == text {
        return Some(Vec::new());
    }
    let range = TextLines::new(text).full_range();
    Some(vec![TextEdit::new(range, formatted)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_whole_text_and_refuses_broken_text() {
        let edits = format_document("concept   a =   true").unwrap();
        assert_eq!(edits.len(), 1);
        assert_eq!(edits[0].new_text, "concept a = true\n");
        assert_eq!(format_document("concept a = true\n"), Some(Vec::new()));
        assert_eq!(format_document("concept a = (true"), None);
    }
}
