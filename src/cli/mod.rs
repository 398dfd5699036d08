//! The command-line interface: argument parsing, reading files, reporting, exit codes.
//!
//! Exit codes scripts can rely on: 0 success (warnings allowed); 1 the input has an
//! error (a program that does not check, a corrupt scene, unsatisfiable demonstrations
//! when asked to fail on them); 2 usage or I/O errors (a missing file, a bad flag).

/// `println!` for text a person reads: control characters that came from the user's
/// files or arguments are shown escaped (see [`crate::printable`]). JSON is printed
/// with `println!` (serde escapes it), data meant for a pipe with [`print_data`].
macro_rules! outln {
    ($($arg:tt)*) => {
        println!("{}", $crate::printable::escape(&format!($($arg)*)))
    };
}
/// [`outln!`] without the newline.
macro_rules! out {
    ($($arg:tt)*) => {
        print!("{}", $crate::printable::escape(&format!($($arg)*)))
    };
}
/// `eprintln!` with [`outln!`]'s escaping.
macro_rules! errln {
    ($($arg:tt)*) => {
        eprintln!("{}", $crate::printable::escape(&format!($($arg)*)))
    };
}
/// `eprint!` with [`outln!`]'s escaping.
macro_rules! err {
    ($($arg:tt)*) => {
        eprint!("{}", $crate::printable::escape(&format!($($arg)*)))
    };
}

/// The stack commands run on (the binary's main thread, the REPL's workers). Passes over
/// programs recurse as deep as a program nests (bounded by the checker: 128 levels an
/// expression, 256 concepts a chain, which inlining multiplies), and a thread's usual 2 or
/// 8 MB is not enough for the deepest programs the checker accepts in an unoptimised
/// build. Only the pages used are ever committed.
pub const STACK_BYTES: usize = 1 << 30;

mod check;
mod eval;
mod explain;
mod fmt;
mod import_ssr;
mod learn;
mod lsp;
mod numbers;
mod perceive;
mod query;
mod repl;
mod run;
mod scenes;
mod sketch;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand, ValueEnum};

use crate::diagnostics::{codes, render_json, render_terminal, Diagnostic};
use crate::fsutil::{read_text, ReadText};
use crate::load::{compile, Compiled, FsResolver, ModuleText};
use crate::source::SourceMap;

pub const EXIT_OK: i32 = 0;
pub const EXIT_INPUT_ERROR: i32 = 1;
pub const EXIT_USAGE: i32 = 2;

#[derive(Parser, Debug)]
#[command(
    name = "synapse",
    version,
    about = "Check, format, run, learn and explain neuro-symbolic preference programs (.syn)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Parse and type-check programs; report every problem found.
    Check(check::CheckArgs),
    /// Rewrite programs in the canonical layout (or, with --check, list those that differ).
    Fmt(fmt::FmtArgs),
    /// Label every pixel of a scene with a learned program; write the label map and an overlay.
    Run(run::RunArgs),
    /// Fill a sketch's holes from demonstrations (MaxSMT) and write the learned program.
    Learn(learn::LearnArgs),
    /// Why a pixel gets its label; why demonstrations are missed; maps of rules and margins.
    Explain(explain::ExplainArgs),
    /// Accuracy (and IoU / mIOU on labelled pixels) of a learned program on demonstrations.
    Eval(eval::EvalArgs),
    /// The pixels whose label the demonstrations leave most uncertain: what to label next.
    Query(query::QueryArgs),
    /// Merge a sentence ("safe since it is on a sidewalk") into a program's sketch.
    Sketch(sketch::SketchArgs),
    /// Convert the paper's SSR demonstration files into a demonstrations file.
    ImportSsr(import_ssr::ImportSsrArgs),
    /// Run the language server on stdin/stdout (for editors).
    Lsp(lsp::LspArgs),
    /// Run ONNX perception models on a photo and write a scene directory.
    Perceive(perceive::PerceiveArgs),
    /// An interactive session: load, define, evaluate at pixels, learn, explain, show, save.
    Repl(repl::ReplArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum OutputFormat {
    #[default]
    Text,
    Json,
}

/// Options every command that reads programs shares.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct LibraryArgs {
    /// Extra directory to search for `import NAME` (repeatable; SYNAPSE_LIB also works).
    #[arg(long = "lib", value_name = "DIR")]
    pub lib: Vec<PathBuf>,
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            if !e.use_stderr() {
                // --help and --version: our own text.
                let _ = e.print();
                return EXIT_OK;
            }
            // A usage error quotes the arguments, which may hold terminal controls.
            errln!("{}", e.render().to_string().trim_end());
            return EXIT_USAGE;
        }
    };
    match cli.command {
        Command::Check(args) => check::run(args),
        Command::Fmt(args) => fmt::run(args),
        Command::Run(args) => run::run(args),
        Command::Learn(args) => learn::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Query(args) => query::run(args),
        Command::Explain(args) => explain::run(args),
        Command::ImportSsr(args) => import_ssr::run(args),
        Command::Lsp(args) => lsp::run(args),
        Command::Sketch(args) => sketch::run(args),
        Command::Perceive(args) => perceive::run(args),
        Command::Repl(args) => repl::run(args),
    }
}

/// Prints `text` (a program, a file's contents) to standard output: as it is when piped,
/// with control characters escaped when a person reads it on a terminal.
pub fn print_data(text: &str) {
    print!(
        "{}",
        crate::printable::escape_if(text, std::io::stdout().is_terminal())
    );
}

/// Whether to colour terminal output: only on a terminal, and never with NO_COLOR.
pub fn use_color() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
}

/// Prints diagnostics in the requested format: text to stderr, JSON to stdout.
pub fn report(sources: &SourceMap, diagnostics: &[Diagnostic], format: OutputFormat) {
    match format {
        OutputFormat::Text => eprint!("{}", render_terminal(sources, diagnostics, use_color())),
        OutputFormat::Json => println!("{}", render_json(sources, diagnostics)),
    }
}

/// Why a program could not be loaded at all.
pub enum LoadFailure {
    /// The file cannot be read: exit 2.
    Io(String),
    /// The file is not text: a diagnostic, exit 1.
    NotUtf8(Box<(Diagnostic, SourceMap)>),
}

/// Reads and compiles a program file.
pub fn compile_file(path: &Path, lib: &LibraryArgs) -> Result<Compiled, LoadFailure> {
    let text = match read_text(path) {
        Ok(ReadText::Text(t)) => t,
        Ok(ReadText::NotUtf8 { valid_up_to }) => {
            let mut sources = SourceMap::new();
            let valid = std::fs::read(path)
                .ok()
                .and_then(|b| String::from_utf8(b[..valid_up_to].to_vec()).ok())
                .unwrap_or_default();
            let file = sources.add(path.display().to_string(), valid.clone());
            let d = Diagnostic::error(
                codes::INVALID_UTF8,
                format!(
                    "{} is not UTF-8 text: the bytes after offset {valid_up_to} are not valid UTF-8",
                    path.display()
                ),
            )
            .at(file, valid.len()..valid.len(), "the text stops being UTF-8 here")
            .with_hint("save the file as UTF-8");
            return Err(LoadFailure::NotUtf8(Box::new((d, sources))));
        }
        Err(e) => {
            return Err(LoadFailure::Io(format!(
                "cannot read {}: {e}",
                path.display()
            )))
        }
    };
    // A file called `prelude.syn` is a copy of the prelude (e.g. `stdlib/prelude.syn`
    // while editing it): it must not import the embedded prelude into itself.
    let key = if path.file_name().is_some_and(|n| n == "prelude.syn") {
        format!("stdlib:{}", crate::stdlib::PRELUDE)
    } else {
        path.canonicalize()
            .unwrap_or_else(|_| path.to_path_buf())
            .display()
            .to_string()
    };
    let root = ModuleText {
        name: path.display().to_string(),
        text,
        dir: path.parent().map(Path::to_path_buf),
        key,
    };
    Ok(compile(root, &FsResolver::from_env(&lib.lib)))
}

/// Reads and compiles a program that must check cleanly (for `run`, `learn`, `eval`,
/// `explain`). On failure the diagnostics are reported and the exit code returned.
pub fn checked_program(
    path: &Path,
    lib: &LibraryArgs,
    format: OutputFormat,
) -> Result<Compiled, i32> {
    let compiled = match compile_file(path, lib) {
        Ok(c) => c,
        Err(LoadFailure::Io(m)) => return Err(usage_error(&m)),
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

/// The preference to work on (the only one, or `preference`) and the demonstrations of
/// `demos` for it: what `learn`, `query` and `eval` start from. On failure the problem is
/// reported and the exit code returned (2 for a missing file, 1 for invalid contents).
pub fn preference_and_demos(
    compiled: &Compiled,
    preference: Option<&str>,
    demos: &Path,
    format: OutputFormat,
) -> Result<(usize, Vec<crate::demos::Demo>), i32> {
    let fail = |d: Diagnostic| {
        report(&compiled.sources, &[d], format);
        EXIT_INPUT_ERROR
    };
    let program = &compiled.checked.program;
    let pref = crate::learn::pick_preference(program, preference).map_err(fail)?;
    if !demos.exists() {
        return Err(usage_error(&format!(
            "cannot read {}: no such file",
            demos.display()
        )));
    }
    let loaded = crate::demos::load_for(
        demos,
        &program.preferences[pref].labels,
        Some(&program.domain),
    )
    .map_err(fail)?;
    Ok((pref, loaded))
}

/// A preference of a checked program lowered to the IR, with a value for every hole it
/// uses (learned, or given in `overrides`): what `run` and `explain` evaluate.
pub struct Runnable {
    pub preference: usize,
    pub lowered: crate::ir::Lowered,
    pub holes: Vec<Option<f64>>,
}

/// Picks the preference (the only one, or the named one), lowers it and fills its holes.
pub fn runnable(
    program: &crate::check::program::Program,
    preference: Option<&str>,
    overrides: &[(String, f64)],
) -> Result<Runnable, Diagnostic> {
    let preference = crate::learn::pick_preference(program, preference)?;
    let lowered = crate::ir::lower(program, preference)?;
    let holes = crate::eval::hole_values(&program.holes, &lowered, overrides)?;
    Ok(Runnable {
        preference,
        lowered,
        holes,
    })
}

/// Prints a usage or I/O error and returns exit code 2.
pub fn usage_error(message: &str) -> i32 {
    errln!("error: {message}");
    EXIT_USAGE
}
