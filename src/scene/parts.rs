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
    IN_MEMORY, PIXELS_PER_POLL,
};
use crate::cancel::Cancel;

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
        self.into_scene_cancellable(allowed, &Cancel::never())
    }

    /// [`SceneParts::into_scene`] that stops with [`SceneError::Interrupted`] within
    /// [`PIXELS_PER_POLL`] pixels of `cancel` being requested.
    pub fn into_scene_cancellable(
        self,
        allowed: Option<&ClassSet>,
        cancel: &Cancel,
    ) -> Result<Scene, SceneError> {
        let mem = Path::new(IN_MEMORY);
        let poll = || {
            cancel.check().map_err(|_| SceneError::Interrupted {
                path: mem.to_path_buf(),
            })
        };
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
        check_camera(&self.intrinsics, &self.pose, w, h)?;
        if self.terrain_classes.len() > MAX_TERRAIN_CLASSES {
            return Err(SceneError::invalid(
                mem,
                format!(
                    "the scene has {} terrain classes; at most {MAX_TERRAIN_CLASSES} are supported",
                    self.terrain_classes.len()
                ),
            ));
        }
        if self.objects.len() > MAX_OBJECT_CLASSES {
            return Err(SceneError::invalid(
                mem,
                format!(
                    "the scene declares {} object classes; at most {MAX_OBJECT_CLASSES} are supported",
                    self.objects.len()
                ),
            ));
        }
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
        for piece in self.terrain.chunks(PIXELS_PER_POLL) {
            poll()?;
            for &t in piece {
                seen[t as usize] = true;
            }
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
        let mut depth = self.depth;
        for piece in depth.iter_mut().flat_map(|d| d.chunks_mut(PIXELS_PER_POLL)) {
            poll()?;
            for v in piece {
                if !(v.is_finite() && *v > 0.0) {
                    *v = f32::INFINITY;
                }
            }
        }
        let mut object_pixels = BTreeMap::new();
        for (name, mask) in &self.objects {
            let mut pixels = Vec::new();
            for (k, piece) in mask.chunks(PIXELS_PER_POLL).enumerate() {
                poll()?;
                let first = (k * PIXELS_PER_POLL) as u32;
                let inside = piece.iter().enumerate().filter(|(_, &m)| m);
                pixels.extend(inside.map(|(i, _)| first + i as u32));
            }
            object_pixels.insert(name.clone(), pixels);
        }
        poll()?;

        Ok(Scene {
            width: w,
            height: h,
            image: self.image,
            camera: Camera::new(self.intrinsics, self.pose),
            terrain: self.terrain,
            terrain_classes: self.terrain_classes,
            object_pixels,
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

/// The most terrain classes a scene may have: the terrain map is 8-bit, and one id is
/// left for unknown terrain (what segmentation gives sky and objects).
pub const MAX_TERRAIN_CLASSES: usize = 255;
/// The most object classes a scene may declare (present or absent): as many as an 8-bit
/// id map can name. Every declared class holds a mask of the image's size.
pub const MAX_OBJECT_CLASSES: usize = 255;

/// The image's pixel count, when a scene may have that many.
pub(crate) fn check_pixel_count(w: u32, h: u32) -> Result<usize, SceneError> {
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

/// The accepted focal lengths, pixels. Outside this range the pinhole model's rays
/// overflow or vanish in `f32` (`fx = 1e-30` puts every ray at infinity); real lenses on
/// real sensors are hundreds to a few thousand pixels.
pub const FOCAL_RANGE_PX: (f32, f32) = (1e-3, 1e6);
/// How far outside the image the principal point may lie, in image sizes: a crop of a
/// larger frame moves it outside, but not by more than a couple of widths.
pub const PRINCIPAL_POINT_MARGIN: f32 = 2.0;
/// The highest camera accepted, metres: above the largest range limit no ground point
/// is in range.
pub const MAX_CAMERA_HEIGHT_M: f32 = MAX_RANGE_LIMIT_M;

/// A number as a person would write it: `1e-30`, not thirty zeros.
fn readable(v: f32) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Checks the camera of a `w × h` image; every error names the key, its value and the
/// allowed range.
fn check_camera(k: &Intrinsics, pose: &Pose, w: u32, h: u32) -> Result<(), SceneError> {
    let mem = Path::new(IN_MEMORY);
    let bad = |key: &str, value: f32, range: String| {
        SceneError::invalid(
            mem,
            format!(
                "the camera's `{key}` is {}; it must be {range}",
                readable(value)
            ),
        )
    };
    let values = [
        ("fx", k.fx),
        ("fy", k.fy),
        ("cx", k.cx),
        ("cy", k.cy),
        ("height", pose.height),
        ("pitch", pose.pitch_deg),
        ("roll", pose.roll_deg),
    ];
    if let Some((key, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
        return Err(bad(key, *v, "a finite number".into()));
    }
    let (lo, hi) = FOCAL_RANGE_PX;
    for (key, f) in [("fx", k.fx), ("fy", k.fy)] {
        if !(lo..=hi).contains(&f) {
            return Err(bad(
                key,
                f,
                format!("a focal length between {lo} and {hi} pixels"),
            ));
        }
    }
    for (key, c, size) in [("cx", k.cx, w), ("cy", k.cy, h)] {
        let size = size as f32;
        let (lo, hi) = (
            -PRINCIPAL_POINT_MARGIN * size,
            (1.0 + PRINCIPAL_POINT_MARGIN) * size,
        );
        if !(lo..=hi).contains(&c) {
            return Err(bad(
                key,
                c,
                format!(
                    "between {lo} and {hi} pixels for this {w}×{h} image (the principal point \
                     may lie at most {PRINCIPAL_POINT_MARGIN} image sizes outside the image)"
                ),
            ));
        }
    }
    if !(pose.height > 0.0 && pose.height <= MAX_CAMERA_HEIGHT_M) {
        return Err(bad(
            "height",
            pose.height,
            format!("more than 0 and at most {MAX_CAMERA_HEIGHT_M} metres above the ground"),
        ));
    }
    if pose.pitch_deg.abs() >= 90.0 {
        return Err(bad(
            "pitch",
            pose.pitch_deg,
            "strictly between -90 and 90 degrees".into(),
        ));
    }
    if pose.roll_deg.abs() > 180.0 {
        return Err(bad(
            "roll",
            pose.roll_deg,
            "between -180 and 180 degrees".into(),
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
