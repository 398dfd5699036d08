//! Makes synthetic pixel demonstrations: generated scenes labelled by
//! `examples/pixel_learning/truth.syn`.
//!
//! `cargo run --release --example make_pixel_demos -- DIR N [WIDTH HEIGHT] [--points K]`
//! writes N scenes under DIR, their label masks (every 4th pixel) or K points per label,
//! and `DIR/demos.toml`. The bundled `examples/pixel_learning/demos/` was made with
//! `-- examples/pixel_learning/demos 3 240 135` and `.../points 3 240 135 --points 40`.

use std::path::PathBuf;
use std::process::ExitCode;

use synapse::load::compile_str;
use synapse::synthetic::{make_demos, Labelling};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let points = args
        .iter()
        .position(|a| a == "--points")
        .and_then(|i| args.get(i + 1))
        .and_then(|k| k.parse().ok());
    let plain: Vec<&String> = args.iter().take_while(|a| *a != "--points").collect();
    let (Some(dir), Some(n)) = (
        plain.first(),
        plain.get(1).and_then(|n| n.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: make_pixel_demos DIR N [WIDTH HEIGHT] [--points K]");
        return ExitCode::from(2);
    };
    let w = plain.get(2).and_then(|v| v.parse().ok()).unwrap_or(240);
    let h = plain.get(3).and_then(|v| v.parse().ok()).unwrap_or(135);
    let truth = compile_str("truth.syn", include_str!("pixel_learning/truth.syn"));
    let dir = PathBuf::from(dir);
    let labelling = match points {
        Some(count) => Labelling::Points { count },
        None => Labelling::Mask { stride: 4 },
    };
    match make_demos(&truth.checked.program, &dir, n, (w, h), 100, labelling) {
        Ok(file) => {
            let text = format!(
                "# Synthetic demonstrations labelled by examples/pixel_learning/truth.syn\n# (made by `cargo run --example make_pixel_demos`).\n\n{}",
                toml::to_string(&file).unwrap_or_default()
            );
            if let Err(e) = std::fs::write(dir.join("demos.toml"), text) {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
            eprintln!(
                "wrote {} demonstrations to {}",
                file.demos.len(),
                dir.display()
            );
            ExitCode::SUCCESS
        }
        Err(d) => {
            eprintln!("error: {}", d.message);
            ExitCode::from(1)
        }
    }
}
