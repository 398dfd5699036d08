//! Document symbols: the outline of the document, from its syntax tree alone, so that
//! it is there even when the program does not check.
//!
//! Domain (its classes as children), concepts, builtins, preferences (their rules as
//! children, named by the rule's text) and learned blocks (their values as children).
//! Clients that cannot nest symbols get the same list flattened, each child naming
//! its container.

use lsp_types::{
    DocumentSymbol, DocumentSymbolResponse, Location, SymbolInformation, SymbolKind, Uri,
};

use super::position::TextLines;
use crate::format;
use crate::syntax::ast::{ClassKind, Item, Module, Span, TypeExpr};

/// Rule names longer than this are shortened with an ellipsis.
const RULE_NAME_WIDTH: usize = 60;

pub fn symbols(
    module: &Module,
    text: &str,
    uri: &Uri,
    hierarchical: bool,
) -> DocumentSymbolResponse {
    let lines = TextLines::new(text);
    let tree: Vec<DocumentSymbol> = module
        .items
        .iter()
        .filter_map(|item| item_symbol(item, &lines))
        .collect();
    if hierarchical {
        DocumentSymbolResponse::Nested(tree)
    } else {
        let mut flat = Vec::new();
        flatten(&tree, None, uri, &mut flat);
        DocumentSymbolResponse::Flat(flat)
    }
}

fn item_symbol(item: &Item, lines: &TextLines<'_>) -> Option<DocumentSymbol> {
    Some(match item {
        Item::Domain(d) => {
            let children = d
                .sections
                .iter()
                .flat_map(|s| s.classes.iter().map(move |c| (s.kind, c)))
                .map(|(kind, c)| {
                    let detail = match kind {
                        ClassKind::Object => "object",
                        ClassKind::Terrain => "terrain",
                    };
                    symbol(
                        &c.name,
                        Some(detail.into()),
                        SymbolKind::ENUM_MEMBER,
                        &c.span,
                        &c.span,
                        lines,
                        Vec::new(),
                    )
                })
                .collect();
            symbol(
                "domain",
                None,
                SymbolKind::NAMESPACE,
                &d.span,
                &d.span,
                lines,
                children,
            )
        }
        Item::Concept(c) => {
            let params: Vec<String> = c
                .params
                .iter()
                .map(|p| format!("{}: {}", p.name.name, type_text(&p.ty)))
                .collect();
            let ret = c
                .ret
                .as_ref()
                .map(|t| format!(" -> {}", type_text(t)))
                .unwrap_or_default();
            let detail = format!("({}){ret}", params.join(", "));
            symbol(
                &c.name.name,
                Some(detail),
                SymbolKind::FUNCTION,
                &c.span,
                &c.name.span,
                lines,
                Vec::new(),
            )
        }
        Item::Builtin(b) => {
            let detail = format!("builtin -> {}", type_text(&b.ret));
            symbol(
                &b.name.name,
                Some(detail),
                SymbolKind::FIELD,
                &b.span,
                &b.name.span,
                lines,
                Vec::new(),
            )
        }
        Item::Preference(p) => {
            let labels: Vec<&str> = p.labels.iter().map(|l| l.name.as_str()).collect();
            let children = p
                .rules
                .iter()
                .map(|r| {
                    let name = match &r.condition {
                        Some(c) => format!("{} when {}", format::expr(&r.result), format::expr(c)),
                        None => format!("{} otherwise", format::expr(&r.result)),
                    };
                    symbol(
                        &shorten(&name),
                        None,
                        SymbolKind::EVENT,
                        &r.span,
                        &r.result.span,
                        lines,
                        Vec::new(),
                    )
                })
                .collect();
            let detail = format!("{{{}}}", labels.join(", "));
            symbol(
                &p.name.name,
                Some(detail),
                SymbolKind::CLASS,
                &p.span,
                &p.name.span,
                lines,
                children,
            )
        }
        Item::Learned(l) => {
            let children = l
                .entries
                .iter()
                .map(|e| {
                    let value = match &e.value.unit {
                        Some((unit, _)) => format!("{} {}", e.value.text, unit.suffix()),
                        None => e.value.text.clone(),
                    };
                    symbol(
                        &format!("?{}", e.hole.name),
                        Some(value),
                        SymbolKind::CONSTANT,
                        &e.span,
                        &e.hole.span,
                        lines,
                        Vec::new(),
                    )
                })
                .collect();
            let detail = l.source.as_ref().map(|(s, _)| format!("from {s}"));
            symbol(
                "learned",
                detail,
                SymbolKind::NAMESPACE,
                &l.span,
                &l.span,
                lines,
                children,
            )
        }
        Item::Import(_) | Item::Error(_) => return None,
    })
}

#[allow(deprecated)] // `deprecated` is a required field of the protocol type.
fn symbol(
    name: &str,
    detail: Option<String>,
    kind: SymbolKind,
    span: &Span,
    selection: &Span,
    lines: &TextLines<'_>,
    children: Vec<DocumentSymbol>,
) -> DocumentSymbol {
    DocumentSymbol {
        // Clients reject empty names; a recovered definition may have one.
        name: if name.is_empty() {
            "?".to_string()
        } else {
            name.to_string()
        },
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: lines.range(span),
        selection_range: lines.range(selection),
        children: (!children.is_empty()).then_some(children),
    }
}

#[allow(deprecated)] // `deprecated` is a required field of the protocol type.
fn flatten(
    tree: &[DocumentSymbol],
    container: Option<&str>,
    uri: &Uri,
    out: &mut Vec<SymbolInformation>,
) {
    for s in tree {
        out.push(SymbolInformation {
            name: s.name.clone(),
            kind: s.kind,
            tags: None,
            deprecated: None,
            location: Location::new(uri.clone(), s.range),
            container_name: container.map(str::to_string),
        });
        if let Some(children) = &s.children {
            flatten(children, Some(&s.name), uri, out);
        }
    }
}

fn type_text(t: &TypeExpr) -> String {
    let names: Vec<&str> = t.alternatives.iter().map(|a| a.name.as_str()).collect();
    names.join(" | ")
}

fn shorten(text: &str) -> String {
    if text.chars().count() <= RULE_NAME_WIDTH {
        return text.to_string();
    }
    let cut: String = text.chars().take(RULE_NAME_WIDTH - 1).collect();
    format!("{cut}…")
}
