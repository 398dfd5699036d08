//! Completion: every name that could be written at the cursor.
//!
//! Offered: concepts (with their signature), builtins, domain classes, the labels of
//! the enclosing preference, the parameters of the enclosing concept, the holes of the
//! document, keywords and type names. After a `?` only holes make sense, so only they
//! are offered. Each item replaces the partial word before the cursor (including its
//! `?`), so accepting `?d_person` after `?d` does not write `??d_person`. The client
//! filters by what was typed; the server does not guess.

use lsp_types::{
    CompletionItem, CompletionItemKind, CompletionTextEdit, Documentation, MarkupContent,
    MarkupKind, Range, TextEdit,
};

use super::describe;
use super::position::TextLines;
use crate::check::types::Type;
use crate::load::Compiled;
use crate::syntax::ast::Item;

/// Words of the language, as the lexer knows them.
pub const KEYWORDS: &[&str] = &[
    "import",
    "domain",
    "objects",
    "terrains",
    "concept",
    "builtin",
    "preference",
    "when",
    "otherwise",
    "and",
    "or",
    "not",
    "if",
    "then",
    "else",
    "in",
    "learned",
    "from",
    "optimal",
    "within",
    "true",
    "false",
    "inf",
];

/// The completion items at byte `offset` of the document `text`.
pub fn complete(
    compiled: Option<&Compiled>,
    text: &str,
    offset: usize,
    markdown: bool,
) -> Vec<CompletionItem> {
    let offset = char_floor(text, offset);
    let start = word_start(text, offset);
    let lines = TextLines::new(text);
    let range = Range::new(lines.position(start), lines.position(offset));
    let after_question_mark = text[start..offset].starts_with('?');
    let mut items = Items {
        range,
        markdown,
        out: Vec::new(),
    };
    if let Some(compiled) = compiled {
        holes(compiled, start, &mut items);
        if !after_question_mark {
            names(compiled, offset, &mut items);
        }
    }
    if !after_question_mark {
        for k in KEYWORDS {
            items.push(k, CompletionItemKind::KEYWORD, None, None, "5");
        }
        for t in Type::NAMES {
            items.push(
                t,
                CompletionItemKind::TYPE_PARAMETER,
                Some("type".into()),
                None,
                "5",
            );
        }
    }
    items.out
}

/// Where the partial word ending at `offset` starts: identifier characters, and one
/// `?` before them.
fn word_start(text: &str, offset: usize) -> usize {
    let offset = char_floor(text, offset);
    let before = &text[..offset];
    let word = before
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_alphanumeric() || *c == '_')
        .last()
        .map_or(offset, |(i, _)| i);
    if before[..word].ends_with('?') {
        word - 1
    } else {
        word
    }
}

/// `offset` clamped to the text and moved back to the start of its character.
fn char_floor(text: &str, offset: usize) -> usize {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

struct Items {
    range: Range,
    markdown: bool,
    out: Vec<CompletionItem>,
}

impl Items {
    fn push(
        &mut self,
        label: &str,
        kind: CompletionItemKind,
        detail: Option<String>,
        doc: Option<&str>,
        rank: &str,
    ) {
        if self.out.iter().any(|i| i.label == label) {
            return;
        }
        let documentation = doc.map(|d| {
            if self.markdown {
                Documentation::MarkupContent(MarkupContent {
                    kind: MarkupKind::Markdown,
                    value: d.to_string(),
                })
            } else {
                Documentation::String(d.to_string())
            }
        });
        self.out.push(CompletionItem {
            label: label.to_string(),
            kind: Some(kind),
            detail,
            documentation,
            sort_text: Some(format!("{rank}{label}")),
            filter_text: Some(label.to_string()),
            text_edit: Some(CompletionTextEdit::Edit(TextEdit::new(
                self.range,
                label.to_string(),
            ))),
            ..CompletionItem::default()
        });
    }
}

/// The named holes used in the document, except one whose only use is the partial
/// word being completed (it is not a hole yet, just what was typed so far).
fn holes(compiled: &Compiled, word_start: usize, items: &mut Items) {
    let program = &compiled.checked.program;
    let root = compiled.root();
    for hole in &program.holes.holes {
        let elsewhere = hole
            .uses
            .iter()
            .any(|(f, span)| *f == root && span.start != word_start);
        if hole.anonymous || !elsewhere {
            continue;
        }
        let detail = format!(
            "{}: {}",
            hole.display(),
            describe::type_name(program, hole.ty)
        );
        let facts = describe::hole_facts(hole).join("\n\n");
        items.push(
            &hole.display(),
            CompletionItemKind::VARIABLE,
            Some(detail),
            Some(&facts),
            "4",
        );
    }
}

fn names(compiled: &Compiled, offset: usize, items: &mut Items) {
    let program = &compiled.checked.program;
    // The definition the cursor is in: the last one starting before it, so that a
    // half-typed rule at the end of an unclosed preference still sees its labels.
    let around = compiled.root_parsed().and_then(|parsed| {
        parsed
            .module
            .items
            .iter()
            .take_while(|i| i.span().start <= offset)
            .last()
    });
    match around {
        Some(Item::Preference(p)) => {
            for l in &p.labels {
                let detail = format!("label of {}", p.name.name);
                items.push(
                    &l.name,
                    CompletionItemKind::ENUM_MEMBER,
                    Some(detail),
                    None,
                    "0",
                );
            }
        }
        Some(Item::Concept(c)) => {
            for p in &c.params {
                let ty: Vec<&str> = p.ty.alternatives.iter().map(|t| t.name.as_str()).collect();
                let detail = format!("{}: {} (parameter)", p.name.name, ty.join(" | "));
                items.push(
                    &p.name.name,
                    CompletionItemKind::VARIABLE,
                    Some(detail),
                    None,
                    "0",
                );
            }
        }
        _ => {}
    }
    for c in &program.concepts {
        let signature = describe::concept_signature(c);
        items.push(
            &c.name,
            CompletionItemKind::FUNCTION,
            Some(signature),
            c.doc.as_deref(),
            "1",
        );
    }
    for b in &program.builtins {
        let signature = describe::builtin_signature(b);
        items.push(
            &b.name,
            CompletionItemKind::FIELD,
            Some(signature),
            b.doc.as_deref(),
            "2",
        );
    }
    for o in &program.domain.objects {
        items.push(
            o,
            CompletionItemKind::ENUM_MEMBER,
            Some("object".into()),
            None,
            "3",
        );
    }
    for t in &program.domain.terrains {
        items.push(
            t,
            CompletionItemKind::ENUM_MEMBER,
            Some("terrain".into()),
            None,
            "3",
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::FsResolver;
    use crate::lsp::document::Document;
    use std::str::FromStr;

    /// The labels offered at the end of `text`, checked as an editor's document.
    fn offered(text: &str) -> Vec<String> {
        let uri = lsp_types::Uri::from_str("untitled:t").unwrap();
        let mut doc = Document::new(uri, 1, text.to_string());
        doc.check(&FsResolver::default());
        complete(doc.context(), text, text.len(), false)
            .into_iter()
            .map(|i| i.label)
            .collect()
    }

    #[test]
    fn words_start_after_separators_and_include_a_question_mark() {
        assert_eq!(word_start("a > ?d_pe", 9), 4);
        assert_eq!(word_start("is_on(side", 10), 6);
        assert_eq!(word_start("x ", 2), 2);
        assert_eq!(word_start("é", 1), 0);
        // Offsets inside a character or past the end do not panic.
        assert!(complete(None, "é", 1, false)
            .iter()
            .any(|i| i.label == "when"));
        assert!(!complete(None, "x", 99, false).is_empty());
    }

    #[test]
    fn offers_concepts_classes_labels_and_holes() {
        let text = "domain { objects person terrains sidewalk }\n\
                    preference p -> {safe, unsafe} {\n    safe when is_far_away_from(person, ?d)\n    ";
        // The text stops inside the preference, as it does while typing.
        let labels = offered(text);
        for wanted in [
            "is_on",
            "distance_to",
            "person",
            "sidewalk",
            "safe",
            "unsafe",
            "?d",
            "when",
        ] {
            assert!(
                labels.iter().any(|l| l == wanted),
                "{wanted} missing from {labels:?}"
            );
        }
        let only_holes = offered(&format!("{text}?"));
        assert!(only_holes.iter().all(|l| l.starts_with('?')));
        assert!(only_holes.iter().any(|l| l == "?d"), "{only_holes:?}");
    }
}
