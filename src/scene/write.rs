//! Writing a scene directory that [`Scene::load`] reads back.
//!
//! Every file is written atomically: encoded in memory, written to a temporary file in the
//! same directory, then renamed over the target, so a reader never sees half a scene file.
//! Files: `image.png`, `terrain.png`, `masks/<class>.png`, `depth.png` (16-bit mm; depths
//! beyond 65.535 m or unknown are 0), `marks.png`, `lines.png`, `scene.toml`.

use std::collections::BTreeMap;
use std::path::Path;

use image::{ImageBuffer, ImageFormat, Luma};

use super::load::MANIFEST_FILE;
use super::manifest::*;
use super::{Scene, SceneError};

impl Scene {
    /// Writes the scene into `dir` (created if needed) as PNG maps and a `scene.toml`.
    pub fn write(&self, dir: &Path) -> Result<(), SceneError> {
        std::fs::create_dir_all(dir.join("masks")).map_err(|e| SceneError::io(dir, e))?;
        let (w, h) = (self.width, self.height);
        write_png(dir, "image.png", &self.image)?;
        write_png(dir, "terrain.png", &gray(w, h, self.terrain.clone()))?;

        let mut masks = BTreeMap::new();
        let mut absent = Vec::new();
        for (class, mask) in &self.objects {
            if !mask.iter().any(|&m| m) {
                absent.push(class.clone());
                continue;
            }
            let file = format!("masks/{class}.png");
            write_png(dir, &file, &gray(w, h, binary(mask)))?;
            masks.insert(class.clone(), file);
        }
        let depth = match &self.depth {
            Some(d) => {
                let mm: Vec<u16> = d
                    .iter()
                    .map(|&m| {
                        let mm = (m * 1000.0).round();
                        if mm.is_finite() && (1.0..=65535.0).contains(&mm) {
                            mm as u16
                        } else {
                            0
                        }
                    })
                    .collect();
                let img: ImageBuffer<Luma<u16>, Vec<u16>> = ImageBuffer::from_raw(w, h, mm)
                    .ok_or_else(|| SceneError::invalid(dir, "depth map has the wrong size"))?;
                write_png(dir, "depth.png", &img)?;
                Some(DepthSection {
                    png_mm: Some("depth.png".into()),
                    ..DepthSection::default()
                })
            }
            None => None,
        };
        let mut parking = ParkingSection::default();
        if let Some(m) = &self.terrain_marks {
            write_png(dir, "marks.png", &gray(w, h, m.clone()))?;
            parking.marks = Some("marks.png".into());
        }
        if let Some(m) = &self.parking_lines {
            write_png(dir, "lines.png", &gray(w, h, binary(m)))?;
            parking.lines = Some("lines.png".into());
        }
        let traversable: Vec<String> = self
            .terrain_classes
            .iter()
            .filter(|(id, _)| self.traversable[**id as usize])
            .map(|(_, n)| n.clone())
            .collect();
        let all_traversable = traversable.len() == self.terrain_classes.len();
        let k = &self.camera.intrinsics;
        let pose = &self.camera.pose;
        let unknown: Vec<u8> = (0..=255u8)
            .filter(|id| self.terrain.contains(id) && !self.terrain_classes.contains_key(id))
            .collect();
        let manifest = Manifest {
            version: MANIFEST_VERSION,
            image: "image.png".into(),
            camera: CameraSection {
                fx: k.fx,
                fy: k.fy,
                cx: k.cx,
                cy: k.cy,
                height: pose.height,
                pitch: pose.pitch_deg,
                roll: pose.roll_deg,
            },
            terrain: TerrainSection {
                map: "terrain.png".into(),
                classes: self
                    .terrain_classes
                    .iter()
                    .map(|(id, n)| (id.to_string(), n.clone()))
                    .collect(),
                unknown: (!unknown.is_empty()).then_some(unknown),
            },
            objects: ObjectsSection {
                masks,
                id_map: None,
                ids: BTreeMap::new(),
                absent,
            },
            depth,
            parking: (parking.marks.is_some() || parking.lines.is_some()).then_some(parking),
            features: FeaturesSection {
                traversable: (!all_traversable).then_some(traversable),
                max_range: (self.max_range != super::DEFAULT_MAX_RANGE_M).then_some(self.max_range),
            },
        };
        let text = toml::to_string(&manifest).map_err(|e| {
            SceneError::invalid(
                &dir.join(MANIFEST_FILE),
                format!("cannot encode the manifest: {e}"),
            )
        })?;
        write_atomic(&dir.join(MANIFEST_FILE), text.as_bytes())
    }
}

fn gray(w: u32, h: u32, data: Vec<u8>) -> ImageBuffer<Luma<u8>, Vec<u8>> {
    // Every map has exactly w·h values (a scene invariant), so this cannot fail; an empty
    // image is the harmless fallback.
    ImageBuffer::from_raw(w, h, data).unwrap_or_else(|| ImageBuffer::new(0, 0))
}

fn binary(mask: &[bool]) -> Vec<u8> {
    mask.iter().map(|&m| if m { 255 } else { 0 }).collect()
}

/// Encodes an image as PNG and writes it atomically.
fn write_png<P, C>(dir: &Path, file: &str, img: &ImageBuffer<P, C>) -> Result<(), SceneError>
where
    P: image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
    C: std::ops::Deref<Target = [P::Subpixel]>,
{
    let path = dir.join(file);
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, ImageFormat::Png)
        .map_err(|e| SceneError::invalid(&path, format!("cannot encode PNG: {e}")))?;
    write_atomic(&path, bytes.get_ref())
}

/// [`crate::fsutil::write_atomic`], with the scene's error type.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SceneError> {
    // A scene directory is the command's own output; its files have no other names to
    // keep in step with.
    crate::fsutil::write_atomic(path, bytes)
        .map(|_| ())
        .map_err(|e| SceneError::io(path, e))
}
