//! Scenes built in memory, and the one place where a scene's invariants are checked.
//!
//! The loader, the generator and perception all build a [`SceneParts`] and call
//! [`SceneParts::into_scene`]; errors name [`IN_MEMORY`] and the loader re-labels them
//! with the file they came from.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use image::RgbImage;

use super::{
    Camera, ClassKind, ClassSet, Intrinsics, Pose, Scene, SceneError, DEFAULT_MAX_RANGE_M,
    IN_MEMORY,
};

/// Everything a scene is made of, before validation.
#[derive(Debug, Clone)]
pub struct SceneParts {
    pub image: RgbImage,
    pub intrinsics: Intrinsics,
    pub pose: Pose,
    /// Terrain id per pixel, row-major.
    pub terrain: Vec<u8>,
    /// Terrain id → class name.
    pub terrain_classes: BTreeMap<u8, String>,
    /// Ids that mean "no terrain known here" (sky, objects, unlabelled). `None`: 0 and 255,
    /// unless the class table uses them.
    pub unknown_terrain_ids: Option<Vec<u8>>,
    /// Object class → mask, row-major. A declared class with an empty mask is "absent".
    pub objects: BTreeMap<String, Vec<bool>>,
    /// Optical depth in metres; values ≤ 0 or not finite mean "no measurement".
    pub depth: Option<Vec<f32>>,
    /// PARKING: terrain-mark id per pixel (0 = no mark).
    pub terrain_marks: Option<Vec<u8>>,
    /// PARKING: painted parking-line mask.
    pub parking_lines: Option<Vec<bool>>,
    /// Terrain classes a robot may drive on; `None` means every known terrain class.
    pub traversable: Option<Vec<String>>,
    /// Ground points beyond this range (metres) count as no ground point.
    pub max_range: Option<f32>,
}

impl SceneParts {
    /// Empty parts for an image: every pixel unknown terrain, no objects, no depth.
    pub fn new(image: RgbImage, intrinsics: Intrinsics, pose: Pose) -> SceneParts {
        let n = image.width() as usize * image.height() as usize;
        SceneParts {
            image,
            intrinsics,
            pose,
            terrain: vec![255; n],
            terrain_classes: BTreeMap::new(),
            unknown_terrain_ids: None,
            objects: BTreeMap::new(),
            depth: None,
            terrain_marks: None,
            parking_lines: None,
            traversable: None,
            max_range: None,
        }
    }

    /// Validates the parts and builds the scene. `allowed` is the program's domain.
    pub fn into_scene(self, allowed: Option<&ClassSet>) -> Result<Scene, SceneError> {
        let mem = Path::new(IN_MEMORY);
        let (w, h) = self.image.dimensions();
        if w == 0 || h == 0 {
            return Err(SceneError::invalid(mem, "the image has no pixels"));
        }
        let n = check_pixel_count(w, h)?;
        let size_err = |what: &str, len: usize| {
            SceneError::invalid(
                mem,
                format!("the {what} has {len} values but the {w}×{h} image has {n} pixels"),
            )
        };
        check_camera(&self.intrinsics, &self.pose)?;
        if self.terrain.len() != n {
            return Err(size_err("terrain map", self.terrain.len()));
        }
        for (name, mask) in &self.objects {
            if mask.len() != n {
                return Err(size_err(&format!("mask of object `{name}`"), mask.len()));
            }
        }
        if let Some(d) = &self.depth {
            if d.len() != n {
                return Err(size_err("depth map", d.len()));
            }
        }
        if let Some(m) = &self.terrain_marks {
            if m.len() != n {
                return Err(size_err("terrain-mark map", m.len()));
            }
        }
        if let Some(m) = &self.parking_lines {
            if m.len() != n {
                return Err(size_err("parking-line mask", m.len()));
            }
        }

        // Names: unique, disjoint between kinds, allowed by the caller.
        let mut terrain_names = BTreeSet::new();
        for name in self.terrain_classes.values() {
            check_name(mem, name)?;
            if !terrain_names.insert(name.as_str()) {
                return Err(SceneError::invalid(
                    mem,
                    format!("the terrain class `{name}` has two ids"),
                ));
            }
        }
        for name in self.objects.keys() {
            check_name(mem, name)?;
            if terrain_names.contains(name.as_str()) {
                return Err(SceneError::invalid(
                    mem,
                    format!("`{name}` is both an object and a terrain class"),
                ));
            }
        }
        if let Some(allowed) = allowed {
            let objects = self.objects.keys().map(|n| (ClassKind::Object, n.as_str()));
            let terrains = terrain_names.iter().map(|n| (ClassKind::Terrain, *n));
            for (kind, name) in objects.chain(terrains) {
                if !allowed.contains(kind, name) {
                    return Err(SceneError::UnknownClass {
                        path: mem.to_path_buf(),
                        kind,
                        name: name.to_string(),
                        suggestion: allowed.suggest(kind, name),
                    });
                }
            }
        }

        let unknown: BTreeSet<u8> = match &self.unknown_terrain_ids {
            Some(ids) => ids.iter().copied().collect(),
            None => [0u8, 255]
                .into_iter()
                .filter(|id| !self.terrain_classes.contains_key(id))
                .collect(),
        };
        if let Some(id) = unknown
            .iter()
            .find(|id| self.terrain_classes.contains_key(id))
        {
            return Err(SceneError::invalid(
                mem,
                format!("terrain id {id} is both a class and unknown"),
            ));
        }
        let mut seen = [false; 256];
        for &t in &self.terrain {
            seen[t as usize] = true;
        }
        if let Some(id) = (0..256).find(|&id| {
            seen[id]
                && !self.terrain_classes.contains_key(&(id as u8))
                && !unknown.contains(&(id as u8))
        }) {
            return Err(SceneError::invalid(
                mem,
                format!(
                    "the terrain map uses id {id}, which is neither in the class table nor an unknown id"
                ),
            ));
        }

        let mut traversable_ids = [false; 256];
        match &self.traversable {
            None => self
                .terrain_classes
                .keys()
                .for_each(|&id| traversable_ids[id as usize] = true),
            Some(names) => {
                for name in names {
                    let id = self
                        .terrain_classes
                        .iter()
                        .find(|(_, n)| *n == name)
                        .map(|(id, _)| *id)
                        .ok_or_else(|| {
                            SceneError::invalid(
                                mem,
                                format!("the traversable terrain `{name}` is not a terrain class of the scene"),
                            )
                        })?;
                    traversable_ids[id as usize] = true;
                }
            }
        }
        let max_range = self.max_range.unwrap_or(DEFAULT_MAX_RANGE_M);
        if !(max_range > 0.0 && max_range <= MAX_RANGE_LIMIT_M) {
            return Err(SceneError::invalid(
                mem,
                format!("the range limit must be between 0 and {MAX_RANGE_LIMIT_M} metres, not {max_range}"),
            ));
        }
        let depth = self.depth.map(|mut d| {
            for v in &mut d {
                if !(v.is_finite() && *v > 0.0) {
                    *v = f32::INFINITY;
                }
            }
            d
        });

        Ok(Scene {
            width: w,
            height: h,
            image: self.image,
            camera: Camera::new(self.intrinsics, self.pose),
            terrain: self.terrain,
            terrain_classes: self.terrain_classes,
            object_pixels: self
                .objects
                .iter()
                .map(|(name, mask)| {
                    let pixels = (0..mask.len() as u32)
                        .filter(|&i| mask[i as usize])
                        .collect();
                    (name.clone(), pixels)
                })
                .collect(),
            objects: self.objects,
            depth,
            terrain_marks: self.terrain_marks,
            parking_lines: self.parking_lines,
            traversable: traversable_ids.to_vec(),
            max_range,
            geometry: OnceLock::new(),
            cache: Mutex::new(HashMap::new()),
        })
    }
}

/// The most pixels a scene may have. Pixel indices are `u32` throughout, and the feature
/// fields' vectorised loops form them in `i32`; far beyond any camera frame.
pub const MAX_PIXELS: usize = 1 << 28;

/// The image's pixel count, when a scene may have that many.
fn check_pixel_count(w: u32, h: u32) -> Result<usize, SceneError> {
    match (w as usize).checked_mul(h as usize) {
        Some(n) if n <= MAX_PIXELS => Ok(n),
        _ => Err(SceneError::invalid(
            Path::new(IN_MEMORY),
            format!(
                "the {w}×{h} image has {} pixels; scenes of more than {MAX_PIXELS} \
                 (256 megapixels) are not supported",
                w as u64 * h as u64
            ),
        )),
    }
}

/// The largest accepted range limit; keeps the frontal-distance range columns short.
const MAX_RANGE_LIMIT_M: f32 = 1000.0;

fn check_name(path: &Path, name: &str) -> Result<(), SceneError> {
    let ok = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(SceneError::invalid(
            path,
            format!("`{name}` is not a valid class name (letters, digits and `_`, not starting with a digit)"),
        ))
    }
}

fn check_camera(k: &Intrinsics, pose: &Pose) -> Result<(), SceneError> {
    let mem = Path::new(IN_MEMORY);
    let finite = [
        k.fx,
        k.fy,
        k.cx,
        k.cy,
        pose.height,
        pose.pitch_deg,
        pose.roll_deg,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !finite {
        return Err(SceneError::invalid(
            mem,
            "the camera has a value that is not a finite number",
        ));
    }
    if k.fx <= 0.0 || k.fy <= 0.0 {
        return Err(SceneError::invalid(
            mem,
            "the focal lengths fx and fy must be positive",
        ));
    }
    if pose.height <= 0.0 {
        return Err(SceneError::invalid(
            mem,
            "the camera height must be positive (metres above the ground)",
        ));
    }
    if pose.pitch_deg.abs() >= 90.0 {
        return Err(SceneError::invalid(
            mem,
            "the camera pitch must be strictly between -90 and 90 degrees",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_are_limited_to_2_to_the_28_pixels() {
        assert_eq!(check_pixel_count(1 << 14, 1 << 14).unwrap(), MAX_PIXELS);
        let err = check_pixel_count((1 << 14) + 1, 1 << 14).unwrap_err();
        assert!(err.to_string().contains("not supported"), "{err}");
        // Far beyond: no overflow.
        assert!(check_pixel_count(u32::MAX, u32::MAX).is_err());
    }
}
