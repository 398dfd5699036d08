//! Spans of a checked program → LSP locations in the editor's terms.
//!
//! A span lives in one of the program's files: the open document itself, a standard
//! library module (materialised on demand, see [`super::stdlib_files`]) or an imported
//! file on disk, whose source name is its path.

use std::path::Path;

use lsp_types::{Location, Uri};

use super::position::TextLines;
use super::stdlib_files::{self, StdlibFiles};
use super::uri;
use crate::load::Compiled;
use crate::source::FileId;
use crate::syntax::ast::Span;

/// The URI of one of the program's files.
pub fn uri_of(
    compiled: &Compiled,
    document: &Uri,
    file: FileId,
    stdlib: &mut StdlibFiles,
) -> Option<Uri> {
    if file == compiled.root() {
        return Some(document.clone());
    }
    let name = compiled.sources.name(file);
    if let Some(module) = stdlib_files::module_of_source_name(name) {
        return stdlib.uri(module);
    }
    let path = Path::new(name);
    let absolute = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    uri::from_path(&absolute)
}

/// The location of `span` in `file`.
pub fn location(
    compiled: &Compiled,
    document: &Uri,
    file: FileId,
    span: &Span,
    stdlib: &mut StdlibFiles,
) -> Option<Location> {
    let uri = uri_of(compiled, document, file, stdlib)?;
    let lines = TextLines::new(compiled.sources.text(file));
    Some(Location::new(uri, lines.range(span)))
}
