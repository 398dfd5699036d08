//! Positions: byte offsets (what every span in the crate uses) ↔ LSP positions.
//!
//! An LSP position is a zero-based line and a column counted in UTF-16 code units (the
//! protocol's default and only mandatory encoding). Lines end at `\n`, `\r\n` or a lone
//! `\r`, as the protocol says. Conversions never fail: a position past the end of a line
//! or of the text is clamped to that end, and a column inside a character (between the
//! two halves of a surrogate pair) lands before that character, so the resulting byte
//! offset is always a character boundary of the text.

use lsp_types::{Position, Range};

use crate::syntax::ast::Span;

/// The line starts of one text, for converting in both directions.
pub struct TextLines<'t> {
    text: &'t str,
    /// Byte offset where each line starts; the first is 0.
    starts: Vec<usize>,
}

impl<'t> TextLines<'t> {
    pub fn new(text: &'t str) -> Self {
        let bytes = text.as_bytes();
        let mut starts = vec![0];
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\n' => starts.push(i + 1),
                b'\r' if bytes.get(i + 1) != Some(&b'\n') => starts.push(i + 1),
                _ => {}
            }
            i += 1;
        }
        TextLines { text, starts }
    }

    /// The LSP position of a byte offset (clamped to the text, floored to a character).
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        // The last line starting at or before the offset.
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let column: usize = self.text[start..offset].chars().map(char::len_utf16).sum();
        Position::new(to_u32(line), to_u32(column))
    }

    /// The byte offset of an LSP position (clamped as described in the module docs).
    pub fn offset(&self, position: Position) -> usize {
        let line = position.line as usize;
        let Some(&start) = self.starts.get(line) else {
            return self.text.len();
        };
        let end = self.line_content_end(line);
        let wanted = position.character as usize;
        let mut units = 0;
        for (i, c) in self.text[start..end].char_indices() {
            if units + c.len_utf16() > wanted {
                return start + i;
            }
            units += c.len_utf16();
        }
        end
    }

    pub fn range(&self, span: &Span) -> Range {
        Range::new(self.position(span.start), self.position(span.end))
    }

    /// The range of the whole text.
    pub fn full_range(&self) -> Range {
        Range::new(Position::new(0, 0), self.position(self.text.len()))
    }

    /// Where the content of `line` ends, before its line terminator.
    fn line_content_end(&self, line: usize) -> usize {
        let Some(&next) = self.starts.get(line + 1) else {
            return self.text.len();
        };
        let bytes = self.text.as_bytes();
        let mut end = next;
        if end > 0 && bytes[end - 1] == b'\n' {
            end -= 1;
        }
        if end > 0 && bytes[end - 1] == b'\r' {
            end -= 1;
        }
        end
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_code_units() {
        // 'é' is 2 bytes and 1 UTF-16 unit; '𝔸' is 4 bytes and 2 units (a surrogate pair).
        let text = "ab\né𝔸x\n";
        let lines = TextLines::new(text);
        assert_eq!(lines.position(0), Position::new(0, 0));
        assert_eq!(lines.position(3), Position::new(1, 0));
        assert_eq!(lines.position(5), Position::new(1, 1)); // before '𝔸'
        assert_eq!(lines.position(9), Position::new(1, 3)); // before 'x'
        assert_eq!(lines.position(10), Position::new(1, 4)); // end of line 1
        assert_eq!(lines.position(text.len()), Position::new(2, 0));
    }

    #[test]
    fn offsets_round_trip_through_positions() {
        let text = "préférence 𝔸 -> {a}\r\n  a otherwise\rb\n";
        let lines = TextLines::new(text);
        for (offset, _) in text.char_indices() {
            // Between the `\r` and `\n` of a line end is no position an editor can name.
            if text[..offset].ends_with('\r') && text[offset..].starts_with('\n') {
                continue;
            }
            assert_eq!(lines.offset(lines.position(offset)), offset, "at {offset}");
        }
        assert_eq!(lines.offset(lines.position(text.len())), text.len());
    }

    #[test]
    fn crlf_and_lone_cr_end_lines() {
        let text = "a\r\nb\rc";
        let lines = TextLines::new(text);
        assert_eq!(lines.position(3), Position::new(1, 0));
        assert_eq!(lines.position(5), Position::new(2, 0));
        // The `\r` of `\r\n` belongs to line 0 but is not part of its content.
        assert_eq!(lines.offset(Position::new(0, 9)), 1);
    }

    #[test]
    fn positions_out_of_range_are_clamped() {
        let text = "ab\n𝔸";
        let lines = TextLines::new(text);
        assert_eq!(lines.offset(Position::new(0, 99)), 2);
        assert_eq!(lines.offset(Position::new(7, 0)), text.len());
        // Column 1 is between the two halves of '𝔸': it lands before the character.
        assert_eq!(lines.offset(Position::new(1, 1)), 3);
        // A byte offset inside a character is floored to its start.
        assert_eq!(lines.position(4), Position::new(1, 0));
        assert_eq!(lines.position(999), Position::new(1, 2));
    }
}
