//! One structured diagnostic type for every stage, and its two renderers.
//!
//! Every phase (lexer, parser, resolver, type checker, scene loader, learner…) reports
//! problems as [`Diagnostic`] values. The terminal renderer uses codespan-reporting; the
//! JSON renderer (`--format json`) and the language server convert the same value. Nothing
//! formats an error string by hand twice.
//!
//! Codes are stable: once published, a code keeps its meaning. The full list lives in
//! [`codes`] so that the README, the LSP and the tests agree on it.

use std::ops::Range;

use codespan_reporting::diagnostic as cs;
use codespan_reporting::term;
use serde::Serialize;

use crate::source::{FileId, SourceMap};

/// How bad a diagnostic is. Only errors make a command fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Warning,
    Error,
}

/// A located piece of text a diagnostic points at.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Label {
    pub file: FileId,
    pub span: Range<usize>,
    pub message: String,
}

impl Label {
    pub fn new(file: FileId, span: Range<usize>, message: impl Into<String>) -> Self {
        Label {
            file,
            span,
            message: message.into(),
        }
    }
}

/// A problem found in the user's input, with a stable code and prose that says what is
/// wrong, where, and how to fix it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub code: codes::Code,
    pub severity: Severity,
    pub message: String,
    /// Where the problem is. `None` for problems that are not in a source file (a missing
    /// scene file, a solver time-out).
    pub primary: Option<Label>,
    pub secondary: Vec<Label>,
    pub notes: Vec<String>,
    pub hint: Option<String>,
}

impl Diagnostic {
    pub fn error(code: codes::Code, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            notes: Vec::new(),
            hint: None,
        }
    }

    pub fn warning(code: codes::Code, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message)
        }
    }

    pub fn at(mut self, file: FileId, span: Range<usize>, message: impl Into<String>) -> Self {
        self.primary = Some(Label::new(file, span, message));
        self
    }

    pub fn with_secondary(
        mut self,
        file: FileId,
        span: Range<usize>,
        message: impl Into<String>,
    ) -> Self {
        self.secondary.push(Label::new(file, span, message));
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    fn to_codespan(&self) -> cs::Diagnostic<FileId> {
        let base = match self.severity {
            Severity::Error => cs::Diagnostic::error(),
            Severity::Warning => cs::Diagnostic::warning(),
        };
        let mut labels = Vec::new();
        if let Some(p) = &self.primary {
            labels.push(cs::Label::primary(p.file, p.span.clone()).with_message(&p.message));
        }
        for s in &self.secondary {
            labels.push(cs::Label::secondary(s.file, s.span.clone()).with_message(&s.message));
        }
        let mut notes = self.notes.clone();
        if let Some(h) = &self.hint {
            notes.push(format!("help: {h}"));
        }
        base.with_message(&self.message)
            .with_code(format!("{}/{}", self.code.id, self.code.name))
            .with_labels(labels)
            .with_notes(notes)
    }
}

/// Renders diagnostics for a terminal (colour when `color` is set) into a string.
///
/// Control characters in the sources and in the messages are shown escaped
/// ([`crate::printable`]): a hostile file must not drive the terminal it is reported on.
pub fn render_terminal(sources: &SourceMap, diagnostics: &[Diagnostic], color: bool) -> String {
    let escaped = escape_for_terminal(sources, diagnostics);
    let (sources, diagnostics) = match &escaped {
        Some((s, d)) => (s, d.as_slice()),
        None => (sources, diagnostics),
    };
    let mut buffer = if color {
        term::termcolor::Buffer::ansi()
    } else {
        term::termcolor::Buffer::no_color()
    };
    let config = term::Config::default();
    for d in diagnostics {
        // Rendering only fails on a span outside its file, which is a bug of ours; fall
        // back to the plain message rather than lose the diagnostic.
        if term::emit_to_write_style(&mut buffer, &config, sources.files(), &d.to_codespan())
            .is_err()
        {
            let _ = std::io::Write::write_all(
                &mut buffer,
                format!("error[{}]: {}\n", d.code.id, d.message).as_bytes(),
            );
        }
    }
    String::from_utf8_lossy(buffer.as_slice()).into_owned()
}

/// The sources and diagnostics with control characters escaped and spans moved to match;
/// `None` when nothing needs it (the usual case costs one scan).
fn escape_for_terminal(
    sources: &SourceMap,
    diagnostics: &[Diagnostic],
) -> Option<(SourceMap, Vec<Diagnostic>)> {
    use crate::printable::{escape, escape_source};
    let files: Vec<_> = (0..sources.len())
        .map(|id| (escape(sources.name(id)), escape_source(sources.text(id))))
        .collect();
    let text_changed = |d: &Diagnostic| {
        let labels = d.primary.iter().chain(&d.secondary);
        std::iter::once(&d.message)
            .chain(labels.map(|l| &l.message))
            .chain(&d.notes)
            .chain(&d.hint)
            .any(|t| matches!(escape(t), std::borrow::Cow::Owned(_)))
    };
    let files_changed = files
        .iter()
        .any(|(name, text)| matches!(name, std::borrow::Cow::Owned(_)) || text.changed());
    if !files_changed && !diagnostics.iter().any(text_changed) {
        return None;
    }
    let mut escaped_sources = SourceMap::new();
    for (name, text) in &files {
        escaped_sources.add(name.to_string(), text.text.clone());
    }
    let label = |l: &Label| Label {
        file: l.file,
        span: files.get(l.file).map_or(l.span.clone(), |(_, t)| {
            t.offset(l.span.start)..t.offset(l.span.end)
        }),
        message: escape(&l.message).into_owned(),
    };
    let escaped_diagnostics = diagnostics
        .iter()
        .map(|d| Diagnostic {
            code: d.code,
            severity: d.severity,
            message: escape(&d.message).into_owned(),
            primary: d.primary.as_ref().map(label),
            secondary: d.secondary.iter().map(label).collect(),
            notes: d.notes.iter().map(|n| escape(n).into_owned()).collect(),
            hint: d.hint.as_ref().map(|h| escape(h).into_owned()),
        })
        .collect();
    Some((escaped_sources, escaped_diagnostics))
}

/// The machine-readable form of one diagnostic (`--format json`, LSP).
#[derive(Debug, Clone, Serialize)]
pub struct JsonDiagnostic {
    pub code: &'static str,
    pub name: &'static str,
    pub severity: Severity,
    pub message: String,
    pub file: Option<String>,
    /// 1-based line and column (in characters) of the primary label's start.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// Byte offsets `[start, end)` of the primary label.
    pub span: Option<[usize; 2]>,
    pub labels: Vec<JsonLabel>,
    pub notes: Vec<String>,
    pub hint: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct JsonLabel {
    pub primary: bool,
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub span: [usize; 2],
    pub message: String,
}

impl Diagnostic {
    pub fn to_json(&self, sources: &SourceMap) -> JsonDiagnostic {
        let label = |l: &Label, primary: bool| {
            let (line, column) = sources.line_column(l.file, l.span.start);
            JsonLabel {
                primary,
                file: sources.name(l.file).to_string(),
                line,
                column,
                span: [l.span.start, l.span.end],
                message: l.message.clone(),
            }
        };
        let mut labels = Vec::new();
        if let Some(p) = &self.primary {
            labels.push(label(p, true));
        }
        labels.extend(self.secondary.iter().map(|s| label(s, false)));
        let first = labels.first().filter(|l| l.primary);
        JsonDiagnostic {
            code: self.code.id,
            name: self.code.name,
            severity: self.severity,
            message: self.message.clone(),
            file: first.map(|l| l.file.clone()),
            line: first.map(|l| l.line),
            column: first.map(|l| l.column),
            span: first.map(|l| l.span),
            labels,
            notes: self.notes.clone(),
            hint: self.hint.clone(),
        }
    }
}

/// Renders diagnostics as a JSON array.
pub fn render_json(sources: &SourceMap, diagnostics: &[Diagnostic]) -> String {
    let items: Vec<JsonDiagnostic> = diagnostics.iter().map(|d| d.to_json(sources)).collect();
    serde_json::to_string_pretty(&items).unwrap_or_else(|_| "[]".to_string())
}

/// Stable diagnostic codes. `E01xx` syntax, `E02xx` names, `E03xx` types and units,
/// `E04xx` holes and learned values, `W05xx` warnings about programs, `E06xx` scenes and
/// images, `E07xx` demonstrations and learning, `E08xx` running and perception.
pub mod codes {
    /// A stable code with a kebab-case name (the LSP shows the name).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub struct Code {
        pub id: &'static str,
        pub name: &'static str,
    }

    macro_rules! codes {
        ($($konst:ident = $id:literal $name:literal;)*) => {
            $(pub const $konst: Code = Code { id: $id, name: $name };)*
            /// Every code, for documentation and tests.
            pub const ALL: &[Code] = &[$($konst),*];
        };
    }

    codes! {
        INVALID_UTF8 = "E0100" "invalid-utf8";
        UNEXPECTED_CHARACTER = "E0101" "unexpected-character";
        UNTERMINATED_STRING = "E0102" "unterminated-string";
        INVALID_NUMBER = "E0103" "invalid-number";
        SYNTAX_ERROR = "E0104" "syntax-error";
        UNEXPECTED_EOF = "E0105" "unexpected-end-of-file";
        ASSIGN_INSTEAD_OF_EQ = "E0106" "assignment-instead-of-equality";
        NESTING_TOO_DEEP = "E0107" "nesting-too-deep";
        UNKNOWN_UNIT = "E0108" "unknown-unit";
        UNKNOWN_NAME = "E0201" "unknown-name";
        UNKNOWN_CLASS = "E0202" "unknown-class";
        DUPLICATE_DEFINITION = "E0203" "duplicate-definition";
        WRONG_ARITY = "E0204" "wrong-arity";
        RECURSIVE_CONCEPT = "E0205" "recursive-concept";
        UNKNOWN_IMPORT = "E0206" "unknown-import";
        LABEL_NOT_IN_SET = "E0207" "label-not-in-set";
        DUPLICATE_CLASS = "E0208" "duplicate-class";
        NOT_CALLABLE = "E0209" "not-callable";
        IMPORT_ERROR = "E0210" "import-error";
        LIBRARY_EXISTS = "E0211" "library-file-exists";
        CONCEPTS_TOO_DEEP = "E0212" "concepts-nested-too-deep";
        IMPORTS_TOO_DEEP = "E0213" "imports-nested-too-deep";
        TYPE_MISMATCH = "E0301" "type-mismatch";
        UNIT_MISMATCH = "E0302" "unit-mismatch";
        HOLE_TYPE_CONFLICT = "E0303" "hole-type-conflict";
        CONDITION_NOT_BOOL = "E0304" "condition-not-bool";
        NOT_COMPARABLE = "E0305" "not-comparable";
        HOLE_NOT_NUMERIC = "E0306" "hole-not-numeric";
        REVERSED_HOLE_BOUNDS = "E0401" "reversed-hole-bounds";
        CONFLICTING_HOLE_BOUNDS = "E0402" "conflicting-hole-bounds";
        LEARNED_OUTSIDE_BOUNDS = "E0403" "learned-value-outside-bounds";
        DUPLICATE_LEARNED = "E0404" "duplicate-learned-value";
        STALE_LEARNED = "W0405" "learned-value-for-unknown-hole";
        NO_OTHERWISE = "W0501" "missing-otherwise";
        UNREACHABLE_RULE = "W0502" "unreachable-rule";
        NO_PREFERENCE = "W0503" "no-preference";
        DIVISION_BY_ZERO = "W0504" "division-by-zero";
        SCENE_IO = "E0601" "scene-file-unreadable";
        SCENE_INVALID = "E0602" "scene-invalid";
        SCENE_SIZE_MISMATCH = "E0603" "scene-size-mismatch";
        SCENE_UNKNOWN_CLASS = "E0604" "scene-unknown-class";
        OUTPUT_NOT_EMPTY = "E0609" "output-not-empty";
        DEMOS_INVALID = "E0701" "demonstrations-invalid";
        UNSATISFIED_DEMOS = "W0702" "unsatisfied-demonstrations";
        SOLVER_TIMEOUT = "W0703" "solver-time-limit";
        SOLVER_FAILED = "E0704" "solver-failed";
        VALUE_AT_BOUND = "W0705" "value-at-bound";
        CONFLICTING_DEMOS = "W0706" "conflicting-demonstrations";
        MASK_SIZE_MISMATCH = "E0707" "mask-size-mismatch";
        UNCONSTRAINED_HOLE = "W0708" "unconstrained-hole";
        STATED_VALUE_CONTRADICTED = "W0709" "stated-value-contradicted";
        SOLVER_MEMORY = "W0710" "solver-memory-limit";
        TIME_LIMIT_BEFORE_SEARCH = "E0711" "time-limit-before-search";
        UNFILLED_HOLES = "E0801" "unfilled-holes";
        UNSUPPORTED_FEATURE = "E0802" "unsupported-feature";
        AMBIGUOUS_PREFERENCE = "E0803" "ambiguous-preference";
        PERCEPTION = "E0804" "perception-failed";
        INTERRUPTED = "E0805" "interrupted";
    }
}
