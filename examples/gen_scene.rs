//! Regenerates the bundled example scene (developer tool; the CLI belongs elsewhere).
//!
//! `cargo run --release --example gen_scene` rewrites `examples/scenes/campus/`;
//! `cargo run --release --example gen_scene -- DIR WIDTH HEIGHT SEED` writes any other.

use std::path::PathBuf;
use std::process::ExitCode;

use synapse::scenegen::{generate_to_dir, SceneSpec};

/// The bundled scene's spec; `tests/scene_generator.rs` checks the committed files match it.
pub const CAMPUS: (u32, u32, u64) = (960, 540, 7);

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (dir, (w, h, seed)) = match args.as_slice() {
        [] => (
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/campus"),
            CAMPUS,
        ),
        [dir, w, h, seed] => match (w.parse(), h.parse(), seed.parse()) {
            (Ok(w), Ok(h), Ok(s)) => (PathBuf::from(dir), (w, h, s)),
            _ => {
                eprintln!("usage: gen_scene [DIR WIDTH HEIGHT SEED]");
                return ExitCode::FAILURE;
            }
        },
        _ => {
            eprintln!("usage: gen_scene [DIR WIDTH HEIGHT SEED]");
            return ExitCode::FAILURE;
        }
    };
    match generate_to_dir(&SceneSpec::new(w, h, seed), &dir) {
        Ok(scene) => {
            println!(
                "wrote a {}×{} scene (seed {seed}) to {}",
                scene.width(),
                scene.height(),
                dir.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
