//! A hostile file cannot drive the terminal it is reported on (issue 14, item 15): control
//! characters from sources, names, sentences and file names are printed escaped, through
//! the real binary, while JSON and data written to files stay exact.

use std::path::PathBuf;

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The terminal controls a hostile file might carry: an escape sequence that clears the
/// screen, a bell, a lone carriage return, a C1 control and a right-to-left override.
const RAW: [&str; 5] = ["\x1b", "\x07", "\r", "\u{9b}", "\u{202e}"];

#[track_caller]
fn assert_inert(text: &str) {
    for raw in RAW {
        assert!(
            !text.contains(raw),
            "{raw:?} reached the terminal: {text:?}"
        );
    }
}

#[test]
fn diagnostics_show_control_characters_escaped_with_their_snippet() {
    let tmp = tempfile::tempdir().unwrap();
    let program = tmp.path().join("hostile.syn");
    std::fs::write(
        &program,
        "domain { objects car terrains road }\n\n// \x1b[2J\x1b]0;owned\x07 cleared\r\n\
         preference p -> {ok, no} {\n    ok when distance_to(\u{202e}car\x1b[8m) > 2\r    no otherwise\u{9b}\n}\n",
    )
    .unwrap();
    let out = exits(synapse().arg("check").arg(&program), 1);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_inert(&stderr);
    // The snippet still points at the right place and shows what is there.
    assert!(stderr.contains("\\u{1b}"), "{stderr}");
    assert!(stderr.contains("\\u{202e}"), "{stderr}");
    assert!(
        stderr.contains("error[E0101/unexpected-character]"),
        "{stderr}"
    );

    // JSON keeps the exact text, escaped by JSON's own rules.
    let out = exits(
        synapse().args(["check", "--format", "json"]).arg(&program),
        1,
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(json.as_array().is_some_and(|a| !a.is_empty()), "{json}");
}

#[test]
fn a_sentence_and_a_file_name_with_escapes_are_shown_escaped() {
    let out = exits(
        synapse().current_dir(root()).args([
            "sketch",
            "examples/contingency_sketch.syn",
            "--says",
            "safe because \x1b[2Jzorp\x07 is far from the car",
        ]),
        0,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_inert(&stderr);
    assert!(stderr.contains("zorp"), "{stderr}");
    // The updated program goes to stdout unchanged when it is piped (it is data).
    assert!(String::from_utf8_lossy(&out.stdout).contains("preference"));

    let tmp = tempfile::tempdir().unwrap();
    let named = tmp.path().join("evil\x1b]0;title\x07.syn");
    std::fs::write(&named, "domain { objects car terrains road }\npreference p -> {a, b} {\n a when distance_to(car) > 1\n b otherwise\n}\n").unwrap();
    let out = exits(synapse().args(["fmt", "--check"]).arg(&named), 1);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_inert(&stdout);
    assert!(stdout.contains("evil\\u{1b}]0;title\\u{7}.syn"), "{stdout}");
}

#[test]
fn usage_errors_quote_arguments_escaped() {
    let out = exits(
        synapse().args([
            "learn",
            "x.syn",
            "--demos",
            "d.toml",
            "--time-limit",
            "\x1b]0;pwn\x07",
        ]),
        2,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    // clap's plain rendering drops the control sequences; what remains is inert.
    assert_inert(&stderr);
    assert!(stderr.contains("--time-limit"), "{stderr}");
}
