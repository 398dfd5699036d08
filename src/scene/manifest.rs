//! The `scene.toml` manifest: its serde model. Paths are relative to the scene directory.
//! The format is documented in `docs/scene-format.md`; unknown keys are errors so that a
//! typo never silently drops a map.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The manifest's current (and only) version.
pub const MANIFEST_VERSION: u32 = 1;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    #[serde(default = "default_version")]
    pub version: u32,
    pub image: String,
    pub camera: CameraSection,
    pub terrain: TerrainSection,
    #[serde(default, skip_serializing_if = "ObjectsSection::is_empty")]
    pub objects: ObjectsSection,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<DepthSection>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parking: Option<ParkingSection>,
    #[serde(default, skip_serializing_if = "FeaturesSection::is_empty")]
    pub features: FeaturesSection,
}

fn default_version() -> u32 {
    MANIFEST_VERSION
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    /// Metres above the ground.
    pub height: f32,
    /// Degrees, positive looks down.
    pub pitch: f32,
    /// Degrees about the optical axis.
    #[serde(default)]
    pub roll: f32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSection {
    /// 8-bit grayscale PNG of terrain ids.
    pub map: String,
    /// Id (as a string key) → terrain class name.
    pub classes: BTreeMap<String, String>,
    /// Ids meaning "unknown"; default 0 and 255 unless used by a class.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unknown: Option<Vec<u8>>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectsSection {
    /// Object class → binary mask PNG (non-zero = object).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub masks: BTreeMap<String, String>,
    /// An 8-bit instance or class id map (0 = no object) …
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id_map: Option<String>,
    /// … and its id → class table (several ids may name one class).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub ids: BTreeMap<String, String>,
    /// Classes declared but absent from this scene (their distances are +infinity).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub absent: Vec<String>,
}

impl ObjectsSection {
    fn is_empty(&self) -> bool {
        self.masks.is_empty()
            && self.id_map.is_none()
            && self.ids.is_empty()
            && self.absent.is_empty()
    }
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthSection {
    /// 16-bit grayscale PNG, millimetres, 0 = no measurement.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub png_mm: Option<String>,
    /// `.npy` float32/float64 array in metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub npy: Option<String>,
    /// A LiDAR scan projected with a calibration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lidar: Option<LidarSection>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LidarSection {
    /// float32 little-endian (x, y, z, intensity) records in the LiDAR frame.
    pub scan: String,
    /// Extrinsics YAML (LiDAR/base frame → camera), in the calibration format of the
    /// paper's robot.
    pub extrinsics: String,
    /// Radius in pixels of the nearest-point fill that densifies the projected scan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_radius: Option<u32>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParkingSection {
    /// 8-bit terrain-mark id map (0 = no mark).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marks: Option<String>,
    /// Binary mask of painted parking lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lines: Option<String>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeaturesSection {
    /// Terrain classes a robot may drive on (default: all terrain classes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traversable: Option<Vec<String>>,
    /// Ground points beyond this many metres count as no ground point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_range: Option<f32>,
}

impl FeaturesSection {
    fn is_empty(&self) -> bool {
        self.traversable.is_none() && self.max_range.is_none()
    }
}
