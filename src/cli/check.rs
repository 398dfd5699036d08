//! `synapse check FILE...`

use std::path::PathBuf;

use super::{compile_file, report, LibraryArgs, LoadFailure, OutputFormat};
use super::{EXIT_INPUT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::JsonDiagnostic;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Programs to check.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

pub fn run(args: CheckArgs) -> i32 {
    let mut exit = EXIT_OK;
    let mut json: Vec<JsonDiagnostic> = Vec::new();
    for path in &args.files {
        let compiled = match compile_file(path, &args.lib) {
            Ok(c) => c,
            Err(LoadFailure::Io(message)) => {
                errln!("error: {message}");
                exit = exit.max(EXIT_USAGE);
                continue;
            }
            Err(LoadFailure::NotUtf8(failure)) => {
                let (d, sources) = *failure;
                match args.format {
                    OutputFormat::Text => report(&sources, &[d], OutputFormat::Text),
                    OutputFormat::Json => json.push(d.to_json(&sources)),
                }
                exit = exit.max(EXIT_INPUT_ERROR);
                continue;
            }
        };
        if compiled.has_errors() {
            exit = exit.max(EXIT_INPUT_ERROR);
        }
        match args.format {
            OutputFormat::Text => {
                report(&compiled.sources, &compiled.diagnostics, OutputFormat::Text)
            }
            OutputFormat::Json => json.extend(
                compiled
                    .diagnostics
                    .iter()
                    .map(|d| d.to_json(&compiled.sources)),
            ),
        }
    }
    if args.format == OutputFormat::Json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json).unwrap_or_else(|_| "[]".into())
        );
    } else if exit == EXIT_OK {
        let n = args.files.len();
        errln!(
            "checked {n} file{}: no errors",
            if n == 1 { "" } else { "s" }
        );
    }
    exit
}
