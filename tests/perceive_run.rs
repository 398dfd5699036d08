//! `perceive` then evaluating a program: the perceived scene feeds the evaluator exactly
//! as `run`/`eval` use it (loaded against the program's domain).

mod perceive_support;

use std::path::Path;

use synapse::eval::evaluate;
use synapse::ir::lower;
use synapse::load::compile_str;
use synapse::perceive::{CameraConfig, Perceiver, PerceptionConfig};
use synapse::scene::{ClassSet, FeatureKey, Scene};

use perceive_support::*;

const PROGRAM: &str = r#"
domain {
    objects  person, car, wall
    terrains road, grass
}
preference stop -> {good, bad} {
    good when is_on(road) and is_far_away_from(person, 0.2 m)
    bad  otherwise
}
"#;

#[test]
fn perceived_scene_runs_a_program() {
    let Some(lib) = ort_library() else { return };
    let body = format!(
        r#"
[camera]
height = 1.2
pitch_deg = 20
hfov_deg = 70

[[model]]
kind = "segmentation"
file = "{seg}"
input = {{ width = 48, height = 32 }}
terrains = {{ 0 = "road", 1 = "grass" }}
objects = {{ 2 = "wall" }}

[[model]]
kind = "detection"
file = "{det}"
input = {{ width = 64, height = 64 }}
[model.classes.person]
id = 0
score_threshold = 0.2
[model.classes.car]
id = 1
"#,
        seg = model("seg.onnx"),
        det = model("det.onnx")
    );
    let dir = tempfile::TempDir::new().unwrap();
    let config =
        PerceptionConfig::parse(&config_text(&lib, &body), Path::new("perception.toml")).unwrap();
    let perception = Perceiver::new(config)
        .unwrap()
        .perceive(test_image(), &CameraConfig::default())
        .unwrap();
    let scene_dir = dir.path().join("scene");
    perception.into_scene().unwrap().write(&scene_dir).unwrap();

    let compiled = compile_str("stop.syn", PROGRAM);
    assert!(!compiled.has_errors(), "{:?}", compiled.diagnostics);
    let program = &compiled.checked.program;
    let domain = ClassSet::new(
        program.domain.objects.iter().cloned(),
        program.domain.terrains.iter().cloned(),
    );
    let scene = Scene::load(&scene_dir, Some(&domain)).unwrap();
    let lowered = lower(program, 0).unwrap();
    let map = evaluate(&lowered, &scene, &[]).unwrap();
    let label = |x: usize, y: usize| map.labels[map.pixels[y * map.width + x] as usize].as_str();

    // Road to the left of the person box, far enough from it on the ground.
    let d = scene
        .feature(&FeatureKey::DistanceTo("person".into()))
        .unwrap();
    assert!(d[[40, 10]] > 0.2, "{}", d[[40, 10]]);
    assert_eq!(label(10, 40), "good");
    assert_eq!(label(30, 50), "bad", "inside the person's box");
    assert_eq!(label(60, 50), "bad", "grass");
    assert_eq!(label(10, 10), "bad", "the sky is the wall, no terrain");
}
