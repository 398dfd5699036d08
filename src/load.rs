//! Loading a program: the root text, its imports and the implied prelude, parsed and
//! checked together. File access goes through [`Resolver`], so the language server and
//! the REPL can check in-memory text with the same code as `synapse check`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::check::{self, Checked, ModuleInput};
use crate::diagnostics::{codes, Diagnostic};
use crate::source::{FileId, SourceMap};
use crate::stdlib;
use crate::syntax::ast::{ImportTarget, Item};
use crate::syntax::{parse_file, Parsed};

/// A module's text and where it lives (for its own relative imports).
pub struct ModuleText {
    pub name: String,
    pub text: String,
    pub dir: Option<PathBuf>,
    /// Identity used to load each module once (a canonical path, or `stdlib:NAME`).
    pub key: String,
}

/// Finds the text of an import.
pub trait Resolver {
    fn resolve(
        &self,
        importer_dir: Option<&Path>,
        target: &ImportTarget,
    ) -> Result<ModuleText, String>;
}

/// Resolves imports on the file system: the standard library first, then `NAME.syn`
/// beside the importing file, then each library directory in order.
#[derive(Debug, Clone, Default)]
pub struct FsResolver {
    pub library_dirs: Vec<PathBuf>,
}

impl FsResolver {
    /// Library directories from `SYNAPSE_LIB` (colon-separated) plus `extra`.
    pub fn from_env(extra: &[PathBuf]) -> Self {
        let mut library_dirs: Vec<PathBuf> = extra.to_vec();
        if let Ok(paths) = std::env::var("SYNAPSE_LIB") {
            library_dirs.extend(std::env::split_paths(&paths));
        }
        FsResolver { library_dirs }
    }

    fn read(path: &Path) -> Result<ModuleText, String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let text = String::from_utf8(bytes)
            .map_err(|_| format!("{} is not valid UTF-8 text", path.display()))?;
        let key = path
            .canonicalize()
            .unwrap_or_else(|_| path.to_path_buf())
            .display()
            .to_string();
        Ok(ModuleText {
            name: path.display().to_string(),
            text,
            dir: path.parent().map(Path::to_path_buf),
            key,
        })
    }
}

impl Resolver for FsResolver {
    fn resolve(
        &self,
        importer_dir: Option<&Path>,
        target: &ImportTarget,
    ) -> Result<ModuleText, String> {
        match target {
            ImportTarget::Library(ident) => {
                if let Some(text) = stdlib::module(&ident.name) {
                    return Ok(ModuleText {
                        name: stdlib::display_name(&ident.name),
                        text: text.to_string(),
                        dir: None,
                        key: format!("stdlib:{}", ident.name),
                    });
                }
                let file = format!("{}.syn", ident.name);
                let mut tried = Vec::new();
                for dir in importer_dir
                    .into_iter()
                    .chain(self.library_dirs.iter().map(PathBuf::as_path))
                {
                    let path = dir.join(&file);
                    if path.is_file() {
                        return Self::read(&path);
                    }
                    tried.push(dir.display().to_string());
                }
                Err(format!(
                    "no library `{}`: looked in the standard library{}",
                    ident.name,
                    if tried.is_empty() {
                        String::new()
                    } else {
                        format!(" and in {}", tried.join(", "))
                    }
                ))
            }
            ImportTarget::Path(path, _) => {
                let path = match importer_dir {
                    Some(dir) => dir.join(path),
                    None => PathBuf::from(path),
                };
                Self::read(&path)
            }
        }
    }
}

/// A loaded and checked program with everything needed to report on it.
pub struct Compiled {
    pub sources: SourceMap,
    /// Every module, dependencies first, the root last.
    pub modules: Vec<(FileId, Parsed)>,
    pub checked: Checked,
    /// Syntax, import and check diagnostics, in that order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Compiled {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    pub fn root(&self) -> FileId {
        self.modules.last().map(|(f, _)| *f).unwrap_or(0)
    }

    pub fn root_parsed(&self) -> Option<&Parsed> {
        self.modules.last().map(|(_, p)| p)
    }
}

/// Parses `text` with its imports (and the prelude, unless `text` is the prelude), and
/// checks the whole program.
pub fn compile(root: ModuleText, resolver: &dyn Resolver) -> Compiled {
    let mut loader = Loader {
        sources: SourceMap::new(),
        modules: Vec::new(),
        diagnostics: Vec::new(),
        loaded: HashMap::new(),
        resolver,
    };
    let is_prelude = root.key == format!("stdlib:{}", stdlib::PRELUDE);
    if !is_prelude {
        if let Some(text) = stdlib::module(stdlib::PRELUDE) {
            loader.load(ModuleText {
                name: stdlib::display_name(stdlib::PRELUDE),
                text: text.to_string(),
                dir: None,
                key: format!("stdlib:{}", stdlib::PRELUDE),
            });
        }
    }
    loader.load(root);
    let inputs: Vec<ModuleInput<'_>> = loader
        .modules
        .iter()
        .map(|(file, parsed)| ModuleInput {
            file: *file,
            module: &parsed.module,
        })
        .collect();
    let checked = check::check(&inputs);
    let mut diagnostics = loader.diagnostics;
    diagnostics.extend(checked.diagnostics.iter().cloned());
    Compiled {
        sources: loader.sources,
        modules: loader.modules,
        checked,
        diagnostics,
    }
}

/// Convenience for in-memory text with no imports beyond the standard library.
pub fn compile_str(name: &str, text: &str) -> Compiled {
    compile(
        ModuleText {
            name: name.to_string(),
            text: text.to_string(),
            dir: None,
            key: format!("memory:{name}"),
        },
        &FsResolver::default(),
    )
}

struct Loader<'r> {
    sources: SourceMap,
    modules: Vec<(FileId, Parsed)>,
    diagnostics: Vec<Diagnostic>,
    /// Modules already loaded (or being loaded: import cycles stop here).
    loaded: HashMap<String, FileId>,
    resolver: &'r dyn Resolver,
}

/// Imports may chain this deep (`a` imports `b` imports `c` …): loading recurses along the
/// chain, and no real library nests anywhere near this.
pub const MAX_IMPORT_DEPTH: usize = 64;

impl Loader<'_> {
    fn load(&mut self, module: ModuleText) -> FileId {
        self.load_at(module, 0)
    }

    fn load_at(&mut self, module: ModuleText, depth: usize) -> FileId {
        if let Some(file) = self.loaded.get(&module.key) {
            return *file;
        }
        let file = self.sources.add(module.name.clone(), module.text.clone());
        self.loaded.insert(module.key.clone(), file);
        let parsed = parse_file(file, &module.text);
        self.diagnostics.extend(parsed.diagnostics.iter().cloned());
        for item in &parsed.module.items {
            let Item::Import(import) = item else { continue };
            if depth + 1 > MAX_IMPORT_DEPTH {
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::IMPORTS_TOO_DEEP,
                        format!("imports chain more than {MAX_IMPORT_DEPTH} modules deep"),
                    )
                    .at(
                        file,
                        import.span.clone(),
                        "this import goes one module too deep",
                    )
                    .with_hint("import the modules you need from fewer levels"),
                );
                continue;
            }
            match self.resolver.resolve(module.dir.as_deref(), &import.target) {
                Ok(dependency) => {
                    self.load_at(dependency, depth + 1);
                }
                Err(reason) => self.diagnostics.push(
                    Diagnostic::error(codes::UNKNOWN_IMPORT, "this import cannot be found")
                        .at(file, import.span.clone(), "imported here")
                        .with_note(reason)
                        .with_hint(
                            "check the name, or add its directory with `--lib DIR` or SYNAPSE_LIB",
                        ),
                ),
            }
        }
        self.modules.push((file, parsed));
        file
    }
}
