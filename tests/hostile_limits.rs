//! Numeric flags, hole values and program depth a careless or hostile user can give
//! (issue 14, items 4, 5 and 14): a usage error or a coded diagnostic, never a panic, a
//! stack overflow or a silent clamp. Through the real binary.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn learn(extra: &[&str]) -> std::process::Output {
    synapse()
        .current_dir(root())
        .args([
            "learn",
            "examples/clicks/sketch.syn",
            "--demos",
            "examples/clicks/demos.toml",
        ])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn time_limits_out_of_range_are_usage_errors() {
    for bad in ["inf", "1e20", "1e308", "NaN", "-1", "0", "soon"] {
        let out = learn(&["--time-limit", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"), "{bad}");
    }
    assert_eq!(learn(&["--time-limit", "5"]).status.code(), Some(0));
    for bad in ["4294967295", "0", "x"] {
        let out = learn(&["--memory-limit", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", stderr(&out));
    }
    for bad in ["0", "-2", "inf", "NaN"] {
        let out = learn(&["--recency-half-life", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", stderr(&out));
    }
}

#[test]
fn hole_values_on_the_command_line_are_finite_and_named_once() {
    let run = |holes: &str| {
        synapse()
            .current_dir(root())
            .args([
                "run",
                "examples/contingency.syn",
                "--scene",
                "examples/scenes/campus",
            ])
            .args(["--holes", holes])
            .output()
            .unwrap()
    };
    for bad in ["d_person=nan", "d_person=inf", "d_person=1,d_person=2"] {
        let out = run(bad);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", stderr(&out));
    }
    assert!(stderr(&run("d_person=1,d_person=2")).contains("given twice"));
    assert_eq!(run("d_person=1.5").status.code(), Some(0));
}

/// A program whose preference calls a chain of `n` concepts; `reversed` defines the chain
/// from the top down (so checking meets the deepest call first).
fn chain(dir: &Path, n: usize, reversed: bool) -> PathBuf {
    let mut concepts: Vec<String> = (1..n)
        .map(|i| format!("concept c{i}() -> bool = c{}()", i - 1))
        .collect();
    concepts.insert(0, "concept c0() -> bool = distance_to(car) > 1".into());
    if reversed {
        concepts.reverse();
    }
    let text = format!(
        "domain {{\n    objects  barricade, board, bush, car, entrance, person, pole, staircase, tree, wall\n    terrains sidewalk, grass, speedway, tiles, bricks, road\n}}\n\n{}\n\npreference p -> {{a, b}} {{\n    a when c{}()\n    b otherwise\n}}\n",
        concepts.join("\n"),
        n - 1
    );
    let path = dir.join(format!("chain-{n}-{reversed}.syn"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_chain_of_concepts_too_deep_is_one_coded_error_not_a_crash() {
    let tmp = tempfile::tempdir().unwrap();
    for reversed in [false, true] {
        let program = chain(tmp.path(), 15_000, reversed);
        for command in ["check", "run", "learn"] {
            let mut c = synapse();
            c.current_dir(root()).arg(command).arg(&program);
            match command {
                "run" => c.args(["--scene", "examples/scenes/campus"]),
                "learn" => c.args(["--demos", "examples/clicks/demos.toml"]),
                _ => &mut c,
            };
            let out = exits(&mut c, 1);
            let err = stderr(&out);
            assert_eq!(err.matches("error[E0212/").count(), 1, "{command}: {err}");
        }
    }
    // The deepest chain the checker accepts runs, even in an unoptimised build.
    let program = chain(tmp.path(), 256, true);
    exits(
        synapse()
            .current_dir(root())
            .arg("run")
            .arg(&program)
            .args(["--scene", "examples/scenes/campus"]),
        0,
    );
}

#[test]
fn a_chain_of_imports_too_deep_is_a_coded_error() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 20_000;
    for i in 0..n {
        let next = if i + 1 < n {
            format!("import m{}\n", i + 1)
        } else {
            String::new()
        };
        std::fs::write(
            tmp.path().join(format!("m{i}.syn")),
            format!("{next}concept k{i}() -> bool = true\n"),
        )
        .unwrap();
    }
    std::fs::write(
        tmp.path().join("main.syn"),
        "import m0\ndomain { objects car terrains road }\npreference p -> {a, b} {\n    a when k0()\n    b otherwise\n}\n",
    )
    .unwrap();
    let out = exits(
        synapse()
            .current_dir(tmp.path())
            .args(["check", "main.syn"]),
        1,
    );
    let err = stderr(&out);
    assert!(
        err.contains("error[E0213/imports-nested-too-deep]"),
        "{err}"
    );
}

#[test]
fn nan_is_shown_as_nan_and_division_by_zero_is_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let program = tmp.path().join("nan.syn");
    std::fs::write(
        &program,
        "domain {\n    objects  barricade, board, bush, car, entrance, person, pole, staircase, tree, wall\n    terrains sidewalk, grass, speedway, tiles, bricks, road\n}\n\npreference p -> {ok, no} {\n    ok when distance_to(car) * 0 / 0 > 1 m\n    no otherwise\n}\n",
    )
    .unwrap();
    let out = exits(synapse().arg("check").arg(&program), 0);
    assert!(
        stderr(&out).contains("warning[W0504/division-by-zero]"),
        "{}",
        stderr(&out)
    );
    let scene = root().join("examples/scenes/campus");
    let explain = |format: &str| {
        let mut c = synapse();
        c.arg("explain")
            .arg(&program)
            .arg("--scene")
            .arg(&scene)
            .args(["--at", "100,400", "--format", format]);
        exits(&mut c, 0).stdout
    };
    let text = String::from_utf8(explain("text")).unwrap();
    assert!(text.contains("= NaN is not > 1"), "{text}");
    let json: serde_json::Value = serde_json::from_slice(&explain("json")).unwrap();
    let atom = &json["pixel"]["rules"][0]["condition"]["atom"];
    assert_eq!(atom["value"], "NaN", "{json}");
    assert_eq!(atom["value_text"], "NaN", "{json}");
}
