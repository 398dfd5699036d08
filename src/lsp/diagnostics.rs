//! The project's [`Diagnostic`]s → LSP diagnostics for one document.
//!
//! Same codes, messages and severities as `synapse check`: `code` is the stable id
//! (`E0201`), the first line of the message ends with the kebab-case name
//! (`[unknown-name]`), the primary label's text, the notes and the hint (`help: …`)
//! follow on their own lines, and secondary labels become related information (when the
//! client supports it; otherwise they are appended to the message too). Only
//! diagnostics whose primary label is in the document are published for it: problems
//! inside the prelude or another imported file belong to that file. A diagnostic
//! without a location is about the program as a whole: it is shown at the start.

use lsp_types::{
    DiagnosticRelatedInformation, DiagnosticSeverity, DiagnosticTag, NumberOrString, Position,
    Range, Uri,
};

use super::locations;
use super::position::TextLines;
use super::stdlib_files::StdlibFiles;
use crate::diagnostics::{codes, Diagnostic, Severity};
use crate::load::Compiled;

pub const SOURCE: &str = "synapse";

/// The diagnostics of `compiled` that belong to its root document.
pub fn for_document(
    compiled: &Compiled,
    uri: &Uri,
    related_information: bool,
    stdlib: &mut StdlibFiles,
) -> Vec<lsp_types::Diagnostic> {
    let root = compiled.root();
    let lines = TextLines::new(compiled.sources.text(root));
    compiled
        .diagnostics
        .iter()
        .filter(|d| d.primary.as_ref().is_none_or(|p| p.file == root))
        .map(|d| convert(d, compiled, uri, &lines, related_information, stdlib))
        .collect()
}

fn convert(
    d: &Diagnostic,
    compiled: &Compiled,
    uri: &Uri,
    lines: &TextLines<'_>,
    related_information: bool,
    stdlib: &mut StdlibFiles,
) -> lsp_types::Diagnostic {
    let range = d
        .primary
        .as_ref()
        .map_or(Range::new(Position::new(0, 0), Position::new(0, 0)), |p| {
            lines.range(&p.span)
        });
    let mut message = format!("{} [{}]", d.message, d.code.name);
    if let Some(p) = &d.primary {
        if !p.message.is_empty() && p.message != d.message {
            message.push_str(&format!("\n{}", p.message));
        }
    }
    let mut related = Vec::new();
    for s in &d.secondary {
        match locations::location(compiled, uri, s.file, &s.span, stdlib) {
            Some(location) if related_information => related.push(DiagnosticRelatedInformation {
                location,
                message: s.message.clone(),
            }),
            _ => {
                let (line, column) = compiled.sources.line_column(s.file, s.span.start);
                message.push_str(&format!(
                    "\n{}:{line}:{column}: {}",
                    compiled.sources.name(s.file),
                    s.message
                ));
            }
        }
    }
    for note in &d.notes {
        message.push_str(&format!("\nnote: {note}"));
    }
    if let Some(hint) = &d.hint {
        message.push_str(&format!("\nhelp: {hint}"));
    }
    lsp_types::Diagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.id.to_string())),
        code_description: None,
        source: Some(SOURCE.to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        // Editors grey out code that never runs.
        tags: (d.code == codes::UNREACHABLE_RULE).then(|| vec![DiagnosticTag::UNNECESSARY]),
        data: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;
    use std::str::FromStr;

    #[test]
    fn codes_ranges_and_hints_follow_the_checker() {
        // 'é' before the error: the column counts UTF-16 units, not bytes.
        let text = "/// é\nconcept a = distance_to(personn) > 1\n";
        let compiled = compile_str("t.syn", text);
        let uri = Uri::from_str("file:///t.syn").unwrap();
        let ds = for_document(&compiled, &uri, true, &mut StdlibFiles::default());
        let d = ds
            .iter()
            .find(|d| d.code == Some(NumberOrString::String("E0201".into())))
            .unwrap_or_else(|| panic!("no E0201 in {ds:?}"));
        assert_eq!(d.range.start, Position::new(1, 24));
        assert_eq!(d.range.end, Position::new(1, 31));
        assert!(d.message.contains("[unknown-name]"), "{}", d.message);
        assert_eq!(d.source.as_deref(), Some(SOURCE));
    }
}
