//! CLI tests of `synapse sketch` (JSON shape, `--write`, the concept-library dialogue,
//! `--define`, `--concept-demos`) and of `synapse learn --from-sentences`. They run the
//! real binary in a temporary directory, with no LLM configured.

use assert_cmd::Command;
use std::path::Path;

const DOMAIN: &str = "domain {\n    objects  tree, person, car\n    terrains sidewalk, grass\n}\n";

const SKETCH: &str = "domain {\n    objects  tree, person, car\n    terrains sidewalk, grass\n}\n\n// The rule people care about.\npreference is_safe -> {safe, unsafe} {\n    safe   when is_on(sidewalk) and is_far_away_from(person, ?d_person)\n    unsafe otherwise\n}\n";

fn synapse(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("synapse").expect("the synapse binary is built");
    c.current_dir(dir)
        .env_remove("SYNAPSE_LLM_URL")
        .env_remove("SYNAPSE_LLM_MODEL")
        .env_remove("SYNAPSE_LIB");
    c
}

/// A fresh directory holding `p.syn` (the sketch), and `synapse sketch p.syn EXTRA --says
/// SENTENCE` run in it.
fn sketch_says(extra: &[&str], sentence: &str) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.syn"), SKETCH).unwrap();
    let out = synapse(dir.path())
        .args(["sketch", "p.syn"])
        .args(extra)
        .arg("--says")
        .arg(sentence)
        .output()
        .unwrap();
    (dir, out)
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn json_has_the_parse_and_the_program() {
    let (dir, out) = sketch_says(
        &["--format", "json"],
        "Not safe as it is too close to the car, even though on a sidewalk.",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["label"], "unsafe");
    assert_eq!(
        v["cnf"],
        serde_json::json!([["is_on(sidewalk)"], ["is_close_to(car, ?)"]])
    );
    assert_eq!(v["unknown"], serde_json::json!([]));
    assert_eq!(v["unknown_predicates"], serde_json::json!([]));
    let program = v["program"].as_str().unwrap();
    assert!(
        program.contains("and is_far_away_from(car, ?d_car)"),
        "{program}"
    );
    assert!(
        program.contains("// The rule people care about."),
        "{program}"
    );
    // Without --write the file is untouched.
    assert_eq!(
        std::fs::read_to_string(dir.path().join("p.syn")).unwrap(),
        SKETCH
    );
}

#[test]
fn write_updates_the_file_and_the_result_checks() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.syn"), DOMAIN).unwrap();
    let out = synapse(dir.path())
        .args([
            "sketch",
            "p.syn",
            "--labels",
            "safe,unsafe",
            "--write",
            "--says",
        ])
        .arg("It is safe since it is on a sidewalk, and is far from any person.")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).is_empty());
    let text = std::fs::read_to_string(dir.path().join("p.syn")).unwrap();
    assert!(
        text.contains("preference is_safe -> {safe, unsafe}"),
        "{text}"
    );
    assert!(
        text.contains("safe   when is_on(sidewalk) and is_far_away_from(person, ?d_person)"),
        "{text}"
    );
    assert!(text.contains("unsafe otherwise"), "{text}");
    synapse(dir.path())
        .args(["check", "p.syn"])
        .assert()
        .success();
    // A second sentence for another place adds a rule.
    synapse(dir.path())
        .args(["sketch", "p.syn", "--write", "--says"])
        .arg("Safe because it is on grass and far from the car.")
        .assert()
        .success();
    let text = std::fs::read_to_string(dir.path().join("p.syn")).unwrap();
    assert!(
        text.contains("safe   when is_on(grass) and is_far_away_from(car, ?d_car)"),
        "{text}"
    );
}

#[test]
fn an_unknown_predicate_starts_the_library_dialogue() {
    let (dir, out) = sketch_says(
        &[],
        "It is unsafe since it is in the shade, even though on a sidewalk.",
    );
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("\"in the shade\""), "{err}");
    assert!(err.contains("--define \"is_in_the_shade = EXPR\""), "{err}");
    assert!(err.contains("--concept-demos"), "{err}");
    assert!(stdout(&out).is_empty());
    let json = synapse(dir.path())
        .args(["sketch", "p.syn", "--format", "json", "--says"])
        .arg("It is unsafe since it is in the shade, even though on a sidewalk.")
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
    assert_eq!(v["program"], serde_json::Value::Null);
    assert_eq!(v["unknown_predicates"], serde_json::json!(["in the shade"]));
    assert_eq!(v["missing"][0]["suggested_name"], "is_in_the_shade");
}

#[test]
fn define_stores_a_concept_that_later_sentences_use() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.syn"), SKETCH).unwrap();
    let says = "It is unsafe since it is in the shade, even though on a sidewalk.";
    // A definition that does not check is not written.
    let bad = synapse(dir.path())
        .args([
            "sketch", "p.syn", "--lib", "mylib", "--says", says, "--define",
        ])
        .arg("is_in_the_shade = distance_to(palm) < 3 m")
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(!dir.path().join("mylib/is_in_the_shade.syn").exists());

    let out = synapse(dir.path())
        .args([
            "sketch", "p.syn", "--lib", "mylib", "--write", "--says", says, "--define",
        ])
        .arg("is_in_the_shade = distance_to(tree) < 3 m")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let concept = std::fs::read_to_string(dir.path().join("mylib/is_in_the_shade.syn")).unwrap();
    assert!(
        concept.contains("concept is_in_the_shade() -> bool = distance_to(tree) < 3 m"),
        "{concept}"
    );
    assert!(
        concept.contains("in the shade"),
        "the doc records the phrase: {concept}"
    );
    let text = std::fs::read_to_string(dir.path().join("p.syn")).unwrap();
    assert!(text.starts_with("import is_in_the_shade\n"), "{text}");
    assert!(text.contains("and not is_in_the_shade()"), "{text}");
    synapse(dir.path())
        .args(["check", "p.syn", "--lib", "mylib"])
        .assert()
        .success();

    // The next sentence finds the concept in the library without being told.
    let next = synapse(dir.path())
        .args([
            "sketch", "p.syn", "--lib", "mylib", "--format", "json", "--says",
        ])
        .arg("Safe because it is on grass and it is in the shade.")
        .output()
        .unwrap();
    assert!(next.status.success(), "{}", stderr(&next));
    let v: serde_json::Value = serde_json::from_str(&stdout(&next)).unwrap();
    assert_eq!(
        v["cnf"],
        serde_json::json!([["is_on(grass)"], ["is_in_the_shade()"]])
    );
    assert!(v["program"]
        .as_str()
        .unwrap()
        .contains("safe   when is_on(grass) and is_in_the_shade()"));
}

#[test]
fn a_concept_is_learned_from_a_few_demonstrations_of_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.syn"), SKETCH).unwrap();
    let demo = |id: &str, label: &str, d: &str| {
        format!("[[demo]]\nid = \"{id}\"\nlabel = \"{label}\"\n[demo.features]\n\"distance_to(tree)\" = {d}\n\n")
    };
    let demos = [
        demo("a", "true", "1.0"),
        demo("b", "true", "2.0"),
        demo("c", "false", "4.0"),
        demo("d", "false", "\"absent\""),
    ]
    .concat();
    std::fs::write(dir.path().join("shade.toml"), demos).unwrap();
    let out = synapse(dir.path())
        .args([
            "sketch",
            "p.syn",
            "--lib",
            "lib",
            "--concept-demos",
            "shade.toml",
            "--says",
        ])
        .arg("Unsafe since it is in the shade, even though on a sidewalk.")
        .arg("--define")
        .arg("is_in_the_shade = distance_to(tree) < ?d_shade")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("4 satisfied"), "{}", stderr(&out));
    let concept = std::fs::read_to_string(dir.path().join("lib/is_in_the_shade.syn")).unwrap();
    // The learned threshold lies between the shaded (2 m) and the open (4 m) examples.
    let value: f64 = concept
        .split("< ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no learned number in {concept}"));
    assert!(value > 2.0 && value <= 4.0, "{concept}");
    assert!(!concept.contains('?'), "{concept}");
    assert!(stdout(&out).contains("not is_in_the_shade()"));
}

#[test]
fn learn_from_sentences_reports_the_curve() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("start.syn"), DOMAIN).unwrap();
    let demo = |id: &str, label: &str, sentence: &str, terrain: &str, person: f64| {
        format!(
            "[[demo]]\nid = \"{id}\"\nlabel = \"{label}\"\nsentence = \"{sentence}\"\n[demo.features]\nterrain = \"{terrain}\"\n\"distance_to(person)\" = {person}\n\"distance_to(car)\" = 10.0\n\n"
        )
    };
    let demos = [
        demo(
            "1",
            "safe",
            "Safe since it is on a sidewalk.",
            "sidewalk",
            5.0,
        ),
        demo(
            "2",
            "unsafe",
            "Unsafe as it is too close to the person, even though on a sidewalk.",
            "sidewalk",
            0.5,
        ),
        demo(
            "3",
            "unsafe",
            "Not safe because it is on grass.",
            "grass",
            6.0,
        ),
        demo(
            "4",
            "safe",
            "Safe, on a sidewalk and far from people.",
            "sidewalk",
            3.0,
        ),
    ]
    .concat();
    std::fs::write(dir.path().join("demos.toml"), demos).unwrap();
    let out = synapse(dir.path())
        .args([
            "learn",
            "start.syn",
            "--demos",
            "demos.toml",
            "--from-sentences",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 4);
    // After the first sentence only 'on a sidewalk' is known: demonstration 2 is wrong.
    assert_eq!(steps[0]["correct"], 3);
    assert_eq!(
        steps[1]["change"],
        "strengthened rule 1 with is_far_away_from(person, ?d_person)"
    );
    assert_eq!(steps[3]["correct"], 4);
    assert_eq!(steps[3]["total"], 4);
    let program = v["program"].as_str().unwrap();
    assert!(
        program.contains("safe   when is_on(sidewalk) and is_far_away_from(person, ?d_person)"),
        "{program}"
    );
    assert!(program.contains("?d_person = "), "{program}");
    // Without a starting program the domain comes from the demonstrations.
    synapse(dir.path())
        .args([
            "learn",
            "--demos",
            "demos.toml",
            "--from-sentences",
            "-o",
            "out.syn",
        ])
        .assert()
        .success();
    synapse(dir.path())
        .args(["check", "out.syn"])
        .assert()
        .success();
}

#[test]
fn define_file_stores_a_concept_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.syn"), SKETCH).unwrap();
    std::fs::write(
        dir.path().join("is_next_to_the_curb.syn"),
        "/// True where the location is next to the curb.\nconcept is_next_to_the_curb() -> bool = distance_to(grass) < 0.5 m\n",
    )
    .unwrap();
    let out = synapse(dir.path())
        .args([
            "sketch",
            "p.syn",
            "--lib",
            "lib",
            "--define-file",
            "is_next_to_the_curb.syn",
            "--says",
        ])
        .arg("Unsafe since it is next to the curb, even though on a sidewalk.")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(dir.path().join("lib/is_next_to_the_curb.syn").is_file());
    assert!(
        stdout(&out).contains("not is_next_to_the_curb()"),
        "{}",
        stdout(&out)
    );
    // A file with its own domain is refused: the classes belong to the importing program.
    std::fs::write(
        dir.path().join("bad.syn"),
        format!("{DOMAIN}\nconcept bad() -> bool = true\n"),
    )
    .unwrap();
    let bad = synapse(dir.path())
        .args([
            "sketch",
            "p.syn",
            "--lib",
            "lib",
            "--define-file",
            "bad.syn",
            "--says",
            "Safe as on grass.",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(stderr(&bad).contains("concepts only"), "{}", stderr(&bad));
    assert!(!dir.path().join("lib/bad.syn").exists());
}

#[test]
fn a_class_the_domain_lacks_is_not_taken_for_a_predicate() {
    let (_dir, out) = sketch_says(&[], "Safe as it is far from the dog and on a sidewalk.");
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("a class the domain lacks: `dog` (object"),
        "{err}"
    );
    assert!(err.contains("`domain` block"), "{err}");
    assert!(!err.contains("--define"), "{err}");
}
