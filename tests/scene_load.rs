//! Loading and validation: every kind of bad scene gives its own error naming the file,
//! converts to a diagnostic with the right code, and never panics.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use synapse::cancel::Cancel;
use synapse::diagnostics::{codes, Diagnostic};
use synapse::scene::npy::write_npy;
use synapse::scene::{ClassKind, ClassSet, Scene, SceneError};
use synapse::scenegen::{generate_parts, generate_to_dir, SceneSpec};
use tempfile::TempDir;

#[path = "support/big_scene.rs"]
mod big_scene;

const W: u32 = 64;
const H: u32 = 36;

/// A valid generated scene in a fresh directory.
fn scene_dir() -> TempDir {
    let dir = tempfile::tempdir().unwrap();
    generate_to_dir(&SceneSpec::new(W, H, 3), dir.path()).unwrap();
    dir
}

fn edit_manifest(dir: &Path, edit: impl FnOnce(&mut toml::Table)) {
    let path = dir.join("scene.toml");
    let mut table: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    edit(&mut table);
    std::fs::write(&path, toml::to_string(&table).unwrap()).unwrap();
}

fn section<'a>(t: &'a mut toml::Table, key: &str) -> &'a mut toml::Table {
    t.get_mut(key).unwrap().as_table_mut().unwrap()
}

fn load_err(dir: &Path) -> SceneError {
    Scene::load(dir, None).expect_err("the scene must be rejected")
}

fn names(err: &SceneError, file: &str) -> bool {
    err.path().ends_with(file) && err.to_string().contains(file)
}

fn gray(w: u32, h: u32) -> image::GrayImage {
    image::GrayImage::new(w, h)
}

#[test]
fn a_valid_scene_round_trips() {
    let dir = scene_dir();
    let a = Scene::load(dir.path(), None).unwrap();
    let again = tempfile::tempdir().unwrap();
    a.write(again.path()).unwrap();
    let b = Scene::load(again.path(), None).unwrap();
    assert_eq!(a.terrain_map(), b.terrain_map());
    assert_eq!(a.depth_map(), b.depth_map());
    assert_eq!(a.image().as_raw(), b.image().as_raw());
    for class in a.object_classes() {
        assert_eq!(a.object_mask(class), b.object_mask(class), "{class}");
    }
    assert_eq!(a.camera(), b.camera());
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(again.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().starts_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_missing_manifest_is_an_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Io { .. }) && names(&err, "scene.toml"),
        "{err}"
    );
    assert_eq!(Diagnostic::from(err).code, codes::SCENE_IO);
}

#[test]
fn bad_toml_and_unknown_keys_are_invalid() {
    let dir = scene_dir();
    std::fs::write(
        dir.path().join("scene.toml"),
        "image = \"image.png\"\n[camera\n",
    )
    .unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Invalid { .. }) && names(&err, "scene.toml"),
        "{err}"
    );
    assert_eq!(Diagnostic::from(err).code, codes::SCENE_INVALID);

    let dir = scene_dir();
    edit_manifest(dir.path(), |t| {
        let image = t.remove("image").unwrap();
        t.insert("imgae".into(), image);
    });
    let err = load_err(dir.path());
    assert!(err.to_string().contains("imgae"), "{err}");
}

#[test]
fn a_missing_file_is_named() {
    let dir = scene_dir();
    std::fs::remove_file(dir.path().join("masks/person.png")).unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Io { .. }) && names(&err, "masks/person.png"),
        "{err}"
    );
}

#[test]
fn a_corrupt_image_is_invalid() {
    let dir = scene_dir();
    std::fs::write(dir.path().join("terrain.png"), b"\x89PNG\r\n\x1a\n garbage").unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Invalid { .. }) && names(&err, "terrain.png"),
        "{err}"
    );
}

#[test]
fn maps_of_the_wrong_size_are_size_mismatches() {
    let dir = scene_dir();
    gray(W + 1, H)
        .save(dir.path().join("masks/car.png"))
        .unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(
            err,
            SceneError::SizeMismatch {
                expected: (W, H),
                found: (65, H),
                ..
            }
        ),
        "{err}"
    );
    assert!(names(&err, "masks/car.png"));
    assert_eq!(Diagnostic::from(err).code, codes::SCENE_SIZE_MISMATCH);

    let dir = scene_dir();
    gray(W, H - 1).save(dir.path().join("terrain.png")).unwrap();
    assert!(names(&load_err(dir.path()), "terrain.png"));
}

#[test]
fn an_rgb_terrain_map_is_rejected() {
    let dir = scene_dir();
    image::RgbImage::new(W, H)
        .save(dir.path().join("terrain.png"))
        .unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Invalid { .. }) && names(&err, "terrain.png"),
        "{err}"
    );
    assert!(err.to_string().contains("8-bit grayscale"));
}

#[test]
fn terrain_ids_outside_the_table_are_rejected() {
    let dir = scene_dir();
    let mut map = gray(W, H);
    map.put_pixel(3, 3, image::Luma([9]));
    map.save(dir.path().join("terrain.png")).unwrap();
    let err = load_err(dir.path());
    assert!(err.to_string().contains("id 9"), "{err}");
    assert!(names(&err, "scene.toml"));
}

#[test]
fn class_names_are_checked_against_the_domain() {
    let dir = scene_dir();
    let domain = ClassSet::new(
        [
            "barricade",
            "board",
            "bush",
            "car",
            "entrance",
            "persn",
            "pole",
            "staircase",
            "tree",
            "wall",
        ],
        ["sidewalk", "grass", "speedway", "tiles", "bricks", "road"],
    );
    let err = Scene::load(dir.path(), Some(&domain)).unwrap_err();
    match &err {
        SceneError::UnknownClass {
            kind,
            name,
            suggestion,
            ..
        } => {
            assert_eq!(
                (*kind, name.as_str(), suggestion.as_deref()),
                (ClassKind::Object, "person", Some("persn"))
            );
        }
        other => panic!("{other}"),
    }
    let d = Diagnostic::from(err);
    assert_eq!(d.code, codes::SCENE_UNKNOWN_CLASS);
    assert!(d.hint.unwrap().contains("persn"));

    let terrains_only = ClassSet::new(
        [
            "barricade",
            "board",
            "bush",
            "car",
            "entrance",
            "person",
            "pole",
            "staircase",
            "tree",
            "wall",
        ],
        ["sidewalk"],
    );
    let err = Scene::load(dir.path(), Some(&terrains_only)).unwrap_err();
    assert!(
        matches!(
            err,
            SceneError::UnknownClass {
                kind: ClassKind::Terrain,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_name_cannot_be_both_object_and_terrain() {
    let dir = scene_dir();
    edit_manifest(dir.path(), |t| {
        section(section(t, "terrain"), "classes").insert("1".into(), "tree".into());
    });
    let err = load_err(dir.path());
    assert!(
        err.to_string().contains("both an object and a terrain"),
        "{err}"
    );
}

#[test]
fn bad_depth_files_are_named() {
    // An 8-bit depth PNG.
    let dir = scene_dir();
    gray(W, H).save(dir.path().join("depth.png")).unwrap();
    let err = load_err(dir.path());
    assert!(
        names(&err, "depth.png") && err.to_string().contains("16-bit"),
        "{err}"
    );

    // .npy: right file, wrong shape; then corrupt.
    let dir = scene_dir();
    std::fs::write(
        dir.path().join("depth.npy"),
        write_npy(
            H as usize,
            W as usize + 2,
            &vec![1.0; (H * (W + 2)) as usize],
        ),
    )
    .unwrap();
    edit_manifest(dir.path(), |t| {
        let depth = section(t, "depth");
        depth.remove("png_mm");
        depth.insert("npy".into(), "depth.npy".into());
    });
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::SizeMismatch { .. }) && names(&err, "depth.npy"),
        "{err}"
    );
    std::fs::write(
        dir.path().join("depth.npy"),
        b"\x93NUMPY\x01\x00\x10\x00{'descr': '<i4'",
    )
    .unwrap();
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Invalid { .. }) && names(&err, "depth.npy"),
        "{err}"
    );

    // Two depth sources at once.
    let dir = scene_dir();
    edit_manifest(dir.path(), |t| {
        section(t, "depth").insert("npy".into(), "depth.npy".into());
    });
    assert!(load_err(dir.path()).to_string().contains("exactly one"));
}

#[test]
fn a_valid_npy_depth_loads() {
    let dir = scene_dir();
    std::fs::write(
        dir.path().join("depth.npy"),
        write_npy(H as usize, W as usize, &vec![4.5; (H * W) as usize]),
    )
    .unwrap();
    edit_manifest(dir.path(), |t| {
        let depth = section(t, "depth");
        depth.remove("png_mm");
        depth.insert("npy".into(), "depth.npy".into());
    });
    let scene = Scene::load(dir.path(), None).unwrap();
    assert!(scene.depth_map().unwrap().iter().all(|&d| d == 4.5));
}

#[test]
fn a_truncated_lidar_scan_is_named() {
    let dir = scene_dir();
    std::fs::write(dir.path().join("scan.bin"), [0u8; 17]).unwrap();
    std::fs::write(
        dir.path().join("extrinsics.yaml"),
        "T12:\n  T1:\n    X: 0\n    Y: 0\n    Z: 0\nT23:\n  R1:\n    axis: \"Z\"\n    alpha: 0\n",
    )
    .unwrap();
    edit_manifest(dir.path(), |t| {
        let depth = section(t, "depth");
        depth.remove("png_mm");
        let mut lidar = toml::Table::new();
        lidar.insert("scan".into(), "scan.bin".into());
        lidar.insert("extrinsics".into(), "extrinsics.yaml".into());
        depth.insert("lidar".into(), lidar.into());
    });
    let err = load_err(dir.path());
    assert!(
        matches!(err, SceneError::Invalid { .. }) && names(&err, "scan.bin"),
        "{err}"
    );
    // An empty but well-formed scan loads (no depth anywhere).
    std::fs::write(dir.path().join("scan.bin"), []).unwrap();
    let scene = Scene::load(dir.path(), None).unwrap();
    assert!(scene.depth_map().unwrap().iter().all(|d| d.is_infinite()));
}

#[test]
fn bad_camera_values_are_invalid() {
    for (key, value) in [
        ("fx", 0.0),
        ("height", -1.0),
        ("pitch", 95.0),
        ("cy", f64::NAN),
    ] {
        let dir = scene_dir();
        edit_manifest(dir.path(), |t| {
            section(t, "camera").insert(key.into(), value.into());
        });
        let err = load_err(dir.path());
        assert!(
            matches!(err, SceneError::Invalid { .. }) && names(&err, "scene.toml"),
            "{key}: {err}"
        );
    }
}

fn dir_with_manifest(text: &str) -> (TempDir, PathBuf) {
    let dir = scene_dir();
    let path = dir.path().to_path_buf();
    std::fs::write(path.join("scene.toml"), text).unwrap();
    (dir, path)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Arbitrary manifests, including mangled copies of a valid one, never panic.
    #[test]
    fn no_manifest_makes_the_loader_panic(cut in 0usize..1200, junk in "[ -~\n]{0,40}") {
        let valid = std::fs::read_to_string(scene_dir().path().join("scene.toml")).unwrap();
        let cut = cut.min(valid.len());
        let text = format!("{}{}", &valid[..cut], junk);
        let (_keep, path) = dir_with_manifest(&text);
        let _ = Scene::load(&path, None);
    }
}

/// A requested cancel stops loading with `Interrupted` (E0805) and no scene: at once when
/// it was asked for before, and midway through a load that takes seconds.
#[test]
fn a_cancelled_load_gives_no_scene() {
    let dir = scene_dir();
    let cancel = Cancel::new();
    assert!(Scene::load_cancellable(dir.path(), None, &cancel).is_ok());
    cancel.request();
    let err = Scene::load_cancellable(dir.path(), None, &cancel).unwrap_err();
    assert!(matches!(err, SceneError::Interrupted { .. }), "{err}");
    assert_eq!(Diagnostic::from(err).code, codes::INTERRUPTED);
    let parts = generate_parts(&SceneSpec::new(W, H, 3)).unwrap();
    let err = parts.into_scene_cancellable(None, &cancel).unwrap_err();
    assert!(matches!(err, SceneError::Interrupted { .. }), "{err}");

    let big = tempfile::tempdir().unwrap();
    big_scene::write_big_scene(big.path(), 6000, 4000, 8);
    let cancel = Cancel::new();
    let asker = cancel.clone();
    let interrupter = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(100));
        asker.request();
    });
    let loaded = Scene::load_cancellable(big.path(), None, &cancel);
    interrupter.join().unwrap();
    assert!(
        matches!(loaded, Err(SceneError::Interrupted { .. })),
        "{loaded:?}"
    );
}
