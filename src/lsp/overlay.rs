//! Imports see the editor's unsaved text: a [`Resolver`] that finds files as
//! [`FsResolver`] does and then takes the text of an open document over the file's.
//!
//! Keys are the loader's module keys (canonical paths), so a file opened under another
//! spelling of its path is still recognised. Only files are overlaid: the standard
//! library always comes from the binary, like the implied prelude.

use std::collections::HashMap;
use std::path::Path;

use crate::load::{FsResolver, ModuleText, Resolver};
use crate::syntax::ast::ImportTarget;

pub struct Overlay<'a> {
    pub files: &'a FsResolver,
    /// Unsaved texts by module key.
    pub open: &'a HashMap<String, String>,
}

impl Resolver for Overlay<'_> {
    fn resolve(
        &self,
        importer_dir: Option<&Path>,
        target: &ImportTarget,
    ) -> Result<ModuleText, String> {
        let mut module = self.files.resolve(importer_dir, target)?;
        if let Some(text) = self.open.get(&module.key) {
            module.text = text.clone();
        }
        Ok(module)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile;
    use crate::syntax::ast::Ident;

    #[test]
    fn an_open_document_replaces_the_file_it_is_the_text_of() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("lib.syn");
        std::fs::write(&lib, "concept saved = true\n").unwrap();
        let key = lib.canonicalize().unwrap().display().to_string();
        let open = HashMap::from([(key, "concept unsaved = true\n".to_string())]);
        let overlay = Overlay {
            files: &FsResolver::default(),
            open: &open,
        };
        let root = ModuleText {
            name: "main.syn".into(),
            text: "import \"lib.syn\"\nconcept uses = unsaved\n".into(),
            dir: Some(dir.path().to_path_buf()),
            key: "memory:main".into(),
        };
        assert!(!compile(root, &overlay).has_errors());
        let library = ImportTarget::Library(Ident {
            name: "prelude".into(),
            span: 0..0,
        });
        let prelude = overlay.resolve(None, &library).unwrap();
        assert_eq!(prelude.key, "stdlib:prelude");
    }
}
