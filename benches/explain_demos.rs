//! `explain --demos`: explaining every demonstration the program gets wrong, with its
//! minimal conflicting set, as the number of demonstrations grows.
//!
//! `cargo bench --bench explain_demos`. The program is the paper's CONTINGENCY program
//! (`examples/contingency.syn`, 12 holes); the demonstrations are feature vectors drawn
//! by a fixed generator (terrain, slope, in-the-way and ten object distances, some
//! absent), labelled by a simple rule of their own and flipped one time in ten, so that
//! the program misses a fifth or more of them and many conflict. Sizes 100, 400 and
//! 1000. Goal (issue 14, item 8): 1000 demonstrations ≤ 2 s (it was 242 s when conflicts
//! were found by deleting one demonstration at a time).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use synapse::explain::explain_demos;
use synapse::learn::NoScenes;
use synapse::load::compile_str;
use synapse::solve::Limits;

const OBJECTS: [&str; 10] = [
    "barricade",
    "board",
    "bush",
    "car",
    "entrance",
    "person",
    "pole",
    "staircase",
    "tree",
    "wall",
];
const TERRAINS: [&str; 6] = ["sidewalk", "grass", "speedway", "tiles", "bricks", "road"];

/// A small deterministic generator (xorshift), so every run sees the same demonstrations.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` feature-vector demonstrations as a demonstrations file.
fn demos_toml(n: usize) -> String {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut out = String::new();
    for i in 0..n {
        let terrain = TERRAINS[(rng.unit() * 6.0) as usize % 6];
        let in_the_way = rng.unit() < 0.2;
        let slope = rng.unit() * 6.0;
        let mut features = String::new();
        let mut near = false;
        for o in OBJECTS {
            let key = if matches!(o, "entrance" | "staircase") {
                "frontal_distance"
            } else {
                "distance_to"
            };
            if rng.unit() < 0.4 {
                features.push_str(&format!("\"{key}({o})\" = \"absent\"\n"));
            } else {
                let d = rng.unit() * 12.0;
                near |= matches!(o, "person" | "car" | "pole") && d < 2.0;
                features.push_str(&format!("\"{key}({o})\" = {d}\n"));
            }
        }
        let good = matches!(terrain, "sidewalk" | "tiles") && !in_the_way && !near && slope < 3.0;
        let label = if good != (rng.unit() < 0.1) {
            "safe"
        } else {
            "unsafe"
        };
        out.push_str(&format!(
            "[[demo]]\nid = \"{i:04}\"\nlabel = \"{label}\"\n\n[demo.features]\n{features}\
             in_the_way = {in_the_way}\nslope = {slope}\nterrain = \"{terrain}\"\n\n"
        ));
    }
    out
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
