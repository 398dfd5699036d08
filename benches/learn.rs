//! The whole learning pipeline on whole labelled masks: partial evaluation + merge + solve.
//!
//! `cargo bench --bench learn`. Scenes come from the project's generator, labelled on every
//! pixel (`Labelling::Mask { stride: 1 }`) by `examples/pixel_learning/truth.syn`; the
//! sketch is `examples/pixel_learning/sketch.syn`. Sizes: 10³, 10⁴, 10⁵ and ≈10⁶ labelled
//! pixels (the last is 4 scenes of 640×400). Scenes are loaded and their feature fields
//! computed before timing (fields have their own bench, `features`), so the timed work is
//! what `learn` adds on top of perception. Two programs: the pixel-learning example (4
//! holes) and the paper's CONTINGENCY program (12 holes; truth `examples/contingency.syn`,
//! sketch `examples/contingency_sketch.syn`). Goal (issue 4): ≤ 2 s at 10⁶ pixels.
//!
//! Times are the process's CPU time (Linux `CLOCK_PROCESS_CPUTIME_ID`: the exact solver
//! filters long work lists on rayon's threads, and their time counts too), which stays
//! meaningful on a machine shared with other jobs. Before timing, each size prints one
//! run's breakdown to stderr — the general partial evaluator on every pixel (what
//! `build_residuals` did before residual keys), `build_residuals` itself (keyed partial
//! evaluation + merge), solve, and the objective — so the phases can be compared.

use std::collections::HashMap;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use synapse::check::program::Program;
use synapse::demos::{Demo, DemoKind};
use synapse::diagnostics::Diagnostic;
use synapse::eval::FeatureSource;
use synapse::ir::lower;
use synapse::learn::{build_residuals, learn, LearnOptions, SceneProvider};
use synapse::load::compile_str;
use synapse::partial::PartialEvaluator;
use synapse::scene::Scene;
use synapse::solve::{solve, Backend};
use synapse::synthetic::{make_demos, Labelling};

#[path = "support/cpu_time.rs"]
mod cpu_time;
use cpu_time::CpuTime;

/// Scenes loaded once, their fields cached across iterations.
struct Loaded(HashMap<PathBuf, Arc<Scene>>);

impl SceneProvider for Loaded {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
        let scene = self.0.get(dir).cloned().ok_or_else(|| {
            Diagnostic::error(
                synapse::diagnostics::codes::DEMOS_INVALID,
                format!("scene {} was not loaded", dir.display()),
            )
        })?;
        Ok(Box::new(scene))
    }
}

struct Setup {
    sketch: Program,
    demos: Vec<Demo>,
    scenes: Loaded,
    pixels: usize,
    _dir: tempfile::TempDir,
}

fn program(name: &str, text: &str) -> Program {
    let c = compile_str(name, text);
    assert!(!c.has_errors(), "{name}: {:?}", c.diagnostics);
    c.checked.program
}

/// The pixel-learning example (4 holes) and the paper's CONTINGENCY program (12 holes):
/// (name, truth, sketch).
const PROGRAMS: [(&str, &str, &str); 2] = [
    (
        "pixel_learning",
        include_str!("../examples/pixel_learning/truth.syn"),
        include_str!("../examples/pixel_learning/sketch.syn"),
    ),
    (
        "contingency",
        include_str!("../examples/contingency.syn"),
        include_str!("../examples/contingency_sketch.syn"),
    ),
];

/// `n` scenes of `w`×`h`, every pixel labelled by the truth program.
fn setup((truth, sketch): (&str, &str), n: usize, (w, h): (u32, u32)) -> Setup {
    let truth = program("truth.syn", truth);
    let sketch = program("sketch.syn", sketch);
    let dir = tempfile::tempdir().unwrap();
    let file = make_demos(
        &truth,
        dir.path(),
        n,
        (w, h),
        300,
        Labelling::Mask { stride: 1 },
    )
    .unwrap();
    let path = dir.path().join("demos.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    let labels = sketch.preferences[0].labels.clone();
    let demos = synapse::demos::load(&path, &labels).unwrap();
    let mut scenes = HashMap::new();
    let mut pixels = 0;
    for d in &demos {
        if let DemoKind::Pixels {
            scene, pixels: px, ..
        } = &d.kind
        {
            pixels += px.len();
            scenes
                .entry(scene.clone())
                .or_insert_with(|| Arc::new(Scene::load(scene, None).unwrap()));
        }
    }
    let s = Setup {
        sketch,
        demos,
        scenes: Loaded(scenes),
        pixels,
        _dir: dir,
    };
    // Computes and caches every field the sketch reads.
    let lowered = lower(&s.sketch, 0).unwrap();
    build_residuals(
        &s.sketch,
        &lowered,
        &s.demos,
        &s.scenes,
        &LearnOptions::default(),
    )
    .unwrap();
    s
}

/// The general path of partial evaluation alone (no keys, no merge): every labelled
/// pixel's residual formula, built and dropped.
fn partial_only(s: &Setup) {
    let lowered = lower(&s.sketch, 0).unwrap();
    let holes = lowered.holes();
    let pe = PartialEvaluator::new(&lowered, &holes);
    for d in &s.demos {
        if let DemoKind::Pixels { scene, pixels, .. } = &d.kind {
            let source = s.scenes.open(scene).unwrap();
            let fields = pe.fields(source.as_ref()).unwrap();
            for (x, y, label) in pixels {
                let label = lowered.labels.iter().position(|l| l == label).unwrap();
                let pixel = *y as usize * fields.width + *x as usize;
                black_box(pe.residual(&fields, pixel, label).unwrap());
            }
        }
    }
}

fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = CpuTime::PROCESS.now();
    let out = f();
    (out, (CpuTime::PROCESS.now() - t) as f64 / 1e6)
}

const SIZES: [(usize, (u32, u32)); 4] = [
    (1, (40, 25)),
    (1, (125, 80)),
    (4, (200, 125)),
    (4, (640, 400)),
];

fn breakdown(name: &str, s: &Setup) {
    let lowered = lower(&s.sketch, 0).unwrap();
    let options = LearnOptions::default();
    let ((), partial_ms) = timed(|| partial_only(s));
    let (residuals, residuals_ms) =
        timed(|| build_residuals(&s.sketch, &lowered, &s.demos, &s.scenes, &options).unwrap());
    let (solution, solve_ms) =
        timed(|| solve(&residuals.problem, Backend::Exact, &options.limits).unwrap());
    eprintln!(
        "{name}/{}: general partial evaluation of every pixel {partial_ms:.0} ms, \
         build_residuals (keyed partial evaluation + merge) {residuals_ms:.0} ms, \
         solve {solve_ms:.0} ms, {} residuals, satisfied {}/{}, optimal {}",
        s.pixels,
        residuals.problem.soft.len(),
        solution.satisfied_weight,
        solution.total_weight,
        solution.optimal
    );
}

fn whole_masks(c: &mut Criterion<CpuTime>) {
    for (name, truth, sketch) in PROGRAMS {
        let mut group = c.benchmark_group(format!("cpu/learn_masks/{name}"));
        group.sample_size(10);
        for (n, size) in SIZES {
            let s = setup((truth, sketch), n, size);
            breakdown(name, &s);
            let options = LearnOptions::default();
            group.bench_with_input(BenchmarkId::from_parameter(s.pixels), &s, |b, s| {
                b.iter(|| black_box(learn(&s.sketch, 0, &s.demos, &s.scenes, &options).unwrap()))
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(CpuTime::PROCESS);
    targets = whole_masks
}
criterion_main!(cpu_time);
