//! The procedural generator: determinism, the committed example scene, and loading it
//! under the CONTINGENCY domain.

use std::path::{Path, PathBuf};

use synapse::scene::{ClassSet, FeatureKey, Scene};
use synapse::scenegen::{generate, generate_to_dir, SceneSpec};

/// Must match `CAMPUS` in `examples/gen_scene.rs`.
const CAMPUS_SPEC: (u32, u32, u64) = (960, 540, 7);

fn campus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/campus")
}

fn contingency_domain() -> ClassSet {
    ClassSet::new(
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
        ["sidewalk", "grass", "speedway", "tiles", "bricks", "road"],
    )
}

#[test]
fn the_same_seed_gives_the_same_scene_and_another_seed_does_not() {
    let a = generate(&SceneSpec::new(160, 90, 5)).unwrap();
    let b = generate(&SceneSpec::new(160, 90, 5)).unwrap();
    let c = generate(&SceneSpec::new(160, 90, 6)).unwrap();
    assert_eq!(a.image().as_raw(), b.image().as_raw());
    assert_eq!(a.terrain_map(), b.terrain_map());
    assert_eq!(a.depth_map(), b.depth_map());
    for class in a.object_classes() {
        assert_eq!(a.object_mask(class), b.object_mask(class), "{class}");
    }
    assert_ne!(a.image().as_raw(), c.image().as_raw());
}

#[test]
fn any_size_works() {
    for (w, h) in [(1, 1), (7, 3), (64, 480), (333, 111)] {
        let s = generate(&SceneSpec::new(w, h, 1)).unwrap();
        assert_eq!((s.width(), s.height()), (w, h));
    }
    assert!(generate(&SceneSpec::new(0, 10, 1)).is_err());
}

#[test]
fn regenerating_the_bundled_scene_is_byte_identical() {
    let dir = campus_dir();
    let tmp = tempfile::tempdir().unwrap();
    let (w, h, seed) = CAMPUS_SPEC;
    generate_to_dir(&SceneSpec::new(w, h, seed), tmp.path()).unwrap();
    let mut files = vec![
        "scene.toml",
        "image.png",
        "terrain.png",
        "depth.png",
        "marks.png",
        "lines.png",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    for entry in std::fs::read_dir(tmp.path().join("masks")).unwrap() {
        files.push(format!(
            "masks/{}",
            entry.unwrap().file_name().to_string_lossy()
        ));
    }
    for file in files {
        let fresh = std::fs::read(tmp.path().join(&file)).unwrap();
        let committed = std::fs::read(dir.join(&file)).unwrap_or_default();
        assert!(
            fresh == committed,
            "{file} differs from the committed example; regenerate with `cargo run --release --example gen_scene`"
        );
    }
}

#[test]
fn the_bundled_scene_loads_under_the_contingency_domain() {
    let domain = contingency_domain();
    let scene = Scene::load(&campus_dir(), Some(&domain)).unwrap();
    assert_eq!((scene.width(), scene.height()), (960, 540));
    for class in ["person", "pole", "wall", "entrance", "tree"] {
        assert!(scene.has_class(class), "{class} is visible");
    }
    assert_eq!(scene.terrain_id("sidewalk"), Some(0));
    assert!(scene.has_class("tiles") && scene.has_class("sidewalk") && scene.has_class("road"));
    // The reloaded scene matches the generated one (depth is stored exactly in mm).
    let (w, h, seed) = CAMPUS_SPEC;
    let generated = generate(&SceneSpec::new(w, h, seed)).unwrap();
    assert_eq!(scene.terrain_map(), generated.terrain_map());
    assert_eq!(scene.depth_map(), generated.depth_map());
    // Sanity of the fields a CONTINGENCY program reads: the sidewalk right in front of the
    // camera is walkable and far from the entrance.
    let way = scene.feature(&FeatureKey::InTheWay).unwrap();
    let d_entrance = scene
        .feature(&FeatureKey::DistanceTo("entrance".into()))
        .unwrap();
    assert_eq!(way[[400, 480]], 1.0);
    assert!(d_entrance[[400, 480]] > 5.0);
}

/// Writes false-colour PNGs of every field of the bundled scene into
/// `SYNAPSE_DUMP_DIR` (for people to look at): `cargo test --test scene_generator -- --ignored`.
#[test]
#[ignore]
fn dump_fields() {
    let Some(out) = std::env::var_os("SYNAPSE_DUMP_DIR").map(PathBuf::from) else {
        println!("set SYNAPSE_DUMP_DIR to write the field images");
        return;
    };
    std::fs::create_dir_all(&out).unwrap();
    let scene = Scene::load(&campus_dir(), None).unwrap();
    let keys = [
        "terrain",
        "depth",
        "slope",
        "in_the_way",
        "distance_to(person)",
        "distance_to(pole)",
        "frontal_distance(entrance)",
        "frontal_distance(person)",
        "distance_to(tiles)",
        "within_parking_lines",
        "terrain_mark",
    ];
    for key in keys {
        let field = scene.feature(&FeatureKey::parse(key).unwrap()).unwrap();
        let finite: Vec<f32> = field.iter().cloned().filter(|v| v.is_finite()).collect();
        let max = finite.iter().cloned().fold(1e-6f32, f32::max).min(30.0);
        let img = image::RgbImage::from_fn(scene.width(), scene.height(), |x, y| {
            let v = field[[y as usize, x as usize]];
            if v.is_infinite() {
                return image::Rgb([0, 0, 60]);
            }
            let t = (v / max).clamp(0.0, 1.0);
            let p = scene.image().get_pixel(x, y);
            image::Rgb([
                (255.0 * t) as u8 / 2 + p[0] / 2,
                (255.0 * (1.0 - t)) as u8 / 2 + p[1] / 2,
                p[2] / 2,
            ])
        });
        img.save(out.join(format!("{}.png", key.replace(['(', ')'], "_"))))
            .unwrap();
    }
}
