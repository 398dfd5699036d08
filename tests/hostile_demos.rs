//! Demonstration files with values that used to be coerced without a word (issue 14,
//! item 12): a text as a distance, a misspelled `"absent"`, booleans that are numbers, an
//! unknown terrain, NaN and negative distances, unknown keys, three-number points, SSR
//! terrain ids that are not ids. Each is an E0701 error naming the demonstration, the key
//! and the line, from `learn`, `eval` and `explain` alike. Through the real binary.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const SKETCH: &str = "domain { objects car, person terrains sidewalk, road }\n\
preference p -> {safe, unsafe} {\n    \
    safe when is_on(sidewalk) and is_far_away_from(car, ?d) and not is_in_the_way()\n    \
    unsafe otherwise\n}\n";

/// Two demonstrations; the second (`bad`, its features from line 10) gets `line`.
fn demos(line: &str) -> String {
    format!(
        "[[demo]]\nid = \"good\"\nlabel = \"safe\"\n[demo.features]\nterrain = \"sidewalk\"\n\
         in_the_way = false\n\"distance_to(car)\" = 5.0\n\n\
         [[demo]]\nid = \"bad\"\nlabel = \"unsafe\"\n[demo.features]\n{line}\n"
    )
}

/// The complete features of `bad` with `key` set to `value`.
fn bad_feature(key: &str, value: &str) -> String {
    let mut lines = vec![
        ("terrain", "\"road\"".to_string()),
        ("in_the_way", "false".to_string()),
        ("\"distance_to(car)\"", "1.0".to_string()),
    ];
    match lines.iter_mut().find(|(k, _)| *k == key) {
        Some(line) => line.1 = value.to_string(),
        None => lines.insert(0, (key, value.to_string())),
    }
    lines
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn command_fails(dir: &Path, command: &str, program: &str, demos_text: &str) -> String {
    std::fs::write(dir.join("demos.toml"), demos_text).unwrap();
    let mut cmd = synapse();
    cmd.current_dir(dir)
        .env("NO_COLOR", "1")
        .args([command, program, "--demos", "demos.toml"]);
    if command == "learn" {
        cmd.args(["-o", "learned.syn"]);
    }
    let out = exits(&mut cmd, 1);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!dir.join("learned.syn").exists(), "nothing is learned");
    stderr
}

#[track_caller]
fn assert_has(text: &str, parts: &[&str]) {
    for p in parts {
        assert!(text.contains(p), "`{p}` not in:\n{text}");
    }
}

#[test]
fn feature_values_of_the_wrong_type_or_range_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sketch.syn"), SKETCH).unwrap();
    let distance = "a distance is a number of metres, at least 0, or \"absent\"";
    for (key, value, shown, expected) in [
        (
            "\"distance_to(car)\"",
            "\"sidewalk\"",
            "\"sidewalk\"",
            distance,
        ),
        ("\"distance_to(car)\"", "true", "true", distance),
        ("\"distance_to(car)\"", "nan", "nan", distance),
        ("\"distance_to(car)\"", "-inf", "-inf", distance),
        ("\"distance_to(car)\"", "-1.0", "-1", distance),
        (
            "\"distance_to(car)\"",
            "\"absnt\"",
            "\"absnt\"",
            "did you mean \"absent\"",
        ),
        ("in_the_way", "2", "2", "it is true or false"),
        ("in_the_way", "\"yes\"", "\"yes\"", "it is true or false"),
        ("terrain", "3", "3", "a terrain is a class name"),
        ("slope", "-5.0", "-5", "degrees from 0 to 90"),
    ] {
        let err = command_fails(
            dir.path(),
            "learn",
            "sketch.syn",
            &demos(&bad_feature(key, value)),
        );
        let key = key.trim_matches('"');
        let line = 13
            + ["terrain", "in_the_way", "distance_to(car)"]
                .iter()
                .position(|k| *k == key)
                .unwrap_or(0);
        assert_has(
            &err,
            &[
                "E0701",
                &format!("demonstration bad: `{key}` is {shown}"),
                expected,
                &format!("demos.toml:{line}"),
            ],
        );
    }
}

#[test]
fn unknown_keys_and_terrains_are_errors_with_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sketch.syn"), SKETCH).unwrap();
    let err = command_fails(
        dir.path(),
        "learn",
        "sketch.syn",
        &demos(&bad_feature("\"distnace_to(person)\"", "1.0")),
    );
    assert_has(
        &err,
        &[
            "E0701",
            "`distnace_to(person)` is not a feature",
            "did you mean `distance_to(person)`?",
            "demos.toml:13",
        ],
    );
    let err = command_fails(
        dir.path(),
        "learn",
        "sketch.syn",
        &demos(&bad_feature("terrain", "\"lava\"")),
    );
    assert_has(
        &err,
        &[
            "`terrain` is \"lava\", which is not a terrain class of the program's domain (sidewalk, road)",
            "demos.toml:13",
        ],
    );
    let err = command_fails(
        dir.path(),
        "learn",
        "sketch.syn",
        &demos(&bad_feature("terrain", "\"raod\"")),
    );
    assert_has(&err, &["did you mean \"road\"?"]);
    // The paper's "not a terrain" is no class, not an error.
    std::fs::write(
        dir.path().join("demos.toml"),
        demos(&bad_feature("terrain", "\"nat\"")),
    )
    .unwrap();
    exits(
        synapse().current_dir(dir.path()).args([
            "learn",
            "sketch.syn",
            "--demos",
            "demos.toml",
            "-o",
            "learned.syn",
        ]),
        0,
    );
}

#[test]
fn eval_and_explain_check_demonstrations_alike() {
    let dir = tempfile::tempdir().unwrap();
    let learned = format!("{SKETCH}\nlearned {{\n    ?d = 2 m\n}}\n");
    std::fs::write(dir.path().join("learned.program.syn"), learned).unwrap();
    for command in ["eval", "explain"] {
        for (key, value, expected) in [
            ("terrain", "\"lava\"", "`terrain` is \"lava\""),
            ("\"distance_to(car)\"", "nan", "`distance_to(car)` is nan"),
        ] {
            let err = command_fails(
                dir.path(),
                command,
                "learned.program.syn",
                &demos(&bad_feature(key, value)),
            );
            assert_has(&err, &["E0701", "demonstration bad", expected]);
        }
    }
}

#[test]
fn a_point_is_two_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sketch.syn"), SKETCH).unwrap();
    let scene = root().join("examples/scenes/campus");
    let text = format!(
        "[[demo]]\nscene = {:?}\nlabel = \"safe\"\npoints = [[400, 300], [1, 2, 3]]\n",
        scene.display().to_string()
    );
    let err = command_fails(dir.path(), "learn", "sketch.syn", &text);
    assert_has(
        &err,
        &[
            "E0701",
            "line 4",
            "point 2 of `points` is [1, 2, 3], but a point is [x, y]",
        ],
    );
}

#[test]
fn import_ssr_refuses_what_is_not_an_ssr_value() {
    let dir = tempfile::tempdir().unwrap();
    let ssr = dir.path().join("ssr");
    std::fs::create_dir(&ssr).unwrap();
    let write = |features: &str| {
        std::fs::write(
            ssr.join("001.json"),
            format!("{{\"label\": \"SAFE\", \"human_nl\": \"fine\", \"ldips_features\": {{{features}}}}}"),
        )
        .unwrap();
    };
    let import = || {
        let out = exits(
            synapse()
                .current_dir(dir.path())
                .env("NO_COLOR", "1")
                .args(["import-ssr", "ssr", "-o", "demos.toml"]),
            1,
        );
        assert!(!dir.path().join("demos.toml").exists());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    for (features, expected) in [
        (
            "\"terrain\": -1.5, \"in_the_way\": 0",
            "feature `terrain` is -1.5, but terrain ids are 0 to 7",
        ),
        ("\"terrain\": 1.5", "feature `terrain` is 1.5"),
        ("\"terrain\": 8", "feature `terrain` is 8"),
        (
            "\"in_the_way\": 2",
            "feature `in_the_way` is 2, but it is 0 or 1",
        ),
        (
            "\"distance_to_car\": -3",
            "`distance_to(car)` is -3, but a distance is a number of metres",
        ),
        ("\"slpoe\": 1", "`slpoe` is not a feature"),
    ] {
        write(features);
        let err = import();
        assert_has(&err, &["E0701", "001.json", expected]);
    }
    write("\"terrain\": 3, \"in_the_way\": 1, \"distance_to_car\": 1111.0, \"slope\": 0.5");
    exits(
        synapse()
            .current_dir(dir.path())
            .args(["import-ssr", "ssr", "-o", "demos.toml"]),
        0,
    );
    let text = std::fs::read_to_string(dir.path().join("demos.toml")).unwrap();
    assert!(
        text.contains("terrain = \"tiles\"") && text.contains("\"distance_to(car)\" = \"absent\""),
        "{text}"
    );
}

/// The paper's 29 real demonstrations import and evaluate as before: its own program gets
/// 24 of them right.
#[test]
fn the_papers_demonstrations_still_load() {
    let ssr = root().join("../shared/data/synapse-contingency/ssr");
    if !ssr.is_dir() {
        eprintln!("skipping: the paper's data is not at {}", ssr.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let demos = dir.path().join("demos.toml");
    exits(
        synapse()
            .args(["import-ssr"])
            .arg(&ssr)
            .arg("-o")
            .arg(&demos),
        0,
    );
    let out = exits(
        synapse()
            .current_dir(root())
            .args(["eval", "examples/contingency.syn", "--demos"])
            .arg(&demos),
        0,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("24 of 29 demonstrations"), "{stdout}");
}
