//! Evaluating the learned CONTINGENCY program over a scene whose feature fields are
//! already computed (the goal: ≤ 2 ms for 960×540 on one core), and how it grows with
//! image size (0.25, 0.5, 1 and 2 megapixels, scenes from the project's generator).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use synapse::eval::{evaluate, hole_values, FeatureSource};
use synapse::ir::lower;
use synapse::load::compile_str;
use synapse::scenegen::{generate, SceneSpec};

fn eval(c: &mut Criterion) {
    let compiled = compile_str(
        "contingency.syn",
        include_str!("../examples/contingency.syn"),
    );
    assert!(!compiled.has_errors());
    let program = &compiled.checked.program;
    let lowered = lower(program, 0).unwrap();
    let values = hole_values(&program.holes, &lowered, &[]).unwrap();
    let mut group = c.benchmark_group("evaluate contingency");
    for (w, h) in [(666, 375), (960, 540), (1333, 750), (1885, 1061)] {
        let scene = generate(&SceneSpec::new(w, h, 7)).unwrap();
        for f in lowered.features() {
            scene.field(f).unwrap();
        }
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{w}x{h}")),
            &scene,
            |b, scene| b.iter(|| evaluate(&lowered, scene, &values).unwrap()),
        );
    }
    group.finish();
}

criterion_group!(benches, eval);
criterion_main!(benches);
