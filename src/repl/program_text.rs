//! The session's program is text: a definition typed at the prompt replaces the
//! definition of the same name in that text (or is appended), so `:save` writes a
//! program that reads like one written by hand, comments and layout kept.
//!
//! Takes the program text and the typed definitions (already parsed without errors);
//! produces the new text. Identity: a concept, builtin or preference by its name; the
//! domain and the `learned` block are each one per program; imports by their target.

use crate::syntax::ast::{ImportTarget, Item};
use crate::syntax::parse_file;

/// What a definition replaces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Key {
    Domain,
    Learned,
    Named(String),
    Import(String),
}

pub fn key(item: &Item) -> Option<Key> {
    Some(match item {
        Item::Domain(_) => Key::Domain,
        Item::Learned(_) => Key::Learned,
        Item::Concept(c) => Key::Named(c.name.name.clone()),
        Item::Builtin(b) => Key::Named(b.name.name.clone()),
        Item::Preference(p) => Key::Named(p.name.name.clone()),
        Item::Import(i) => Key::Import(match &i.target {
            ImportTarget::Library(id) => id.name.clone(),
            ImportTarget::Path(p, _) => p.clone(),
        }),
        Item::Error(_) => return None,
    })
}

/// A human name for a key, for "defined concept `c`" messages.
pub fn describe(item: &Item) -> String {
    match item {
        Item::Domain(_) => "the domain".into(),
        Item::Learned(_) => "the learned values".into(),
        Item::Concept(c) => format!("concept `{}`", c.name.name),
        Item::Builtin(b) => format!("builtin `{}`", b.name.name),
        Item::Preference(p) => format!("preference `{}`", p.name.name),
        Item::Import(_) => "an import".into(),
        Item::Error(_) => "a definition".into(),
    }
}

/// Whether the definition replaced an existing one or was added.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    Replaced,
    Added,
}

/// `program` with `definition` (the text of one item, `///` docs included) put in place
/// of the item with the same key.
pub fn splice(program: &str, definition: &str, key: &Key) -> (String, Change) {
    let parsed = parse_file(0, program);
    let existing = parsed
        .module
        .items
        .iter()
        .find(|item| self::key(item).as_ref() == Some(key));
    match existing {
        Some(item) => {
            let span = item.span();
            let start = doc_start(program, span.start);
            let end = span.end.min(program.len());
            let mut out = String::with_capacity(program.len() + definition.len());
            out.push_str(&program[..start]);
            out.push_str(definition.trim());
            out.push_str(&program[end..]);
            (out, Change::Replaced)
        }
        None => {
            let mut out = program.trim_end().to_string();
            if !out.is_empty() {
                out.push_str("\n\n");
            }
            out.push_str(definition.trim());
            out.push('\n');
            (out, Change::Added)
        }
    }
}

/// The start of the `///` lines directly above offset `start` (the item's docs go with
/// it when it is replaced).
fn doc_start(text: &str, start: usize) -> usize {
    let mut start = start.min(text.len());
    // Only a definition that starts a line can have doc lines above it.
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
    if !text[line_start..start].trim().is_empty() {
        return start;
    }
    let mut result = line_start;
    while line_start > 0 {
        let prev_start = text[..line_start - 1]
            .rfind('\n')
            .map(|i| i + 1)
            .unwrap_or(0);
        if text[prev_start..line_start].trim_start().starts_with("///") {
            result = prev_start;
            line_start = prev_start;
        } else {
            break;
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    const PROGRAM: &str = "// header\n\n/// old doc\nconcept a = true\n\nconcept b = false\n";

    #[test]
    fn replaces_by_name_with_its_docs() {
        let (text, change) = splice(
            PROGRAM,
            "/// new doc\nconcept a = false",
            &Key::Named("a".into()),
        );
        assert_eq!(change, Change::Replaced);
        assert_eq!(
            text,
            "// header\n\n/// new doc\nconcept a = false\n\nconcept b = false\n"
        );
    }

    #[test]
    fn appends_new_definitions() {
        let (text, change) = splice(PROGRAM, "concept c = true", &Key::Named("c".into()));
        assert_eq!(change, Change::Added);
        assert!(text.ends_with("concept b = false\n\nconcept c = true\n"));
        let (text, _) = splice("", "domain { objects car }", &Key::Domain);
        assert_eq!(text, "domain { objects car }\n");
    }
}
