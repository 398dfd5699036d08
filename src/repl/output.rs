//! What a command produces, before it meets a terminal: text, diagnostics (with the
//! sources they point into) or a label map to preview. The front end renders them; tests
//! look at them directly.

use std::path::PathBuf;

use crate::diagnostics::{render_terminal, Diagnostic};
use crate::eval::LabelMap;
use crate::printable::escape;
use crate::render::terminal_preview_marked;
use crate::source::SourceMap;

/// Diagnostics and the sources their labels point into.
#[derive(Clone)]
pub struct Reported {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
}

impl Reported {
    pub fn new(sources: SourceMap, diagnostics: Vec<Diagnostic>) -> Self {
        Reported {
            sources,
            diagnostics,
        }
    }

    /// A diagnostic that points at no source text (a missing file, a solver failure).
    pub fn bare(diagnostic: Diagnostic) -> Self {
        Reported::new(SourceMap::new(), vec![diagnostic])
    }

    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

impl From<Diagnostic> for Reported {
    fn from(d: Diagnostic) -> Self {
        Reported::bare(d)
    }
}

/// Width of the `:show` preview, in terminal columns.
pub const PREVIEW_COLUMNS: usize = 64;

#[derive(Clone)]
pub enum Output {
    Text(String),
    /// A usage mistake (a command with the wrong arguments): a plain message.
    Error(String),
    Diagnostics(Reported),
    /// `:show`: where the overlay went, a one-line summary and the label map.
    Preview {
        path: PathBuf,
        summary: String,
        map: LabelMap,
        /// A pixel to point at (`:ask`), drawn white in the preview.
        mark: Option<(u32, u32)>,
    },
    /// A command Ctrl-C stopped: what it did not do and what the session still holds.
    Interrupted(String),
    Quit,
}

impl Output {
    /// The text to print. Diagnostics render exactly as `synapse check` renders them.
    /// Text from the user's files (names, sentences, program text) is shown with its
    /// control characters escaped; only the colour preview sends escapes of its own.
    pub fn render(&self, color: bool) -> String {
        match self {
            Output::Text(t) => with_newline(escape(t).into_owned()),
            Output::Error(m) => with_newline(format!("error: {}", escape(m))),
            Output::Diagnostics(r) => render_terminal(&r.sources, &r.diagnostics, color),
            Output::Preview {
                path,
                summary,
                map,
                mark,
            } => {
                let mut out =
                    escape(&format!("{summary}\noverlay: {}\n", path.display())).into_owned();
                if color {
                    out.push_str(&terminal_preview_marked(map, PREVIEW_COLUMNS, *mark));
                } else {
                    out.push_str(
                        "(no colour preview: NO_COLOR is set or output is not a terminal)\n",
                    );
                }
                out
            }
            Output::Interrupted(m) => with_newline(format!("interrupted: {}", escape(m))),
            Output::Quit => String::new(),
        }
    }

    pub fn is_error(&self) -> bool {
        match self {
            Output::Error(_) => true,
            Output::Diagnostics(r) => r.has_errors(),
            _ => false,
        }
    }
}

fn with_newline(mut s: String) -> String {
    if !s.ends_with('\n') {
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod escape_tests {
    use super::*;

    #[test]
    fn text_from_files_is_shown_escaped() {
        let shown = Output::Text("class \x1b[2Jcar".into()).render(true);
        assert_eq!(shown, "class \\u{1b}[2Jcar\n");
        let shown = Output::Error("no file `a\rb`".into()).render(false);
        assert_eq!(shown, "error: no file `a\\u{d}b`\n");
    }
}
