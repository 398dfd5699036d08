//! `synapse fmt FILE... [--check]`

use std::path::PathBuf;

use super::{report, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::format::format;
use crate::fsutil::{read_text, write_atomic, ReadText};
use crate::source::SourceMap;
use crate::syntax::parse_file;

#[derive(clap::Args, Debug)]
pub struct FmtArgs {
    /// Programs to format in place.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Change nothing; list the files whose layout is not canonical and exit 1 if any.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: FmtArgs) -> i32 {
    let mut exit = EXIT_OK;
    for path in &args.files {
        let text = match read_text(path) {
            Ok(ReadText::Text(t)) => t,
            Ok(ReadText::NotUtf8 { valid_up_to }) => {
                errln!(
                    "error[E0100]: {} is not UTF-8 text (invalid byte after offset {valid_up_to})",
                    path.display()
                );
                exit = exit.max(EXIT_INPUT_ERROR);
                continue;
            }
            Err(e) => {
                errln!("error: cannot read {}: {e}", path.display());
                exit = exit.max(EXIT_USAGE);
                continue;
            }
        };
        let mut sources = SourceMap::new();
        let file = sources.add(path.display().to_string(), text.clone());
        let parsed = parse_file(file, &text);
        let Some(formatted) = format(&parsed, &text) else {
            report(&sources, &parsed.diagnostics, OutputFormat::Text);
            errln!(
                "error: {} has syntax errors, so it was not formatted",
                path.display()
            );
            exit = exit.max(EXIT_INPUT_ERROR);
            continue;
        };
        if formatted == text {
            continue;
        }
        if args.check {
            outln!("{}", path.display());
            exit = exit.max(EXIT_INPUT_ERROR);
        } else {
            match write_atomic(path, formatted.as_bytes()) {
                Ok(w) => w.report(path),
                Err(e) => {
                    errln!("error: cannot write {}: {e}", path.display());
                    exit = exit.max(EXIT_USAGE);
                }
            }
        }
    }
    exit
}
