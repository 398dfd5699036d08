//! Active queries on a real-sized scene: `synapse query`'s work for 30 clicks on one
//! 960×540 scene.
//!
//! `cargo bench --bench query`. The scene is the bundled `examples/scenes/campus`; 30
//! clicks on it are drawn by `synapse::synthetic::clicks` from the labels of
//! `examples/click_learning/dev/pull_over.syn`, and the sketch is that program with its
//! values taken out. Timed: learning from the clicks (partial evaluation, solving, the
//! unlabelled-pixel evidence) and proposing 5 queries, with the scene's feature fields
//! computed before timing (they have their own bench, `features`). Goal (issue 13):
//! ≤ 200 ms. The bench also writes the clicks to `target/query-bench/demos.toml`, so the
//! whole command can be timed from outside:
//! `synapse query target/query-bench/sketch.syn --demos target/query-bench/demos.toml`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use synapse::demos::{Demo, DemoFile, DemoKind, DemoSpec};
use synapse::learn::{learn, query, LearnOptions, QueryOptions};
use synapse::load::compile_str;
use synapse::scene::Scene;
use synapse::synthetic::{clicks, truth_labels, MemoryScenes};

const CLICKS: usize = 30;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let truth_text =
        std::fs::read_to_string(root.join("examples/click_learning/dev/pull_over.syn"))
            .expect("the truth program");
    let truth = compile_str("pull_over.syn", &truth_text);
    assert!(!truth.has_errors());
    let truth = truth.checked.program;
    let mut sketch = truth.clone();
    for hole in &mut sketch.holes.holes {
        hole.learned = None;
    }
    let dir = root.join("examples/scenes/campus");
    let scene = Arc::new(Scene::load(&dir, None).expect("the bundled scene"));
    let map = truth_labels(&truth, &scene).expect("truth labels");
    let mut points: Vec<(u32, u32, usize)> = Vec::new();
    for i in 0..CLICKS {
        points.extend(clicks(&map, i, 1, 0x5eed));
    }
    let demos: Vec<Demo> = points
        .iter()
        .enumerate()
        .map(|(i, (x, y, l))| Demo {
            id: format!("click-{i}"),
            sentence: None,
            weight: 1.0,
            kind: DemoKind::Pixels {
                scene: dir.clone(),
                pixels: vec![(*x, *y, map.labels[*l].clone())],
                mask: None,
            },
        })
        .collect();
    write_for_the_command_line(root, &truth_text, &dir, &points, &map.labels);
    let mut scenes = MemoryScenes::default();
    scenes.insert(dir.clone(), scene.clone());
    // Compute every field the sketch reads before timing.
    let warm = learn(&sketch, 0, &demos, &scenes, &LearnOptions::default()).expect("learns");
    eprintln!(
        "30 clicks on 960×540: {} of {} satisfied; values {}",
        warm.satisfied_demos(),
        warm.demos.len(),
        warm.holes
            .iter()
            .map(|h| format!("{} {:.2}", h.name, h.value))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut group = c.benchmark_group("query");
    group.sample_size(20);
    group.bench_function("960x540/30 clicks/learn + 5 queries", |b| {
        b.iter(|| {
            let result = learn(&sketch, 0, &demos, &scenes, &LearnOptions::default()).unwrap();
            let proposals = query(
                &sketch,
                0,
                &demos,
                &result,
                &scenes,
                std::slice::from_ref(&dir),
                &QueryOptions::default(),
            )
            .unwrap();
            black_box(proposals)
        })
    });
    group.bench_function("960x540/30 clicks/5 queries alone", |b| {
        b.iter(|| {
            black_box(
                query(
                    &sketch,
                    0,
                    &demos,
                    &warm,
                    &scenes,
                    std::slice::from_ref(&dir),
                    &QueryOptions::default(),
                )
                .unwrap(),
            )
        })
    });
    group.finish();
}

/// The sketch and the clicks as files, for timing `synapse query` as a whole process.
fn write_for_the_command_line(
    root: &Path,
    truth_text: &str,
    scene: &Path,
    points: &[(u32, u32, usize)],
    labels: &[String],
) {
    let out: PathBuf = root.join("target/query-bench");
    if std::fs::create_dir_all(&out).is_err() {
        return;
    }
    let sketch = match truth_text.find("\nlearned from") {
        Some(i) => &truth_text[..i],
        None => truth_text,
    };
    let file = DemoFile {
        demos: points
            .iter()
            .enumerate()
            .map(|(i, (x, y, l))| DemoSpec {
                id: Some(format!("click-{i}")),
                label: Some(labels[*l].clone()),
                scene: Some(scene.display().to_string()),
                points: Some(vec![[*x, *y]]),
                ..DemoSpec::default()
            })
            .collect(),
    };
    let _ = std::fs::write(out.join("sketch.syn"), format!("{sketch}\n"));
    if let Ok(text) = toml::to_string(&file) {
        let _ = std::fs::write(out.join("demos.toml"), text);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
