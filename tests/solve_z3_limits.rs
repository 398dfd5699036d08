//! z3 under a memory limit it cannot meet still yields a solution, never an error.
//!
//! In its own test binary: z3's memory limit is process-global, so it would also squeeze
//! the z3 runs of other tests running in parallel threads.

use std::time::Duration;

use synapse::solve::{solve, Backend, Cmp, Formula, HoleSpec, Limits, Problem, Soft};

#[test]
fn a_tiny_memory_limit_still_answers() {
    let mut soft = Vec::new();
    for i in 0..3000u64 {
        let d = ((i * 37) % 1009) as f64 / 7.0;
        let s = ((i * 53) % 997) as f64 / 11.0;
        let f = Formula::And(vec![
            Formula::threshold(0, Cmp::Lt, d),
            Formula::threshold(1, Cmp::Gt, s),
            Formula::threshold(2, Cmp::Lt, (i % 89) as f64),
        ]);
        soft.push(Soft {
            formula: if i % 3 == 0 { f.not() } else { f },
            weight: 1,
            tag: i as usize,
        });
    }
    let p = Problem {
        holes: (0..3)
            .map(|i| HoleSpec::unbounded(format!("h{i}")))
            .collect(),
        soft,
        hard: vec![],
    };
    let limits = Limits {
        time: Duration::from_secs(5),
        memory_mb: 1,
    };
    let s = solve(&p, Backend::Z3, &limits).unwrap();
    println!(
        "z3 asked for 1 MB: satisfied {}/{}, optimal {}, model objective {:?}, {:?}",
        s.satisfied_weight, s.total_weight, s.optimal, s.stats.z3_objective, s.stats.elapsed
    );
    assert_eq!(s.values.len(), 3);
    assert_eq!(p.evaluate(&s.values).0, s.satisfied_weight);
    if s.optimal {
        let exact = solve(&p, Backend::Exact, &limits).unwrap();
        assert_eq!(exact.satisfied_weight, s.satisfied_weight);
    }
}
