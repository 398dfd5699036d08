//! `synapse sketch PROGRAM --says "SENTENCE" [--label L] [--format json] [--write]`, the
//! concept-library dialogue (`--define`, `--define-file`, `--concept-demos`), and the
//! command-line side of `synapse learn --from-sentences`.
//!
//! The concept library is the first `--lib DIR`, else the first `SYNAPSE_LIB` entry, else
//! `./concepts/`; it is also searched for imports, so a concept stored there is found by
//! the `import` the sketch update adds.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::json;

use super::learn::LearnArgs;
use super::{compile_file, report, LibraryArgs, LoadFailure, OutputFormat};
use super::{EXIT_INPUT_ERROR, EXIT_OK};
use crate::demos::{self, DemoFile, FeatureValue};
use crate::diagnostics::{codes, Diagnostic};
use crate::fsutil::write_atomic;
use crate::learn::{pick_preference, LearnOptions};
use crate::lifelong::Lifelong;
use crate::load::{compile, Compiled, FsResolver, ModuleText};
use crate::nl::{parser_from_env, ExplanationParser, ParamKind, Parse};
use crate::sketch::{
    definition_from_file, labels_of, learn_concept, library_dir, load_library, missing_entity,
    parse_define, store, suggested_name, update_sketch, vocabulary, Signature, SketchRequest,
    CONCEPT_LABELS,
};

#[derive(clap::Args, Debug)]
pub struct SketchArgs {
    /// The program whose sketch the sentence updates (it may hold only a domain).
    pub program: PathBuf,
    /// The person's explanation, e.g. "It is safe since it is on a sidewalk".
    #[arg(long, value_name = "SENTENCE")]
    pub says: String,
    /// The demonstration's label, whatever the sentence says.
    #[arg(long)]
    pub label: Option<String>,
    /// Labels of the preference to create when the program has none, e.g. safe,unsafe.
    #[arg(long, value_delimiter = ',')]
    pub labels: Vec<String>,
    /// The preference to update (or to create), when not the only one.
    #[arg(long)]
    pub preference: Option<String>,
    /// Write the updated program back into PROGRAM.
    #[arg(long)]
    pub write: bool,
    /// Define a concept the sentence needs and store it in the concept library:
    /// "NAME = EXPR" (holes allowed with --concept-demos).
    #[arg(long, value_name = "NAME = EXPR")]
    pub define: Option<String>,
    /// Store the concepts of this .syn file in the concept library.
    #[arg(long, value_name = "FILE", conflicts_with = "define")]
    pub define_file: Option<PathBuf>,
    /// Learn the holes of the --define'd concept from these demonstrations (labels true/false).
    #[arg(long, value_name = "FILE")]
    pub concept_demos: Option<PathBuf>,
    /// Replace a concept-library file that already defines the --define'd concept
    /// differently (every program importing it changes).
    #[arg(long)]
    pub force: bool,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

/// The library arguments with the concept-library directory first.
fn with_library(lib: &LibraryArgs) -> (PathBuf, LibraryArgs) {
    let dir = library_dir(&lib.lib);
    let mut dirs = vec![dir.clone()];
    dirs.extend(lib.lib.iter().filter(|d| **d != dir).cloned());
    (dir, LibraryArgs { lib: dirs })
}

/// Compiles `text` as if it were the file `path`.
fn compile_as(path: &Path, text: &str, lib: &LibraryArgs) -> Compiled {
    let key = path
        .canonicalize()
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string();
    compile(
        ModuleText {
            name: path.display().to_string(),
            text: text.to_string(),
            dir: path.parent().map(Path::to_path_buf),
            key,
        },
        &FsResolver::from_env(&lib.lib),
    )
}

fn load(path: &Path, lib: &LibraryArgs, format: OutputFormat) -> Result<Compiled, i32> {
    let compiled = match compile_file(path, lib) {
        Ok(c) => c,
        Err(LoadFailure::Io(m)) => return Err(super::usage_error(&m)),
        Err(LoadFailure::NotUtf8(f)) => {
            report(&f.1, &[f.0], format);
            return Err(EXIT_INPUT_ERROR);
        }
    };
    if compiled.has_errors() {
        report(&compiled.sources, &compiled.diagnostics, format);
        return Err(EXIT_INPUT_ERROR);
    }
    Ok(compiled)
}

pub fn run(args: SketchArgs) -> i32 {
    let (lib_dir, lib) = with_library(&args.lib);
    let compiled = match load(&args.program, &lib, args.format) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let fail = |d: Diagnostic| {
        report(&compiled.sources, &[d], args.format);
        EXIT_INPUT_ERROR
    };
    let parser = match parser_from_env() {
        Ok(p) => p,
        Err(e) => return fail(e.into()),
    };
    let program = &compiled.checked.program;
    let labels = match pick_preference(program, args.preference.as_deref()) {
        Ok(p) => labels_of(program, p),
        Err(_) if program.preferences.is_empty() || args.preference.is_some() => {
            args.labels.clone()
        }
        Err(d) => return fail(d),
    };
    if labels.is_empty() {
        return super::usage_error(
            "the program has no preference yet: give its labels with --labels, e.g. --labels safe,unsafe",
        );
    }
    let parse_with = |library: &[Signature]| -> Result<Parse, Diagnostic> {
        let vocab = vocabulary(program, library, &labels);
        parser
            .parse(&args.says, &vocab, args.label.as_deref())
            .map_err(Diagnostic::from)
    };
    let mut library = match load_library(&lib_dir) {
        Ok(l) => l,
        Err(d) => return fail(d),
    };
    if args.define.is_some() || args.define_file.is_some() {
        let phrase = match parse_with(&library) {
            Ok(p) => p.unknown_predicates.first().cloned(),
            Err(d) => return fail(d),
        };
        if let Err(d) = define(&args, &lib_dir, phrase.as_deref(), &compiled) {
            return fail(d);
        }
        library = match load_library(&lib_dir) {
            Ok(l) => l,
            Err(d) => return fail(d),
        };
    }
    let parse = match parse_with(&library) {
        Ok(p) => p,
        Err(d) => return fail(d),
    };
    if !parse.unknown_predicates.is_empty() {
        let vocab = vocabulary(program, &library, &labels);
        let entities: Vec<_> = parse
            .unknown_predicates
            .iter()
            .map(|p| missing_entity(parser.as_ref(), &vocab, p))
            .collect();
        return dialogue(&args, &parse, &entities, &lib_dir, &compiled);
    }
    let name = args
        .preference
        .clone()
        .unwrap_or_else(|| format!("is_{}", labels[0]));
    let request = SketchRequest {
        parse: &parse,
        preference: args.preference.as_deref(),
        new_preference: Some((&name, &labels)),
    };
    let recompile = |text: &str| compile_as(&args.program, text, &lib);
    let update = match update_sketch(&compiled, &library, &request, &recompile) {
        Ok(u) => u,
        Err(d) => return fail(d),
    };
    if args.write {
        match write_atomic(&args.program, update.text.as_bytes()) {
            Ok(w) => w.report(&args.program),
            Err(e) => {
                return super::usage_error(&format!("cannot write {}: {e}", args.program.display()))
            }
        }
    }
    match args.format {
        OutputFormat::Json => {
            let mut v = parse.to_json();
            v["program"] = json!(update.text);
            v["change"] = json!(update.change.to_string());
            v["imports"] = json!(update.imports);
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => {
            errln!("{}", update.change);
            if !parse.unknown.is_empty() {
                errln!("words not understood: {}", parse.unknown.join(", "));
            }
            if !args.write {
                super::print_data(&update.text);
            }
        }
    }
    EXIT_OK
}

/// Stores the concept of `--define`/`--define-file` (learned from `--concept-demos` when
/// given) in the library directory.
fn define(
    args: &SketchArgs,
    lib_dir: &Path,
    phrase: Option<&str>,
    compiled: &Compiled,
) -> Result<(), Diagnostic> {
    let mut def = match (&args.define, &args.define_file) {
        (Some(text), _) => parse_define(text, phrase)?,
        (None, Some(file)) => definition_from_file(file)?,
        (None, None) => return Ok(()),
    };
    let domain = &compiled.checked.program.domain;
    if let Some(file) = &args.concept_demos {
        let labels: Vec<String> = CONCEPT_LABELS.iter().map(|l| l.to_string()).collect();
        let demos = demos::load(file, &labels)?;
        let scenes = super::scenes::SceneDirs::new(&compiled.checked.program);
        let (learned, result) =
            learn_concept(&def, domain, &demos, &scenes, &LearnOptions::default())?;
        errln!(
            "learned `{}` from {} demonstrations: {} satisfied",
            def.name,
            result.demos.len(),
            result.satisfied_demos()
        );
        def = learned;
    }
    let (path, written) = store(lib_dir, &def, domain, args.force)?;
    written.report(&path);
    errln!("stored concept `{}` in {}", def.name, path.display());
    Ok(())
}

/// The library-update dialogue: which predicates (or classes) are missing and how to
/// supply them. A class the domain lacks needs no definition, only a domain entry.
fn dialogue(
    args: &SketchArgs,
    parse: &Parse,
    entities: &[Option<(String, ParamKind)>],
    lib_dir: &Path,
    compiled: &Compiled,
) -> i32 {
    let mut missing = Vec::new();
    let mut predicates = Vec::new();
    let mut classes = Vec::new();
    for (phrase, entity) in parse.unknown_predicates.iter().zip(entities) {
        match entity {
            Some((class, kind)) => {
                let kind = if *kind == ParamKind::Terrain {
                    "terrain"
                } else {
                    "object"
                };
                missing.push(json!({"phrase": phrase, "kind": kind, "class": class}));
                classes.push(format!("`{class}` ({kind}, in \"{phrase}\")"));
            }
            None => {
                missing.push(json!({"phrase": phrase, "kind": "predicate", "suggested_name": suggested_name(phrase)}));
                predicates.push(phrase.clone());
            }
        }
    }
    let mut diagnostics = Vec::new();
    if let Some(first) = predicates.first() {
        let name = suggested_name(first);
        let listed: Vec<String> = predicates.iter().map(|p| format!("\"{p}\"")).collect();
        diagnostics.push(
            Diagnostic::error(
                codes::UNKNOWN_NAME,
                format!(
                    "the sentence uses {} the concept library lacks: {}",
                    if predicates.len() > 1 { "predicates" } else { "a predicate" },
                    listed.join(", ")
                ),
            )
            .with_note(format!(
                "the concept library is {}; the program is unchanged",
                lib_dir.display()
            ))
            .with_hint(format!(
                "define it and run again: --define \"{name} = EXPR\" (e.g. `distance_to(CLASS) < ?`), \
                 or --define-file FILE.syn; or teach it from a few demonstrations labelled true/false: \
                 --define \"{name} = EXPR-WITH-HOLES\" --concept-demos FILE.toml"
            )),
        );
    }
    if !classes.is_empty() {
        diagnostics.push(
            Diagnostic::error(
                codes::UNKNOWN_CLASS,
                format!(
                    "the sentence names {} the domain lacks: {}",
                    if classes.len() > 1 {
                        "classes"
                    } else {
                        "a class"
                    },
                    classes.join(", ")
                ),
            )
            .with_note("the program is unchanged")
            .with_hint(
                "add it to the program's `domain` block if perception can see it, then run again",
            ),
        );
    }
    match args.format {
        OutputFormat::Json => {
            let mut v = parse.to_json();
            v["program"] = serde_json::Value::Null;
            v["missing"] = json!(missing);
            v["message"] = json!(diagnostics
                .iter()
                .map(|d| d.message.clone())
                .collect::<Vec<_>>()
                .join("; "));
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => report(&compiled.sources, &diagnostics, OutputFormat::Text),
    }
    EXIT_INPUT_ERROR
}

/// The domain a demonstrations file implies: objects from its feature names, terrains from
/// its `terrain` values (a class measured by `distance_to` that is also a terrain value is
/// a terrain).
fn implied_domain(file: &DemoFile) -> String {
    let mut terrains = BTreeSet::new();
    let mut classes = BTreeSet::new();
    for spec in &file.demos {
        for (name, value) in spec.features.iter().flatten() {
            if name == "terrain" {
                if let FeatureValue::Text(t) = value {
                    terrains.insert(t.clone());
                }
            } else if let Some((_, arg)) = name.split_once('(') {
                classes.insert(arg.trim_end_matches(')').trim().to_string());
            }
        }
    }
    let objects: Vec<String> = classes.difference(&terrains).cloned().collect();
    let join = |s: Vec<String>| s.join(", ");
    let mut out = String::from("domain {\n");
    if !objects.is_empty() {
        out.push_str(&format!("    objects  {}\n", join(objects)));
    }
    if !terrains.is_empty() {
        out.push_str(&format!(
            "    terrains {}\n",
            join(terrains.into_iter().collect())
        ));
    }
    out.push_str("}\n");
    out
}

/// `synapse learn [PROGRAM] --demos FILE --from-sentences`.
pub fn learn_from_sentences(args: &LearnArgs) -> i32 {
    let (lib_dir, lib) = with_library(&args.lib);
    let text = match std::fs::read_to_string(&args.demos) {
        Ok(t) => t,
        Err(e) => return super::usage_error(&format!("cannot read {}: {e}", args.demos.display())),
    };
    // A malformed file gets its proper diagnostic from the full loader below.
    let file: DemoFile = toml::from_str(&text).unwrap_or_default();
    let (start, path, compiled) = match &args.program {
        Some(p) => match load(p, &lib, args.format) {
            Ok(c) => (c.sources.text(c.root()).to_string(), p.clone(), Some(c)),
            Err(code) => return code,
        },
        None => (implied_domain(&file), PathBuf::from("sketch.syn"), None),
    };
    let preference = args.preference.clone();
    let labels = match compiled.as_ref().and_then(|c| {
        let program = &c.checked.program;
        pick_preference(program, preference.as_deref())
            .ok()
            .map(|p| labels_of(program, p))
    }) {
        Some(l) => l,
        None => {
            let mut seen: Vec<String> = Vec::new();
            for l in file.demos.iter().filter_map(|d| d.label.clone()) {
                if !seen.contains(&l) {
                    seen.push(l);
                }
            }
            seen
        }
    };
    let fail = |d: Diagnostic| {
        report(&crate::source::SourceMap::new(), &[d], args.format);
        EXIT_INPUT_ERROR
    };
    if labels.len() < 2 {
        return fail(Diagnostic::error(
            codes::DEMOS_INVALID,
            "learning from sentences needs demonstrations of at least two labels",
        ));
    }
    let demos = match demos::load(&args.demos, &labels) {
        Ok(d) => d,
        Err(d) => return fail(d),
    };
    let library = match load_library(&lib_dir) {
        Ok(l) => l,
        Err(d) => return fail(d),
    };
    let parser: Box<dyn ExplanationParser> = match parser_from_env() {
        Ok(p) => p,
        Err(e) => return fail(e.into()),
    };
    // Each step of the lifelong loop learns within the time limit.
    let options = LearnOptions {
        recency_half_life: args.recency_half_life,
        limits: crate::solve::Limits {
            time: std::time::Duration::from_secs_f64(args.time_limit),
            memory_mb: args.memory_limit,
        },
        ..LearnOptions::default()
    };
    let name = preference.unwrap_or_else(|| format!("is_{}", labels[0]));
    let source = args.demos.display().to_string();
    let compile_text = |t: &str| compile_as(&path, t, &lib);
    // The sketch update never adds classes, so the starting domain is the run's.
    let initial = compile_text(&start);
    if initial.has_errors() {
        report(&initial.sources, &initial.diagnostics, args.format);
        return EXIT_INPUT_ERROR;
    }
    let scenes = super::scenes::SceneDirs::new(&initial.checked.program);
    let run = match (Lifelong {
        compile: &compile_text,
        parser: parser.as_ref(),
        library: &library,
        labels: &labels,
        preference: &name,
        scenes: &scenes,
        options: &options,
        source: &source,
    })
    .run(&start, &demos)
    {
        Ok(r) => r,
        Err(d) => return fail(d),
    };
    let target = if args.write {
        args.program.clone()
    } else {
        args.output.clone()
    };
    if let Some(p) = &target {
        match write_atomic(p, run.program.as_bytes()) {
            Ok(w) => w.report(p),
            Err(e) => return super::usage_error(&format!("cannot write {}: {e}", p.display())),
        }
    }
    match args.format {
        OutputFormat::Json => {
            let steps: Vec<serde_json::Value> = run
                .steps
                .iter()
                .map(|s| {
                    let mut v = s.parse.as_ref().map(Parse::to_json).unwrap_or(json!({}));
                    v["demo"] = json!(s.demo);
                    v["change"] = json!(s.change);
                    v["correct"] = json!(s.correct);
                    v["total"] = json!(s.total);
                    v
                })
                .collect();
            let v = json!({"steps": steps, "program": run.program});
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => {
            outln!("step demo  correct  change");
            for (i, s) in run.steps.iter().enumerate() {
                let acc = s.correct.map_or("-".into(), |c| format!("{c}/{}", s.total));
                outln!("{:>4} {:<5} {:>7}  {}", i + 1, s.demo, acc, s.change);
            }
            if target.is_none() {
                outln!("\n{}", run.program);
            }
        }
    }
    EXIT_OK
}
