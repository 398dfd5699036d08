//! `synapse import-ssr DIR -o demos.toml`: the paper's published demonstrations.

use std::path::PathBuf;

use super::{EXIT_INPUT_ERROR, EXIT_OK};
use crate::diagnostics::render_terminal;
use crate::fsutil::write_atomic;
use crate::source::SourceMap;

#[derive(clap::Args, Debug)]
pub struct ImportSsrArgs {
    /// Directory of the paper's `NNN.json` files (e.g. synapse-contingency/ssr).
    pub dir: PathBuf,
    /// Demonstrations file to write.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
}

pub fn run(args: ImportSsrArgs) -> i32 {
    let file = match crate::demos::import_ssr(&args.dir) {
        Ok(f) => f,
        Err(d) => {
            err!(
                "{}",
                render_terminal(&SourceMap::new(), &[d], super::use_color())
            );
            return EXIT_INPUT_ERROR;
        }
    };
    let body = match toml::to_string(&file) {
        Ok(t) => t,
        Err(e) => return super::usage_error(&format!("cannot encode the demonstrations: {e}")),
    };
    let text = format!(
        "# Demonstrations imported by `synapse import-ssr` from {}\n# (terrain ids mapped to names, 1111 = \"absent\").\n\n{body}",
        args.dir.display()
    );
    match write_atomic(&args.output, text.as_bytes()) {
        Ok(w) => w.report(&args.output),
        Err(e) => {
            return super::usage_error(&format!("cannot write {}: {e}", args.output.display()))
        }
    }
    errln!(
        "wrote {} demonstrations to {}",
        file.demos.len(),
        args.output.display()
    );
    EXIT_OK
}
