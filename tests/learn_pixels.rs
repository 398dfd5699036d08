//! Learning from pixels end to end: the bundled synthetic demonstrations
//! (`examples/pixel_learning/`, scenes from the generator labelled by `truth.syn`) as
//! label masks and as points, through the real binary; and in the library, held-out
//! mIOU against the truth on scenes the learner never saw.

use std::path::Path;

use assert_cmd::Command;
use synapse::demos::load;
use synapse::eval::{evaluate, hole_values};
use synapse::ir::lower;
use synapse::learn::{learn, LearnOptions};
use synapse::load::compile_str;
use synapse::scenegen::{generate, SceneSpec};
use synapse::synthetic::{make_demos, miou, truth_labels, Labelling};

const TRUTH: &[(&str, f64)] = &[
    ("d_person", 2.5),
    ("d_pole", 1.2),
    ("d_car", 4.0),
    ("d_entrance", 3.0),
];

fn learn_cli(demos: &str) -> serde_json::Value {
    let out = Command::cargo_bin("synapse")
        .unwrap()
        .args([
            "learn",
            "examples/pixel_learning/sketch.syn",
            "--format",
            "json",
            "--demos",
            demos,
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn masks_recover_the_truth() {
    let v = learn_cli("examples/pixel_learning/demos/demos.toml");
    // The truth labels every pixel, so every labelled pixel can be satisfied.
    assert_eq!(v["pixels"]["satisfied"], v["pixels"]["total"], "{v}");
    assert_eq!(v["satisfied"], v["total"]);
    // The person threshold is pinned down to a few centimetres by the masks.
    let d = &v["holes"]["d_person"];
    assert!((d["value"].as_f64().unwrap() - 2.5).abs() < 0.05, "{d}");
    for (name, truth) in TRUTH {
        let iv = &v["holes"][name]["interval"];
        let lo = iv[0].as_f64().unwrap_or(f64::NEG_INFINITY);
        let hi = iv[1].as_f64().unwrap_or(f64::INFINITY);
        assert!(
            lo <= *truth && *truth <= hi,
            "{name}: truth {truth} outside the learned interval {iv}"
        );
    }
}

#[test]
fn points_learn_a_consistent_program() {
    let v = learn_cli("examples/pixel_learning/points/demos.toml");
    assert_eq!(v["pixels"]["satisfied"], v["pixels"]["total"], "{v}");
    let d = v["holes"]["d_person"]["value"].as_f64().unwrap();
    assert!((1.5..3.5).contains(&d), "{v}");
}

#[test]
fn held_out_miou_is_high_after_a_few_scenes() {
    let truth = compile_str(
        "truth.syn",
        include_str!("../examples/pixel_learning/truth.syn"),
    );
    let sketch = compile_str(
        "sketch.syn",
        include_str!("../examples/pixel_learning/sketch.syn"),
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = make_demos(
        &truth.checked.program,
        tmp.path(),
        3,
        (192, 108),
        500,
        Labelling::Mask { stride: 3 },
    )
    .unwrap();
    let path = tmp.path().join("demos.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    let demos = load(&path, &["safe".into(), "unsafe".into()]).unwrap();
    struct Dirs;
    impl synapse::learn::SceneProvider for Dirs {
        fn open(
            &self,
            dir: &Path,
        ) -> Result<Box<dyn synapse::eval::FeatureSource + '_>, synapse::diagnostics::Diagnostic>
        {
            Ok(Box::new(
                synapse::scene::Scene::load(dir, None)
                    .map_err(synapse::diagnostics::Diagnostic::from)?,
            ))
        }
    }
    let program = &sketch.checked.program;
    let result = learn(program, 0, &demos, &Dirs, &LearnOptions::default()).unwrap();
    let lowered = lower(program, 0).unwrap();
    let mut values = vec![None; program.holes.len()];
    for h in &result.holes {
        values[h.id] = Some(h.value);
    }
    let (mut predicted, mut truths) = (Vec::new(), Vec::new());
    for seed in 900..903 {
        let scene = generate(&SceneSpec::new(192, 108, seed)).unwrap();
        predicted.push(evaluate(&lowered, &scene, &values).unwrap());
        truths.push(truth_labels(&truth.checked.program, &scene).unwrap());
    }
    let m = miou(&predicted, &truths, 2);
    assert!(m > 0.9, "held-out mIOU {m}");
    // And the truth's own values reach 100%, so the metric can tell.
    let t_lowered = lower(&truth.checked.program, 0).unwrap();
    let t_values = hole_values(&truth.checked.program.holes, &t_lowered, &[]).unwrap();
    let scene = generate(&SceneSpec::new(192, 108, 900)).unwrap();
    let own = evaluate(&t_lowered, &scene, &t_values).unwrap();
    assert_eq!(miou(&[own], &truths[..1], 2), 1.0);
}
