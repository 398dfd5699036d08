//! `synapse repl [PROGRAM] [--scene DIR] [--demos FILE]`: the interactive session.

use std::path::PathBuf;
use std::time::Duration;

use super::LibraryArgs;
use crate::repl::terminal::{run as run_terminal, StartOptions};
use crate::repl::SessionOptions;

#[derive(clap::Args, Debug)]
pub struct ReplArgs {
    /// A program to start with (as `:load PROGRAM`).
    pub program: Option<PathBuf>,
    /// A scene to start with (as `:scene DIR`).
    #[arg(long, value_name = "DIR")]
    pub scene: Option<PathBuf>,
    /// Demonstrations to start with (as `:demos FILE`).
    #[arg(long, value_name = "FILE")]
    pub demos: Option<PathBuf>,
    /// Where `:show` writes overlays (default: a directory under the system's temp dir).
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Time limit for `learn`, in seconds.
    #[arg(long, default_value_t = 30.0, value_parser = super::numbers::seconds)]
    pub time_limit: f64,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

pub fn run(args: ReplArgs) -> i32 {
    let mut session = SessionOptions {
        library_dirs: args.lib.lib,
        time_limit: Duration::from_secs_f64(args.time_limit.clamp(0.001, 1e6)),
        ..SessionOptions::default()
    };
    if let Some(dir) = args.out_dir {
        session.out_dir = dir;
    }
    run_terminal(StartOptions {
        program: args.program,
        scene: args.scene,
        demos: args.demos,
        session,
    })
}
