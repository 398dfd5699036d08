//! Feature-field timings on generated street scenes (10 object classes).
//!
//! `cargo bench --bench features`. The fields are computed on one thread, so these are
//! single-core figures (`RAYON_NUM_THREADS=1` changes nothing). Goal: all fields of a
//! 960×540 scene in ≤ 30 ms on one core.
//!
//! Two measurements: wall time (criterion's default) and, in the `cpu/` groups, the
//! benchmark thread's CPU time (Linux `CLOCK_THREAD_CPUTIME_ID`, which includes the
//! kernel's page faults), which stays meaningful on a machine shared with other jobs.
//!
//! Two memory regimes (see `synapse::memory`): `all_fields_960x540` with freed memory kept
//! for reuse, as the binary runs (a process handling scene after scene), and
//! `all_fields_960x540_fresh_pages`, where every field lands on pages fresh from the
//! kernel, as for the first scene of a process. Everything else runs in the first regime.

use criterion::measurement::Measurement;
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use synapse::memory::{set_freed_memory, FreedMemory};
use synapse::scene::{FeatureKey, Scene};
use synapse::scenegen::{generate, Class, SceneSpec};

/// Every field a CONTINGENCY program can read: terrain, depth, slope, in_the_way and
/// distance_to / frontal_distance for each of the ten object classes.
fn all_keys() -> Vec<FeatureKey> {
    let mut keys = vec![
        FeatureKey::Terrain,
        FeatureKey::Depth,
        FeatureKey::Slope,
        FeatureKey::InTheWay,
    ];
    for class in Class::ALL {
        keys.push(FeatureKey::DistanceTo(class.name().into()));
        keys.push(FeatureKey::FrontalDistance(class.name().into()));
    }
    keys
}

/// Computes the fields and returns the scene, so that freeing them is not timed.
fn compute_all(scene: Scene, keys: &[FeatureKey]) -> Scene {
    for key in keys {
        // Benches may unwrap: generated scenes are valid.
        std::hint::black_box(scene.feature(key).unwrap());
    }
    scene
}

fn scene(w: u32, h: u32) -> Scene {
    generate(&SceneSpec::new(w, h, 7)).unwrap()
}

#[path = "support/cpu_time.rs"]
mod cpu_time;
use cpu_time::CpuTime;

/// Keeps the two measurements' results apart.
fn prefix<M: 'static>() -> &'static str {
    if std::any::type_name::<M>().ends_with("CpuTime") {
        "cpu/"
    } else {
        ""
    }
}

/// Times computing `keys` on fresh copies of `scene` (cache empty, copying not timed).
fn bench_all<M: Measurement + 'static>(
    c: &mut Criterion<M>,
    name: &str,
    scene: &Scene,
    keys: &[FeatureKey],
) {
    c.bench_function(&format!("{}{name}", prefix::<M>()), |b| {
        b.iter_batched(
            || scene.clone(),
            |s| compute_all(s, keys),
            BatchSize::LargeInput,
        )
    });
}

fn all_fields<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let keys = all_keys();
    let base = scene(960, 540);
    set_freed_memory(FreedMemory::ReturnToKernel);
    bench_all(c, "all_fields_960x540_fresh_pages", &base, &keys);
    set_freed_memory(FreedMemory::KeepForReuse);
    bench_all(c, "all_fields_960x540", &base, &keys);
    let mut flat = synapse::scenegen::generate_parts(&SceneSpec {
        with_depth: false,
        ..SceneSpec::new(960, 540, 7)
    })
    .unwrap();
    flat.depth = None;
    let flat = flat.into_scene(None).unwrap();
    bench_all(c, "all_fields_960x540_flat_ground", &flat, &keys);
}

fn per_feature<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let base = scene(960, 540);
    let mut group = c.benchmark_group(format!("{}feature_960x540", prefix::<M>()));
    group.bench_function("geometry", |b| {
        b.iter_batched(
            || base.clone(),
            |s| {
                s.ground_grid();
                s
            },
            BatchSize::LargeInput,
        )
    });
    let keys = [
        FeatureKey::Terrain,
        FeatureKey::Depth,
        FeatureKey::Slope,
        FeatureKey::InTheWay,
        FeatureKey::DistanceTo("person".into()),
        FeatureKey::DistanceTo("sidewalk".into()),
        FeatureKey::FrontalDistance("entrance".into()),
        FeatureKey::WithinParkingLines,
    ];
    for key in keys {
        group.bench_function(key.to_string(), |b| {
            b.iter_batched(
                || {
                    let s = base.clone();
                    // Back-projection is shared by all fields; time it separately.
                    s.ground_grid();
                    s
                },
                |s| {
                    std::hint::black_box(s.feature(&key).unwrap());
                    s
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

fn scaling<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let keys = all_keys();
    let mut group = c.benchmark_group(format!("{}all_fields_by_size", prefix::<M>()));
    group.sample_size(10);
    for (w, h) in [(666, 375), (943, 530), (1333, 750), (1886, 1061)] {
        let base = scene(w, h);
        let mp = (w * h) as f64 / 1e6;
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{mp:.2}MP")),
            &base,
            |b, base| {
                b.iter_batched(
                    || base.clone(),
                    |s| compute_all(s, &keys),
                    BatchSize::LargeInput,
                )
            },
        );
    }
    group.finish();
}

criterion_group!(wall, all_fields, per_feature, scaling);
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(CpuTime::THREAD);
    targets = all_fields, per_feature, scaling
}
criterion_main!(wall, cpu_time);
