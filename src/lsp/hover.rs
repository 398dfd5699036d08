//! Hover: what the thing under the cursor is.
//!
//! A concept or builtin shows its signature and doc comment; a hole its type and, once
//! learned, its value, optimal interval and the demonstrations it came from; a class,
//! label, parameter or preference what it is; any other expression its type.

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};

use super::describe;
use super::lookup::{self, Target};
use super::position::TextLines;
use crate::load::Compiled;
use crate::syntax::ast::ClassKind;

/// The hover at byte `offset` of the document, `None` when there is nothing there.
pub fn hover(compiled: &Compiled, text: &str, offset: usize, markdown: bool) -> Option<Hover> {
    let found = lookup::at(compiled, offset)?;
    let program = &compiled.checked.program;
    let (code, prose): (String, Vec<String>) = match &found.target {
        Target::Concept(id) => {
            let c = program.concepts.get(*id)?;
            (
                describe::concept_signature(c),
                doc_and_home(compiled, c.doc.as_deref(), c.origin.file),
            )
        }
        Target::Builtin(id) => {
            let b = program.builtins.get(*id)?;
            let mut prose = doc_and_home(compiled, b.doc.as_deref(), b.origin.file);
            prose.push("Implemented in Rust over the scene's perception maps.".to_string());
            (describe::builtin_signature(b), prose)
        }
        Target::Hole(id) => {
            let h = program.holes.get(*id)?;
            (
                format!("{}: {}", h.display(), describe::type_name(program, h.ty)),
                describe::hole_facts(h),
            )
        }
        Target::Class(name, kind) => {
            let kind = match kind {
                ClassKind::Object => "object",
                ClassKind::Terrain => "terrain",
            };
            (
                format!("{name}: {kind}"),
                vec![format!("A class of the domain's {kind}s.")],
            )
        }
        Target::Label { preference, label } => {
            let p = program.preferences.get(*preference)?;
            let name = p.labels.get(*label)?;
            (
                format!(
                    "{name}: {}",
                    describe::type_name(program, crate::check::types::Type::Label(*preference))
                ),
                vec![format!(
                    "A label of `{}`.",
                    describe::preference_signature(p)
                )],
            )
        }
        Target::Param { name, ty, of } => (
            format!("{name}: {ty}"),
            vec![format!("A parameter of `{of}`.")],
        ),
        Target::Preference(index) => {
            let p = program.preferences.get(*index)?;
            let mut prose: Vec<String> = p.doc.iter().cloned().collect();
            prose.push(format!(
                "{} rule{}.",
                p.rules.len(),
                if p.rules.len() == 1 { "" } else { "s" }
            ));
            (describe::preference_signature(p), prose)
        }
        Target::Expr(e) => (describe::type_name(program, e.ty), Vec::new()),
    };
    let lines = TextLines::new(text);
    Some(Hover {
        contents: HoverContents::Markup(render(&code, &prose, markdown)),
        range: Some(lines.range(&found.span)),
    })
}

/// The doc comment, and where the definition lives when it is not this document.
fn doc_and_home(compiled: &Compiled, doc: Option<&str>, file: usize) -> Vec<String> {
    let mut prose: Vec<String> = doc.map(str::to_string).into_iter().collect();
    if file != compiled.root() {
        prose.push(format!("Defined in {}.", compiled.sources.name(file)));
    }
    prose
}

fn render(code: &str, prose: &[String], markdown: bool) -> MarkupContent {
    let value = if markdown {
        let mut out = format!("```synapse\n{code}\n```");
        for p in prose {
            out.push_str("\n\n");
            out.push_str(p);
        }
        out
    } else {
        std::iter::once(code.to_string())
            .chain(prose.iter().cloned())
            .collect::<Vec<_>>()
            .join("\n\n")
    };
    MarkupContent {
        kind: if markdown {
            MarkupKind::Markdown
        } else {
            MarkupKind::PlainText
        },
        value,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;

    const TEXT: &str = "domain { objects car }\n\
        /// Close to a car.\n\
        concept near(d: meters) -> bool = distance_to(car) < d\n\
        preference p -> {a, b} {\n    a when near(?d) and slope < 10\n    b otherwise\n}\n";

    fn hover_text(at: &str, delta: usize) -> Option<String> {
        let compiled = compile_str("t.syn", TEXT);
        assert!(!compiled.has_errors(), "{:?}", compiled.diagnostics);
        let offset = TEXT.find(at).unwrap() + delta;
        hover(&compiled, TEXT, offset, false).map(|h| match h.contents {
            HoverContents::Markup(m) => m.value,
            other => panic!("not markup: {other:?}"),
        })
    }

    #[test]
    fn names_at_their_definition_and_at_their_use() {
        let at_definition = hover_text("near(d", 0).unwrap();
        assert!(at_definition.starts_with("concept near(d: meters) -> bool\n\nClose to a car."));
        assert_eq!(hover_text("near(?d", 2), Some(at_definition));
        assert!(hover_text("< d\n", 2).unwrap().starts_with("d: meters"));
        assert!(hover_text("car) <", 0).unwrap().starts_with("car: object"));
        assert!(hover_text("p ->", 0)
            .unwrap()
            .starts_with("preference p -> {a, b}"));
    }

    #[test]
    fn holes_and_plain_expressions() {
        let hole = hover_text("?d)", 1).unwrap();
        assert!(hole.starts_with("?d: meters"), "{hole}");
        assert!(hole.contains("not learned yet"));
        assert_eq!(hover_text("< 10", 0).as_deref(), Some("bool"));
        assert_eq!(hover_text("10", 1).as_deref(), Some("degrees"));
        assert_eq!(hover_text("    a when", 0), None);
    }
}
