//! `learn --time-limit` bounds the whole command and says what it cut (issue 14, item 9),
//! through the binary: a limit that runs out before the search is a coded error, a search
//! it cuts writes `within` instead of `optimal`, and a program of hundreds of rules stays
//! within the limit (its residuals are linear in the rules, not quadratic).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A preference of `rules` rules over two holes each, beside the pixel-learning demos.
fn many_rules(dir: &Path, rules: usize) -> PathBuf {
    let objects = [
        "barricade",
        "board",
        "bush",
        "car",
        "person",
        "pole",
        "tree",
        "wall",
    ];
    let body: String = (0..rules)
        .map(|i| {
            format!(
                "    {} when is_far_away_from({}, ?a{i}) and not is_inclined(?b{i})\n",
                if i % 2 == 0 { "safe" } else { "unsafe" },
                objects[i % objects.len()]
            )
        })
        .collect();
    let text = format!(
        "domain {{\n    objects  barricade, board, bush, car, entrance, person, pole, staircase, tree, wall\n    \
         terrains sidewalk, grass, speedway, tiles, bricks, road\n}}\n\n\
         preference p -> {{safe, unsafe}} {{\n{body}    unsafe otherwise\n}}\n"
    );
    let path = dir.join(format!("rules{rules}.syn"));
    std::fs::write(&path, text).unwrap();
    path
}

fn demos() -> PathBuf {
    root().join("examples/pixel_learning/demos/demos.toml")
}

#[test]
fn a_limit_that_runs_out_before_the_search_is_a_coded_error() {
    let tmp = tempfile::tempdir().unwrap();
    let program = many_rules(tmp.path(), 40);
    let out = synapse()
        .arg("learn")
        .arg(&program)
        .arg("--demos")
        .arg(demos())
        .args(["--time-limit", "0.000001", "--write"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("error[E0711/time-limit-before-search]")
            && stderr.contains("nothing was learned"),
        "{stderr}"
    );
    // Nothing was written.
    assert!(!std::fs::read_to_string(&program)
        .unwrap()
        .contains("learned"));
}

#[test]
fn hundreds_of_rules_stay_within_the_limit() {
    // Before: 500 rules made residuals quadratic in the rules; `--time-limit 0.1` ran
    // for minutes and took 17 GB before the operating system killed it.
    let tmp = tempfile::tempdir().unwrap();
    let program = many_rules(tmp.path(), 500);
    learn_within(&program, 3.0);
}

#[test]
fn a_search_the_limit_cuts_is_written_within_not_optimal() {
    let tmp = tempfile::tempdir().unwrap();
    let limit = 3.0;
    // 30 rules, 60 holes over the three masks: the residuals take a fraction of the limit,
    // the search far more than it.
    let took = learn_within(&many_rules(tmp.path(), 30), limit);
    assert!(took.is_some(), "30 rules reach the search within {limit} s");
}

/// Learns `program` with a time limit of `limit` seconds and checks what it promises:
/// the command ends within 10% + 1 s of the limit (with a margin for a loaded machine),
/// and a result the limit cut is not called optimal. `None` when the limit ran out
/// before the search (E0711).
fn learn_within(program: &Path, limit: f64) -> Option<Duration> {
    let started = Instant::now();
    let out = synapse()
        .arg("learn")
        .arg(program)
        .arg("--demos")
        .arg(demos())
        .args(["--time-limit", &limit.to_string()])
        .timeout(Duration::from_secs(600))
        .output()
        .unwrap();
    let took = started.elapsed();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    // The bound the command promises is 10% + 1 s; the margin on top is for a loaded
    // machine, far below what an unbounded run takes.
    assert!(
        took < Duration::from_secs_f64(limit * 1.1 + 1.0 + 20.0),
        "{took:?} for a {limit} s limit: {stderr}"
    );
    match out.status.code() {
        // Learned, but the limit cut the search or the widening of the intervals.
        Some(0) => {
            assert!(
                stderr.contains("warning[W0703/solver-time-limit]"),
                "{stderr}"
            );
            assert!(stdout.contains(" within "), "{stdout}");
            // No learned value (in the report or the learned block) is called optimal.
            let entries = stdout.lines().filter(|l| l.trim_start().starts_with('?'));
            for entry in entries {
                assert!(!entry.contains(" optimal "), "{entry}");
            }
            assert!(stdout.contains("not proven optimal"), "{stdout}");
            Some(took)
        }
        // Or the limit ran out while the constraints were built.
        Some(1) => {
            assert!(stderr.contains("E0711"), "{stderr}");
            None
        }
        other => panic!("exit {other:?}: {stderr}"),
    }
}

#[test]
fn within_intervals_parse_format_and_show() {
    let tmp = tempfile::tempdir().unwrap();
    let program = tmp.path().join("cut.syn");
    std::fs::write(
        &program,
        "domain {\n    objects  car\n    terrains road\n}\n\npreference p -> {ok, no} {\n    ok when distance_to(car) > ?d\n    no otherwise\n}\n\n\
         /// Learned by `synapse learn` from 3 demonstrations (3 satisfied). The time limit cut the search.\n\
         learned from \"demos.toml\" {\n    ?d = 2.5 m within (2 .. 3]\n}\n",
    )
    .unwrap();
    exits(synapse().arg("check").arg(&program), 0);
    // `fmt` keeps `within` (exit 0: canonical as written).
    exits(synapse().args(["fmt", "--check"]).arg(&program), 0);
}
