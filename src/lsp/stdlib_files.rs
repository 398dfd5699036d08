//! The embedded standard library, materialised as files so an editor can open it.
//!
//! The prelude is text inside the binary, not a file, yet "go to definition" on
//! `is_on` must land somewhere. Each module is written once per session to
//! `<temp dir>/synapse-stdlib/NAME.syn` (rewritten only when its content differs, and
//! atomically, so several servers sharing the directory never see a half-written file).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use lsp_types::Uri;

use crate::fsutil::write_atomic;
use crate::stdlib;

/// The directory the standard library is materialised in.
pub fn cache_dir() -> PathBuf {
    std::env::temp_dir().join("synapse-stdlib")
}

/// The standard library module a path is the materialised copy of, if any.
pub fn module_of_path(path: &Path) -> Option<&'static str> {
    let dir = path.parent()?;
    if dir != cache_dir() {
        return None;
    }
    let stem = path.file_stem()?.to_str()?;
    let is_syn = path.extension().is_some_and(|e| e == "syn");
    stdlib::MODULES
        .iter()
        .map(|(name, _)| *name)
        .find(|name| is_syn && *name == stem)
}

/// The standard library module a source name (`<stdlib>/prelude.syn`) stands for.
pub fn module_of_source_name(name: &str) -> Option<&'static str> {
    stdlib::MODULES
        .iter()
        .map(|(module, _)| *module)
        .find(|module| stdlib::display_name(module) == name)
}

/// Materialised files, each written at most once per session.
#[derive(Default)]
pub struct StdlibFiles {
    written: HashMap<&'static str, Option<Uri>>,
}

impl StdlibFiles {
    /// The URI of the materialised copy of `module`, writing it if needed; `None` when
    /// the module does not exist or the file cannot be written.
    pub fn uri(&mut self, module: &'static str) -> Option<Uri> {
        self.written
            .entry(module)
            .or_insert_with(|| materialise(module))
            .clone()
    }
}

fn materialise(module: &str) -> Option<Uri> {
    let text = stdlib::module(module)?;
    let dir = cache_dir();
    std::fs::create_dir_all(&dir).ok()?;
    let path = dir.join(format!("{module}.syn"));
    let current = std::fs::read(&path).ok();
    if current.as_deref() != Some(text.as_bytes()) {
        // The server's own cache of the standard library: nothing else names these files.
        let _ = write_atomic(&path, text.as_bytes()).ok()?;
    }
    super::uri::from_path(&path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prelude_is_written_once_with_its_text() {
        let mut files = StdlibFiles::default();
        let uri = files.uri(stdlib::PRELUDE).unwrap();
        let path = super::super::uri::to_path(&uri).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            stdlib::module(stdlib::PRELUDE).unwrap()
        );
        assert_eq!(module_of_path(&path), Some(stdlib::PRELUDE));
        assert_eq!(files.uri(stdlib::PRELUDE), Some(uri));
        assert_eq!(files.uri("no-such-module"), None);
        assert_eq!(
            module_of_source_name(&stdlib::display_name(stdlib::PRELUDE)),
            Some(stdlib::PRELUDE)
        );
    }
}
