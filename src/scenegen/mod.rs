//! A procedural street-scene generator: seeded, any size, flat ground.
//!
//! Takes a [`SceneSpec`]; produces a [`Scene`] (image, terrain and terrain-mark maps,
//! masks of the ten CONTINGENCY object classes, parking lines, 16-bit-exact depth, camera
//! intrinsics and pose) or writes it as a scene directory. The same spec always gives the
//! same scene, byte for byte: layout and textures come from a SplitMix64 stream and a
//! stateless hash, never from the clock or the platform.

mod layout;
mod render;
mod rng;

use std::collections::BTreeMap;
use std::path::Path;

pub use layout::{mark, terrain, Class};
pub use rng::{mix, SplitMix64};

use crate::scene::{Camera, Intrinsics, Pose, Scene, SceneError, SceneParts, IN_MEMORY};

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec {
    pub width: u32,
    pub height: u32,
    pub seed: u64,
    /// Metres above the ground.
    pub camera_height: f32,
    /// Degrees, positive looks down.
    pub pitch_deg: f32,
    /// Horizontal field of view, degrees.
    pub fov_deg: f32,
    /// Whether the scene carries its depth map (otherwise the loader uses the flat-ground
    /// model, which gives the same ground points).
    pub with_depth: bool,
}

impl SceneSpec {
    pub fn new(width: u32, height: u32, seed: u64) -> SceneSpec {
        SceneSpec {
            width,
            height,
            seed,
            camera_height: 1.4,
            pitch_deg: 6.0,
            fov_deg: 80.0,
            with_depth: true,
        }
    }

    pub fn camera(&self) -> Camera {
        let f = self.width as f32 / 2.0 / (self.fov_deg.to_radians() / 2.0).tan();
        Camera::new(
            Intrinsics {
                fx: f,
                fy: f,
                cx: (self.width as f32 - 1.0) / 2.0,
                cy: (self.height as f32 - 1.0) / 2.0,
            },
            Pose {
                height: self.camera_height,
                pitch_deg: self.pitch_deg,
                roll_deg: 0.0,
            },
        )
    }
}

/// Generates the scene's parts (for callers that want to alter them before validation).
pub fn generate_parts(spec: &SceneSpec) -> Result<SceneParts, SceneError> {
    let mem = Path::new(IN_MEMORY);
    if spec.width == 0 || spec.height == 0 || spec.width > 16384 || spec.height > 16384 {
        return Err(SceneError::invalid(
            mem,
            format!(
                "cannot generate a {}×{} scene (1–16384 pixels a side)",
                spec.width, spec.height
            ),
        ));
    }
    if !(spec.fov_deg > 1.0 && spec.fov_deg < 170.0) {
        return Err(SceneError::invalid(
            mem,
            "the field of view must be between 1 and 170 degrees",
        ));
    }
    let mut rng = SplitMix64::new(spec.seed);
    let layout = layout::Layout::random(&mut rng);
    let camera = spec.camera();
    let r = render::render(&layout, &camera, spec.width, spec.height, spec.seed);
    let mut parts = SceneParts::new(r.image, camera.intrinsics, camera.pose);
    parts.terrain = r.terrain;
    parts.terrain_classes = terrain::NAMES
        .iter()
        .map(|(id, n)| (*id, n.to_string()))
        .collect::<BTreeMap<_, _>>();
    parts.unknown_terrain_ids = Some(vec![terrain::UNKNOWN]);
    parts.objects = r.objects;
    // Quantised to millimetres as the depth PNG stores it, so a written and reloaded scene
    // has exactly the depths of the generated one.
    parts.depth = spec.with_depth.then(|| {
        r.depth
            .iter()
            .map(|&d| {
                let mm = (d * 1000.0).round();
                if mm.is_finite() && (1.0..=65535.0).contains(&mm) {
                    mm / 1000.0
                } else {
                    f32::INFINITY
                }
            })
            .collect()
    });
    parts.terrain_marks = Some(r.marks);
    parts.parking_lines = Some(r.parking_lines);
    Ok(parts)
}

/// Generates a validated scene.
pub fn generate(spec: &SceneSpec) -> Result<Scene, SceneError> {
    generate_parts(spec)?.into_scene(None)
}

/// Generates a scene and writes it as a scene directory.
pub fn generate_to_dir(spec: &SceneSpec, dir: &Path) -> Result<Scene, SceneError> {
    let scene = generate(spec)?;
    scene.write(dir)?;
    Ok(scene)
}
