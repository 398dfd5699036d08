//! Scenes: an image plus what perception says about it, and the feature fields over it.
//!
//! Takes a scene directory (`scene.toml` manifest, see `docs/scene-format.md`) or parts
//! built in memory ([`SceneParts`], used by the generator and perception); produces a
//! validated [`Scene`] whose per-pixel feature fields ([`FeatureKey`]) are computed lazily,
//! once, and cached.
//!
//! Invariants of a [`Scene`]: every map has the image's `height × width` size (row-major,
//! index `y * width + x`); terrain ids are in the class table or in the unknown set; object
//! and terrain names are disjoint and, when the caller gave a [`ClassSet`], declared by it;
//! depths are finite and positive or `f32::INFINITY` (no measurement).

mod camera;
mod classes;
mod edt;
mod error;
mod features;
mod geometry;
pub mod image_io;
pub mod lidar;
mod load;
mod manifest;
pub mod npy;
mod parts;
mod write;
pub mod yaml;

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex, OnceLock};

use image::RgbImage;
use ndarray::Array2;

pub use camera::{Camera, Intrinsics, Pose};
pub use classes::ClassSet;
pub use edt::{squared_brute_force, Edt, RowCells};
pub use error::{ClassKind, SceneError, IN_MEMORY};
pub use features::{FeatureKey, IN_THE_WAY_OFFSET_M, PARKING_BAY_MAX_WIDTH_M};
pub use geometry::{
    GroundGrid, PolarGrid, FRONTAL_COLUMNS_PER_BIN, FRONTAL_RANGE_BIN_M, MAX_GRID_CELLS,
    MIN_CELL_M, NO_CELL,
};
pub use load::MANIFEST_FILE;
pub use parts::{
    SceneParts, FOCAL_RANGE_PX, MAX_CAMERA_HEIGHT_M, MAX_OBJECT_CLASSES, MAX_PIXELS,
    MAX_TERRAIN_CLASSES, PRINCIPAL_POINT_MARGIN,
};

use geometry::Geometry;

/// Pixels a loop over a map handles between two polls of a cancel (loading, validating):
/// a few milliseconds of work even in an unoptimised build.
const PIXELS_PER_POLL: usize = 1 << 18;

/// Ground points farther than this from the camera are treated like the sky (no ground
/// point) unless the manifest says otherwise: at that range a pixel spans metres.
pub const DEFAULT_MAX_RANGE_M: f32 = 60.0;

/// A loaded, validated scene. Cheap to share across threads; feature fields are cached.
pub struct Scene {
    width: u32,
    height: u32,
    image: RgbImage,
    camera: Camera,
    terrain: Vec<u8>,
    terrain_classes: BTreeMap<u8, String>,
    objects: BTreeMap<String, Vec<bool>>,
    /// The same masks as sorted pixel indices, so per-class work is O(object pixels).
    object_pixels: BTreeMap<String, Vec<u32>>,
    depth: Option<Vec<f32>>,
    terrain_marks: Option<Vec<u8>>,
    parking_lines: Option<Vec<bool>>,
    traversable: Vec<bool>,
    max_range: f32,
    geometry: OnceLock<Geometry>,
    cache: Mutex<HashMap<FeatureKey, Arc<Array2<f32>>>>,
}

impl Clone for Scene {
    /// Clones the data with an empty feature cache (benches use this to time cold fields).
    fn clone(&self) -> Scene {
        Scene {
            width: self.width,
            height: self.height,
            image: self.image.clone(),
            camera: self.camera,
            terrain: self.terrain.clone(),
            terrain_classes: self.terrain_classes.clone(),
            objects: self.objects.clone(),
            object_pixels: self.object_pixels.clone(),
            depth: self.depth.clone(),
            terrain_marks: self.terrain_marks.clone(),
            parking_lines: self.parking_lines.clone(),
            traversable: self.traversable.clone(),
            max_range: self.max_range,
            geometry: OnceLock::new(),
            cache: Mutex::new(HashMap::new()),
        }
    }
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("camera", &self.camera)
            .field("terrain_classes", &self.terrain_classes)
            .field("objects", &self.objects.keys().collect::<Vec<_>>())
            .field("has_depth", &self.depth.is_some())
            .finish_non_exhaustive()
    }
}

impl Scene {
    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn image(&self) -> &RgbImage {
        &self.image
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The id of a terrain class in the terrain map.
    pub fn terrain_id(&self, name: &str) -> Option<u8> {
        self.terrain_classes
            .iter()
            .find(|(_, n)| n.as_str() == name)
            .map(|(id, _)| *id)
    }

    /// The name of a terrain id, `None` for unknown ids.
    pub fn terrain_name(&self, id: u8) -> Option<&str> {
        self.terrain_classes.get(&id).map(String::as_str)
    }

    /// The terrain table, id → name.
    pub fn terrain_classes(&self) -> &BTreeMap<u8, String> {
        &self.terrain_classes
    }

    /// The object classes the scene declares (present or not).
    pub fn object_classes(&self) -> impl Iterator<Item = &str> {
        self.objects.keys().map(String::as_str)
    }

    /// Whether at least one pixel shows this object or terrain class.
    pub fn has_class(&self, name: &str) -> bool {
        if let Some(pixels) = self.object_pixels.get(name) {
            return !pixels.is_empty();
        }
        match self.terrain_id(name) {
            Some(id) => self.terrain.contains(&id),
            None => false,
        }
    }

    /// The raw terrain id map, row-major.
    pub fn terrain_map(&self) -> &[u8] {
        &self.terrain
    }

    /// An object class's mask, row-major, `None` when the scene does not declare it.
    pub fn object_mask(&self, name: &str) -> Option<&[bool]> {
        self.objects.get(name).map(Vec::as_slice)
    }

    /// The measured depth map in metres (`INFINITY` = no measurement), if the scene has one.
    pub fn depth_map(&self) -> Option<&[f32]> {
        self.depth.as_deref()
    }

    /// The ground-frame point `(X, Y)` in metres seen at pixel `(x, y)`, `None` off the
    /// image, above the horizon, beyond the range limit, or without depth measurement.
    pub fn ground_point(&self, x: u32, y: u32) -> Option<[f32; 2]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        self.geometry()
            .ground_point(&self.camera, self.width as usize, x as usize, y as usize)
    }

    /// The ground grid distance fields are computed on.
    pub fn ground_grid(&self) -> GroundGrid {
        self.geometry().grid
    }

    /// A feature field of the image's size (`height` rows × `width` columns), computed on
    /// first request and cached; safe to call from several threads.
    pub fn feature(&self, key: &FeatureKey) -> Result<Arc<Array2<f32>>, SceneError> {
        if let Some(hit) = self.cache_lock().get(key) {
            return Ok(Arc::clone(hit));
        }
        // Computed without holding the lock so that other fields can be computed in
        // parallel; a race computes a field twice, and the first stored copy wins.
        let field = features::compute(self, key)?;
        let mut cache = self.cache_lock();
        Ok(Arc::clone(cache.entry(key.clone()).or_insert(field)))
    }

    fn cache_lock(&self) -> std::sync::MutexGuard<'_, HashMap<FeatureKey, Arc<Array2<f32>>>> {
        // A panic while holding the lock cannot leave the map half-updated (insertions are
        // single calls), so a poisoned lock is still usable.
        self.cache.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn geometry(&self) -> &Geometry {
        self.geometry.get_or_init(|| Geometry::compute(self))
    }

    fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }
}
