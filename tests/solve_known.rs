//! Known MaxSMT instances with hand-computed optima, solved by both backends.

use std::time::Duration;

use synapse::solve::{
    solve, Atom, Backend, Cmp, Formula, HoleSpec, Limits, Problem, Soft, Solution,
};

fn t(h: usize, cmp: Cmp, c: f64) -> Formula {
    Formula::threshold(h, cmp, c)
}

fn soft(formula: Formula, weight: u64) -> Soft {
    Soft {
        formula,
        weight,
        tag: 0,
    }
}

fn limits() -> Limits {
    Limits {
        time: Duration::from_secs(20),
        memory_mb: 1024,
    }
}

/// Solves with both backends, checks the invariants every solution must keep, and returns
/// (exact, z3).
fn both(p: &Problem) -> (Solution, Solution) {
    let e = solve(p, Backend::Exact, &limits()).unwrap();
    let z = solve(p, Backend::Z3, &limits()).unwrap();
    for s in [&e, &z] {
        assert!(s.optimal, "{:?} did not prove optimality", s.backend);
        let (w, sat) = p.evaluate(&s.values);
        assert_eq!(w, s.satisfied_weight);
        assert_eq!(sat, s.satisfied);
        for ((v, iv), h) in s.values.iter().zip(&s.intervals).zip(&p.holes) {
            assert!(iv.contains(*v), "{v} outside {iv:?}");
            assert!(h.lo <= *v && *v <= h.hi);
        }
    }
    assert_eq!(e.backend, Backend::Exact);
    assert_eq!(z.backend, Backend::Z3);
    assert_eq!(e.satisfied_weight, z.satisfied_weight);
    (e, z)
}

fn holes(n: usize) -> Vec<HoleSpec> {
    (0..n)
        .map(|i| HoleSpec::unbounded(format!("h{i}")))
        .collect()
}

#[test]
fn separable_threshold_takes_the_midpoint() {
    // Safe at distances 4 and 5 (`d > ?`), unsafe at 1 and 2: any value in [2, 4) works.
    let p = Problem {
        holes: holes(1),
        soft: vec![
            soft(t(0, Cmp::Lt, 4.0), 1),
            soft(t(0, Cmp::Lt, 5.0), 1),
            soft(t(0, Cmp::Lt, 1.0).not(), 1),
            soft(t(0, Cmp::Lt, 2.0).not(), 1),
        ],
        hard: vec![],
    };
    let (e, z) = both(&p);
    for s in [e, z] {
        assert_eq!(s.satisfied_weight, 4);
        let iv = s.intervals[0];
        assert_eq!(
            (iv.lo, iv.lo_closed, iv.hi, iv.hi_closed),
            (2.0, true, 4.0, false)
        );
        assert_eq!(s.values[0], 3.0);
    }
}

#[test]
fn contradictory_constraints_keep_the_heavier() {
    let p = Problem {
        holes: holes(1),
        soft: vec![
            soft(t(0, Cmp::Gt, 5.0), 3),
            soft(t(0, Cmp::Lt, 2.0), 2),
            soft(Formula::Const(false), 4),
        ],
        hard: vec![],
    };
    let (e, _) = both(&p);
    assert_eq!(e.satisfied_weight, 3);
    assert_eq!(e.total_weight, 9);
    assert_eq!(e.satisfied, vec![true, false, false]);
    // Open lower end at 5, infinite upper end: 5 + max(1, 5/10).
    assert_eq!(e.values[0], 6.0);
}

#[test]
fn strict_and_non_strict_ends() {
    // Both move inwards by the margin: the interval's end is a data point, closed for
    // x >= 3 and open for x > 3.
    let non_strict = Problem {
        holes: holes(1),
        soft: vec![soft(t(0, Cmp::Ge, 3.0), 1)],
        hard: vec![],
    };
    let (e, _) = both(&non_strict);
    assert_eq!(e.values[0], 4.0);
    assert!(e.intervals[0].lo_closed);
    let strict = Problem {
        holes: holes(1),
        soft: vec![soft(t(0, Cmp::Gt, 3.0), 1)],
        hard: vec![],
    };
    let (e, _) = both(&strict);
    assert_eq!(e.values[0], 4.0);
    assert!(!e.intervals[0].lo_closed);
    // x <= 3 and x >= 3 together: only the point 3.
    let point = Problem {
        holes: holes(1),
        soft: vec![soft(t(0, Cmp::Ge, 3.0), 1), soft(t(0, Cmp::Le, 3.0), 1)],
        hard: vec![],
    };
    let (e, _) = both(&point);
    assert_eq!(e.satisfied_weight, 2);
    assert_eq!(e.values[0], 3.0);
    // x < 3 and x > 3 cannot both hold.
    let gap = Problem {
        holes: holes(1),
        soft: vec![soft(t(0, Cmp::Gt, 3.0), 1), soft(t(0, Cmp::Lt, 3.0), 1)],
        hard: vec![],
    };
    assert_eq!(both(&gap).0.satisfied_weight, 1);
}

#[test]
fn infinite_constants_are_absent_objects() {
    // `distance_to(person) > ?d` where no person is in the scene: always true.
    let p = Problem {
        holes: holes(1),
        soft: vec![
            soft(t(0, Cmp::Lt, f64::INFINITY), 5),
            soft(t(0, Cmp::Lt, f64::INFINITY).not(), 1),
            soft(t(0, Cmp::Lt, 2.0), 1),
        ],
        hard: vec![],
    };
    let (e, _) = both(&p);
    assert_eq!(e.satisfied_weight, 6);
    assert_eq!(e.values[0], 1.0); // open upper end 2, margin 1
}

#[test]
fn bounds_exclude_the_unconstrained_optimum() {
    // Three constraints want x > 10, one wants x < 1; the bounds [0, 5] leave only x < 1.
    let p = Problem {
        holes: vec![HoleSpec::bounded("d", 0.0, 5.0)],
        soft: vec![soft(t(0, Cmp::Gt, 10.0), 3), soft(t(0, Cmp::Lt, 1.0), 1)],
        hard: vec![],
    };
    let (e, z) = both(&p);
    for s in [e, z] {
        assert_eq!(s.satisfied_weight, 1);
        let iv = s.intervals[0];
        assert_eq!(
            (iv.lo, iv.lo_closed, iv.hi, iv.hi_closed),
            (0.0, true, 1.0, false)
        );
        // The lower end 0 is only a bound: the value leaves the demonstration at 1 by the
        // margin, but never more than half way to the bound, so it does not collapse onto
        // it (a threshold sitting on a bound would make its condition vacuous).
        assert_eq!(s.values[0], 0.5);
    }
}

#[test]
fn equality_and_disequality_atoms() {
    let p = Problem {
        holes: holes(2),
        soft: vec![
            soft(t(0, Cmp::Eq, 2.0), 2),
            soft(t(0, Cmp::Ne, 2.0), 1),
            soft(
                Formula::And(vec![t(1, Cmp::Ne, 0.0), t(1, Cmp::Ge, 0.0)]),
                2,
            ),
            soft(t(1, Cmp::Le, 0.0), 1),
        ],
        hard: vec![],
    };
    let (e, _) = both(&p);
    assert_eq!(e.satisfied_weight, 4);
    assert_eq!(e.values[0], 2.0);
    assert!(e.values[1] > 0.0);
}

#[test]
fn decision_list_over_two_holes() {
    // safe when d > ?a and s < ?b; four demonstrations, the third is noise.
    let safe = |d: f64, s: f64| Formula::And(vec![t(0, Cmp::Lt, d), t(1, Cmp::Gt, s)]);
    let p = Problem {
        holes: holes(2),
        soft: vec![
            soft(safe(5.0, 1.0), 1),
            soft(safe(6.0, 2.0), 1),
            soft(safe(0.5, 9.0), 1),
            soft(safe(1.0, 1.5).not(), 1),
            soft(safe(8.0, 7.0).not(), 1),
        ],
        hard: vec![],
    };
    let (e, _) = both(&p);
    assert_eq!(e.satisfied_weight, 4);
    assert!(!e.satisfied[2]);
}

#[test]
fn hard_constraints_are_respected() {
    let p = Problem {
        holes: holes(2),
        soft: vec![soft(t(0, Cmp::Gt, 5.0), 3), soft(t(1, Cmp::Gt, 5.0), 2)],
        hard: vec![Formula::Or(vec![t(0, Cmp::Le, 5.0), t(1, Cmp::Le, 5.0)])],
    };
    let (e, _) = both(&p);
    assert_eq!(e.satisfied_weight, 3);
    assert!(e.hard_satisfied);
    let infeasible = Problem {
        holes: holes(1),
        soft: vec![],
        hard: vec![t(0, Cmp::Gt, 1.0), t(0, Cmp::Lt, 0.0)],
    };
    assert!(solve(&infeasible, Backend::Exact, &limits()).is_err());
    assert!(solve(&infeasible, Backend::Z3, &limits()).is_err());
}

#[test]
fn sums_of_holes_go_to_z3() {
    // h0 + h1 < 4 and both above 1.5: only z3 handles the sum.
    let sum = Formula::Atom(Atom {
        terms: vec![(0, 1.0), (1, 1.0)],
        cmp: Cmp::Lt,
        constant: 4.0,
    });
    let p = Problem {
        holes: holes(2),
        soft: vec![
            soft(sum, 1),
            soft(t(0, Cmp::Gt, 1.5), 1),
            soft(t(1, Cmp::Gt, 1.5), 1),
        ],
        hard: vec![],
    };
    assert!(solve(&p, Backend::Exact, &limits()).is_err());
    let s = solve(&p, Backend::Auto, &limits()).unwrap();
    assert_eq!(s.backend, Backend::Z3);
    assert_eq!(s.satisfied_weight, 3);
    assert_eq!(p.evaluate(&s.values).0, 3);
}

#[test]
fn invalid_bounds_are_an_error_not_a_panic() {
    let p = Problem {
        holes: vec![HoleSpec::bounded("d", 5.0, 1.0)],
        soft: vec![],
        hard: vec![],
    };
    let err = solve(&p, Backend::Auto, &limits()).unwrap_err();
    let d: synapse::diagnostics::Diagnostic = err.into();
    assert!(d.message.contains("bounds"));
}

#[test]
fn a_tiny_time_limit_still_answers() {
    // 400 noisy two-hole constraints; 1 ms is not enough to prove anything with z3.
    let mut soft_cs = Vec::new();
    for i in 0..400u64 {
        let d = ((i * 37) % 101) as f64 / 3.0;
        let s = ((i * 53) % 97) as f64 / 7.0;
        let f = Formula::And(vec![t(0, Cmp::Lt, d), t(1, Cmp::Gt, s)]);
        soft_cs.push(soft(if i % 3 == 0 { f.not() } else { f }, 1 + i % 4));
    }
    let p = Problem {
        holes: holes(2),
        soft: soft_cs,
        hard: vec![],
    };
    let tiny = Limits {
        time: Duration::from_millis(1),
        memory_mb: 512,
    };
    for backend in [Backend::Exact, Backend::Z3] {
        let s = solve(&p, backend, &tiny).unwrap();
        assert_eq!(s.values.len(), 2);
        assert_eq!(p.evaluate(&s.values).0, s.satisfied_weight);
        if s.optimal {
            // Only acceptable when the backend really finished: compare with a full run.
            let full = solve(&p, Backend::Exact, &limits()).unwrap();
            assert_eq!(s.satisfied_weight, full.satisfied_weight);
        }
    }
    let zero = Limits {
        time: Duration::ZERO,
        memory_mb: 512,
    };
    let s = solve(&p, Backend::Exact, &zero).unwrap();
    assert!(!s.optimal);
}

#[test]
fn a_value_held_at_a_bound_says_what_lies_past_it() {
    // As above: the bounds [0, 5] keep x below 1, where one constraint holds; past the upper
    // bound, x > 10 would satisfy the other three.
    let p = Problem {
        holes: vec![HoleSpec::bounded("d", 0.0, 5.0)],
        soft: vec![soft(t(0, Cmp::Gt, 10.0), 3), soft(t(0, Cmp::Lt, 1.0), 1)],
        hard: vec![],
    };
    let s = solve(&p, Backend::Exact, &Limits::default()).unwrap();
    let (better, gain) =
        synapse::solve::gain_past_bounds(&p, &s.values, 0, (5.0, f64::INFINITY)).unwrap();
    assert!(better > 10.0, "{better}");
    assert_eq!(gain, 2);
    // Nothing below the lower bound 0 helps.
    assert_eq!(
        synapse::solve::gain_past_bounds(&p, &s.values, 0, (f64::NEG_INFINITY, 0.0)),
        None
    );
}
