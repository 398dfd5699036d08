//! Running the real `synapse` binary from CLI tests (included with `#[path]`).

use std::process::Output;

use assert_cmd::Command;

pub fn synapse() -> Command {
    Command::cargo_bin("synapse").expect("the synapse binary is built")
}

/// Runs `cmd` and checks its exit code, showing its stderr when the code differs.
#[track_caller]
pub fn exits(cmd: &mut Command, code: i32) -> Output {
    let out = cmd.output().expect("the binary runs");
    assert_eq!(
        out.status.code(),
        Some(code),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}
