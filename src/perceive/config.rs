//! `perception.toml`: which ONNX models to run, how to feed them, how to read their outputs.
//!
//! Takes the file's text; produces a validated [`PerceptionConfig`] whose model paths are
//! absolute (resolved against the file's directory). Invariants after [`PerceptionConfig::parse`]:
//! at least one model; at most one depth model; every class name is a valid identifier and
//! is used as a terrain or as an object, never both; thresholds lie in `[0, 1]`; the
//! normalisation's `std` is non-zero. The format is described in `docs/perception.md`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::PerceiveError;

/// The whole file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionConfig {
    #[serde(default)]
    pub runtime: RuntimeConfig,
    #[serde(default)]
    pub camera: CameraConfig,
    #[serde(rename = "model", default)]
    pub models: Vec<ModelConfig>,
}

/// The most intra-op threads a model may ask for. More threads than cores only add
/// contention, and ONNX Runtime starts them all when a model is opened: `threads = 100000`
/// asked the system for 100,000 threads per model.
pub const MAX_THREADS: usize = 256;

/// Where ONNX Runtime is and how many threads it may use.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuntimeConfig {
    /// Path to `libonnxruntime.so.*`; `ORT_DYLIB_PATH` is used when absent.
    pub library: Option<PathBuf>,
    /// Intra-op threads per model; ONNX Runtime's default (all cores) when absent.
    pub threads: Option<usize>,
}

/// The camera written into the scene. Every value is optional; `camera::resolve` fills in
/// the missing ones (defaults in `perceive/camera.rs`).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    pub fx: Option<f32>,
    pub fy: Option<f32>,
    pub cx: Option<f32>,
    pub cy: Option<f32>,
    /// Horizontal field of view in degrees, used for `fx`/`fy` when they are absent.
    pub hfov_deg: Option<f32>,
    /// Metres above the ground.
    pub height: Option<f32>,
    /// Degrees, positive looks down.
    pub pitch_deg: Option<f32>,
    pub roll_deg: Option<f32>,
    /// Ground points farther than this (metres) count as no ground point.
    pub max_range: Option<f32>,
}

/// One model, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ModelConfig {
    Segmentation(SegmentationConfig),
    Detection(DetectionConfig),
    Depth(DepthConfig),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    #[default]
    Nchw,
    Nhwc,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DType {
    #[default]
    F32,
    U8,
}

/// How the image is brought to the model's input size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ResizeMode {
    /// Scale each axis to the input size (the aspect ratio may change).
    #[default]
    Stretch,
    /// Scale keeping the aspect ratio and pad the rest with black, centred.
    Letterbox,
    /// Feed the image at its own size (the model must accept any size).
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ChannelOrder {
    #[default]
    Rgb,
    Bgr,
}

/// How the image becomes the model's input tensor.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputConfig {
    /// The input's name; the model's first input when absent.
    pub name: Option<String>,
    /// Input size in pixels; taken from the model when it declares a fixed size.
    pub width: Option<u32>,
    pub height: Option<u32>,
    #[serde(default)]
    pub layout: Layout,
    #[serde(default)]
    pub dtype: DType,
    #[serde(default)]
    pub resize: ResizeMode,
    #[serde(default)]
    pub channels: ChannelOrder,
    /// f32 only: `value = (pixel * scale - mean) / std` per channel, pixel in 0..=255.
    #[serde(default = "default_scale")]
    pub scale: f32,
    #[serde(default = "default_mean")]
    pub mean: [f32; 3],
    #[serde(default = "default_std")]
    pub std: [f32; 3],
}

fn default_scale() -> f32 {
    1.0 / 255.0
}
fn default_mean() -> [f32; 3] {
    [0.0; 3]
}
fn default_std() -> [f32; 3] {
    [1.0; 3]
}

impl Default for InputConfig {
    fn default() -> Self {
        InputConfig {
            name: None,
            width: None,
            height: None,
            layout: Layout::default(),
            dtype: DType::default(),
            resize: ResizeMode::default(),
            channels: ChannelOrder::default(),
            scale: default_scale(),
            mean: default_mean(),
            std: default_std(),
        }
    }
}

/// Semantic segmentation: logits `N×C×h×w` (or class ids `N×h×w`) → terrain and objects.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentationConfig {
    pub name: Option<String>,
    pub file: PathBuf,
    #[serde(default)]
    pub input: InputConfig,
    /// The output's name; the model's first output when absent.
    pub output: Option<String>,
    /// `NCHW` logits (default) or `NHWC`.
    #[serde(default)]
    pub output_layout: Layout,
    /// Model class index → domain terrain name.
    #[serde(default)]
    pub terrains: BTreeMap<String, String>,
    /// Model class index → domain object name.
    #[serde(default)]
    pub objects: BTreeMap<String, String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BoxFormat {
    #[default]
    Xyxy,
    Xywh,
    Cxcywh,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BoxUnits {
    /// Fractions of the input tensor's width and height.
    #[default]
    Normalized,
    /// Pixels of the input tensor.
    Pixels,
}

/// Output names of a detector; the model's outputs 0, 1, 2 in that order when absent.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionOutputs {
    pub boxes: Option<String>,
    pub scores: Option<String>,
    pub classes: Option<String>,
}

/// One domain object a detector reports.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectedClass {
    /// The model's class index (for an open-vocabulary detector: the prompt's index).
    pub id: i64,
    /// Overrides the model's `score_threshold` for this class.
    pub score_threshold: Option<f32>,
    /// Overrides the model's `nms_threshold` for this class.
    pub nms_threshold: Option<f32>,
}

/// Object detection: boxes, scores and class ids → one mask per domain object (the union
/// of its kept boxes).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionConfig {
    pub name: Option<String>,
    pub file: PathBuf,
    #[serde(default)]
    pub input: InputConfig,
    #[serde(default)]
    pub outputs: DetectionOutputs,
    #[serde(default)]
    pub box_format: BoxFormat,
    #[serde(default)]
    pub box_units: BoxUnits,
    /// Boxes scoring below this are dropped.
    #[serde(default = "default_score_threshold")]
    pub score_threshold: f32,
    /// A box overlapping a higher-scoring box of its class with an IoU above this is
    /// dropped (non-maximum suppression); 1 keeps every box.
    #[serde(default = "default_nms_threshold")]
    pub nms_threshold: f32,
    /// Domain object name → model class and thresholds.
    #[serde(default)]
    pub classes: BTreeMap<String, DetectedClass>,
}

// The paper's common Grounded-SAM parameters (box 0.3, NMS 0.4).
fn default_score_threshold() -> f32 {
    0.3
}
fn default_nms_threshold() -> f32 {
    0.4
}

/// What a depth model's output means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DepthValues {
    /// Metres: `depth = scale · v + shift`.
    #[default]
    Metric,
    /// Depth up to an unknown scale (needs `scale`, or `fit`): `depth = scale · v + shift`.
    Relative,
    /// Inverse depth, as relative Depth Anything exports give (needs `scale`, or `fit`):
    /// `depth = 1 / (scale · v + shift)`.
    Disparity,
}

/// Monocular depth: `N×1×h×w`, `N×h×w` or `h×w` → depth in metres per pixel.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthConfig {
    pub name: Option<String>,
    pub file: PathBuf,
    #[serde(default)]
    pub input: InputConfig,
    pub output: Option<String>,
    #[serde(default)]
    pub values: DepthValues,
    pub scale: Option<f32>,
    #[serde(default)]
    pub shift: f32,
    /// Find `scale` and `shift` per image instead of configuring them.
    pub fit: Option<DepthFit>,
}

/// How a depth model's scale and shift are found per image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DepthFit {
    /// Least squares against the flat-ground depth the camera predicts, over pixels with a
    /// known terrain (or every pixel below the horizon when no model gives terrain).
    Ground,
}

impl ModelConfig {
    /// The name errors use: the configured `name`, else the file's stem.
    pub fn display_name(&self) -> String {
        let (name, file) = match self {
            ModelConfig::Segmentation(m) => (&m.name, &m.file),
            ModelConfig::Detection(m) => (&m.name, &m.file),
            ModelConfig::Depth(m) => (&m.name, &m.file),
        };
        name.clone().unwrap_or_else(|| {
            file.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| file.display().to_string())
        })
    }

    pub fn kind(&self) -> &'static str {
        match self {
            ModelConfig::Segmentation(_) => "segmentation",
            ModelConfig::Detection(_) => "detection",
            ModelConfig::Depth(_) => "depth",
        }
    }

    pub fn file(&self) -> &Path {
        match self {
            ModelConfig::Segmentation(m) => &m.file,
            ModelConfig::Detection(m) => &m.file,
            ModelConfig::Depth(m) => &m.file,
        }
    }

    pub fn input(&self) -> &InputConfig {
        match self {
            ModelConfig::Segmentation(m) => &m.input,
            ModelConfig::Detection(m) => &m.input,
            ModelConfig::Depth(m) => &m.input,
        }
    }

    fn file_mut(&mut self) -> &mut PathBuf {
        match self {
            ModelConfig::Segmentation(m) => &mut m.file,
            ModelConfig::Detection(m) => &mut m.file,
            ModelConfig::Depth(m) => &mut m.file,
        }
    }
}

impl PerceptionConfig {
    /// Reads and validates a `perception.toml`.
    pub fn load(path: &Path) -> Result<PerceptionConfig, PerceiveError> {
        let text = std::fs::read_to_string(path).map_err(|e| PerceiveError::io(path, e))?;
        PerceptionConfig::parse(&text, path)
    }

    /// Parses and validates the text of `path`; relative paths are resolved against its
    /// directory.
    pub fn parse(text: &str, path: &Path) -> Result<PerceptionConfig, PerceiveError> {
        let mut config: PerceptionConfig =
            toml::from_str(text).map_err(|e| PerceiveError::config(path, e.message()))?;
        let base = path.parent().unwrap_or(Path::new(""));
        for m in &mut config.models {
            let f = m.file_mut();
            if f.is_relative() {
                *f = base.join(&*f);
            }
        }
        if let Some(lib) = &mut config.runtime.library {
            if lib.is_relative() {
                *lib = base.join(&*lib);
            }
        }
        config.validate(path)?;
        Ok(config)
    }

    fn validate(&self, path: &Path) -> Result<(), PerceiveError> {
        let err = |m: String| PerceiveError::config(path, m);
        if self.models.is_empty() {
            return Err(err("no models: add at least one `[[model]]` table".into()));
        }
        if self
            .models
            .iter()
            .filter(|m| matches!(m, ModelConfig::Depth(_)))
            .count()
            > 1
        {
            return Err(err(
                "more than one depth model: a scene has one depth map".into()
            ));
        }
        if let Some(n) = self.runtime.threads {
            if !(1..=MAX_THREADS).contains(&n) {
                let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
                return Err(err(format!(
                    "`runtime.threads` is {n}; it must be between 1 and {MAX_THREADS} \
                     (this machine has {cores} cores; leave it out for ONNX Runtime's default)"
                )));
            }
        }
        let mut terrains = BTreeSet::new();
        let mut objects = BTreeSet::new();
        for m in &self.models {
            let name = m.display_name();
            let input = m.input();
            if input.std.iter().any(|s| *s == 0.0 || !s.is_finite()) {
                return Err(err(format!(
                    "model `{name}`: every `input.std` value must be a non-zero number"
                )));
            }
            if input.dtype == DType::U8
                && (input.mean != default_mean()
                    || input.std != default_std()
                    || input.scale != default_scale())
            {
                return Err(err(format!(
                    "model `{name}`: `mean`, `std` and `scale` apply to f32 inputs; a u8 input gets the raw 0..255 pixel values"
                )));
            }
            if matches!((input.width, input.height), (Some(0), _) | (_, Some(0))) {
                return Err(err(format!(
                    "model `{name}`: the input size must be positive"
                )));
            }
            match m {
                ModelConfig::Segmentation(s) => {
                    if s.terrains.is_empty() && s.objects.is_empty() {
                        return Err(err(format!(
                            "segmentation model `{name}` maps no class: add `[model.terrains]` or `[model.objects]` (class index = \"name\")"
                        )));
                    }
                    for (table, names, set) in [
                        ("terrains", &s.terrains, &mut terrains),
                        ("objects", &s.objects, &mut objects),
                    ] {
                        for (index, class) in names {
                            if index.parse::<usize>().is_err() {
                                return Err(err(format!(
                                    "model `{name}`: `{table}` keys are the model's class indices (0, 1, …), not `{index}`"
                                )));
                            }
                            check_class_name(class)
                                .map_err(|m| err(format!("model `{name}`: {m}")))?;
                            set.insert(class.clone());
                        }
                    }
                }
                ModelConfig::Detection(d) => {
                    if d.classes.is_empty() {
                        return Err(err(format!(
                            "detection model `{name}` maps no class: add `[model.classes.NAME]` tables with the model's class `id`"
                        )));
                    }
                    let mut thresholds = vec![
                        ("score_threshold", d.score_threshold),
                        ("nms_threshold", d.nms_threshold),
                    ];
                    for (class, c) in &d.classes {
                        check_class_name(class).map_err(|m| err(format!("model `{name}`: {m}")))?;
                        objects.insert(class.clone());
                        thresholds.extend(c.score_threshold.map(|t| ("score_threshold", t)));
                        thresholds.extend(c.nms_threshold.map(|t| ("nms_threshold", t)));
                    }
                    if let Some((key, t)) =
                        thresholds.iter().find(|(_, t)| !(0.0..=1.0).contains(t))
                    {
                        return Err(err(format!(
                            "model `{name}`: `{key}` must be between 0 and 1, not {t}"
                        )));
                    }
                }
                ModelConfig::Depth(d) => {
                    if d.fit.is_some() && (d.scale.is_some() || d.shift != 0.0) {
                        return Err(err(format!(
                            "depth model `{name}`: `fit = \"ground\"` finds `scale` and `shift` itself; remove them"
                        )));
                    }
                    let needs_scale = d.values != DepthValues::Metric && d.fit.is_none();
                    if needs_scale && d.scale.is_none() {
                        return Err(err(format!(
                            "depth model `{name}` gives {} depth: set `scale` (and `shift`) to turn it into metres, or `fit = \"ground\"`",
                            if d.values == DepthValues::Relative { "relative" } else { "inverse (disparity)" }
                        )));
                    }
                    if !d.scale.unwrap_or(1.0).is_finite() || !d.shift.is_finite() {
                        return Err(err(format!(
                            "model `{name}`: `scale` and `shift` must be finite numbers"
                        )));
                    }
                }
            }
        }
        if let Some(both) = terrains.intersection(&objects).next() {
            return Err(err(format!(
                "`{both}` is used both as a terrain and as an object; a class is one or the other"
            )));
        }
        Ok(())
    }
}

fn check_class_name(name: &str) -> Result<(), String> {
    let ok = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(format!(
            "`{name}` is not a valid class name (letters, digits and `_`, not starting with a digit)"
        ))
    }
}
