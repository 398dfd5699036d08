//! `synapse lsp`: the language server on stdin/stdout (see [`crate::lsp`]).

use super::{LibraryArgs, EXIT_INPUT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::load::FsResolver;
use crate::lsp::{run_stdio, Ended};

#[derive(clap::Args, Debug)]
pub struct LspArgs {
    /// Accepted for editors that pass it; stdio is the only transport.
    #[arg(long)]
    pub stdio: bool,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

/// Exit 0 after `shutdown` + `exit`, 1 after an `exit` without `shutdown` (as the
/// protocol asks), 2 when the connection itself failed.
pub fn run(args: LspArgs) -> i32 {
    match run_stdio(FsResolver::from_env(&args.lib.lib)) {
        Ok(Ended::Orderly) => EXIT_OK,
        Ok(Ended::Abruptly) => EXIT_INPUT_ERROR,
        Err(message) => {
            errln!("error: {message}");
            EXIT_USAGE
        }
    }
}
