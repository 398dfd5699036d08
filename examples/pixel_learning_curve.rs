//! How close learning from pixels comes to the truth as demonstrations grow.
//!
//! `cargo run --release --example pixel_learning_curve [WIDTH HEIGHT]` generates 1, 3,
//! 10 and 30 scenes labelled by `examples/pixel_learning/truth.syn` (masks, every 4th
//! pixel), learns `examples/pixel_learning/sketch.syn` from each set, and prints the
//! learned thresholds against the truth and the mIOU on 5 held-out scenes.

use std::path::Path;
use std::time::Instant;

use synapse::demos::load;
use synapse::diagnostics::Diagnostic;
use synapse::eval::{evaluate, FeatureSource};
use synapse::ir::lower;
use synapse::learn::{learn, LearnOptions, SceneProvider};
use synapse::load::compile_str;
use synapse::scene::Scene;
use synapse::scenegen::{generate, SceneSpec};
use synapse::synthetic::{make_demos, miou, truth_labels, Labelling};

struct Dirs;

impl SceneProvider for Dirs {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
        Ok(Box::new(Scene::load(dir, None).map_err(Diagnostic::from)?))
    }
}

fn main() -> Result<(), String> {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (w, h) = (
        args.first().copied().unwrap_or(320),
        args.get(1).copied().unwrap_or(180),
    );
    let truth = compile_str("truth.syn", include_str!("pixel_learning/truth.syn"));
    let sketch = compile_str("sketch.syn", include_str!("pixel_learning/sketch.syn"));
    let program = &sketch.checked.program;
    let lowered = lower(program, 0).map_err(|d| d.message)?;
    let held_out: Vec<Scene> = (2000..2005)
        .map(|s| generate(&SceneSpec::new(w, h, s)))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let truths: Vec<_> = held_out
        .iter()
        .map(|s| truth_labels(&truth.checked.program, s))
        .collect::<Result<_, _>>()
        .map_err(|d| d.message)?;
    println!("scenes {w}x{h}, masks every 4th pixel; truth: d_person 2.5, d_pole 1.2, d_car 4, d_entrance 3 (m)");
    println!(
        "{:>5} {:>8} {:>8}  {:<34} {:<34} {:<34} {:<34} {:>8}",
        "demos", "pixels", "learn s", "d_person", "d_pole", "d_car", "d_entrance", "mIOU"
    );
    for n in [1usize, 3, 10, 30] {
        let tmp = tempfile::tempdir().map_err(|e| e.to_string())?;
        let file = make_demos(
            &truth.checked.program,
            tmp.path(),
            n,
            (w, h),
            1000,
            Labelling::Mask { stride: 4 },
        )
        .map_err(|d| d.message)?;
        let path = tmp.path().join("demos.toml");
        std::fs::write(&path, toml::to_string(&file).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
        let demos = load(&path, &["safe".into(), "unsafe".into()]).map_err(|d| d.message)?;
        let started = Instant::now();
        let result =
            learn(program, 0, &demos, &Dirs, &LearnOptions::default()).map_err(|d| d.message)?;
        let seconds = started.elapsed().as_secs_f64();
        let mut values = vec![None; program.holes.len()];
        for hole in &result.holes {
            values[hole.id] = Some(hole.value);
        }
        let predicted: Vec<_> = held_out
            .iter()
            .map(|s| evaluate(&lowered, s, &values))
            .collect::<Result<_, _>>()
            .map_err(|d| d.message)?;
        let m = miou(&predicted, &truths, 2);
        let show = |name: &str| {
            result
                .holes
                .iter()
                .find(|h| h.name == name)
                .map(|h| {
                    format!(
                        "{:.3} in [{:.3}, {:.3}]",
                        h.value, h.interval.lo, h.interval.hi
                    )
                })
                .unwrap_or_default()
        };
        println!(
            "{n:>5} {:>8} {seconds:>8.3}  {:<34} {:<34} {:<34} {:<34} {:>8.4}",
            result.labelled_pixels,
            show("?d_person"),
            show("?d_pole"),
            show("?d_car"),
            show("?d_entrance"),
            m
        );
    }
    Ok(())
}
