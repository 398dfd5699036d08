//! One open document: its unsaved text and the result of checking that text.
//!
//! The text in the editor, not the file on disk, is what gets checked; imports resolve
//! relative to the document's own directory through [`crate::load::FsResolver`],
//! exactly as `synapse check` would resolve them if the file were saved (and, through
//! [`super::overlay`], to the unsaved text of other open documents). A document named like the
//! prelude (or the materialised prelude itself) is checked as the prelude, so it does
//! not import a second copy of itself.

use std::path::{Path, PathBuf};

use lsp_types::{Range, TextDocumentContentChangeEvent, Uri};

use super::position::TextLines;
use super::repair;
use super::stdlib_files;
use super::uri;
use crate::load::{compile, Compiled, ModuleText, Resolver};
use crate::stdlib;

pub struct Document {
    pub uri: Uri,
    pub version: i32,
    pub text: String,
    pub path: Option<PathBuf>,
    /// `None` until checked, or when checking failed unexpectedly.
    pub analysis: Option<Compiled>,
    /// The check of the text with its brackets closed (see [`super::repair`]), when the
    /// text as written stops inside a definition.
    pub repaired: Option<Compiled>,
}

impl Document {
    pub fn new(uri: Uri, version: i32, text: String) -> Self {
        let path = uri::to_path(&uri);
        Document {
            uri,
            version,
            text,
            path,
            analysis: None,
            repaired: None,
        }
    }

    /// Applies edits in order: whole-text replacements, or ranged edits from clients
    /// that send them even though the server asked for full text.
    pub fn apply(&mut self, version: i32, changes: Vec<TextDocumentContentChangeEvent>) {
        for change in changes {
            match change.range {
                None => self.text = change.text,
                Some(range) => self.replace(range, &change.text),
            }
        }
        self.version = version;
        self.analysis = None;
        self.repaired = None;
    }

    fn replace(&mut self, range: Range, with: &str) {
        let lines = TextLines::new(&self.text);
        let start = lines.offset(range.start);
        let end = lines.offset(range.end).max(start);
        self.text.replace_range(start..end, with);
    }

    /// The check of the text as written: what diagnostics report.
    pub fn compiled(&self) -> Option<&Compiled> {
        self.analysis.as_ref()
    }

    /// The check to answer questions about positions from: the repaired text's when
    /// there is one, since it has a tree where the written text may have none.
    pub fn context(&self) -> Option<&Compiled> {
        self.repaired.as_ref().or(self.analysis.as_ref())
    }

    /// Checks the current text with its imports, and its repaired form if it leaves
    /// brackets open (it stops inside a definition).
    pub fn check(&mut self, resolver: &dyn Resolver) {
        self.analysis = Some(compile(self.module_text(&self.text), resolver));
        self.repaired = repair::close_brackets(&self.text)
            .map(|text| compile(self.module_text(&text), resolver));
    }

    fn module_text(&self, text: &str) -> ModuleText {
        let name = match &self.path {
            Some(p) => p.display().to_string(),
            None => self.uri.as_str().to_string(),
        };
        ModuleText {
            name,
            text: text.to_string(),
            dir: self
                .path
                .as_deref()
                .and_then(Path::parent)
                .map(Path::to_path_buf),
            key: self.key(),
        }
    }

    /// The loader's identity for this module (see the module docs for the prelude).
    pub fn key(&self) -> String {
        let Some(path) = &self.path else {
            return format!("memory:{}", self.uri.as_str());
        };
        if let Some(module) = stdlib_files::module_of_path(path) {
            return format!("stdlib:{module}");
        }
        if path.file_name().is_some_and(|n| n == "prelude.syn") {
            return format!("stdlib:{}", stdlib::PRELUDE);
        }
        path.canonicalize()
            .unwrap_or_else(|_| path.clone())
            .display()
            .to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lsp_types::Position;
    use std::str::FromStr;

    #[test]
    fn ranged_and_full_changes_apply_in_order() {
        let uri = Uri::from_str("file:///tmp/x.syn").unwrap();
        let mut doc = Document::new(uri, 1, "concept a = 1\n".into());
        doc.apply(
            2,
            vec![TextDocumentContentChangeEvent {
                range: Some(Range::new(Position::new(0, 8), Position::new(0, 9))),
                range_length: None,
                text: "bé".into(),
            }],
        );
        assert_eq!(doc.text, "concept bé = 1\n");
        doc.apply(
            3,
            vec![TextDocumentContentChangeEvent {
                range: None,
                range_length: None,
                text: "concept c = 2\n".into(),
            }],
        );
        assert_eq!((doc.text.as_str(), doc.version), ("concept c = 2\n", 3));
    }
}
