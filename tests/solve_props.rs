//! Property: on random small instances the exact solver, z3 and brute force over the grid
//! reach the same optimum, and z3's answer holds when its formulas are evaluated.

use std::time::Duration;

use proptest::prelude::*;
use synapse::solve::{solve, Backend, Cmp, Formula, HoleSpec, Limits, Problem, Soft};

const CMPS: [Cmp; 6] = [Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge, Cmp::Eq, Cmp::Ne];

fn atom(holes: usize) -> impl Strategy<Value = Formula> {
    (0..holes, 0..6usize, 0..10i32).prop_map(|(h, c, k)| {
        // Constant 9 stands for an absent object (+inf).
        let constant = if k == 9 { f64::INFINITY } else { f64::from(k) };
        Formula::threshold(h, CMPS[c], constant)
    })
}

fn formula(holes: usize) -> impl Strategy<Value = Formula> {
    atom(holes).prop_recursive(3, 12, 4, |inner| {
        prop_oneof![
            inner.clone().prop_map(Formula::not),
            prop::collection::vec(inner.clone(), 1..4).prop_map(Formula::And),
            prop::collection::vec(inner, 1..4).prop_map(Formula::Or),
        ]
    })
}

fn problem() -> impl Strategy<Value = Problem> {
    (1..=3usize).prop_flat_map(|n| {
        let bounds = prop::collection::vec((any::<bool>(), -1..4i32, 4..10i32), n);
        let soft = prop::collection::vec((formula(n), 1..6u64), 0..=30);
        (bounds, soft).prop_map(move |(bounds, soft)| Problem {
            holes: bounds
                .into_iter()
                .enumerate()
                .map(|(i, (bounded, lo, hi))| {
                    if bounded {
                        HoleSpec::bounded(format!("h{i}"), f64::from(lo), f64::from(hi))
                    } else {
                        HoleSpec::unbounded(format!("h{i}"))
                    }
                })
                .collect(),
            soft: soft
                .into_iter()
                .enumerate()
                .map(|(tag, (formula, weight))| Soft {
                    formula,
                    weight,
                    tag,
                })
                .collect(),
            hard: vec![],
        })
    })
}

/// The best objective over one representative value per cell of every hole.
fn brute_force(p: &Problem) -> u64 {
    let mut candidates: Vec<Vec<f64>> = Vec::new();
    for h in &p.holes {
        let mut cs: Vec<f64> = (0..9).map(f64::from).collect();
        cs.extend([h.lo, h.hi].into_iter().filter(|b| b.is_finite()));
        let mut vals: Vec<f64> = cs.clone();
        for c in &cs {
            vals.extend([c - 0.25, c + 0.25]);
        }
        vals.retain(|v| h.lo <= *v && *v <= h.hi);
        candidates.push(vals);
    }
    let mut best = 0;
    let mut point = vec![0.0; p.holes.len()];
    fn rec(p: &Problem, c: &[Vec<f64>], i: usize, point: &mut Vec<f64>, best: &mut u64) {
        if i == c.len() {
            *best = (*best).max(p.evaluate(point).0);
            return;
        }
        for &v in &c[i] {
            point[i] = v;
            rec(p, c, i + 1, point, best);
        }
    }
    rec(p, &candidates, 0, &mut point, &mut best);
    best
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn exact_z3_and_brute_force_agree(p in problem()) {
        let limits = Limits { time: Duration::from_secs(30), memory_mb: 1024 };
        let exact = solve(&p, Backend::Exact, &limits).unwrap();
        let z3 = solve(&p, Backend::Z3, &limits).unwrap();
        prop_assert!(exact.optimal);
        prop_assert!(z3.optimal);
        let best = brute_force(&p);
        prop_assert_eq!(exact.satisfied_weight, best);
        prop_assert_eq!(z3.satisfied_weight, best);
        // z3's own model, before post-processing, is optimal too.
        prop_assert_eq!(z3.stats.z3_objective, Some(best));
        for s in [&exact, &z3] {
            prop_assert_eq!(p.evaluate(&s.values).0, s.satisfied_weight);
            for ((v, iv), h) in s.values.iter().zip(&s.intervals).zip(&p.holes) {
                prop_assert!(iv.contains(*v));
                prop_assert!(h.lo <= *v && *v <= h.hi);
            }
        }
        // Both report the same representation: identical values when the optimum is unique
        // is not guaranteed, but the exact solver is deterministic.
        let again = solve(&p, Backend::Exact, &limits).unwrap();
        prop_assert_eq!(&again.values, &exact.values);
    }
}
