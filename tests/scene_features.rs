//! Feature fields on hand-made tiny scenes and on generated scenes checked against
//! brute-force definitions.

use image::RgbImage;
use synapse::scene::{FeatureKey, Intrinsics, Pose, Scene, SceneParts, IN_THE_WAY_OFFSET_M};
use synapse::scenegen::{generate, SceneSpec};

const W: u32 = 200;
const H: u32 = 150;
const K: Intrinsics = Intrinsics {
    fx: 150.0,
    fy: 150.0,
    cx: 100.0,
    cy: 75.0,
};
const POSE: Pose = Pose {
    height: 2.0,
    pitch_deg: 30.0,
    roll_deg: 0.0,
};

/// A camera looking down at a sidewalk; `paint` marks pixels as grass (id 2).
fn ground_scene(paint: impl Fn(u32, u32) -> bool, objects: Vec<(&str, Vec<bool>)>) -> Scene {
    let mut p = SceneParts::new(RgbImage::new(W, H), K, POSE);
    p.terrain_classes.insert(1, "sidewalk".into());
    p.terrain_classes.insert(2, "grass".into());
    p.terrain = (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .map(|(x, y)| if paint(x, y) { 2 } else { 1 })
        .collect();
    p.traversable = Some(vec!["sidewalk".into()]);
    for (name, mask) in objects {
        p.objects.insert(name.into(), mask);
    }
    p.into_scene(None).unwrap()
}

fn at(field: &ndarray::Array2<f32>, x: u32, y: u32) -> f32 {
    field[[y as usize, x as usize]]
}

#[test]
fn in_the_way_follows_the_paper_definition() {
    // Grass in the image's left third.
    let scene = ground_scene(|x, _| x < 60, vec![]);
    let way = scene.feature(&FeatureKey::InTheWay).unwrap();
    let cam = *scene.camera();
    // Reference: the predicate_library's is_in_the_way, point by point, except at the
    // border: a point off the image reads the nearest pixel in it.
    let reference = |x: u32, y: u32| -> f32 {
        let Some([gx, gy]) = scene.ground_point(x, y) else {
            return 0.0;
        };
        let d = IN_THE_WAY_OFFSET_M;
        let ok = [[d, 0.0], [-d, 0.0], [0.0, d], [0.0, -d]].iter().all(|o| {
            match cam.project([gx + o[0], gy + o[1], 0.0]) {
                Some([u, v, _]) => {
                    let u = u.round().clamp(0.0, W as f32 - 1.0);
                    let v = v.round().clamp(0.0, H as f32 - 1.0);
                    scene.terrain_map()[(v as u32 * W + u as u32) as usize] == 1
                }
                None => false,
            }
        });
        if ok {
            1.0
        } else {
            0.0
        }
    };
    let mut ones = 0;
    for y in 0..H {
        for x in 0..W {
            assert_eq!(at(&way, x, y), reference(x, y), "pixel ({x},{y})");
            ones += at(&way, x, y) as u32;
        }
    }
    assert!(ones > 1000, "a wide sidewalk has room: {ones} pixels");
    // Middle of the sidewalk: free all around.
    assert_eq!(at(&way, 140, 80), 1.0);
    // On the grass and right next to it.
    assert_eq!(at(&way, 30, 80), 0.0);
    assert_eq!(at(&way, 62, 80), 0.0);
    // At the image's bottom edge (1 m nearer is below the image) the sidewalk is in the way
    // as it is a few rows up, where the grass is more than 1 m to the side.
    assert_eq!(at(&way, 170, 149), 1.0);
    for x in 150..190 {
        for y in H - 4..H {
            assert_eq!(at(&way, x, y), at(&way, x, H - 12), "pixel ({x},{y})");
        }
    }
}

#[test]
fn objects_block_in_the_way() {
    let mut mask = vec![false; (W * H) as usize];
    for y in 70..90 {
        for x in 110..160 {
            mask[(y * W + x) as usize] = true;
        }
    }
    let free = ground_scene(|_, _| false, vec![]);
    let blocked = ground_scene(|_, _| false, vec![("person", mask)]);
    let (a, b) = (
        free.feature(&FeatureKey::InTheWay).unwrap(),
        blocked.feature(&FeatureKey::InTheWay).unwrap(),
    );
    assert_eq!(at(&a, 134, 95), 1.0);
    assert_eq!(at(&b, 134, 95), 0.0, "the person stands within 1 m");
}

/// A person standing straight ahead: a mask column block whose bottom row is `foot`.
fn person_ahead(foot: u32) -> Vec<bool> {
    let mut mask = vec![false; (W * H) as usize];
    for y in foot - 20..=foot {
        for x in 96..=104 {
            mask[(y * W + x) as usize] = true;
        }
    }
    mask
}

#[test]
fn frontal_distance_measures_along_the_viewing_direction() {
    let foot = 90;
    let scene = ground_scene(|_, _| false, vec![("person", person_ahead(foot))]);
    let frontal = scene
        .feature(&FeatureKey::FrontalDistance("person".into()))
        .unwrap();
    let person_range = scene.ground_point(100, foot).unwrap()[0];
    for y in [100u32, 120, 149] {
        let here = scene.ground_point(100, y).unwrap()[0];
        let expected = person_range - here;
        let got = at(&frontal, 100, y);
        assert!(
            (got - expected).abs() < 0.15,
            "row {y}: {got} vs {expected}"
        );
    }
    // On the person: 0. Behind it (farther), and well to the side: not in front.
    assert_eq!(at(&frontal, 100, foot - 5), 0.0);
    assert!(at(&frontal, 100, foot - 25).is_infinite());
    assert!(at(&frontal, 20, 120).is_infinite());
    // The extended-object predicate: in front within 1 m.
    let in_front_1m = |y| at(&frontal, 100, y) <= 1.0;
    assert!(in_front_1m(foot + 3));
    assert!(!in_front_1m(149));
}

#[test]
fn distance_to_uses_the_ground_contact_and_is_infinite_when_absent() {
    let foot = 90;
    let scene = ground_scene(
        |x, _| x < 20,
        vec![
            ("person", person_ahead(foot)),
            ("pole", vec![false; (W * H) as usize]),
        ],
    );
    let d = scene
        .feature(&FeatureKey::DistanceTo("person".into()))
        .unwrap();
    let contact = scene.ground_point(100, foot).unwrap();
    for (x, y) in [(100u32, 140u32), (20, 120), (180, 100), (150, 60)] {
        let p = scene.ground_point(x, y).unwrap();
        // Nearest contact point: the bottom row of the block, columns 96..=104.
        let expected = (96..=104)
            .map(|cx| scene.ground_point(cx, foot).unwrap())
            .map(|c| ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt())
            .fold(f32::INFINITY, f32::min);
        let cell = scene.ground_grid().cell;
        let got = at(&d, x, y);
        assert!(
            (got - expected).abs() <= 1.5 * cell,
            "({x},{y}): {got} vs {expected} (cell {cell})"
        );
    }
    assert!(contact[0] > 0.0);
    assert_eq!(at(&d, 100, foot - 10), 0.0, "on the person itself");
    let absent = scene
        .feature(&FeatureKey::DistanceTo("pole".into()))
        .unwrap();
    assert!(absent.iter().all(|v| v.is_infinite()));
    let undeclared = scene
        .feature(&FeatureKey::DistanceTo("car".into()))
        .unwrap();
    assert!(undeclared.iter().all(|v| v.is_infinite()));
    assert!(scene.has_class("person") && !scene.has_class("pole") && !scene.has_class("car"));
    // Terrain classes work too: the grass strip at the left.
    let grass = scene
        .feature(&FeatureKey::DistanceTo("grass".into()))
        .unwrap();
    assert_eq!(at(&grass, 10, 100), 0.0);
    assert!(at(&grass, 150, 100) > 1.0);
}

#[test]
fn fields_have_the_image_shape_and_are_cached() {
    let scene = ground_scene(|_, _| false, vec![]);
    for key in [
        "terrain",
        "depth",
        "slope",
        "in_the_way",
        "terrain_mark",
        "within_parking_lines",
        "available_parking_lines",
    ] {
        let key = FeatureKey::parse(key).unwrap();
        let a = scene.feature(&key).unwrap();
        assert_eq!(a.dim(), (H as usize, W as usize), "{key}");
        let b = scene.feature(&key).unwrap();
        assert!(std::sync::Arc::ptr_eq(&a, &b), "{key} is cached");
    }
    assert_eq!(
        FeatureKey::parse("distance_to(person)"),
        Some(FeatureKey::DistanceTo("person".into()))
    );
    assert_eq!(
        FeatureKey::parse("frontal_distance( entrance )").map(|k| k.to_string()),
        Some("frontal_distance(entrance)".into())
    );
    assert_eq!(FeatureKey::parse("distance_to()"), None);
    assert_eq!(FeatureKey::parse("colour"), None);
}

fn brute_force_distance(scene: &Scene, class: &str) -> Vec<f32> {
    // Ground contacts of a depth scene: every mask pixel's point.
    let mask = scene.object_mask(class).unwrap();
    let (w, h) = (scene.width(), scene.height());
    let contacts: Vec<[f32; 2]> = (0..w * h)
        .filter(|&i| mask[i as usize])
        .filter_map(|i| scene.ground_point(i % w, i / w))
        .collect();
    (0..w * h)
        .map(|i| {
            if mask[i as usize] {
                return 0.0;
            }
            match scene.ground_point(i % w, i / w) {
                Some(p) => contacts
                    .iter()
                    .map(|c| ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt())
                    .fold(f32::INFINITY, f32::min),
                None => f32::INFINITY,
            }
        })
        .collect()
}

#[test]
fn distance_to_matches_brute_force_on_a_generated_scene() {
    let scene = generate(&SceneSpec::new(120, 68, 11)).unwrap();
    let cell = scene.ground_grid().cell;
    for class in ["person", "pole", "car", "tree"] {
        let fast = scene
            .feature(&FeatureKey::DistanceTo(class.into()))
            .unwrap();
        let slow = brute_force_distance(&scene, class);
        for (i, (&f, &s)) in fast.iter().zip(&slow).enumerate() {
            if s.is_infinite() {
                assert!(f.is_infinite(), "{class} pixel {i}: {f} vs inf");
            } else {
                assert!(
                    (f - s).abs() <= 1.5 * cell,
                    "{class} pixel {i}: {f} vs {s} (cell {cell})"
                );
            }
        }
    }
}

#[test]
fn parking_lines_give_bays() {
    let scene = generate(&SceneSpec::new(480, 270, 3)).unwrap();
    let within = scene.feature(&FeatureKey::WithinParkingLines).unwrap();
    let avail = scene.feature(&FeatureKey::AvailableParkingLines).unwrap();
    assert!(avail.iter().all(|&v| v == 1.0));
    let n = within.iter().filter(|&&v| v == 1.0).count();
    assert!(
        n > 0 && n < within.len() / 4,
        "{n} pixels within parking lines"
    );
    let marks = scene.feature(&FeatureKey::TerrainMark).unwrap();
    assert!(marks.iter().any(|&m| m == 2.0));
}
