//! Learning from clicks through the real binary: `query`, the values sentences state, and
//! what `learn`, `explain --demos` and `eval` report about the demonstrations (values held
//! at a bound, conflicting pairs, masks of the wrong size, unconstrained holes).

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// A demonstrations file in `dir` whose demonstrations label pixels of the bundled scene.
fn clicks_file(dir: &Path, body: &str) -> PathBuf {
    let campus = root().join("examples/scenes/campus");
    let path = dir.join("demos.toml");
    std::fs::write(
        &path,
        body.replace("{CAMPUS}", &campus.display().to_string()),
    )
    .unwrap();
    path
}

fn codes(v: &serde_json::Value) -> Vec<String> {
    v["warnings"]
        .as_array()
        .map(|ws| {
            ws.iter()
                .map(|w| w["code"].as_str().unwrap_or_default().to_string())
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn query_proposes_open_pixels_spread_over_the_scene() {
    let out = exits(
        synapse().current_dir(root()).args([
            "query",
            "examples/clicks/sketch.syn",
            "--demos",
            "examples/clicks/demos.toml",
            "-n",
            "4",
            "--format",
            "json",
        ]),
        0,
    );
    let v = json(&out);
    let queries = v["queries"].as_array().unwrap();
    assert_eq!(queries.len(), 4, "{v}");
    let labelled = [(480, 480), (200, 420), (600, 355)];
    let mut seen: Vec<(f64, f64)> = Vec::new();
    for q in queries {
        let (x, y) = (q["x"].as_u64().unwrap(), q["y"].as_u64().unwrap());
        assert!(x < 960 && y < 540, "{q}");
        assert!(
            !labelled.contains(&(x, y)),
            "asks about a labelled pixel: {q}"
        );
        assert!(
            ["safe", "unsafe"].contains(&q["guess"].as_str().unwrap()),
            "{q}"
        );
        let holes = q["holes"].as_array().unwrap();
        assert!(!holes.is_empty(), "{q}");
        // Each proposal's hole is still open: its pixel must lie where the hole's interval
        // leaves the label undecided, so the interval is not a single point.
        for h in holes {
            let name = h.as_str().unwrap().trim_start_matches('?');
            let iv = &v["holes"][name]["interval"];
            assert_ne!(iv[0], iv[1], "{name}: {iv}");
        }
        // Spread: at least 5% of the diagonal from every earlier proposal.
        let p = (x as f64, y as f64);
        for s in &seen {
            let d = ((p.0 - s.0).powi(2) + (p.1 - s.1).powi(2)).sqrt();
            assert!(d >= 0.05 * (960f64.hypot(540.0)) - 1.0, "{p:?} near {s:?}");
        }
        seen.push(p);
    }
    // The text form says the same in prose.
    let out = exits(
        synapse().current_dir(root()).args([
            "query",
            "examples/clicks/sketch.syn",
            "--demos",
            "examples/clicks/demos.toml",
            "-n",
            "2",
        ]),
        0,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("2 pixels to label next"), "{text}");
    assert!(
        text.contains("guess:") && text.contains("pins down ?d_"),
        "{text}"
    );
}

#[test]
fn query_refuses_a_missing_scene() {
    let out = exits(
        synapse().current_dir(root()).args([
            "query",
            "examples/clicks/sketch.syn",
            "--demos",
            "examples/clicks/demos.toml",
            "--scene",
            "no/such/scene",
        ]),
        2,
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/scene"));
}

#[test]
fn a_stated_distance_becomes_the_value_when_the_clicks_allow_it() {
    // "a person is less than 3 metres away" in examples/clicks/demos.toml.
    let out = exits(
        synapse().current_dir(root()).args([
            "learn",
            "examples/clicks/sketch.syn",
            "--demos",
            "examples/clicks/demos.toml",
            "--format",
            "json",
        ]),
        0,
    );
    let v = json(&out);
    assert_eq!(v["holes"]["d_person"]["value"], 3.0, "{v}");
    let stated = v["stated"].as_array().unwrap();
    assert!(
        stated
            .iter()
            .any(|s| s["hole"] == "d_person" && s["used"] == true && s["demo"] == "by-the-person"),
        "{v}"
    );
    // A stated value the clicks contradict is reported, not used: the safe click is
    // 5.34 m from a person, so 10 m cannot be the threshold.
    let tmp = tempfile::tempdir().unwrap();
    let demos = clicks_file(
        tmp.path(),
        r#"
[[demo]]
id = "near-sidewalk"
label = "safe"
scene = "{CAMPUS}"
points = [[480, 480]]

[[demo]]
id = "too-near"
label = "unsafe"
sentence = "Unsafe: I want 10 metres from any person."
scene = "{CAMPUS}"
points = [[600, 355]]
"#,
    );
    let out = exits(
        synapse()
            .current_dir(root())
            .args(["learn", "examples/clicks/sketch.syn", "--format", "json"])
            .arg("--demos")
            .arg(&demos),
        0,
    );
    let v = json(&out);
    assert!(codes(&v).contains(&"W0709".to_string()), "{v}");
    let value = v["holes"]["d_person"]["value"].as_f64().unwrap();
    assert!(value < 5.34, "{value}");
}

#[test]
fn a_value_held_at_a_declared_bound_is_reported_with_what_lies_past_it() {
    let tmp = tempfile::tempdir().unwrap();
    let sketch = std::fs::read_to_string(root().join("examples/pixel_learning/sketch.syn"))
        .unwrap()
        .replace(
            "is_far_away_from(person, ?d_person)",
            "is_far_away_from(person, ?d_person in 0..1)",
        );
    let program = tmp.path().join("bounded.syn");
    std::fs::write(&program, sketch).unwrap();
    let demos = root().join("examples/pixel_learning/demos/demos.toml");
    let out = exits(
        synapse()
            .args(["learn", "--format", "json"])
            .arg(&program)
            .arg("--demos")
            .arg(&demos),
        0,
    );
    let v = json(&out);
    let warning = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "W0705")
        .unwrap_or_else(|| panic!("no W0705 in {v}"));
    let message = warning["message"].as_str().unwrap();
    assert!(
        message.contains("?d_person") && message.contains("upper bound 1"),
        "{message}"
    );
    assert_eq!(v["holes"]["d_person"]["interval"][1], 1.0);
    // In text the warnings go to stderr, the program to stdout.
    let out = exits(
        synapse()
            .arg("learn")
            .arg(&program)
            .arg("--demos")
            .arg(&demos),
        0,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning[W0705/value-at-bound]"), "{err}");
    assert!(!String::from_utf8_lossy(&out.stdout).contains("W0705"));
}

#[test]
fn the_same_pixel_labelled_both_ways_names_the_pair() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = clicks_file(
        tmp.path(),
        r#"
[[demo]]
id = "here-safe"
label = "safe"
scene = "{CAMPUS}"
points = [[480, 480]]

[[demo]]
id = "grass"
label = "unsafe"
scene = "{CAMPUS}"
points = [[200, 420]]

[[demo]]
id = "here-unsafe"
label = "unsafe"
scene = "{CAMPUS}"
points = [[480, 480]]
"#,
    );
    let out = exits(
        synapse()
            .current_dir(root())
            .args(["learn", "examples/clicks/sketch.syn", "--format", "json"])
            .arg("--demos")
            .arg(&demos)
            .arg("-o")
            .arg(tmp.path().join("learned.syn")),
        0,
    );
    let v = json(&out);
    let conflict = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "W0706")
        .unwrap_or_else(|| panic!("no W0706 in {v}"));
    let message = conflict["message"].as_str().unwrap();
    assert!(
        message.contains("here-safe")
            && message.contains("here-unsafe")
            && message.contains("(480, 480)"),
        "{message}"
    );
    // explain --demos names the same pair.
    let out = exits(
        synapse()
            .arg("explain")
            .arg(tmp.path().join("learned.syn"))
            .arg("--demos")
            .arg(&demos),
        0,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("here-safe and here-unsafe label pixel (480, 480)"),
        "{text}"
    );
}

#[test]
fn a_mask_of_another_size_than_its_scene_is_an_error_naming_both() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = root().join("examples/pixel_learning/demos/scene-100");
    for (w, h) in [(100u32, 60u32), (300, 200)] {
        let mask = tmp.path().join(format!("mask-{w}.png"));
        image::GrayImage::from_pixel(w, h, image::Luma([1]))
            .save(&mask)
            .unwrap();
        let demos = tmp.path().join(format!("demos-{w}.toml"));
        std::fs::write(
            &demos,
            format!(
                "[[demo]]\nid = \"m\"\nscene = \"{}\"\nmask = \"{}\"\n",
                scene.display(),
                mask.display()
            ),
        )
        .unwrap();
        let out = exits(
            synapse()
                .current_dir(root())
                .args(["learn", "examples/pixel_learning/sketch.syn"])
                .arg("--demos")
                .arg(&demos),
            1,
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("E0707"), "{err}");
        assert!(
            err.contains(&format!("{w}×{h}")) && err.contains("240×135"),
            "{err}"
        );
    }
}

#[test]
fn a_hole_no_demonstration_constrains_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    // Both clicks are off the sidewalk: nothing says anything about the distances.
    let demos = clicks_file(
        tmp.path(),
        r#"
[[demo]]
id = "grass"
label = "unsafe"
scene = "{CAMPUS}"
points = [[200, 420]]
"#,
    );
    let out = exits(
        synapse()
            .current_dir(root())
            .args(["learn", "examples/clicks/sketch.syn", "--format", "json"])
            .arg("--demos")
            .arg(&demos),
        0,
    );
    let v = json(&out);
    let w = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "W0708")
        .unwrap_or_else(|| panic!("no W0708 in {v}"));
    assert!(w["message"].as_str().unwrap().contains("?d_car"), "{w}");
}

#[test]
fn eval_reports_pixel_accuracy_and_what_each_miss_got() {
    let tmp = tempfile::tempdir().unwrap();
    let learned = tmp.path().join("learned.syn");
    exits(
        synapse()
            .current_dir(root())
            .args([
                "learn",
                "examples/pixel_learning/sketch.syn",
                "--demos",
                "examples/pixel_learning/points/demos.toml",
            ])
            .arg("-o")
            .arg(&learned),
        0,
    );
    let out = exits(
        synapse()
            .current_dir(root())
            .arg("eval")
            .arg(&learned)
            .args([
                "--demos",
                "examples/pixel_learning/demos/demos.toml",
                "--format",
                "json",
            ]),
        0,
    );
    let v = json(&out);
    let (right, total) = (
        v["locations"]["correct"].as_u64().unwrap(),
        v["locations"]["total"].as_u64().unwrap(),
    );
    assert_eq!(total, 3 * 2040);
    let accuracy = v["accuracy"].as_f64().unwrap();
    assert!(
        (accuracy - right as f64 / total as f64).abs() < 1e-12,
        "{v}"
    );
    assert!(accuracy > 0.9, "{v}");
    for w in v["wrong"].as_array().unwrap() {
        let wrong = w["wrong"].as_u64().unwrap();
        let counted: u64 = w["mistakes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                assert_ne!(m["expected"], m["got"], "{m}");
                m["count"].as_u64().unwrap()
            })
            .sum();
        assert_eq!(counted, wrong, "{w}");
    }
    let out = exits(
        synapse()
            .current_dir(root())
            .arg("eval")
            .arg(&learned)
            .args(["--demos", "examples/pixel_learning/demos/demos.toml"]),
        0,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("accuracy "), "{text}");
    if v["wrong"].as_array().is_some_and(|w| !w.is_empty()) {
        assert!(
            text.contains("expected ") && text.contains(", got "),
            "{text}"
        );
    }
}

#[test]
fn the_learned_block_keeps_open_ends_and_names_the_demos_relative_to_the_program() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("programs");
    std::fs::create_dir_all(&out_dir).unwrap();
    let data = tmp.path().join("data");
    std::fs::create_dir_all(&data).unwrap();
    let demos = clicks_file(
        &data,
        &std::fs::read_to_string(root().join("examples/clicks/demos.toml"))
            .unwrap()
            .replace("../scenes/campus", "{CAMPUS}"),
    );
    let learned = out_dir.join("learned.syn");
    exits(
        synapse()
            .current_dir(root())
            .args(["learn", "examples/clicks/sketch.syn"])
            .arg("--demos")
            .arg(&demos)
            .arg("-o")
            .arg(&learned),
        0,
    );
    let text = std::fs::read_to_string(&learned).unwrap();
    assert!(
        text.contains("learned from \"../data/demos.toml\""),
        "{text}"
    );
    // [0 .. 5.34): closed at the bound, open at the safe click's distance.
    assert!(text.contains("optimal [0 .. 5.336697)"), "{text}");
    // It checks, formats to itself, and learning again changes nothing.
    exits(synapse().arg("check").arg(&learned), 0);
    exits(synapse().args(["fmt", "--check"]).arg(&learned), 0);
    let again = out_dir.join("again.syn");
    exits(
        synapse()
            .arg("learn")
            .arg(&learned)
            .arg("--demos")
            .arg(&demos)
            .arg("-o")
            .arg(&again),
        0,
    );
    assert_eq!(std::fs::read_to_string(&again).unwrap(), text);
}
