//! Scene files a careless or hostile user can give `synapse run` (issue 14, items 5, 6, 7
//! and 14): a calibration nested 50,000 deep, 100,000 classes, images whose header claims
//! more pixels than a scene may have (or another size than the scene's), unbounded knobs
//! and cameras no lens has. Each is one coded error, from the header or the manifest,
//! before anything is decoded or allocated; never a crash. Through the real binary.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{exits, synapse};
#[path = "support/png.rs"]
mod png;
use png::png_claiming;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of the bundled campus scene, to be spoiled.
fn campus_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_dir(&root().join("examples/scenes/campus"), dir.path());
    dir
}

fn copy_dir(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            std::fs::create_dir(&target).unwrap();
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

fn edit_manifest(dir: &Path, edit: impl FnOnce(String) -> String) {
    let path = dir.join("scene.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, edit(text)).unwrap();
}

/// `synapse run` on the scene: it must fail with exit 1; its stderr.
#[track_caller]
fn run_fails(scene: &Path) -> String {
    let out = exits(
        synapse()
            .current_dir(root())
            .env("NO_COLOR", "1")
            .args(["run", "examples/contingency.syn", "--scene"])
            .arg(scene),
        1,
    );
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[track_caller]
fn assert_has(text: &str, parts: &[&str]) {
    for p in parts {
        assert!(text.contains(p), "`{p}` not in:\n{text}");
    }
}

#[test]
fn the_bundled_scene_runs() {
    exits(
        synapse().current_dir(root()).args([
            "run",
            "examples/contingency.syn",
            "--scene",
            "examples/scenes/campus",
        ]),
        0,
    );
}

/// A scene whose depth comes from a LiDAR scan (here empty) and the extrinsics `yaml`.
fn lidar_scene(yaml: &str, fill_radius: Option<u32>) -> tempfile::TempDir {
    let dir = campus_copy();
    std::fs::write(dir.path().join("scan.bin"), []).unwrap();
    std::fs::write(dir.path().join("ext.yaml"), yaml).unwrap();
    let radius = fill_radius.map_or(String::new(), |r| format!("fill_radius = {r}\n"));
    edit_manifest(dir.path(), |t| {
        t.replace(
            "[depth]\npng_mm = \"depth.png\"\n",
            &format!("[depth.lidar]\nscan = \"scan.bin\"\nextrinsics = \"ext.yaml\"\n{radius}"),
        )
    });
    dir
}

#[test]
fn a_calibration_nested_50000_deep_is_a_coded_error() {
    let deep = format!("T12:\n  T1:\n    X:\n      {}1\n", "- ".repeat(50_000));
    let dir = lidar_scene(&deep, None);
    let err = run_fails(dir.path());
    assert_has(
        &err,
        &["E0602", "ext.yaml", "line 4", "nested more than 64 levels"],
    );
    // Nested mappings count alike.
    let maps: String = (0..100)
        .map(|i| format!("{}k{i}:\n", "  ".repeat(i)))
        .collect();
    let dir = lidar_scene(&maps, None);
    assert_has(
        &run_fails(dir.path()),
        &["E0602", "ext.yaml", "levels deep"],
    );
}

#[test]
fn fill_radius_is_bounded() {
    let calibration =
        "T12:\n  T1:\n    X: 0\n    Y: 0\n    Z: 0\nT23:\n  R1:\n    axis: Z\n    alpha: 90\n";
    for radius in [17, 200, 100_000] {
        let dir = lidar_scene(calibration, Some(radius));
        let err = run_fails(dir.path());
        assert_has(
            &err,
            &[
                "E0602",
                "scene.toml",
                &format!("`[depth.lidar] fill_radius` is {radius}"),
                "between 0 and 16 pixels",
            ],
        );
    }
}

#[test]
fn class_counts_are_checked_before_masks_are_made() {
    // About 1 MB of manifest; each class would have been a mask of the image's size.
    let dir = campus_copy();
    let classes: Vec<String> = (0..100_000).map(|i| format!("\"c{i}\"")).collect();
    edit_manifest(dir.path(), |t| {
        t.replace(
            "[objects.masks]",
            &format!(
                "[objects]\nabsent = [{}]\n\n[objects.masks]",
                classes.join(", ")
            ),
        )
    });
    let err = run_fails(dir.path());
    assert_has(
        &err,
        &["E0602", "scene.toml", "100010 classes", "at most 255"],
    );

    let dir = campus_copy();
    let terrains: String = (0..300)
        .map(|i| format!("{} = \"t{i}\"\n", i + 6))
        .collect();
    edit_manifest(dir.path(), |t| {
        t.replace("5 = \"road\"\n", &format!("5 = \"road\"\n{terrains}"))
    });
    let err = run_fails(dir.path());
    assert_has(&err, &["E0602", "`[terrain.classes]` has 306 classes"]);
}

#[test]
fn an_image_claiming_too_many_pixels_is_refused_from_its_header() {
    let dir = campus_copy();
    std::fs::write(dir.path().join("image.png"), png_claiming(23_000, 23_000)).unwrap();
    let err = run_fails(dir.path());
    assert_has(
        &err,
        &[
            "E0602",
            "image.png",
            "23000×23000",
            "268435456",
            "not decoded",
        ],
    );
}

#[test]
fn a_map_of_another_size_is_refused_from_its_header() {
    for (file, kind) in [
        ("masks/car.png", "a mask"),
        ("terrain.png", "an id map"),
        ("depth.png", "a depth map"),
    ] {
        let dir = campus_copy();
        std::fs::write(dir.path().join(file), png_claiming(12_000, 12_000)).unwrap();
        let err = run_fails(dir.path());
        assert_has(&err, &["E0603", file, "12000×12000", "960×540"]);
        assert!(!err.contains("not a readable"), "{kind} was decoded: {err}");
    }
    // Past the pixel limit the limit is what is reported, whatever the scene's size.
    let dir = campus_copy();
    std::fs::write(
        dir.path().join("masks/car.png"),
        png_claiming(100_000, 100_000),
    )
    .unwrap();
    assert_has(
        &run_fails(dir.path()),
        &["E0602", "masks/car.png", "100000×100000", "not decoded"],
    );
}

#[test]
fn cameras_no_lens_has_fail_validation() {
    for (key, value, range) in [
        (
            "fx",
            "1e-30",
            "a focal length between 0.001 and 1000000 pixels",
        ),
        ("fy", "1e30", "a focal length between"),
        (
            "cx",
            "1e30",
            "between -1920 and 2880 pixels for this 960×540 image",
        ),
        ("cy", "-1e30", "between -1080 and 1620 pixels"),
        ("height", "1e9", "at most 1000 metres"),
        ("roll", "400", "between -180 and 180 degrees"),
        ("pitch", "90", "strictly between -90 and 90 degrees"),
        ("fx", "nan", "a finite number"),
    ] {
        let dir = campus_copy();
        edit_manifest(dir.path(), |t| {
            let line = t
                .lines()
                .find(|l| l.starts_with(&format!("{key} = ")))
                .unwrap()
                .to_string();
            t.replace(&line, &format!("{key} = {value}"))
        });
        let err = run_fails(dir.path());
        let shown = value.replace("nan", "NaN");
        assert_has(
            &err,
            &[
                "E0602",
                "scene.toml",
                &format!("the camera's `{key}` is {shown}"),
                range,
            ],
        );
    }
}
