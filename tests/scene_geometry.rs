//! Geometry on known cameras: the flat-ground model against closed-form distances,
//! projection round trips, and depth-based back-projection agreeing with the flat model.

use image::RgbImage;
use synapse::scene::{Camera, Intrinsics, Pose, SceneParts};

const K: Intrinsics = Intrinsics {
    fx: 500.0,
    fy: 500.0,
    cx: 160.0,
    cy: 120.0,
};

fn parts(pose: Pose) -> SceneParts {
    let mut p = SceneParts::new(RgbImage::new(320, 240), K, pose);
    p.terrain = vec![1; 320 * 240];
    p.terrain_classes.insert(1, "sidewalk".into());
    p
}

#[test]
fn a_pixel_below_the_horizon_lands_at_the_analytic_distance() {
    let pose = Pose {
        height: 1.5,
        pitch_deg: 10.0,
        roll_deg: 0.0,
    };
    let scene = parts(pose).into_scene(None).unwrap();
    for v in [130u32, 160, 200, 239] {
        // On the principal column the ray is depressed by pitch + atan((v - cy) / fy).
        let angle = 10f32.to_radians() + ((v as f32 - K.cy) / K.fy).atan();
        let expected = 1.5 / angle.tan();
        let [x, y] = scene.ground_point(160, v).unwrap();
        assert!(
            (x - expected).abs() < 1e-3 * expected,
            "row {v}: {x} vs {expected}"
        );
        assert!(y.abs() < 1e-4);
    }
}

#[test]
fn columns_left_of_centre_land_to_the_left() {
    let scene = parts(Pose {
        height: 1.2,
        pitch_deg: 5.0,
        roll_deg: 0.0,
    })
    .into_scene(None)
    .unwrap();
    let [x, y] = scene.ground_point(60, 200).unwrap();
    // Lateral offset is (cx - u) / fx times the optical depth; Y is positive to the left.
    let depth = scene.camera().ground_hit(60.0, 200.0).unwrap()[2];
    assert!((y - (160.0 - 60.0) / 500.0 * depth).abs() < 1e-3, "{y}");
    assert!(x > 0.0);
}

#[test]
fn rays_at_or_above_the_horizon_have_no_ground_point() {
    let scene = parts(Pose {
        height: 1.5,
        pitch_deg: 10.0,
        roll_deg: 0.0,
    })
    .into_scene(None)
    .unwrap();
    let horizon = scene.camera().horizon_row(160.0).unwrap();
    let expected = K.cy - K.fy * 10f32.to_radians().tan();
    assert!((horizon - expected).abs() < 1e-2, "{horizon} vs {expected}");
    assert!(scene
        .ground_point(160, horizon.floor() as u32 - 1)
        .is_none());
    assert!(scene.ground_point(160, 0).is_none());
    assert!(scene.ground_point(320, 239).is_none(), "off the image");
    // Just below the horizon the point is beyond the 60 m range limit: also none.
    assert!(scene.ground_point(160, horizon.ceil() as u32).is_none());
}

#[test]
fn project_inverts_ground_hit() {
    let cam = Camera::new(
        K,
        Pose {
            height: 1.4,
            pitch_deg: 12.0,
            roll_deg: 3.0,
        },
    );
    for (u, v) in [
        (10.0, 200.0),
        (160.0, 120.0),
        (300.0, 230.0),
        (80.5, 150.25),
    ] {
        let [x, y, depth] = cam.ground_hit(u, v).unwrap();
        let [pu, pv, pd] = cam.project([x, y, 0.0]).unwrap();
        assert!(
            (pu - u).abs() < 1e-2 && (pv - v).abs() < 1e-2,
            "({u},{v}) → ({pu},{pv})"
        );
        assert!((pd - depth).abs() < 1e-3 * depth);
    }
    // A point behind the camera does not project.
    assert!(cam.project([-5.0, 0.0, 0.0]).is_none());
}

#[test]
fn roll_tilts_the_horizon() {
    let cam = Camera::new(
        K,
        Pose {
            height: 1.4,
            pitch_deg: 0.0,
            roll_deg: 5.0,
        },
    );
    let (left, right) = (
        cam.horizon_row(0.0).unwrap(),
        cam.horizon_row(319.0).unwrap(),
    );
    let slope = (right - left) / 319.0;
    assert!(
        (slope.abs() - 5f32.to_radians().tan()).abs() < 1e-3,
        "{slope}"
    );
}

#[test]
fn depth_back_projection_agrees_with_the_flat_model() {
    let pose = Pose {
        height: 1.5,
        pitch_deg: 8.0,
        roll_deg: 0.0,
    };
    let flat = parts(pose).into_scene(None).unwrap();
    let cam = *flat.camera();
    let mut p = parts(pose);
    p.depth = Some(
        (0..240u32)
            .flat_map(|v| (0..320u32).map(move |u| (u, v)))
            .map(|(u, v)| cam.ground_hit(u as f32, v as f32).map_or(0.0, |g| g[2]))
            .collect(),
    );
    let with_depth = p.into_scene(None).unwrap();
    for (u, v) in [(0, 239), (160, 200), (300, 150), (40, 135)] {
        let a = flat.ground_point(u, v).unwrap();
        let b = with_depth.ground_point(u, v).unwrap();
        assert!(
            (a[0] - b[0]).abs() < 1e-2 && (a[1] - b[1]).abs() < 1e-2,
            "{a:?} vs {b:?}"
        );
    }
    // The slope of flat ground from depth is ~0.
    let slope = with_depth
        .feature(&synapse::scene::FeatureKey::Slope)
        .unwrap();
    let max = slope.iter().cloned().fold(0.0f32, f32::max);
    assert!(max < 1.0, "flat ground slope up to {max}°");
}

#[test]
fn slope_of_an_inclined_plane_is_its_angle() {
    let pose = Pose {
        height: 1.5,
        pitch_deg: 8.0,
        roll_deg: 0.0,
    };
    let cam = Camera::new(K, pose);
    for angle in [5.0f32, 10.0, 20.0] {
        // Ground rising ahead: Z = X · tan(angle); the ray hits it at t = H / (dx·tan − dz).
        let tan = angle.to_radians().tan();
        let depth: Vec<f32> = (0..240u32)
            .flat_map(|v| (0..320u32).map(move |u| (u, v)))
            .map(|(u, v)| {
                let d = cam.ray_ground(u as f32, v as f32);
                let t = 1.5 / (d[0] * tan - d[2]);
                if t > 0.0 && t < 50.0 {
                    t
                } else {
                    0.0
                }
            })
            .collect();
        let mut p = parts(pose);
        p.depth = Some(depth);
        let scene = p.into_scene(None).unwrap();
        let slope = scene.feature(&synapse::scene::FeatureKey::Slope).unwrap();
        for (u, v) in [(160usize, 200usize), (40, 230), (300, 180)] {
            let s = slope[[v, u]];
            assert!((s - angle).abs() < 0.2, "{angle}° plane at ({u},{v}): {s}");
        }
    }
}
