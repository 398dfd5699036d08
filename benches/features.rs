//! Feature-field timings on generated street scenes (10 object classes).
//!
//! `cargo bench --bench features`. The fields are computed on one thread, so these are
//! single-core figures (`RAYON_NUM_THREADS=1` changes nothing). Goal: all fields of a
//! 960×540 scene in ≤ 30 ms on one core.
//!
//! Two measurements: wall time (criterion's default) and, in the `cpu/` groups, the
//! benchmark thread's CPU time (Linux `CLOCK_THREAD_CPUTIME_ID`), which stays meaningful
//! on a machine shared with other jobs.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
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

fn compute_all(scene: &Scene, keys: &[FeatureKey]) {
    for key in keys {
        // Benches may unwrap: generated scenes are valid.
        std::hint::black_box(scene.feature(key).unwrap());
    }
}

fn scene(w: u32, h: u32) -> Scene {
    generate(&SceneSpec::new(w, h, 7)).unwrap()
}

/// CPU time of the calling thread, in nanoseconds.
#[cfg(target_os = "linux")]
fn thread_cpu_ns() -> u64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

#[cfg(not(target_os = "linux"))]
fn thread_cpu_ns() -> u64 {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_nanos() as u64
}

struct CpuTime;

/// Keeps the two measurements' results apart.
fn prefix<M: 'static>() -> &'static str {
    if std::any::type_name::<M>().ends_with("CpuTime") {
        "cpu/"
    } else {
        ""
    }
}
struct Nanos;

impl ValueFormatter for Nanos {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical >= 1e6 {
            (1e6, "ms (cpu)")
        } else {
            (1e3, "µs (cpu)")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }
    fn scale_throughputs(&self, _: f64, _: &Throughput, _: &mut [f64]) -> &'static str {
        "ns (cpu)"
    }
    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &Nanos
    }
}

fn all_fields<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let keys = all_keys();
    let base = scene(960, 540);
    c.bench_function(&format!("{}all_fields_960x540", prefix::<M>()), |b| {
        b.iter_batched(
            || base.clone(),
            |s| compute_all(&s, &keys),
            BatchSize::LargeInput,
        )
    });
    let mut flat = synapse::scenegen::generate_parts(&SceneSpec {
        with_depth: false,
        ..SceneSpec::new(960, 540, 7)
    })
    .unwrap();
    flat.depth = None;
    let flat = flat.into_scene(None).unwrap();
    c.bench_function(
        &format!("{}all_fields_960x540_flat_ground", prefix::<M>()),
        |b| {
            b.iter_batched(
                || flat.clone(),
                |s| compute_all(&s, &keys),
                BatchSize::LargeInput,
            )
        },
    );
}

fn per_feature<M: Measurement + 'static>(c: &mut Criterion<M>) {
    let base = scene(960, 540);
    let mut group = c.benchmark_group(format!("{}feature_960x540", prefix::<M>()));
    group.bench_function("geometry", |b| {
        b.iter_batched(|| base.clone(), |s| s.ground_grid(), BatchSize::LargeInput)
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
                |s| s.feature(&key).unwrap(),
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
                    |s| compute_all(&s, &keys),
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
    config = Criterion::default().with_measurement(CpuTime);
    targets = all_fields, per_feature, scaling
}
criterion_main!(wall, cpu_time);
