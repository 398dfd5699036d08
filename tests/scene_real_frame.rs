//! The real camera frame with its LiDAR scan (`../shared/data/synapse-frame/`): the scan
//! projected with the robot's calibration must land plausibly in the image.
//! Skips with a message when the data is absent. Set `SYNAPSE_OVERLAY_DIR` to keep the
//! overlay PNG of projected points for a person to look at.

use std::path::{Path, PathBuf};

use image::{Rgb, RgbImage};
use synapse::scene::lidar::{self, Extrinsics};

const EXTRINSICS: &str = "calib/robot_calib__jackal_baselink_to_zed_left_extrinsics.yaml";
const INTRINSICS: &str = "calib/robot_calib__jackal_zed_left_rect_intrinsics_540.yaml";

fn frame_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/synapse-frame");
    let dir = if dir.exists() {
        dir
    } else {
        PathBuf::from("/work/shared/data/synapse-frame")
    };
    if dir.join("000000.bin").exists() {
        Some(dir)
    } else {
        println!(
            "skipping: the real frame data is not present at {}",
            dir.display()
        );
        None
    }
}

fn colour(depth: f32) -> Rgb<u8> {
    // Near red → far blue, 0–20 m.
    let t = (depth / 20.0).clamp(0.0, 1.0);
    Rgb([
        (255.0 * (1.0 - t)) as u8,
        (255.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8,
        (255.0 * t) as u8,
    ])
}

#[test]
fn lidar_projects_plausibly_onto_the_real_frame() {
    let Some(dir) = frame_dir() else { return };
    let image = image::open(dir.join("000000.png")).unwrap().to_rgb8();
    let (w, h) = image.dimensions();
    assert_eq!((w, h), (960, 540));
    let points = lidar::parse_scan(&std::fs::read(dir.join("000000.bin")).unwrap()).unwrap();
    assert_eq!(points.len(), 131072);
    let ext_name = std::env::var("SYNAPSE_EXTRINSICS").unwrap_or(EXTRINSICS.to_string());
    let ext = Extrinsics::parse(&std::fs::read_to_string(dir.join(&ext_name)).unwrap()).unwrap();
    let (k, size) =
        lidar::parse_intrinsics(&std::fs::read_to_string(dir.join(INTRINSICS)).unwrap()).unwrap();
    assert!(size.is_some());

    let projected = lidar::project(&points, &ext, &k, w, h);
    let mut overlay: RgbImage = image.clone();
    for p in &projected {
        let (x, y) = (p.u.round() as i64, p.v.round() as i64);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let (xx, yy) = (
                (x + dx).clamp(0, w as i64 - 1),
                (y + dy).clamp(0, h as i64 - 1),
            );
            overlay.put_pixel(xx as u32, yy as u32, colour(p.depth));
        }
    }
    let keep = std::env::var_os("SYNAPSE_OVERLAY_DIR").map(PathBuf::from);
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = keep.unwrap_or_else(|| tmp.path().to_path_buf());
    let out = out_dir.join("lidar_overlay.png");
    overlay.save(&out).unwrap();
    println!("overlay written to {}", out.display());
    // A forward camera sees a good share of a 360° scan.
    assert!(
        projected.len() > 5_000,
        "only {} points land in the image",
        projected.len()
    );
    for p in &projected {
        assert!(p.u >= -0.5 && p.v >= -0.5 && p.u < w as f32 - 0.5 && p.v < h as f32 - 0.5);
        assert!(p.depth > 0.0);
    }

    // Ground returns (LiDAR z near its minimum) must lie below the horizon and get farther
    // toward it: mean depth per band of rows increases upward.
    // The ground's height in the LiDAR frame: the median z of returns 1–3 m away.
    let mut near_z: Vec<f32> = points
        .iter()
        .filter(|p| (1.0..3.0).contains(&p.xyz[0].hypot(p.xyz[1])))
        .map(|p| p.xyz[2])
        .collect();
    near_z.sort_by(f32::total_cmp);
    let ground_z = near_z[near_z.len() / 2];
    println!("ground at z = {ground_z:.2} m in the LiDAR frame");
    let ground: Vec<_> = projected
        .iter()
        .filter(|p| (points[p.index].xyz[2] - ground_z).abs() < 0.08 && p.depth < 30.0)
        .collect();
    assert!(ground.len() > 500, "{} ground points", ground.len());
    let horizon = k.cy; // the camera is nearly level
    let below = ground.iter().filter(|p| p.v > horizon - 20.0).count();
    assert!(
        below as f32 > 0.95 * ground.len() as f32,
        "{below} of {} ground points below the horizon",
        ground.len()
    );
    let band = |lo: f32, hi: f32| {
        let ds: Vec<f32> = ground
            .iter()
            .filter(|p| p.v >= lo && p.v < hi)
            .map(|p| p.depth)
            .collect();
        ds.iter().sum::<f32>() / ds.len().max(1) as f32
    };
    let (far, mid, near) = (band(300.0, 340.0), band(380.0, 420.0), band(460.0, 540.0));
    println!(
        "mean ground depth by rows: 300–340 {far:.2} m, 380–420 {mid:.2} m, 460–540 {near:.2} m"
    );
    assert!(
        far > mid && mid > near,
        "ground depth must grow toward the horizon"
    );

    let depth = lidar::depth_map(&points, &ext, &k, w, h, lidar::DEFAULT_FILL_RADIUS);
    let measured = depth.iter().filter(|d| d.is_finite()).count();
    assert!(depth.iter().all(|&d| d.is_infinite() || d > 0.0));
    println!(
        "depth map: {measured} of {} pixels measured after filling",
        depth.len()
    );
    assert!(measured > projected.len());
}

/// The same frame as a scene directory whose depth comes from the LiDAR section of the
/// manifest: the loader's path through the scan, and ground geometry from real depth.
#[test]
fn a_lidar_scene_loads_with_plausible_ground() {
    let Some(dir) = frame_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    image::GrayImage::from_pixel(960, 540, image::Luma([255]))
        .save(tmp.path().join("terrain.png"))
        .unwrap();
    // The camera sits 0.74 m above the LiDAR, which is 0.40 m above the ground (measured
    // from the scan), pitched 1° down (the calibration's Y rotation).
    let manifest = format!(
        "image = {:?}\n[camera]\nfx = 559.844\nfy = 559.390\ncx = 489.962\ncy = 296.303\nheight = 1.14\npitch = 1.0\n\
         [terrain]\nmap = \"terrain.png\"\n[terrain.classes]\n0 = \"sidewalk\"\n\
         [depth.lidar]\nscan = {:?}\nextrinsics = {:?}\n",
        dir.join("000000.png").display().to_string(),
        dir.join("000000.bin").display().to_string(),
        dir.join(EXTRINSICS).display().to_string(),
    );
    std::fs::write(tmp.path().join("scene.toml"), manifest).unwrap();
    let scene = synapse::scene::Scene::load(tmp.path(), None).unwrap();
    let depth = scene.depth_map().unwrap();
    assert!(depth.iter().filter(|d| d.is_finite()).count() > 200_000);
    // The pavement at the bottom centre is a couple of metres ahead, on the camera's axis.
    let bottom: Vec<[f32; 2]> = (470..510)
        .filter_map(|x| scene.ground_point(x, 520))
        .collect();
    assert!(
        bottom.len() > 20,
        "{} ground points on row 520",
        bottom.len()
    );
    let mean_x = bottom.iter().map(|p| p[0]).sum::<f32>() / bottom.len() as f32;
    let mean_y = bottom.iter().map(|p| p[1]).sum::<f32>() / bottom.len() as f32;
    println!("row 520, centre: ground point ≈ ({mean_x:.2}, {mean_y:.2}) m");
    assert!(
        (1.0..5.0).contains(&mean_x) && mean_y.abs() < 1.0,
        "({mean_x}, {mean_y})"
    );
    // The pavement is nearly level. Nearest-point filling makes the LiDAR depth a staircase,
    // so slopes from two-pixel differences are noisy (about 12° median here, against ~90°
    // for walls): the bound checks the geometry is right, not that the field is smooth.
    let slope = scene.feature(&synapse::scene::FeatureKey::Slope).unwrap();
    let mut s: Vec<f32> = (440..540)
        .flat_map(|y| (200..760).map(move |x| (x, y)))
        .map(|(x, y)| slope[[y, x]])
        .collect();
    s.sort_by(f32::total_cmp);
    let median = s[s.len() / 2];
    println!("median pavement slope {median:.1}°");
    assert!(median < 20.0, "median pavement slope {median}°");
}
