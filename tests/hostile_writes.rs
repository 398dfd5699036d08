//! Writers never replace what a path points at, never overwrite silently, and change only
//! what they mean to (issue 14, items 1 and 2), through the real binary.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};

mod perceive_support;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A canonical program and its unformatted twin, in `dir`.
fn programs(dir: &Path) -> (PathBuf, PathBuf) {
    let tidy = dir.join("tidy.syn");
    std::fs::write(
        &tidy,
        "domain { objects car terrains road }\n\npreference p -> {ok, no} {\n    ok when distance_to(car) > 2\n    no otherwise\n}\n",
    )
    .unwrap();
    let messy = dir.join("messy.syn");
    std::fs::write(
        &messy,
        "domain {objects car terrains road}\npreference p -> {ok, no} {\n ok when distance_to(car)>2\n no otherwise }\n",
    )
    .unwrap();
    (tidy, messy)
}

#[cfg(unix)]
#[test]
fn fmt_through_a_symlink_formats_the_target_and_keeps_the_link() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, messy) = programs(tmp.path());
    let link = tmp.path().join("link.syn");
    std::os::unix::fs::symlink("messy.syn", &link).unwrap();
    exits(synapse().arg("fmt").arg(&link), 0);
    let meta = std::fs::symlink_metadata(&link).unwrap();
    assert!(
        meta.file_type().is_symlink(),
        "the link was replaced by a file"
    );
    let formatted = std::fs::read_to_string(&messy).unwrap();
    assert!(
        formatted.contains("    ok when distance_to(car) > 2\n"),
        "{formatted}"
    );
    exits(synapse().args(["fmt", "--check"]).arg(&messy), 0);

    // A chain of links is followed to its end; every link stays a link.
    let (_, messy) = programs(tmp.path());
    let second = tmp.path().join("second.syn");
    std::os::unix::fs::symlink("link.syn", &second).unwrap();
    exits(synapse().arg("fmt").arg(&second), 0);
    for l in [&link, &second] {
        assert!(std::fs::symlink_metadata(l)
            .unwrap()
            .file_type()
            .is_symlink());
    }
    exits(synapse().args(["fmt", "--check"]).arg(&messy), 0);
}

#[cfg(unix)]
#[test]
fn a_hard_linked_file_is_replaced_and_the_other_name_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, messy) = programs(tmp.path());
    let other = tmp.path().join("other.syn");
    std::fs::hard_link(&messy, &other).unwrap();
    let out = exits(synapse().arg("fmt").arg(&messy), 0);
    let err = stderr(&out);
    assert!(err.contains("1 other hard link"), "{err}");
    // The write was atomic: the other name still has the old, complete content.
    let old = std::fs::read_to_string(&other).unwrap();
    assert!(old.contains("distance_to(car)>2"), "{old}");
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_written_into_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    // /dev/null stays a device (as root a rename over it would replace it).
    let out = exits(
        synapse()
            .current_dir(root())
            .args([
                "run",
                "examples/contingency.syn",
                "--scene",
                "examples/scenes/campus",
            ])
            .args(["-o", "/dev/null"]),
        0,
    );
    drop(out);
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device());
    // A FIFO gets the bytes, and stays a FIFO.
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("labels.fifo");
    let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path; mkfifo only creates a file.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).unwrap())
    };
    exits(
        synapse()
            .current_dir(root())
            .args([
                "run",
                "examples/contingency.syn",
                "--scene",
                "examples/scenes/campus",
                "-o",
            ])
            .arg(&fifo),
        0,
    );
    let bytes = reader.join().unwrap();
    assert!(bytes.starts_with(b"\x89PNG"), "{} bytes", bytes.len());
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // A directory is refused.
    let out = exits(
        synapse()
            .current_dir(root())
            .args([
                "run",
                "examples/contingency.syn",
                "--scene",
                "examples/scenes/campus",
                "-o",
            ])
            .arg(tmp.path()),
        2,
    );
    assert!(stderr(&out).contains("is a directory"), "{}", stderr(&out));
}

#[test]
fn learn_write_changes_only_the_learned_block() {
    let tmp = tempfile::tempdir().unwrap();
    let program = tmp.path().join("p.syn");
    let text = "//! Mine.\ndomain {\n    objects  barricade, board, bush, car, entrance, person, pole, staircase, tree, wall\n    terrains sidewalk, grass, speedway, tiles, bricks, road\n}\n\npreference is_safe -> {safe, unsafe} {\n    safe   when is_on(sidewalk)   and is_far_away_from(person, ?d_person)   // people\n                and is_far_away_from(pole, ?d_pole) and is_far_away_from(car, ?d_car)\n    unsafe otherwise   // the rest\n}\n\n/// old\nlearned from \"x\" {\n    ?d_person = 1 m\n}\n\n// the end\n";
    std::fs::write(&program, text).unwrap();
    let demos = tmp.path().join("demos.toml");
    std::fs::write(
        &demos,
        std::fs::read_to_string(root().join("examples/clicks/demos.toml"))
            .unwrap()
            .replace(
                "../scenes/campus",
                &root().join("examples/scenes/campus").display().to_string(),
            ),
    )
    .unwrap();
    exits(
        synapse()
            .arg("learn")
            .arg(&program)
            .arg("--demos")
            .arg(&demos)
            .arg("--write"),
        0,
    );
    let after = std::fs::read_to_string(&program).unwrap();
    let (head, _) = text.split_once("/// old").unwrap();
    assert!(
        after.starts_with(head),
        "the text before the block changed:\n{after}"
    );
    assert!(after.ends_with("}\n\n// the end\n"), "{after}");
    assert!(after.contains("learned from \"demos.toml\" {"), "{after}");
    assert!(!after.contains("/// old"), "{after}");
}

#[test]
fn define_refuses_to_replace_a_library_concept_unless_forced() {
    let tmp = tempfile::tempdir().unwrap();
    let program = tmp.path().join("p.syn");
    std::fs::write(
        &program,
        "domain {\n    objects tree, person\n    terrains grass, sidewalk\n}\n\npreference p -> {safe, unsafe} {\n    safe when is_on(grass)\n    unsafe otherwise\n}\n",
    )
    .unwrap();
    let says = "Unsafe since it is in the shade.";
    let define = |body: &str, force: bool| {
        let mut c = synapse();
        c.current_dir(tmp.path())
            .args([
                "sketch", "p.syn", "--lib", "lib", "--says", says, "--define",
            ])
            .arg(format!("is_in_the_shade = {body}"));
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    let first = define("distance_to(tree) < 3 m", false);
    assert!(first.status.success(), "{}", stderr(&first));
    let stored = tmp.path().join("lib/is_in_the_shade.syn");
    let before = std::fs::read_to_string(&stored).unwrap();
    // The same definition again is fine.
    assert!(define("distance_to(tree) < 3 m", false).status.success());
    // Another one is refused, and the file is untouched.
    let other = define("distance_to(tree) < 5 m", false);
    assert_eq!(other.status.code(), Some(1));
    let err = stderr(&other);
    assert!(err.contains("E0211") && err.contains("--force"), "{err}");
    assert!(
        err.contains("< 3 m") && err.contains("< 5 m"),
        "both texts: {err}"
    );
    assert_eq!(std::fs::read_to_string(&stored).unwrap(), before);
    // With --force it is replaced.
    assert!(define("distance_to(tree) < 5 m", true).status.success());
    assert!(std::fs::read_to_string(&stored).unwrap().contains("< 5 m"));
}

#[test]
fn perceive_refuses_a_directory_that_is_not_empty() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("perception.toml"), "").unwrap();
    perceive_support::test_image()
        .save(tmp.path().join("photo.png"))
        .unwrap();
    let out_dir = tmp.path().join("scene");
    std::fs::create_dir_all(&out_dir).unwrap();
    std::fs::write(out_dir.join("notes.txt"), "mine").unwrap();
    for force in [false, true] {
        let mut c = synapse();
        c.current_dir(tmp.path()).args([
            "perceive",
            "photo.png",
            "--models",
            "perception.toml",
            "-o",
            "scene",
        ]);
        if force {
            c.arg("--force");
        }
        let out = exits(&mut c, 1);
        let err = stderr(&out);
        assert!(err.contains("E0609") && err.contains("not empty"), "{err}");
        assert_eq!(
            std::fs::read_to_string(out_dir.join("notes.txt")).unwrap(),
            "mine"
        );
    }
    // A scene directory needs --force.
    std::fs::remove_file(out_dir.join("notes.txt")).unwrap();
    std::fs::write(out_dir.join("scene.toml"), "old").unwrap();
    let out = exits(
        synapse().current_dir(tmp.path()).args([
            "perceive",
            "photo.png",
            "--models",
            "perception.toml",
            "-o",
            "scene",
        ]),
        1,
    );
    assert!(stderr(&out).contains("--force"), "{}", stderr(&out));
}

#[test]
fn perceive_with_force_replaces_a_scene_whole() {
    let Some(lib) = perceive_support::ort_library() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    perceive_support::test_image()
        .save(tmp.path().join("photo.png"))
        .unwrap();
    std::fs::write(
        tmp.path().join("perception.toml"),
        perceive_support::config_text(
            &lib,
            &format!(
                "[[model]]\nkind = \"segmentation\"\nfile = \"{}\"\ninput = {{ width = 48, height = 32 }}\nterrains = {{ 0 = \"road\", 1 = \"grass\" }}\nobjects = {{ 2 = \"wall\" }}\n",
                perceive_support::model("seg.onnx")
            ),
        ),
    )
    .unwrap();
    let scene = tmp.path().join("scene");
    std::fs::create_dir_all(scene.join("masks")).unwrap();
    std::fs::write(scene.join("scene.toml"), "old").unwrap();
    std::fs::write(scene.join("masks/person.png"), "old mask").unwrap();
    exits(
        synapse().current_dir(tmp.path()).args([
            "perceive",
            "photo.png",
            "--models",
            "perception.toml",
            "-o",
            "scene",
            "--force",
        ]),
        0,
    );
    assert!(
        !scene.join("masks/person.png").exists(),
        "an old mask was left behind"
    );
    synapse::scene::Scene::load(&scene, None).unwrap();
}
