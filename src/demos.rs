//! Demonstration files (`demos.toml`): what the person showed, in a form people keep next
//! to their programs under version control.
//!
//! ```toml
//! # A feature-vector demonstration, as in the paper's published data.
//! [[demo]]
//! id = "001"
//! label = "safe"
//! sentence = "It is safe since it is on a sidewalk, and is far from any person."
//! [demo.features]
//! terrain = "sidewalk"                # a terrain class of the program's domain
//! in_the_way = false
//! slope = 0.45                        # degrees
//! "distance_to(person)" = 4.32        # metres
//! "frontal_distance(entrance)" = "absent"   # no such object: infinitely far
//!
//! # Labelled pixels on a scene (paths relative to this file).
//! [[demo]]
//! scene = "scenes/street-1"
//! label = "unsafe"
//! points = [[412, 388], [415, 390]]   # x, y
//!
//! [[demo]]
//! scene = "scenes/street-2"
//! mask = "scenes/street-2/labels.png" # 8-bit: 0 unlabelled, k = the k-th label
//! ```
//! Feature names are written as in programs: a builtin, with its class argument.
//! `weight` (default 1) scales a demonstration's constraints.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use ndarray::Array2;
use serde::{Deserialize, Serialize};

use crate::check::program::DomainInfo;
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::ir::FeatureRef;
use crate::syntax::ast::ClassKind;

#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct DemoFile {
    #[serde(rename = "demo", default)]
    pub demos: Vec<DemoSpec>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DemoSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sentence: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[u32; 2]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mask: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub features: Option<BTreeMap<String, FeatureValue>>,
}

/// A feature's value in a feature-vector demonstration.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum FeatureValue {
    Bool(bool),
    Number(f64),
    /// A class name (for `terrain`), or `"absent"` for an object that is not there.
    Text(String),
}

/// A validated demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    pub id: String,
    pub sentence: Option<String>,
    pub weight: f64,
    pub kind: DemoKind,
}

#[derive(Debug, Clone, PartialEq)]
pub enum DemoKind {
    /// One location described by its features, with its label.
    Features {
        label: String,
        features: BTreeMap<String, FeatureValue>,
    },
    /// Labelled pixels of a scene: `(x, y, label)`.
    Pixels {
        scene: PathBuf,
        pixels: Vec<(u32, u32, String)>,
        /// Where the pixels came from (a mask file), for messages.
        mask: Option<PathBuf>,
    },
}

impl Demo {
    /// The demonstration's label when it has one label (feature vectors and points).
    pub fn label(&self) -> Option<&str> {
        match &self.kind {
            DemoKind::Features { label, .. } => Some(label),
            DemoKind::Pixels { pixels, .. } => {
                let first = pixels.first().map(|p| p.2.as_str())?;
                pixels.iter().all(|p| p.2 == first).then_some(first)
            }
        }
    }
}

fn invalid(file: &Path, message: impl Into<String>) -> Diagnostic {
    Diagnostic::error(codes::DEMOS_INVALID, message).with_note(format!("in {}", file.display()))
}

/// Reads and validates a demonstrations file. `labels` is the preference's label set;
/// mask files are decoded here (their k-th value is the k-th label).
pub fn load(path: &Path, labels: &[String]) -> Result<Vec<Demo>, Diagnostic> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        invalid(
            path,
            format!(
                "cannot read the demonstrations file {}: {e}",
                path.display()
            ),
        )
    })?;
    let file: DemoFile = toml::from_str(&text).map_err(|e| {
        invalid(
            path,
            format!(
                "{} is not a valid demonstrations file: {}",
                path.display(),
                e.message()
            ),
        )
        .with_hint("see the format in the README (`[[demo]]` tables)")
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    file.demos
        .iter()
        .enumerate()
        .map(|(i, spec)| validate(path, &base, i, spec, labels))
        .collect()
}

fn validate(
    path: &Path,
    base: &Path,
    index: usize,
    spec: &DemoSpec,
    labels: &[String],
) -> Result<Demo, Diagnostic> {
    let id = spec.id.clone().unwrap_or_else(|| format!("#{}", index + 1));
    let check_label = |l: &str| -> Result<String, Diagnostic> {
        if labels.iter().any(|x| x == l) {
            Ok(l.to_string())
        } else {
            Err(invalid(
                path,
                format!("demonstration {id} is labelled `{l}`, which is not one of the preference's labels ({})", labels.join(", ")),
            ))
        }
    };
    let weight = spec.weight.unwrap_or(1.0);
    if !(weight.is_finite() && weight > 0.0) {
        return Err(invalid(
            path,
            format!("demonstration {id} has weight {weight}; weights must be positive"),
        ));
    }
    let kind = match (&spec.features, &spec.scene) {
        (Some(features), None) => {
            let label = spec.label.as_deref().ok_or_else(|| {
                invalid(
                    path,
                    format!("demonstration {id} has features but no `label`"),
                )
            })?;
            DemoKind::Features {
                label: check_label(label)?,
                features: features.clone(),
            }
        }
        (None, Some(scene)) => {
            let scene = base.join(scene);
            match (&spec.points, &spec.mask) {
                (Some(points), None) => {
                    let label = spec.label.as_deref().ok_or_else(|| {
                        invalid(
                            path,
                            format!("demonstration {id} has points but no `label`"),
                        )
                    })?;
                    let label = check_label(label)?;
                    if points.is_empty() {
                        return Err(invalid(
                            path,
                            format!("demonstration {id} has an empty `points` list"),
                        ));
                    }
                    DemoKind::Pixels {
                        scene,
                        pixels: points
                            .iter()
                            .map(|[x, y]| (*x, *y, label.clone()))
                            .collect(),
                        mask: None,
                    }
                }
                (None, Some(mask)) => {
                    let mask_path = base.join(mask);
                    let pixels = read_mask(&mask_path, labels, &id)?;
                    DemoKind::Pixels {
                        scene,
                        pixels,
                        mask: Some(mask_path),
                    }
                }
                _ => {
                    return Err(invalid(
                        path,
                        format!(
                            "demonstration {id} on a scene needs exactly one of `points` or `mask`"
                        ),
                    ))
                }
            }
        }
        _ => {
            return Err(invalid(
                path,
                format!("demonstration {id} needs either `features` or a `scene` (not both)"),
            ))
        }
    };
    Ok(Demo {
        id,
        sentence: spec.sentence.clone(),
        weight,
        kind,
    })
}

fn read_mask(
    path: &Path,
    labels: &[String],
    id: &str,
) -> Result<Vec<(u32, u32, String)>, Diagnostic> {
    let img = image::open(path)
        .map_err(|e| {
            Diagnostic::error(
                codes::DEMOS_INVALID,
                format!("cannot read the label mask {}: {e}", path.display()),
            )
            .with_note(format!("for demonstration {id}"))
        })?
        .to_luma8();
    let mut pixels = Vec::new();
    for (x, y, v) in img.enumerate_pixels() {
        let k = v.0[0] as usize;
        if k == 0 {
            continue;
        }
        let Some(label) = labels.get(k - 1) else {
            return Err(Diagnostic::error(
                codes::DEMOS_INVALID,
                format!(
                    "the label mask {} has value {k} at ({x}, {y}), but the preference has only {} labels",
                    path.display(),
                    labels.len()
                ),
            )
            .with_hint("mask values are 0 for unlabelled pixels and k for the k-th label"));
        };
        pixels.push((x, y, label.clone()));
    }
    if pixels.is_empty() {
        return Err(Diagnostic::error(
            codes::DEMOS_INVALID,
            format!("the label mask {} labels no pixel", path.display()),
        ));
    }
    Ok(pixels)
}

/// A feature-vector demonstration seen as a one-pixel scene.
pub struct FeatureVector<'a> {
    pub id: &'a str,
    pub features: &'a BTreeMap<String, FeatureValue>,
    pub domain: &'a DomainInfo,
}

impl FeatureSource for FeatureVector<'_> {
    fn shape(&self) -> (usize, usize) {
        (1, 1)
    }

    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
        let key = feature.to_string();
        let value = self.features.get(&key).ok_or_else(|| {
            Diagnostic::error(
                codes::DEMOS_INVALID,
                format!(
                    "demonstration {} does not give `{key}`, which the program uses",
                    self.id
                ),
            )
            .with_hint(format!("add `\"{key}\" = …` to its features"))
        })?;
        let v = match value {
            FeatureValue::Bool(b) => *b as u8 as f32,
            FeatureValue::Number(x) => *x as f32,
            FeatureValue::Text(t) if t == "absent" || t == "inf" => f32::INFINITY,
            FeatureValue::Text(t) => match self.domain.terrains.iter().position(|c| c == t) {
                Some(i) => i as f32,
                // A terrain perception saw but the domain does not name (the paper's
                // "NAT"): equal to no class.
                None => -1.0,
            },
        };
        Ok(Arc::new(Array2::from_elem((1, 1), v)))
    }

    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        match kind {
            ClassKind::Terrain => self
                .domain
                .terrains
                .iter()
                .position(|c| c == name)
                .map(|i| i as f32),
            ClassKind::Object => None,
        }
    }

    fn exact(&self, feature: &FeatureRef) -> Option<f64> {
        match self.features.get(&feature.to_string())? {
            FeatureValue::Number(x) => Some(*x),
            _ => None,
        }
    }
}

/// Converts the paper's SSR files (`NNN.json`) to demonstrations: terrain ids become
/// names, 1111 ("no such object") becomes `"absent"`, the sentence is kept.
pub fn import_ssr(dir: &Path) -> Result<DemoFile, Diagnostic> {
    const TERRAINS: [&str; 8] = [
        "sidewalk", "grass", "speedway", "tiles", "bricks", "road", "nat", "rest",
    ];
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| {
            Diagnostic::error(
                codes::DEMOS_INVALID,
                format!("cannot read {}: {e}", dir.display()),
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Diagnostic::error(
            codes::DEMOS_INVALID,
            format!("{} has no .json files", dir.display()),
        ));
    }
    let mut demos = Vec::new();
    for file in files {
        let bad = |what: String| {
            Diagnostic::error(codes::DEMOS_INVALID, format!("{}: {what}", file.display()))
        };
        let text = std::fs::read_to_string(&file).map_err(|e| bad(format!("cannot read: {e}")))?;
        let json: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
        let label = json["label"]
            .as_str()
            .ok_or_else(|| bad("no `label`".into()))?
            .to_lowercase();
        let raw = json["ldips_features"]
            .as_object()
            .ok_or_else(|| bad("no `ldips_features`".into()))?;
        let mut features = BTreeMap::new();
        for (name, value) in raw {
            let number = value
                .as_f64()
                .ok_or_else(|| bad(format!("feature `{name}` is not a number")))?;
            let (key, v) = if name == "terrain" {
                let t = TERRAINS
                    .get(number as usize)
                    .ok_or_else(|| bad(format!("unknown terrain id {number}")))?;
                ("terrain".to_string(), FeatureValue::Text(t.to_string()))
            } else if name == "in_the_way" {
                ("in_the_way".to_string(), FeatureValue::Bool(number != 0.0))
            } else if name == "slope" {
                ("slope".to_string(), FeatureValue::Number(number))
            } else if let Some(class) = name.strip_prefix("distance_to_") {
                (format!("distance_to({class})"), distance(number))
            } else if let Some(class) = name.strip_prefix("frontal_distance_") {
                (format!("frontal_distance({class})"), distance(number))
            } else {
                (name.clone(), FeatureValue::Number(number))
            };
            features.insert(key, v);
        }
        demos.push(DemoSpec {
            id: file.file_stem().map(|s| s.to_string_lossy().into_owned()),
            label: Some(label),
            sentence: json["human_nl"].as_str().map(str::to_string),
            features: Some(features),
            ..DemoSpec::default()
        });
    }
    Ok(DemoFile { demos })
}

/// The paper's data writes 1111 for "no such object detected".
fn distance(v: f64) -> FeatureValue {
    if v >= 1111.0 {
        FeatureValue::Text("absent".to_string())
    } else {
        FeatureValue::Number(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_validates() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d.toml");
        std::fs::write(
            &path,
            "[[demo]]\nid = \"a\"\nlabel = \"safe\"\n[demo.features]\nterrain = \"road\"\n\"distance_to(car)\" = \"absent\"\n",
        )
        .unwrap();
        let labels = vec!["safe".to_string(), "unsafe".to_string()];
        let demos = load(&path, &labels).unwrap();
        assert_eq!(demos[0].label(), Some("safe"));
        std::fs::write(&path, "[[demo]]\nlabel = \"maybe\"\nfeatures = {}\n").unwrap();
        let err = load(&path, &labels).unwrap_err();
        assert!(
            err.message.contains("not one of the preference's labels"),
            "{}",
            err.message
        );
        std::fs::write(&path, "[[demo]]\nlabel = \"safe\"\n").unwrap();
        assert!(load(&path, &labels).is_err());
        std::fs::write(&path, "not toml [").unwrap();
        assert!(load(&path, &labels).is_err());
    }
}
