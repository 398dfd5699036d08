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
//! Feature names are written as in programs: a builtin, with its class argument; each
//! value must have its feature's type and range ([`features`]), and every error says
//! which demonstration and which key, at which line. `weight` (default 1) scales a
//! demonstration's constraints.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use ndarray::Array2;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};

use crate::check::program::DomainInfo;
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::ir::FeatureRef;
use crate::scene::image_io::decode_checked;
use crate::syntax::ast::ClassKind;

pub mod features;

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
    #[serde(
        default,
        deserialize_with = "exact_pairs",
        skip_serializing_if = "Option::is_none"
    )]
    pub points: Option<Vec<[u32; 2]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mask: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub features: Option<BTreeMap<String, FeatureValue>>,
}

/// `points = [[x, y], …]`. Serde fills a `[u32; 2]` from the first two numbers of
/// `[1, 2, 3]` and drops the third, so each point is read as a list that must have two.
fn exact_pairs<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[u32; 2]>>, D::Error> {
    let Some(points) = Option::<Vec<Vec<u32>>>::deserialize(d)? else {
        return Ok(None);
    };
    points
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            <[u32; 2]>::try_from(p).map_err(|p| {
                D::Error::custom(format!(
                    "point {} of `points` is {p:?}, but a point is [x, y]: two pixel coordinates",
                    i + 1
                ))
            })
        })
        .collect::<Result<_, _>>()
        .map(Some)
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
    load_for(path, labels, None)
}

/// [`load`], and when the program's `domain` is given every `terrain` value must be one of
/// its terrain classes (or unclassified terrain); without it that is checked when a
/// program reads the value.
pub fn load_for(
    path: &Path,
    labels: &[String],
    domain: Option<&DomainInfo>,
) -> Result<Vec<Demo>, Diagnostic> {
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
        let line = e.span().map(|s| line_at(&text, s.start));
        let place = line.map(|l| format!(", line {l}")).unwrap_or_default();
        invalid(
            path,
            format!(
                "{} is not a valid demonstrations file{place}: {}",
                path.display(),
                e.message()
            ),
        )
        .with_hint("see the format in the README (`[[demo]]` tables)")
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let source = Source { path, text: &text };
    file.demos
        .iter()
        .enumerate()
        .map(|(i, spec)| validate(&source, &base, i, spec, labels, domain))
        .collect()
}

/// A demonstrations file being validated, for messages that say where.
struct Source<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Source<'_> {
    /// An error about the `index`-th demonstration (or its feature `key`), with its line.
    fn invalid(&self, index: usize, key: Option<&str>, message: impl Into<String>) -> Diagnostic {
        let place = match line_of(self.text, index, key) {
            Some(line) => format!("{}:{line}", self.path.display()),
            None => self.path.display().to_string(),
        };
        Diagnostic::error(codes::DEMOS_INVALID, message).with_note(format!("in {place}"))
    }
}

/// The line of the `index`-th `[[demo]]`, or of its feature `key`. The file is parsed a
/// second time, keeping spans, only when a message needs a line.
fn line_of(text: &str, index: usize, key: Option<&str>) -> Option<usize> {
    #[derive(Deserialize)]
    struct Spans {
        #[serde(default)]
        demo: Vec<toml::Spanned<DemoSpans>>,
    }
    #[derive(Deserialize)]
    struct DemoSpans {
        #[serde(default)]
        features: BTreeMap<String, toml::Spanned<toml::Value>>,
    }
    let spans: Spans = toml::from_str(text).ok()?;
    let demo = spans.demo.get(index)?;
    let at = match key {
        Some(k) => demo.get_ref().features.get(k)?.span().start,
        None => demo.span().start,
    };
    Some(line_at(text, at))
}

fn line_at(text: &str, byte: usize) -> usize {
    text.get(..byte).map_or(0, |t| t.matches('\n').count()) + 1
}

fn validate(
    source: &Source,
    base: &Path,
    index: usize,
    spec: &DemoSpec,
    labels: &[String],
    domain: Option<&DomainInfo>,
) -> Result<Demo, Diagnostic> {
    let invalid = |message: String| source.invalid(index, None, message);
    let id = spec.id.clone().unwrap_or_else(|| format!("#{}", index + 1));
    let check_label = |l: &str| -> Result<String, Diagnostic> {
        if labels.iter().any(|x| x == l) {
            Ok(l.to_string())
        } else {
            Err(invalid(format!("demonstration {id} is labelled `{l}`, which is not one of the preference's labels ({})", labels.join(", ")),
            ))
        }
    };
    let weight = spec.weight.unwrap_or(1.0);
    if !(weight.is_finite() && weight > 0.0) {
        return Err(invalid(format!(
            "demonstration {id} has weight {weight}; weights must be positive"
        )));
    }
    let kind = match (&spec.features, &spec.scene) {
        (Some(features), None) => {
            let label = spec.label.as_deref().ok_or_else(|| {
                invalid(format!("demonstration {id} has features but no `label`"))
            })?;
            let label = check_label(label)?;
            let checked = match domain {
                Some(domain) => features::check(features)
                    .and_then(|()| features::check_terrain(features, &domain.terrains)),
                None => features::check(features),
            };
            checked.map_err(|p| {
                let d = source.invalid(
                    index,
                    Some(&p.key),
                    format!("demonstration {id}: {}", p.message),
                );
                match p.hint {
                    Some(h) => d.with_hint(h),
                    None => d,
                }
            })?;
            DemoKind::Features {
                label,
                features: features.clone(),
            }
        }
        (None, Some(scene)) => {
            let scene = base.join(scene);
            match (&spec.points, &spec.mask) {
                (Some(points), None) => {
                    let label = spec.label.as_deref().ok_or_else(|| {
                        invalid(format!("demonstration {id} has points but no `label`"))
                    })?;
                    let label = check_label(label)?;
                    if points.is_empty() {
                        return Err(invalid(format!(
                            "demonstration {id} has an empty `points` list"
                        )));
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
                    return Err(invalid(format!(
                        "demonstration {id} on a scene needs exactly one of `points` or `mask`"
                    )))
                }
            }
        }
        _ => {
            return Err(invalid(format!(
                "demonstration {id} needs either `features` or a `scene` (not both)"
            )))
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
    let unreadable = |e: String| {
        Diagnostic::error(
            codes::DEMOS_INVALID,
            format!("cannot read the label mask {}: {e}", path.display()),
        )
        .with_note(format!("for demonstration {id}"))
    };
    let bytes = std::fs::read(path).map_err(|e| unreadable(e.to_string()))?;
    // Its size is checked against the scene's later; the header's pixel count now.
    let img = decode_checked(&bytes, None)
        .map_err(|e| unreadable(e.to_string()))?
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

/// The error for demonstration `id` that a features check found, where no file is known.
fn problem_diagnostic(id: &str, problem: features::FeatureProblem) -> Diagnostic {
    let d = Diagnostic::error(
        codes::DEMOS_INVALID,
        format!("demonstration {id}: {}", problem.message),
    );
    match problem.hint {
        Some(h) => d.with_hint(h),
        None => d,
    }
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
            FeatureValue::Text(t) if features::ABSENT.contains(&t.as_str()) => f32::INFINITY,
            // A terrain name (the only other text `load` accepts).
            FeatureValue::Text(t) => {
                features::check_terrain(self.features, &self.domain.terrains)
                    .map_err(|p| problem_diagnostic(self.id, p))?;
                match self.domain.terrains.iter().position(|c| c == t) {
                    Some(i) => i as f32,
                    // Terrain the paper's perception saw but no class names: no class.
                    None => -1.0,
                }
            }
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
                // `as usize` would make -1.5 id 0, the sidewalk.
                let t = (number.fract() == 0.0 && number >= 0.0)
                    .then(|| TERRAINS.get(number as usize))
                    .flatten()
                    .ok_or_else(|| {
                        bad(format!(
                            "feature `terrain` is {number}, but terrain ids are 0 to {} ({})",
                            TERRAINS.len() - 1,
                            TERRAINS.join(", ")
                        ))
                    })?;
                ("terrain".to_string(), FeatureValue::Text(t.to_string()))
            } else if name == "in_the_way" {
                if number != 0.0 && number != 1.0 {
                    return Err(bad(format!(
                        "feature `in_the_way` is {number}, but it is 0 or 1"
                    )));
                }
                ("in_the_way".to_string(), FeatureValue::Bool(number == 1.0))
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
        // What `load` would refuse is refused here, naming the JSON file and its key.
        features::check(&features).map_err(|p| {
            let d = bad(format!("`ldips_features`: {}", p.message));
            match p.hint {
                Some(h) => d.with_hint(h),
                None => d,
            }
        })?;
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
