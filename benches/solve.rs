//! Solver benches on CONTINGENCY-shaped problems.
//!
//! The instance mimics partial evaluation of the paper's final CONTINGENCY sketch over
//! labelled pixels: twelve holes; rule 1 = `terrain == sidewalk ∧ in_the_way == 0 ∧` nine
//! `distance > ?` atoms `∧ slope < ?`, rule 2 = `terrain == tiles ∧` two `distance > ?`
//! atoms, else unsafe. Pixel features come from a seeded generator (30 % of objects absent,
//! i.e. +∞), labels from the program with known thresholds, then 2 % of labels flipped.
//! Each pixel's residual goes through the [`Merger`] (the partial evaluator's path), and the
//! timed work is merge + solve.
//!
//! Groups: `real_29/exact` (the paper's 29 demonstrations, when `../shared/data` is here),
//! `exact_contingency/N` for N = 10³…10⁶ labelled pixels, and `z3_vs_exact/1000`.
//! Before timing, each size prints its objective (and z3's at 10³) to stderr.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use synapse::solve::{solve, Backend, Cmp, Formula, HoleSpec, Limits, Merger, Problem};

#[path = "../tests/support/contingency_ssr.rs"]
mod contingency_ssr;
use contingency_ssr::SLOPE;

/// Thresholds of the labelling program: holes 0–8 are `distance > ?`, 9 is `slope < ?`,
/// 10–11 are rule 2's `distance > ?`.
const TRUTH: [f64; 12] = [2.0, 0.5, 5.0, 0.3, 0.5, 0.3, 1.0, 3.0, 3.0, 3.0, 1.0, 0.5];

struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Pixel {
    terrain: u8,
    in_the_way: bool,
    /// Indexed like the holes: distances for 0–8 and 10–11, slope at 9.
    features: [f64; 12],
    safe: bool,
}

fn pixels(n: usize, seed: u64) -> Vec<Pixel> {
    let mut rng = SplitMix(seed);
    (0..n)
        .map(|_| {
            let r = rng.unit();
            let terrain = if r < 0.45 {
                0
            } else if r < 0.65 {
                3
            } else {
                1 + (rng.next() % 5) as u8
            };
            let in_the_way = rng.unit() < 0.1;
            let mut features = [0.0; 12];
            for (h, f) in features.iter_mut().enumerate() {
                *f = if h == SLOPE {
                    rng.unit() * 8.0
                } else if rng.unit() < 0.3 {
                    f64::INFINITY
                } else {
                    rng.unit() * 20.0
                };
            }
            let mut p = Pixel {
                terrain,
                in_the_way,
                features,
                safe: false,
            };
            p.safe = program(&p, &TRUTH) != (rng.unit() < 0.02);
            p
        })
        .collect()
}

fn program(p: &Pixel, t: &[f64; 12]) -> bool {
    let f = &p.features;
    match p.terrain {
        0 => !p.in_the_way && (0..9).all(|h| f[h] > t[h]) && f[SLOPE] < t[SLOPE],
        3 => f[10] > t[10] && f[11] > t[11],
        _ => false,
    }
}

/// The residual of one labelled pixel: the program's SAFE condition with the pixel's
/// features in place, negated for an UNSAFE label.
fn residual(p: &Pixel) -> Formula {
    let f = &p.features;
    let cond = match p.terrain {
        0 if !p.in_the_way => {
            let mut atoms: Vec<Formula> = (0..9)
                .filter(|&h| f[h].is_finite())
                .map(|h| Formula::threshold(h, Cmp::Lt, f[h]))
                .collect();
            atoms.push(Formula::threshold(SLOPE, Cmp::Gt, f[SLOPE]));
            Formula::And(atoms)
        }
        3 => Formula::And(
            (10..12)
                .filter(|&h| f[h].is_finite())
                .map(|h| Formula::threshold(h, Cmp::Lt, f[h]))
                .collect(),
        ),
        _ => Formula::Const(false),
    };
    if p.safe {
        cond
    } else {
        cond.not()
    }
}

fn problem(px: &[Pixel]) -> Problem {
    let mut merger = Merger::new();
    for (i, p) in px.iter().enumerate() {
        merger.add_owned(residual(p), 1, i);
    }
    let mut holes: Vec<HoleSpec> = (0..12)
        .map(|h| HoleSpec::bounded(format!("h{h}"), 0.0, f64::INFINITY))
        .collect();
    holes[SLOPE].hi = 90.0;
    Problem {
        holes,
        soft: merger.finish(),
        hard: vec![],
    }
}

fn limits() -> Limits {
    Limits {
        time: Duration::from_secs(60),
        memory_mb: 4096,
    }
}

fn z3_limits() -> Limits {
    Limits {
        time: Duration::from_secs(10),
        memory_mb: 4096,
    }
}

/// One exact solve at 10⁷ pixels when `SYNAPSE_BENCH_10M` is set (about 6 GB of memory).
fn exact_ten_million() {
    if std::env::var_os("SYNAPSE_BENCH_10M").is_none() {
        return;
    }
    let px = pixels(10_000_000, 42);
    let started = std::time::Instant::now();
    let p = problem(&px);
    let merged = started.elapsed();
    let s = solve(&p, Backend::Exact, &limits()).expect("solves");
    eprintln!(
        "exact_contingency/10000000: merge {merged:?}, merge+solve {:?}, satisfied {}/{}, optimal {}, {} nodes",
        started.elapsed(),
        s.satisfied_weight,
        s.total_weight,
        s.optimal,
        s.stats.nodes
    );
}

fn exact_contingency(c: &mut Criterion) {
    exact_ten_million();
    let mut group = c.benchmark_group("exact_contingency");
    group.sample_size(10);
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let px = pixels(n, 42);
        let p = problem(&px);
        let s = solve(&p, Backend::Exact, &limits()).expect("solves");
        let truth_weight = px.iter().filter(|q| program(q, &TRUTH) == q.safe).count();
        eprintln!(
            "exact_contingency/{n}: {} residuals, satisfied {}/{} (truth {truth_weight}), optimal {}, {} nodes, {:?}",
            p.soft.len(),
            s.satisfied_weight,
            s.total_weight,
            s.optimal,
            s.stats.nodes,
            s.stats.elapsed
        );
        group.bench_with_input(BenchmarkId::from_parameter(n), &px, |b, px| {
            b.iter(|| {
                let p = problem(px);
                black_box(solve(&p, Backend::Exact, &limits()).expect("solves"))
            })
        });
    }
    group.finish();
}

fn z3_vs_exact(c: &mut Criterion) {
    let mut group = c.benchmark_group("z3_vs_exact");
    group.sample_size(10);
    let px = pixels(1_000, 7);
    let p = problem(&px);
    let e = solve(&p, Backend::Exact, &limits()).expect("solves");
    let z = solve(&p, Backend::Z3, &limits()).expect("solves");
    eprintln!(
        "z3_vs_exact/1000: exact {} (optimal {}, {:?}), z3 {} (model {:?}, optimal {}, {:?})",
        e.satisfied_weight,
        e.optimal,
        e.stats.elapsed,
        z.satisfied_weight,
        z.stats.z3_objective,
        z.optimal,
        z.stats.elapsed
    );
    // z3 beyond 10³ under its time limit, once (too slow to sample): objective reached vs
    // the exact optimum.
    {
        let n = 10_000usize;
        let px = pixels(n, 7);
        let p = problem(&px);
        let e = solve(&p, Backend::Exact, &limits()).expect("solves");
        let z = solve(&p, Backend::Z3, &z3_limits()).expect("solves");
        eprintln!(
            "z3_vs_exact/{n}: exact {} ({:?}), z3 with a {:?} limit {} (model {:?}, optimal {}, {:?})",
            e.satisfied_weight,
            e.stats.elapsed,
            z3_limits().time,
            z.satisfied_weight,
            z.stats.z3_objective,
            z.optimal,
            z.stats.elapsed
        );
    }
    group.bench_function("exact/1000", |b| {
        b.iter(|| black_box(solve(&p, Backend::Exact, &limits()).expect("solves")))
    });
    group.bench_function("z3/1000", |b| {
        b.iter(|| black_box(solve(&p, Backend::Z3, &limits()).expect("solves")))
    });
    group.finish();
}

/// The paper's 29 real demonstrations under its final sketch (as in `tests/solve_real.rs`),
/// one soft constraint per demonstration; skipped when `../shared/data` is absent.
fn real_29(c: &mut Criterion) {
    let Some(dir) = contingency_ssr::data_dir() else {
        return;
    };
    let p = contingency_ssr::problem(&dir);
    let s = solve(&p, Backend::Exact, &limits()).expect("solves");
    eprintln!(
        "real_29: satisfied {}/{}, optimal {}, {:?}",
        s.satisfied_weight, s.total_weight, s.optimal, s.stats.elapsed
    );
    c.bench_function("real_29/exact", |b| {
        b.iter(|| black_box(solve(&p, Backend::Exact, &limits()).expect("solves")))
    });
}

criterion_group!(benches, real_29, exact_contingency, z3_vs_exact);
criterion_main!(benches);
