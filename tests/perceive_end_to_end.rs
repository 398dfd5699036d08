//! Each model kind end to end: image → ONNX Runtime → scene directory → scene loader.
//!
//! The tiny models in `tests/models/` (made by `make_models.py`) compute their outputs
//! from the pixel colours, so every map the loader reads back is predictable.

mod perceive_support;

use std::path::Path;

use image::RgbImage;
use synapse::perceive::{CameraConfig, Perceiver, PerceptionConfig};
use synapse::scene::{ClassSet, FeatureKey, Scene};
use tempfile::TempDir;

use perceive_support::*;

/// Perceives `image` with the config `body` and loads the written scene back.
fn perceive(body: &str, image: RgbImage) -> Option<(Scene, TempDir)> {
    let lib = ort_library()?;
    let dir = TempDir::new().unwrap();
    let cfg_path = dir.path().join("perception.toml");
    let config = PerceptionConfig::parse(&config_text(&lib, body), &cfg_path).unwrap();
    let mut perceiver = Perceiver::new(config).unwrap();
    let perception = perceiver.perceive(image, &CameraConfig::default()).unwrap();
    let scene_dir = dir.path().join("scene");
    perception.into_scene().unwrap().write(&scene_dir).unwrap();
    let scene = Scene::load(&scene_dir, None).unwrap();
    Some((scene, dir))
}

fn terrain_at(scene: &Scene, x: u32, y: u32) -> Option<&str> {
    let id = scene.terrain_map()[(y * scene.width() + x) as usize];
    scene.terrain_name(id)
}

fn mask_at(scene: &Scene, class: &str, x: u32, y: u32) -> bool {
    scene.object_mask(class).unwrap()[(y * scene.width() + x) as usize]
}

fn count(mask: &[bool]) -> usize {
    mask.iter().filter(|&&m| m).count()
}

const SEGMENTATION: &str = r#"
[[model]]
kind = "segmentation"
name = "terrain"
file = "SEG"
input = { width = 48, height = 32 }
terrains = { 0 = "road", 1 = "grass" }
objects = { 2 = "wall" }
"#;

#[test]
fn segmentation_gives_terrain_and_objects() {
    let body = SEGMENTATION.replace("SEG", &model("seg.onnx"));
    let Some((scene, _dir)) = perceive(&body, test_image()) else {
        return;
    };
    assert_eq!((scene.width(), scene.height()), (96, 64));
    let names: Vec<&str> = scene
        .terrain_classes()
        .values()
        .map(String::as_str)
        .collect();
    assert_eq!(names, ["road", "grass"]);
    // Away from the boundaries (the logits are a quarter of the image size, so borders
    // blend over a few pixels), every pixel has its colour's class.
    assert_eq!(terrain_at(&scene, 10, 50), Some("road"));
    assert_eq!(terrain_at(&scene, 60, 40), Some("grass"));
    assert_eq!(
        terrain_at(&scene, 10, 10),
        None,
        "the sky is the object wall"
    );
    assert_eq!(
        terrain_at(&scene, 90, 60),
        None,
        "black is an unmapped class"
    );
    assert!(mask_at(&scene, "wall", 10, 10));
    assert!(!mask_at(&scene, "wall", 10, 50));
    // The wall covers the top half, give or take the blended boundary row.
    let wall = count(scene.object_mask("wall").unwrap());
    assert!((96 * 30..=96 * 34).contains(&wall), "{wall}");
    // A domain that declares the classes accepts the scene.
    let domain = ClassSet::new(["wall", "person"], ["road", "grass", "tiles"]);
    let dir = _dir.path().join("scene");
    Scene::load(&dir, Some(&domain)).unwrap();
    let narrow = ClassSet::new(["person"], ["road", "grass"]);
    assert!(Scene::load(&dir, Some(&narrow)).is_err());
}

#[test]
fn u8_nhwc_input_at_native_size_is_exact() {
    let body = format!(
        r#"
[[model]]
kind = "segmentation"
file = "{}"
input = {{ dtype = "u8", layout = "nhwc", resize = "none" }}
terrains = {{ 0 = "road", 1 = "grass", 2 = "sky" }}
"#,
        model("seg_u8_nhwc.onnx")
    );
    let image = test_image();
    let Some((scene, _dir)) = perceive(&body, image.clone()) else {
        return;
    };
    for (x, y, px) in image.enumerate_pixels() {
        let want = match *px {
            RED => Some("road"),
            GREEN => Some("grass"),
            BLUE => Some("sky"),
            _ => None,
        };
        assert_eq!(terrain_at(&scene, x, y), want, "pixel {x},{y}");
    }
}

fn detection_config(extra: &str, resize: &str) -> String {
    format!(
        r#"
[[model]]
kind = "detection"
file = "{}"
input = {{ width = 64, height = 64, resize = "{resize}" }}
{extra}
[model.classes.person]
id = 0
score_threshold = 0.2
[model.classes.car]
id = 1
"#,
        model("det.onnx")
    )
}

#[test]
fn detection_boxes_become_masks_with_thresholds_and_nms() {
    let Some((scene, _dir)) = perceive(&detection_config("", "stretch"), test_image()) else {
        return;
    };
    // person: the box (0.25, 0.5)–(0.5, 1.0) of a 96×64 image is x 24..48, y 32..64; its
    // score is the mean red (≈ 0.30 here), above person's 0.2.
    let person = scene.object_mask("person").unwrap();
    assert_eq!(count(person), 24 * 32);
    assert!(mask_at(&scene, "person", 24, 32) && mask_at(&scene, "person", 47, 63));
    assert!(!mask_at(&scene, "person", 23, 40) && !mask_at(&scene, "person", 48, 40));
    // car: the 0.9 box (0.6, 0.1)–(0.9, 0.4) = x 57.6..86.4, y 6.4..25.6, i.e. columns
    // 58..=85 and rows 6..=25 by pixel centres; the 0.8 box overlapping it is suppressed
    // (it would reach row 26), and the 0.1 box in the corner is below the threshold.
    let car = scene.object_mask("car").unwrap();
    assert_eq!(count(car), 28 * 20);
    assert!(mask_at(&scene, "car", 58, 6) && mask_at(&scene, "car", 85, 25));
    assert!(!mask_at(&scene, "car", 70, 26));
    assert!(!mask_at(&scene, "person", 2, 2));
}

#[test]
fn detection_without_nms_keeps_overlapping_boxes() {
    let Some((scene, _dir)) = perceive(
        &detection_config("nms_threshold = 1.0", "stretch"),
        test_image(),
    ) else {
        return;
    };
    assert!(mask_at(&scene, "car", 70, 26), "the 0.8 box is kept");
}

#[test]
fn detection_score_threshold_drops_a_dark_image_person() {
    // An all-green image has mean red 30/255 ≈ 0.12 < 0.2: no person.
    let image = RgbImage::from_pixel(96, 64, GREEN);
    let Some((scene, _dir)) = perceive(&detection_config("", "stretch"), image) else {
        return;
    };
    assert_eq!(
        scene.object_classes().collect::<Vec<_>>(),
        ["car", "person"]
    );
    assert!(!scene.has_class("person"), "declared but absent");
    assert!(scene.has_class("car"));
}

#[test]
fn letterboxed_boxes_map_back_through_the_padding() {
    // All red, so that the person's score (the mean red, padding included) stays high.
    let image = RgbImage::from_pixel(96, 64, RED);
    let Some((scene, _dir)) = perceive(&detection_config("", "letterbox"), image) else {
        return;
    };
    // 96×64 into 64×64 keeps the aspect: content 64×43 at y offset 10. The person box
    // (0.25, 0.5)–(0.5, 1.0) in tensor pixels is (16, 32)–(32, 64) → image x 24..48,
    // y (32 − 10)·64/43 ≈ 32.7 .. beyond the bottom (clamped).
    assert!(mask_at(&scene, "person", 24, 33) && mask_at(&scene, "person", 47, 63));
    assert!(
        !mask_at(&scene, "person", 30, 32),
        "row 32's centre is above 32.7"
    );
    assert_eq!(count(scene.object_mask("person").unwrap()), 24 * 31);
}

#[test]
fn depth_in_metres_reaches_the_scene() {
    let body = format!(
        r#"
[[model]]
kind = "depth"
file = "{}"
input = {{ resize = "none" }}
values = "metric"
"#,
        model("depth.onnx")
    );
    // Red rises along x: depth = 1 + 9 · red / 255 metres.
    let image = RgbImage::from_fn(64, 32, |x, _| image::Rgb([(x * 4) as u8, 0, 0]));
    let Some((scene, _dir)) = perceive(&body, image) else {
        return;
    };
    let depth = scene.depth_map().expect("a depth map");
    for x in 0..64u32 {
        let want = 1.0 + 9.0 * (x * 4) as f32 / 255.0;
        let got = depth[(5 * 64 + x) as usize];
        assert!((got - want).abs() <= 0.0006, "x {x}: {got} vs {want}");
    }
}

#[test]
fn relative_depth_with_scale_and_resizing() {
    let body = format!(
        r#"
[[model]]
kind = "depth"
file = "{}"
input = {{ width = 16, height = 16 }}
values = "relative"
scale = 2.0
shift = 0.5
"#,
        model("depth.onnx")
    );
    let image = RgbImage::from_pixel(40, 30, image::Rgb([255, 0, 0]));
    let Some((scene, _dir)) = perceive(&body, image) else {
        return;
    };
    // Model gives 10 everywhere; 2 · 10 + 0.5 = 20.5 m.
    assert!(scene
        .depth_map()
        .unwrap()
        .iter()
        .all(|d| (d - 20.5).abs() < 1e-3));
}

#[test]
fn all_kinds_together_feed_the_feature_fields() {
    let body = format!(
        "{}\n{}\n[[model]]\nkind = \"depth\"\nfile = \"{}\"\ninput = {{ width = 48, height = 32 }}\n\n[camera]\nheight = 1.2\npitch_deg = 20\nhfov_deg = 70\n",
        SEGMENTATION.replace("SEG", &model("seg.onnx")),
        detection_config("", "stretch"),
        model("depth.onnx")
    );
    let Some((scene, dir)) = perceive(&body, test_image()) else {
        return;
    };
    assert!(scene.has_class("road") && scene.has_class("wall") && scene.has_class("person"));
    assert!(scene.depth_map().is_some());
    assert_eq!(scene.camera().pose.height, 1.2);
    // The fields `run` evaluates come out of the perceived scene.
    let d = scene
        .feature(&FeatureKey::DistanceTo("person".into()))
        .unwrap();
    assert_eq!(d.dim(), (64, 96));
    assert_eq!(d[[50, 30]], 0.0, "on the person's box");
    let t = scene.feature(&FeatureKey::Terrain).unwrap();
    assert_eq!(t.dim(), (64, 96));
    assert!(Path::new(&dir.path().join("scene/scene.toml")).is_file());
}

#[test]
fn relative_depth_fitted_to_the_ground() {
    use synapse::scene::{Camera, Intrinsics, Pose};
    // The camera the scene will have (hfov 60° on 64 px: fx = 32 / tan 30°).
    let (w, h) = (64u32, 48u32);
    let fx = 32.0 / 30f32.to_radians().tan();
    let camera = Camera::new(
        Intrinsics {
            fx,
            fy: fx,
            cx: 31.5,
            cy: 23.5,
        },
        Pose {
            height: 1.5,
            pitch_deg: 15.0,
            roll_deg: 0.0,
        },
    );
    // Green ground whose red channel makes the depth model say half the true optical
    // depth (1 + 9·red/255 = t/2), for ground 2–12 m away; blue (unmapped terrain)
    // elsewhere, which the fit ignores.
    let truth = |x: u32, y: u32| {
        camera
            .ground_hit(x as f32, y as f32)
            .map(|g| g[2])
            .filter(|t| (2.0..=12.0).contains(t))
    };
    let image = RgbImage::from_fn(w, h, |x, y| match truth(x, y) {
        Some(t) => image::Rgb([((t / 2.0 - 1.0) * 255.0 / 9.0).round() as u8, 220, 0]),
        None => BLUE,
    });
    let body = format!(
        r#"
[camera]
height = 1.5
pitch_deg = 15
hfov_deg = 60

[[model]]
kind = "segmentation"
file = "{}"
input = {{ dtype = "u8", layout = "nhwc", resize = "none" }}
terrains = {{ 1 = "grass" }}

[[model]]
kind = "depth"
file = "{}"
input = {{ resize = "none" }}
values = "relative"
fit = "ground"
"#,
        model("seg_u8_nhwc.onnx"),
        model("depth.onnx")
    );
    let Some((scene, _dir)) = perceive(&body, image) else {
        return;
    };
    let depth = scene.depth_map().unwrap();
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            if let Some(t) = truth(x, y) {
                let d = depth[(y * w + x) as usize];
                // Red is quantised to 1/255 of 18 m (≈ 7 cm), plus the mm of depth.png.
                assert!((d - t).abs() < 0.08, "pixel {x},{y}: {d} vs {t}");
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked}");
}
