//! The user's concept library (the paper's Algorithm 2): a directory of `.syn` concept
//! files, one module per file (`import NAME` finds `NAME.syn`), that later programs and
//! sentences can use.
//!
//! Reading: every `*.syn` file of the directory is parsed (not checked: a concept file
//! names classes of the programs that import it, so it has no domain of its own) and its
//! boolean concepts become [`Signature`]s whose `import` is the file's module name.
//!
//! Writing: a new concept arrives as a [`Definition`] — from `NAME = EXPR` text, from a
//! `.syn` file, or learned from a few demonstrations of it ([`learn_concept`]: the holes
//! of its definition are filled by [`crate::learn::learn`] on a two-label preference that
//! wraps it, and written in as numbers). [`store`] checks it against the program's domain
//! before writing it, atomically; a definition that does not check is never written.

use std::path::{Path, PathBuf};

use super::vocab::{sig_param, Signature};
use crate::check::program::DomainInfo;
use crate::check::types::{ParamType, Type};
use crate::demos::{Demo, DemoKind};
use crate::diagnostics::{codes, Diagnostic};
use crate::fsutil::write_atomic;
use crate::learn::{learn, LearnOptions, LearnResult, SceneProvider};
use crate::load::compile_str;
use crate::syntax::ast::{ExprKind, Item};
use crate::syntax::parse_file;
use crate::writeback::number;

/// The labels a concept's demonstrations carry.
pub const CONCEPT_LABELS: [&str; 2] = ["true", "false"];

/// The concept-library directory: the first of `dirs`, else the first `SYNAPSE_LIB`
/// entry, else `./concepts`.
pub fn library_dir(dirs: &[PathBuf]) -> PathBuf {
    if let Some(d) = dirs.first() {
        return d.clone();
    }
    std::env::var_os("SYNAPSE_LIB")
        .and_then(|v| std::env::split_paths(&v).next())
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("concepts"))
}

/// The concepts of every `*.syn` file in `dir` (none when it does not exist), in file-name
/// order. Files that do not parse are reported, not skipped silently.
pub fn load_library(dir: &Path) -> Result<Vec<Signature>, Diagnostic> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "syn"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for path in files {
        let Some(module) = path
            .file_stem()
            .and_then(|s| s.to_str())
            .map(str::to_string)
        else {
            continue;
        };
        let text = std::fs::read_to_string(&path).map_err(|e| {
            Diagnostic::error(
                codes::UNKNOWN_IMPORT,
                format!("cannot read concept file {}: {e}", path.display()),
            )
        })?;
        let parsed = parse_file(0, &text);
        if parsed.diagnostics.iter().any(|d| d.is_error()) {
            return Err(Diagnostic::error(
                codes::IMPORT_ERROR,
                format!("concept file {} has syntax errors", path.display()),
            )
            .with_hint(format!("run `synapse check {}`", path.display())));
        }
        for item in &parsed.module.items {
            let Item::Concept(c) = item else { continue };
            let ret_bool = c
                .ret
                .as_ref()
                .is_none_or(|r| r.alternatives.iter().all(|a| a.name == "bool"));
            let params: Option<Vec<_>> = c
                .params
                .iter()
                .map(|p| {
                    let types: Option<Vec<Type>> =
                        p.ty.alternatives
                            .iter()
                            .map(|a| Type::from_name(&a.name))
                            .collect();
                    types.and_then(|t| sig_param(&ParamType(t)))
                })
                .collect();
            if let (true, Some(params)) = (ret_bool, params) {
                out.push(Signature {
                    name: c.name.name.clone(),
                    params,
                    doc: c
                        .doc
                        .as_deref()
                        .unwrap_or("")
                        .split_whitespace()
                        .collect::<Vec<_>>()
                        .join(" "),
                    import: Some(module.clone()),
                });
            }
        }
    }
    Ok(out)
}

/// A concept to store: its name (also the file's module name) and the file's text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Definition {
    pub name: String,
    pub text: String,
}

/// The concept name suggested for a phrase the parser could not place: "in the shade" →
/// `is_in_the_shade`, "next to the curb" → `is_next_to_the_curb`.
pub fn suggested_name(phrase: &str) -> String {
    let words: Vec<String> = phrase
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect();
    let joined = words.join("_");
    if joined.starts_with("is_") {
        joined
    } else {
        format!("is_{joined}")
    }
}

/// A definition from `NAME = EXPR` or `NAME(p: type, …) = EXPR`: a boolean concept whose
/// doc comment records `phrase` (the words it stands for), so later sentences find it.
pub fn parse_define(define: &str, phrase: Option<&str>) -> Result<Definition, Diagnostic> {
    let bad = |why: &str| {
        Diagnostic::error(codes::SYNTAX_ERROR, format!("cannot read the definition `{define}`: {why}"))
            .with_hint("write it as NAME = EXPR, e.g. --define \"is_in_the_shade = distance_to(tree) < ?d_shade\"")
    };
    let (head, body) = define
        .split_once('=')
        .ok_or_else(|| bad("there is no `=`"))?;
    let (head, body) = (head.trim(), body.trim());
    if body.is_empty() || body.starts_with('=') {
        return Err(bad("the expression after `=` is missing"));
    }
    let name_end = head.find('(').unwrap_or(head.len());
    let name = head[..name_end].trim();
    let ident = !name.is_empty()
        && name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ident {
        return Err(bad(
            "the name must be an identifier such as is_in_the_shade",
        ));
    }
    let params = if name_end < head.len() {
        &head[name_end..]
    } else {
        "()"
    };
    let doc = match phrase {
        Some(p) => format!("True where the location is {p} (defined by the user)."),
        None => format!(
            "True where the location is {} (defined by the user).",
            name.trim_start_matches("is_").replace('_', " ")
        ),
    };
    Ok(Definition {
        name: name.to_string(),
        text: format!("/// {doc}\nconcept {name}{params} -> bool = {body}\n"),
    })
}

/// A definition from a `.syn` file's text; its module name is the file's stem.
pub fn definition_from_file(path: &Path) -> Result<Definition, Diagnostic> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Diagnostic::error(
            codes::UNKNOWN_IMPORT,
            format!("cannot read {}: {e}", path.display()),
        )
    })?;
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .map(str::to_string)
        .ok_or_else(|| {
            Diagnostic::error(codes::UNKNOWN_IMPORT, "the definition file has no name")
        })?;
    Ok(Definition { name, text })
}

fn domain_block(domain: &DomainInfo) -> String {
    let mut out = String::from("domain {\n");
    if !domain.objects.is_empty() {
        out.push_str(&format!("    objects {}\n", domain.objects.join(", ")));
    }
    if !domain.terrains.is_empty() {
        out.push_str(&format!("    terrains {}\n", domain.terrains.join(", ")));
    }
    out.push_str("}\n\n");
    out
}

/// Checks a definition as the programs of `domain` would import it: it must hold
/// concepts (and imports) only, define at least one concept, and check.
pub fn check_definition(def: &Definition, domain: &DomainInfo) -> Result<(), Diagnostic> {
    let parsed = parse_file(0, &def.text);
    let mut concepts = 0;
    for item in &parsed.module.items {
        match item {
            Item::Concept(_) => concepts += 1,
            Item::Import(_) | Item::Learned(_) | Item::Error(_) => {}
            Item::Domain(_) | Item::Preference(_) | Item::Builtin(_) => {
                return Err(Diagnostic::error(
                    codes::IMPORT_ERROR,
                    format!("the definition of `{}` must hold concepts only", def.name),
                )
                .with_note("the classes come from the domain of the program that imports it"))
            }
        }
    }
    if concepts == 0 && parsed.diagnostics.is_empty() {
        return Err(Diagnostic::error(
            codes::IMPORT_ERROR,
            format!("the definition of `{}` defines no concept", def.name),
        ));
    }
    let text = format!("{}{}", domain_block(domain), def.text);
    let compiled = compile_str(&format!("{}.syn", def.name), &text);
    let errors: Vec<&Diagnostic> = compiled
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .collect();
    if let Some(first) = errors.first() {
        let mut d = Diagnostic::error(
            first.code,
            format!("the definition of `{}` does not check", def.name),
        );
        for e in &errors {
            d = d.with_note(e.message.clone());
        }
        return Err(d);
    }
    Ok(())
}

/// Checks `def` and writes it to `dir/NAME.syn` (creating `dir`); returns the path and
/// what the write noticed (other hard links of a replaced file).
///
/// Every program that imports the concept changes with the file, so a file that exists
/// with other content is replaced only with `force`; without it the error shows the
/// definition there and the one that would replace it. The same text again is a no-op.
pub fn store(
    dir: &Path,
    def: &Definition,
    domain: &DomainInfo,
    force: bool,
) -> Result<(PathBuf, crate::fsutil::Written), Diagnostic> {
    check_definition(def, domain)?;
    let io = |e: std::io::Error, path: &Path| {
        Diagnostic::error(
            codes::IMPORT_ERROR,
            format!("cannot write {}: {e}", path.display()),
        )
    };
    std::fs::create_dir_all(dir).map_err(|e| io(e, dir))?;
    let path = dir.join(format!("{}.syn", def.name));
    if let Ok(old) = std::fs::read_to_string(&path) {
        if old == def.text {
            return Ok((path, crate::fsutil::Written::default()));
        }
        if !force {
            return Err(Diagnostic::error(
                codes::LIBRARY_EXISTS,
                format!(
                    "the concept library already has {}, and every program that imports `{}` would change with it",
                    path.display(),
                    def.name
                ),
            )
            .with_note(format!("it holds:\n{}", old.trim_end()))
            .with_note(format!("it would hold:\n{}", def.text.trim_end()))
            .with_hint("give --force to replace it, or choose another name"));
        }
    }
    let written = write_atomic(&path, def.text.as_bytes()).map_err(|e| io(e, &path))?;
    Ok((path, written))
}

/// Learns the holes of a zero-parameter concept definition from demonstrations labelled
/// `true`/`false`, and returns the definition with the learned values written in.
pub fn learn_concept(
    def: &Definition,
    domain: &DomainInfo,
    demos: &[Demo],
    scenes: &dyn SceneProvider,
    options: &LearnOptions,
) -> Result<(Definition, LearnResult), Diagnostic> {
    check_definition(def, domain)?;
    // The wrapper's labels cannot be `true`/`false` (keywords).
    let wrapper = format!(
        "{}{}\npreference concept_holds -> {{holds, fails}} {{\n    holds when {}()\n    fails otherwise\n}}\n",
        domain_block(domain),
        def.text,
        def.name
    );
    let compiled = compile_str(&format!("{}.syn", def.name), &wrapper);
    if compiled.has_errors() {
        return Err(Diagnostic::error(
            codes::WRONG_ARITY,
            format!(
                "`{}` can be learned from demonstrations only when it takes no parameters",
                def.name
            ),
        ));
    }
    let renamed: Vec<Demo> = demos.iter().map(rename_labels).collect();
    let program = &compiled.checked.program;
    let result = learn(program, 0, &renamed, scenes, options)?;
    let root = compiled.root();
    // The definition's text starts right after the domain block in the wrapper.
    let offset = domain_block(domain).len();
    let parsed = compiled
        .root_parsed()
        .ok_or_else(|| Diagnostic::error(codes::SOLVER_FAILED, "no program"))?;
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for item in &parsed.module.items {
        let Item::Concept(c) = item else { continue };
        c.body.walk(&mut |e| {
            if !matches!(e.kind, ExprKind::Hole(_)) {
                return;
            }
            let Some(id) = program.holes.at_site(root, e.span.start) else {
                return;
            };
            let Some(h) = result.holes.iter().find(|h| h.id == id) else {
                return;
            };
            let unit = match h.ty {
                Type::Meters => " m",
                Type::Degrees => " deg",
                _ => "",
            };
            edits.push((e.span.clone(), format!("{}{unit}", number(h.value))));
        });
    }
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut text = def.text.clone();
    for (range, replacement) in edits {
        if range.start >= offset && range.end <= offset + text.len() {
            text.replace_range(range.start - offset..range.end - offset, &replacement);
        }
    }
    let note = format!(
        "/// Learned from {} demonstrations ({} satisfied).\n",
        result.demos.len(),
        result.satisfied_demos()
    );
    let learned = Definition {
        name: def.name.clone(),
        text: insert_before_concept(&text, &note),
    };
    check_definition(&learned, domain)?;
    Ok((learned, result))
}

/// Adds a doc line just above the `concept` keyword (after the existing doc comment).
fn insert_before_concept(text: &str, line: &str) -> String {
    match text.find("concept ") {
        Some(at) => format!("{}{line}{}", &text[..at], &text[at..]),
        None => text.to_string(),
    }
}

fn rename_labels(demo: &Demo) -> Demo {
    let map = |l: &str| {
        if l == CONCEPT_LABELS[0] {
            "holds".to_string()
        } else {
            "fails".to_string()
        }
    };
    let kind = match &demo.kind {
        DemoKind::Features { label, features } => DemoKind::Features {
            label: map(label),
            features: features.clone(),
        },
        DemoKind::Pixels {
            scene,
            pixels,
            mask,
        } => DemoKind::Pixels {
            scene: scene.clone(),
            pixels: pixels.iter().map(|(x, y, l)| (*x, *y, map(l))).collect(),
            mask: mask.clone(),
        },
    };
    Demo {
        kind,
        ..demo.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domain() -> DomainInfo {
        DomainInfo {
            objects: vec!["tree".into()],
            terrains: vec!["grass".into()],
        }
    }

    #[test]
    fn names_come_from_the_phrase() {
        assert_eq!(suggested_name("in the shade"), "is_in_the_shade");
        assert_eq!(suggested_name("next to the curb"), "is_next_to_the_curb");
        assert_eq!(suggested_name("is shaded"), "is_shaded");
    }

    #[test]
    fn definitions_are_read_and_checked() {
        let def =
            parse_define("is_shaded = distance_to(tree) < 2 m", Some("in the shade")).unwrap();
        assert_eq!(def.name, "is_shaded");
        assert_eq!(
            def.text,
            "/// True where the location is in the shade (defined by the user).\nconcept is_shaded() -> bool = distance_to(tree) < 2 m\n"
        );
        check_definition(&def, &domain()).unwrap();
        let with_params = parse_define("near(o: object) = distance_to(o) < 1 m", None).unwrap();
        assert!(with_params.text.contains("concept near(o: object) -> bool"));
        check_definition(&with_params, &domain()).unwrap();
        for bad in ["no equals sign", "= x", "2x = true", "x = "] {
            assert!(parse_define(bad, None).is_err(), "{bad}");
        }
        let unknown_class = parse_define("s = distance_to(palm) < 2 m", None).unwrap();
        assert!(check_definition(&unknown_class, &domain()).is_err());
        let not_a_concept = Definition {
            name: "p".into(),
            text: "preference p -> {a, b} {\n    a otherwise\n}\n".into(),
        };
        assert!(check_definition(&not_a_concept, &domain()).is_err());
    }

    #[test]
    fn stored_concepts_are_found_again() {
        let dir = tempfile::tempdir().unwrap();
        assert!(load_library(&dir.path().join("missing"))
            .unwrap()
            .is_empty());
        let def =
            parse_define("is_shaded = distance_to(tree) < 2 m", Some("in the shade")).unwrap();
        let (path, _) = store(dir.path(), &def, &domain(), false).unwrap();
        assert_eq!(path, dir.path().join("is_shaded.syn"));
        let sigs = load_library(dir.path()).unwrap();
        assert_eq!(sigs.len(), 1);
        assert_eq!(sigs[0].name, "is_shaded");
        assert!(sigs[0].params.is_empty());
        assert_eq!(sigs[0].import.as_deref(), Some("is_shaded"));
        assert!(sigs[0].doc.contains("in the shade"));
    }
}
