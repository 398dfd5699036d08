//! `explain --demos`: explaining every demonstration the program gets wrong, with its
//! minimal conflicting set, as the number of demonstrations grows.
//!
//! `cargo bench --bench explain_demos`. The program is the paper's CONTINGENCY program
//! (`examples/contingency.syn`, 12 holes); the demonstrations are noisy feature vectors
//! (`tests/support/noisy_demos.rs`), so that the program misses a fifth or more of them
//! and many conflict. Sizes 100, 400 and
//! 1000. Goal (issue 14, item 8): 1000 demonstrations ≤ 2 s (it was 242 s when conflicts
//! were found by deleting one demonstration at a time).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use synapse::explain::explain_demos;
use synapse::learn::NoScenes;
use synapse::load::compile_str;
use synapse::solve::Limits;

#[path = "../tests/support/noisy_demos.rs"]
mod noisy_demos;

/// `n` demonstrations as a demonstrations file.
fn demos_toml(n: usize) -> String {
    noisy_demos::noisy_demos(n, 0x9e37_79b9_7f4a_7c15)
        .into_values()
        .collect()
}

fn bench(c: &mut Criterion) {
    let compiled = compile_str(
        "contingency.syn",
        include_str!("../examples/contingency.syn"),
    );
    assert!(!compiled.has_errors(), "{:?}", compiled.diagnostics);
    let program = &compiled.checked.program;
    let holes: Vec<Option<f64>> = program
        .holes
        .holes
        .iter()
        .map(|h| h.learned.as_ref().map(|l| l.value))
        .collect();
    let labels = &program.preferences[0].labels;
    let dir = tempfile::tempdir().unwrap();
    let scenes = NoScenes;
    let limits = Limits {
        time: Duration::from_secs(30),
        memory_mb: 4096,
    };
    let mut group = c.benchmark_group("explain_demos");
    group.sample_size(10);
    for n in [100, 400, 1000] {
        let path = dir.path().join(format!("demos{n}.toml"));
        std::fs::write(&path, demos_toml(n)).unwrap();
        let demos = synapse::demos::load(&path, labels).unwrap();
        let once = explain_demos(
            program,
            &compiled.sources,
            0,
            &demos,
            &scenes,
            &holes,
            &limits,
        )
        .unwrap();
        eprintln!(
            "{n} demonstrations: {} missed, {} distinct minimal conflicting sets",
            once.missed.len(),
            once.conflicts.len()
        );
        assert!(once.cut_after.is_none(), "the time limit cut {n}");
        group.bench_with_input(BenchmarkId::from_parameter(n), &demos, |b, demos| {
            b.iter(|| {
                black_box(
                    explain_demos(
                        program,
                        &compiled.sources,
                        0,
                        demos,
                        &scenes,
                        &holes,
                        &limits,
                    )
                    .unwrap(),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
