//! Perception: from a photo to a scene, by running ONNX models through ONNX Runtime.
//!
//! Takes an RGB image and a [`PerceptionConfig`] (`perception.toml`, see
//! `docs/perception.md`): semantic segmentation, object detection and monocular depth
//! models with their pre-processing; produces [`SceneParts`] — terrain map, object masks,
//! depth, camera — that [`SceneParts::into_scene`] validates and `Scene::write` stores.
//!
//! Pipeline per model: [`preprocess`] (resize, layout, dtype, normalisation, checked
//! against the model's declared input) → ONNX Runtime → [`outputs`] (any numeric tensor as
//! `f32`) → [`segmentation`] / [`detection`] / [`depth`] (back to image pixels through the
//! [`frame::Frame`] of the resize) → [`merge`] (several models into one scene's maps).
//! Terrain ids are 1, 2, … in order of first mention; 255 is unknown terrain.
//!
//! Invariants: nothing here panics on a bad model, config or library (the library is
//! loaded under `catch_unwind`, see [`runtime`]); every class name in the output is one
//! the config declares, and every declared object is in the scene (empty mask = absent).

pub mod camera;
pub mod config;
pub mod depth;
pub mod detection;
mod error;
pub mod frame;
pub mod merge;
pub mod outputs;
pub mod preprocess;
pub mod resample;
pub mod runtime;
pub mod segmentation;

use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

use image::RgbImage;
use merge::Merged;
use ort::session::{Session, SessionOutputs};

use crate::scene::image_io::decode_checked;
use crate::scene::{Camera, Scene, SceneParts, DEFAULT_MAX_RANGE_M};

pub use camera::ResolvedCamera;
pub use config::{CameraConfig, ModelConfig, PerceptionConfig};
pub use error::{PerceiveError, ONNXRUNTIME_VERSION};
use preprocess::InputTensor;

/// Terrain id for pixels no model gives a terrain to.
pub const UNKNOWN_TERRAIN: u8 = 255;

/// Loaded models, ready to run on any number of images.
pub struct Perceiver {
    camera: CameraConfig,
    models: Vec<LoadedModel>,
    terrain_ids: BTreeMap<String, u8>,
}

struct LoadedModel {
    name: String,
    config: ModelConfig,
    session: Session,
}

/// How long one model took on one image.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelTiming {
    pub model: String,
    pub kind: &'static str,
    /// ONNX Runtime's `run` alone.
    pub inference: Duration,
    /// Pre-processing, inference and post-processing.
    pub total: Duration,
}

/// What perception made of one image.
#[derive(Debug, Clone)]
pub struct Perception {
    pub parts: SceneParts,
    pub camera: ResolvedCamera,
    pub timings: Vec<ModelTiming>,
}

impl Perception {
    /// Validates the parts as a scene.
    pub fn into_scene(self) -> Result<Scene, PerceiveError> {
        Ok(self.parts.into_scene(None)?)
    }
}

/// Reads a PNG or JPEG as RGB.
pub fn read_image(path: &Path) -> Result<RgbImage, PerceiveError> {
    let bytes = std::fs::read(path).map_err(|e| PerceiveError::io(path, e))?;
    // The header's pixel count is checked before the pixels are allocated.
    let img = decode_checked(&bytes, None).map_err(|e| PerceiveError::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(img.to_rgb8())
}

impl Perceiver {
    /// Loads ONNX Runtime (the config's `runtime.library`, else `ORT_DYLIB_PATH`) and every
    /// model.
    pub fn new(config: PerceptionConfig) -> Result<Perceiver, PerceiveError> {
        let env_value = std::env::var(runtime::ORT_DYLIB_ENV).ok();
        let library =
            runtime::resolve_library(config.runtime.library.as_deref(), env_value.as_deref())?;
        let env = runtime::environment(&library)?;
        let mut terrain_ids = BTreeMap::new();
        let mut next_id = 1u8;
        let mut models = Vec::with_capacity(config.models.len());
        for m in config.models {
            if let ModelConfig::Segmentation(s) = &m {
                let mut by_index: Vec<(usize, &String)> = s
                    .terrains
                    .iter()
                    .filter_map(|(i, n)| i.parse().ok().map(|i| (i, n)))
                    .collect();
                by_index.sort();
                for (_, name) in by_index {
                    if !terrain_ids.contains_key(name) {
                        if next_id == UNKNOWN_TERRAIN {
                            return Err(PerceiveError::model(
                                &m.display_name(),
                                "maps more than 254 terrains; a scene's terrain map has 254 class ids",
                            ));
                        }
                        terrain_ids.insert(name.clone(), next_id);
                        next_id += 1;
                    }
                }
            }
            let session = runtime::open_session(&env, m.file(), config.runtime.threads)?;
            models.push(LoadedModel {
                name: m.display_name(),
                config: m,
                session,
            });
        }
        Ok(Perceiver {
            camera: config.camera,
            models,
            terrain_ids,
        })
    }

    /// Runs every model on the image. `camera` overrides the config's `[camera]` values.
    pub fn perceive(
        &mut self,
        image: RgbImage,
        camera: &CameraConfig,
    ) -> Result<Perception, PerceiveError> {
        let (w, h) = image.dimensions();
        if w == 0 || h == 0 {
            return Err(PerceiveError::Image {
                path: "<image>".into(),
                message: "the image has no pixels".into(),
            });
        }
        let n = w as usize * h as usize;
        let cam = camera::resolve(&self.camera.overridden_by(camera), w, h);
        let mut merged = Merged::new(n);
        let mut timings = Vec::new();
        for m in &mut self.models {
            let start = Instant::now();
            let inference = run_model(m, &image, &self.terrain_ids, &mut merged)?;
            timings.push(ModelTiming {
                model: m.name.clone(),
                kind: m.config.kind(),
                inference,
                total: start.elapsed(),
            });
        }
        if let Some(p) = merged.pending_fit.take() {
            let camera = Camera::new(cam.intrinsics, cam.pose);
            let range = cam.max_range.unwrap_or(DEFAULT_MAX_RANGE_M);
            let ground = merged.ground_depths(&camera, w, range);
            let (scale, shift) = depth::fit(&p.model, p.values, &p.raw, &ground)?;
            merged.depth = Some(depth::to_metres(p.values, &p.raw, scale, shift));
        }
        let mut parts = SceneParts::new(image, cam.intrinsics, cam.pose);
        parts.terrain = merged.terrain;
        parts.terrain_classes = self
            .terrain_ids
            .iter()
            .map(|(name, id)| (*id, name.clone()))
            .collect();
        parts.unknown_terrain_ids = Some(vec![0, UNKNOWN_TERRAIN]);
        parts.objects = merged.objects;
        parts.depth = merged.depth;
        parts.max_range = cam.max_range;
        Ok(Perception {
            parts,
            camera: cam,
            timings,
        })
    }
}

/// Runs one model and merges its result; returns the inference time.
fn run_model(
    m: &mut LoadedModel,
    image: &RgbImage,
    terrain_ids: &BTreeMap<String, u8>,
    merged: &mut Merged,
) -> Result<Duration, PerceiveError> {
    let (w, h) = image.dimensions();
    let name = m.name.clone();
    let input_cfg = m.config.input().clone();
    let plan = preprocess::plan_input(&name, &m.session, &input_cfg, w, h)?;
    let (tensor, frame) = preprocess::make_input(image, &input_cfg, &plan)?;
    let start = Instant::now();
    let run_err = |e: ort::Error| {
        PerceiveError::model(
            &name,
            format!(
                "ONNX Runtime could not run it: {}",
                first_line(&e.to_string())
            ),
        )
    };
    let outputs: SessionOutputs<'_> = match tensor {
        InputTensor::F32(t) => m.session.run(ort::inputs![plan.name.as_str() => t]),
        InputTensor::U8(t) => m.session.run(ort::inputs![plan.name.as_str() => t]),
    }
    .map_err(run_err)?;
    let inference = start.elapsed();
    match &m.config {
        ModelConfig::Segmentation(s) => {
            let out = outputs::output(&name, &outputs, s.output.as_deref(), 0)?;
            let map = segmentation::class_map(&name, &out, s.output_layout, &frame)?;
            if let Some(nc) = map.num_classes {
                let mapped = s.terrains.keys().chain(s.objects.keys());
                if let Some(k) = mapped
                    .filter_map(|k| k.parse::<usize>().ok())
                    .find(|&k| k >= nc)
                {
                    return Err(PerceiveError::model(
                        &name,
                        format!(
                            "perception.toml maps class index {k} but the model gives {nc} classes (0..{})",
                            nc - 1
                        ),
                    ));
                }
            }
            merged.add_segmentation(s, &map, terrain_ids);
        }
        ModelConfig::Detection(d) => {
            if outputs.len() < 2 {
                let names: Vec<String> = outputs.keys().map(|k| format!("`{k}`")).collect();
                return Err(PerceiveError::model(
                    &name,
                    format!(
                        "has {} output ({}); a detector gives boxes, scores and class ids (or boxes and per-class scores)",
                        outputs.len(),
                        names.join(", ")
                    ),
                ));
            }
            let boxes = outputs::output(&name, &outputs, d.outputs.boxes.as_deref(), 0)?;
            let scores = outputs::output(&name, &outputs, d.outputs.scores.as_deref(), 1)?;
            let classes = if d.outputs.classes.is_some() || outputs.len() > 2 {
                Some(outputs::output(
                    &name,
                    &outputs,
                    d.outputs.classes.as_deref(),
                    2,
                )?)
            } else {
                None
            };
            let dets = detection::detections(&name, d, &boxes, &scores, classes.as_ref(), &frame)?;
            for (object, mask) in detection::masks(d, &dets, w, h) {
                merged.add_object(&object, mask);
            }
        }
        ModelConfig::Depth(d) => {
            let out = outputs::output(&name, &outputs, d.output.as_deref(), 0)?;
            let raw = depth::sample(&name, &out, &frame)?;
            if d.fit.is_some() {
                merged.pending_fit = Some(merge::PendingFit {
                    model: name.clone(),
                    values: d.values,
                    raw,
                });
            } else {
                let scale = d.scale.unwrap_or(1.0);
                merged.depth = Some(depth::to_metres(d.values, &raw, scale, d.shift));
            }
        }
    }
    Ok(inference)
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or(s).trim().to_string()
}
