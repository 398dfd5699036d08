//! Loading a scene directory: reads `scene.toml` and the files it names, checks each
//! file's format and size (naming the file in every error), then validates the whole
//! through [`SceneParts::into_scene`].
//!
//! What a small file can claim is checked before it costs memory or time: the class
//! counts and knobs of the manifest before any file is read, and every image's size
//! from its header (the pixel limit, then the scene's size) before it is decoded.
//!
//! Loading can be cancelled ([`Scene::load_cancellable`]): it polls between files, while
//! decoding (see `image_io`) and every [`PIXELS_PER_POLL`] pixels of the loops over maps
//! (validation's too), and returns [`SceneError::Interrupted`], never a partial scene.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use image::{DynamicImage, RgbImage};

use super::image_io::decode_checked_cancellable;
use super::manifest::{DepthSection, Manifest, MANIFEST_VERSION};
use super::parts::{MAX_OBJECT_CLASSES, MAX_TERRAIN_CLASSES};
use super::{
    lidar, npy, ClassSet, Intrinsics, Pose, Scene, SceneError, SceneParts, PIXELS_PER_POLL,
};
use crate::cancel::Cancel;

/// The manifest's file name inside a scene directory.
pub const MANIFEST_FILE: &str = "scene.toml";

impl Scene {
    /// Loads and validates the scene in `dir`. `allowed` (the program's domain) makes any
    /// other class name an error.
    pub fn load(dir: &Path, allowed: Option<&ClassSet>) -> Result<Scene, SceneError> {
        Scene::load_cancellable(dir, allowed, &Cancel::never())
    }

    /// [`Scene::load`] that stops with [`SceneError::Interrupted`] soon after `cancel` is
    /// requested.
    pub fn load_cancellable(
        dir: &Path,
        allowed: Option<&ClassSet>,
        cancel: &Cancel,
    ) -> Result<Scene, SceneError> {
        let manifest_path = dir.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&manifest_path)
            .map_err(|e| SceneError::io(&manifest_path, e))?;
        let manifest: Manifest = toml::from_str(&text)
            .map_err(|e| SceneError::invalid(&manifest_path, e.message().to_string()))?;
        if manifest.version != MANIFEST_VERSION {
            return Err(SceneError::invalid(
                &manifest_path,
                format!(
                    "unsupported manifest version {} (this synapse reads version {MANIFEST_VERSION})",
                    manifest.version
                ),
            ));
        }
        check_manifest_limits(&manifest).map_err(|m| SceneError::invalid(&manifest_path, m))?;
        let loader = Loader {
            dir,
            manifest_path: &manifest_path,
            cancel,
        };
        loader
            .parts(&manifest)?
            .into_scene_cancellable(allowed, cancel)
            .map_err(|e| e.with_path(&manifest_path))
    }
}

/// The counts and knobs a manifest states, checked before anything they size is built:
/// 100,000 absent classes would otherwise allocate 100,000 masks.
fn check_manifest_limits(m: &Manifest) -> Result<(), String> {
    let terrains = m.terrain.classes.len();
    if terrains > MAX_TERRAIN_CLASSES {
        return Err(format!(
            "`[terrain.classes]` has {terrains} classes; a scene has at most {MAX_TERRAIN_CLASSES} \
             (the terrain map is 8-bit and keeps one id for unknown terrain)"
        ));
    }
    let o = &m.objects;
    let objects: std::collections::BTreeSet<&str> = o
        .masks
        .keys()
        .chain(o.ids.values())
        .chain(&o.absent)
        .map(String::as_str)
        .collect();
    if objects.len() > MAX_OBJECT_CLASSES {
        return Err(format!(
            "`[objects]` declares {} classes; a scene has at most {MAX_OBJECT_CLASSES}",
            objects.len()
        ));
    }
    if let Some(r) = m.depth.as_ref().and_then(|d| d.lidar.as_ref()?.fill_radius) {
        if r > lidar::MAX_FILL_RADIUS {
            return Err(format!(
                "`[depth.lidar] fill_radius` is {r}; it must be between 0 and {} pixels \
                 (the fill's work grows with the square of the radius)",
                lidar::MAX_FILL_RADIUS
            ));
        }
    }
    Ok(())
}

struct Loader<'a> {
    dir: &'a Path,
    manifest_path: &'a Path,
    cancel: &'a Cancel,
}

impl Loader<'_> {
    /// `Err(Interrupted)` once stopping was asked for.
    fn poll(&self) -> Result<(), SceneError> {
        self.cancel.check().map_err(|_| SceneError::Interrupted {
            path: self.dir.to_path_buf(),
        })
    }

    fn parts(&self, m: &Manifest) -> Result<SceneParts, SceneError> {
        let image_path = self.path(&m.image);
        let image: RgbImage = self.decode(&image_path, None)?.into_rgb8();
        let size = image.dimensions();
        let c = &m.camera;
        let intrinsics = Intrinsics {
            fx: c.fx,
            fy: c.fy,
            cx: c.cx,
            cy: c.cy,
        };
        let pose = Pose {
            height: c.height,
            pitch_deg: c.pitch,
            roll_deg: c.roll,
        };
        let mut parts = SceneParts::new(image, intrinsics, pose);

        parts.terrain = self.id_map(&m.terrain.map, size)?;
        parts.terrain_classes = self.id_table(&m.terrain.classes)?;
        parts.unknown_terrain_ids = m.terrain.unknown.clone();

        let n = size.0 as usize * size.1 as usize;
        let mut objects: BTreeMap<String, Vec<bool>> = BTreeMap::new();
        for (class, file) in &m.objects.masks {
            objects.insert(class.clone(), self.mask(file, size)?);
        }
        match (&m.objects.id_map, m.objects.ids.is_empty()) {
            (Some(file), _) => {
                let ids = self.id_map(file, size)?;
                let table = self.id_table(&m.objects.ids)?;
                let path = self.path(file);
                for (i, &id) in ids.iter().enumerate() {
                    if i % PIXELS_PER_POLL == 0 {
                        self.poll()?;
                    }
                    if id == 0 {
                        continue;
                    }
                    let class = table.get(&id).ok_or_else(|| {
                        SceneError::invalid(
                            &path,
                            format!("object id {id} is not in the manifest's `objects.ids` table"),
                        )
                    })?;
                    objects
                        .entry(class.clone())
                        .or_insert_with(|| vec![false; n])[i] = true;
                }
                for class in table.values() {
                    objects
                        .entry(class.clone())
                        .or_insert_with(|| vec![false; n]);
                }
            }
            (None, false) => {
                return Err(SceneError::invalid(
                    self.manifest_path,
                    "`objects.ids` is given without an `objects.id_map` to apply it to",
                ))
            }
            (None, true) => {}
        }
        for class in &m.objects.absent {
            if objects.contains_key(class) {
                return Err(SceneError::invalid(
                    self.manifest_path,
                    format!("the object class `{class}` is listed as absent but has a mask"),
                ));
            }
            objects.insert(class.clone(), vec![false; n]);
        }
        parts.objects = objects;

        if let Some(depth) = &m.depth {
            parts.depth = Some(self.depth(depth, size, &intrinsics)?);
        }
        if let Some(p) = &m.parking {
            if let Some(file) = &p.marks {
                parts.terrain_marks = Some(self.id_map(file, size)?);
            }
            if let Some(file) = &p.lines {
                parts.parking_lines = Some(self.mask(file, size)?);
            }
        }
        parts.traversable = m.features.traversable.clone();
        parts.max_range = m.features.max_range;
        Ok(parts)
    }

    fn path(&self, relative: &str) -> PathBuf {
        self.dir.join(relative)
    }

    fn read(&self, path: &Path) -> Result<Vec<u8>, SceneError> {
        self.poll()?;
        std::fs::read(path).map_err(|e| SceneError::io(path, e))
    }

    /// Decodes an image file; a map of the scene (`expected` = the image's size) is refused
    /// from its header when it has another size.
    fn decode(
        &self,
        path: &Path,
        expected: Option<(u32, u32)>,
    ) -> Result<DynamicImage, SceneError> {
        let bytes = self.read(path)?;
        decode_checked_cancellable(&bytes, expected, self.cancel)
            .map_err(|e| e.into_scene_error(path))
    }

    fn check_size(
        &self,
        path: &Path,
        found: (u32, u32),
        expected: (u32, u32),
    ) -> Result<(), SceneError> {
        if found == expected {
            Ok(())
        } else {
            Err(SceneError::SizeMismatch {
                path: path.to_path_buf(),
                expected,
                found,
            })
        }
    }

    /// An 8-bit single-channel map of ids.
    fn id_map(&self, file: &str, size: (u32, u32)) -> Result<Vec<u8>, SceneError> {
        let path = self.path(file);
        match self.decode(&path, Some(size))? {
            DynamicImage::ImageLuma8(img) => Ok(img.into_raw()),
            other => Err(SceneError::invalid(
                &path,
                format!(
                    "an id map must be an 8-bit grayscale image, this one is {:?}",
                    other.color()
                ),
            )),
        }
    }

    /// A binary mask: any non-zero value is inside.
    fn mask(&self, file: &str, size: (u32, u32)) -> Result<Vec<bool>, SceneError> {
        let path = self.path(file);
        let img = self.decode(&path, Some(size))?;
        self.convert(&img.into_luma8().into_raw(), |v| v != 0)
    }

    /// `f` of every value of a decoded map, polling the cancel between pieces.
    fn convert<T, U>(&self, values: &[T], f: impl Fn(T) -> U) -> Result<Vec<U>, SceneError>
    where
        T: Copy,
    {
        let mut out = Vec::with_capacity(values.len());
        for piece in values.chunks(PIXELS_PER_POLL) {
            self.poll()?;
            out.extend(piece.iter().map(|&v| f(v)));
        }
        Ok(out)
    }

    fn id_table(
        &self,
        table: &BTreeMap<String, String>,
    ) -> Result<BTreeMap<u8, String>, SceneError> {
        table
            .iter()
            .map(|(id, name)| {
                id.trim()
                    .parse::<u8>()
                    .map(|id| (id, name.clone()))
                    .map_err(|_| {
                        SceneError::invalid(
                            self.manifest_path,
                            format!("`{id}` is not a class id (expected an integer 0–255)"),
                        )
                    })
            })
            .collect()
    }

    fn depth(
        &self,
        d: &DepthSection,
        size: (u32, u32),
        k: &Intrinsics,
    ) -> Result<Vec<f32>, SceneError> {
        let given = [d.png_mm.is_some(), d.npy.is_some(), d.lidar.is_some()];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(SceneError::invalid(
                self.manifest_path,
                "`[depth]` must name exactly one of `png_mm`, `npy` or `lidar`",
            ));
        }
        if let Some(file) = &d.png_mm {
            let path = self.path(file);
            return match self.decode(&path, Some(size))? {
                DynamicImage::ImageLuma16(img) => {
                    self.convert(&img.into_raw(), |mm| mm as f32 / 1000.0)
                }
                other => Err(SceneError::invalid(
                    &path,
                    format!(
                        "a depth PNG must be 16-bit grayscale in millimetres, this one is {:?}",
                        other.color()
                    ),
                )),
            };
        }
        if let Some(file) = &d.npy {
            let path = self.path(file);
            let arr =
                npy::parse_npy(&self.read(&path)?).map_err(|e| SceneError::invalid(&path, e))?;
            let dim = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
            self.check_size(&path, (dim(arr.cols), dim(arr.rows)), size)?;
            return Ok(arr.data);
        }
        match &d.lidar {
            Some(l) => {
                let scan_path = self.path(&l.scan);
                let points = lidar::parse_scan(&self.read(&scan_path)?)
                    .map_err(|e| SceneError::invalid(&scan_path, e))?;
                let ext_path = self.path(&l.extrinsics);
                let text = String::from_utf8(self.read(&ext_path)?)
                    .map_err(|_| SceneError::invalid(&ext_path, "not UTF-8 text"))?;
                let ext = lidar::Extrinsics::parse(&text)
                    .map_err(|e| SceneError::invalid(&ext_path, e))?;
                let radius = l.fill_radius.unwrap_or(lidar::DEFAULT_FILL_RADIUS);
                self.poll()?;
                Ok(lidar::depth_map(&points, &ext, k, size.0, size.1, radius))
            }
            None => Err(SceneError::invalid(
                self.manifest_path,
                "`[depth]` is empty",
            )),
        }
    }
}
