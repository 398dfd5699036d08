//! CLI tests of `synapse run` and `synapse explain`, on scenes made by the project's
//! generator and on the paper's real demonstrations (skipped when absent).

use std::path::{Path, PathBuf};

use synapse::scenegen::{generate_to_dir, SceneSpec};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn small_scene(dir: &Path) -> PathBuf {
    let scene = dir.join("scene");
    generate_to_dir(&SceneSpec::new(160, 90, 3), &scene).unwrap();
    scene
}

#[test]
fn run_writes_labels_and_overlay_and_reports_json() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small_scene(tmp.path());
    let labels = tmp.path().join("labels.png");
    let overlay = tmp.path().join("overlay.png");
    let out = synapse()
        .args([
            "run",
            "examples/contingency.syn",
            "--format",
            "json",
            "--scene",
        ])
        .arg(&scene)
        .arg("-o")
        .arg(&labels)
        .arg("--overlay")
        .arg(&overlay)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let safe = v["share"]["safe"].as_f64().unwrap();
    let unsafe_ = v["share"]["unsafe"].as_f64().unwrap();
    assert!((safe + unsafe_ - 1.0).abs() < 1e-9, "{v}");
    assert!(v["seconds"]["evaluate"].as_f64().is_some());
    let l = image::open(&labels).unwrap().to_luma8();
    assert_eq!(l.dimensions(), (160, 90));
    // Every pixel is labelled (the program has `otherwise`): values 1 or 2.
    assert!(l.pixels().all(|p| p.0[0] == 1 || p.0[0] == 2));
    let o = image::open(&overlay).unwrap();
    assert_eq!((o.width(), o.height()), (160, 90));
}

#[test]
fn run_names_unfilled_holes_and_accepts_them_on_the_command_line() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small_scene(tmp.path());
    let out = exits(
        synapse()
            .args(["run", "examples/dropoff_sketch.syn", "--scene"])
            .arg(&scene),
        1,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("E0801") && err.contains("?d_person") && err.contains("--holes"),
        "{err}"
    );
    let out = synapse()
        .args(["run", "examples/dropoff_sketch.syn", "--scene"])
        .arg(&scene)
        .args([
            "--holes",
            "d_tiles_entrance=0,d_entrance=0,d_person=2,d_bush=0.2,d_staircase=0,d_car=3",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn run_rejects_broken_scenes_with_a_diagnostic() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small_scene(tmp.path());
    std::fs::write(scene.join("terrain.png"), b"not a png").unwrap();
    let out = exits(
        synapse()
            .args(["run", "examples/contingency.syn", "--scene"])
            .arg(&scene),
        1,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("terrain.png"), "{err}");
    let out = synapse()
        .args([
            "run",
            "examples/contingency.syn",
            "--scene",
            "no/such/scene",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn explain_a_pixel_in_prose_and_json() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small_scene(tmp.path());
    let out = synapse()
        .args([
            "explain",
            "examples/contingency.syn",
            "--at",
            "80,80",
            "--scene",
        ])
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let prose = String::from_utf8_lossy(&out.stdout);
    assert!(prose.starts_with("(80, 80) is "), "{prose}");
    assert!(prose.contains("rule 1 (safe)"), "{prose}");
    let out = synapse()
        .args([
            "explain",
            "examples/contingency.syn",
            "--at",
            "80,80",
            "--format",
            "json",
            "--scene",
        ])
        .arg(&scene)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let pixel = &v["pixel"];
    assert!(pixel["label"].is_string());
    let rules = pixel["rules"].as_array().unwrap();
    assert_eq!(rules[0]["rule"], 1);
    // The atoms name the features and the holes their thresholds came from.
    let text = pixel.to_string();
    assert!(text.contains("\"feature\":\"terrain\""), "{text}");
    let out = synapse()
        .args([
            "explain",
            "examples/contingency.syn",
            "--at",
            "999,1",
            "--scene",
        ])
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn explain_maps_are_written() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small_scene(tmp.path());
    let map = tmp.path().join("why.png");
    exits(
        synapse()
            .args(["explain", "examples/contingency.syn", "--scene"])
            .arg(&scene)
            .arg("--map")
            .arg(&map),
        0,
    );
    for p in [map.clone(), tmp.path().join("why.margin.png")] {
        let img = image::open(&p).unwrap();
        assert_eq!((img.width(), img.height()), (160, 90), "{}", p.display());
    }
}

fn real_demos(tmp: &Path) -> Option<PathBuf> {
    let ssr = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/synapse-contingency/ssr");
    if !ssr.is_dir() {
        eprintln!("skipping: the paper's data is not at {}", ssr.display());
        return None;
    }
    let demos = tmp.join("demos.toml");
    exits(
        synapse().arg("import-ssr").arg(&ssr).arg("-o").arg(&demos),
        0,
    );
    Some(demos)
}

#[test]
fn explain_demos_names_the_misses_of_the_papers_program() {
    let tmp = tempfile::tempdir().unwrap();
    let Some(demos) = real_demos(tmp.path()) else {
        return;
    };
    let out = exits(
        synapse()
            .args(["explain", "examples/contingency.syn", "--demos"])
            .arg(&demos),
        0,
    );
    let prose = String::from_utf8_lossy(&out.stdout);
    assert!(
        prose.starts_with("`is_safe` gets 24 of 29 demonstrations right."),
        "{prose}"
    );
    for id in ["007", "012", "018", "021", "026"] {
        assert!(
            prose.contains(&format!("demonstration {id} is labelled")),
            "{id} missing in:\n{prose}"
        );
    }
    // 021 is wrong because the wall is exactly at the learned threshold: the explanation
    // says so with the feature, the hole and its value.
    assert!(
        prose.contains("distance_to(wall) = 0.40165 m is > ?d_wall = 0.40165 m"),
        "{prose}"
    );
    assert!(prose.contains("minimal conflicting sets"), "{prose}");
    let out = synapse()
        .args([
            "explain",
            "examples/contingency.syn",
            "--format",
            "json",
            "--demos",
        ])
        .arg(&demos)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["demos"]["correct"], 24);
    let missed: Vec<&str> = v["demos"]["missed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect();
    assert_eq!(missed, vec!["007", "012", "018", "021", "026"]);
    let m007 = &v["demos"]["missed"][0];
    assert_eq!(m007["predicted"], "unsafe");
    assert!(!m007["conflict"].as_array().unwrap().is_empty());
}

#[test]
fn learn_then_eval_on_the_real_demonstrations() {
    let tmp = tempfile::tempdir().unwrap();
    let Some(demos) = real_demos(tmp.path()) else {
        return;
    };
    let learned = tmp.path().join("learned.syn");
    let out = synapse()
        .args([
            "learn",
            "examples/contingency_sketch.syn",
            "--format",
            "json",
            "--demos",
        ])
        .arg(&demos)
        .arg("-o")
        .arg(&learned)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["satisfied"], 28);
    assert_eq!(v["total"], 29);
    let d = &v["holes"]["d_person"];
    let (lo, hi) = (
        d["interval"][0].as_f64().unwrap(),
        d["interval"][1].as_f64().unwrap(),
    );
    let value = d["value"].as_f64().unwrap();
    assert!(lo < value && value < hi, "{d}");
    // The learned program checks, keeps its holes, and evaluates to the same count.
    let out = synapse().arg("check").arg(&learned).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = std::fs::read_to_string(&learned).unwrap();
    assert!(
        text.contains("is_far_away_from(person, ?d_person)") && text.contains("learned from"),
        "{text}"
    );
    let out = synapse()
        .args(["eval", "--format", "json"])
        .arg(&learned)
        .arg("--demos")
        .arg(&demos)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["correct"], 28, "{v}");
    // Learning again from the learned program changes nothing.
    let again = tmp.path().join("again.syn");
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

#[test]
fn contradictory_demonstrations_still_give_a_program_and_name_the_misses() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = tmp.path().join("d.toml");
    std::fs::write(
        &demos,
        "[[demo]]\nid = \"a\"\nlabel = \"safe\"\nfeatures = { terrain = \"sidewalk\", \"distance_to(car)\" = 5.0 }\n\
         [[demo]]\nid = \"b\"\nlabel = \"unsafe\"\nfeatures = { terrain = \"sidewalk\", \"distance_to(car)\" = 5.0 }\n\
         [[demo]]\nid = \"c\"\nlabel = \"unsafe\"\nfeatures = { terrain = \"sidewalk\", \"distance_to(car)\" = 1.0 }\n",
    )
    .unwrap();
    let prog = tmp.path().join("p.syn");
    std::fs::write(
        &prog,
        "domain { objects car terrains sidewalk }\npreference p -> {safe, unsafe} {\n    safe when is_on(sidewalk) and is_far_away_from(car, ?d)\n    unsafe otherwise\n}\n",
    )
    .unwrap();
    let out = exits(
        synapse()
            .arg("learn")
            .arg(&prog)
            .arg("--demos")
            .arg(&demos)
            .arg("--write"),
        0,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("W0702") && (err.contains(": a") || err.contains(": b")),
        "{err}"
    );
    let text = std::fs::read_to_string(&prog).unwrap();
    assert!(text.contains("?d = "), "{text}");
}
