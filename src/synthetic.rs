//! Synthetic demonstrations with a known answer: scenes from the project's generator,
//! labelled by a *truth* program with known thresholds. Learning from them and comparing
//! the learned thresholds (and the held-out mIOU) with the truth measures the learner end
//! to end, on masks and on points.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::check::program::Program;
use crate::demos::{DemoFile, DemoSpec};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::{evaluate, hole_values, FeatureSource, LabelMap, NO_LABEL};
use crate::fsutil::write_atomic;
use crate::ir::lower;
use crate::learn::SceneProvider;
use crate::render::{label_png, png_bytes};
use crate::scene::Scene;
use crate::scenegen::{generate_to_dir, mix, SceneSpec, SplitMix64};

/// How the person labels a scene: every `stride`-th pixel of a mask, or a few points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Labelling {
    /// A label mask keeping one pixel in `stride` along each axis (0 elsewhere).
    Mask { stride: u32 },
    /// `count` points per label, spread over the pixels with that label.
    Points { count: usize },
}

/// The truth program's label map on a scene.
pub fn truth_labels(truth: &Program, scene: &Scene) -> Result<LabelMap, Diagnostic> {
    let lowered = lower(truth, 0)?;
    let holes = hole_values(&truth.holes, &lowered, &[])?;
    evaluate(&lowered, scene, &holes)
}

/// Writes `n` scenes (seeds `first_seed..`) of `width`×`height` under `dir`, labels them
/// with `truth`, and returns the demonstrations (paths relative to `dir`).
pub fn make_demos(
    truth: &Program,
    dir: &Path,
    n: usize,
    (width, height): (u32, u32),
    first_seed: u64,
    labelling: Labelling,
) -> Result<DemoFile, Diagnostic> {
    let labels = truth
        .preferences
        .first()
        .map(|p| p.labels.clone())
        .unwrap_or_default();
    let mut demos = Vec::new();
    for i in 0..n {
        let seed = first_seed + i as u64;
        let name = format!("scene-{seed:03}");
        let scene_dir = dir.join(&name);
        let scene = generate_to_dir(&SceneSpec::new(width, height, seed), &scene_dir)
            .map_err(Diagnostic::from)?;
        let map = truth_labels(truth, &scene)?;
        match labelling {
            Labelling::Mask { stride } => {
                let mut sparse = map.clone();
                for (idx, p) in sparse.pixels.iter_mut().enumerate() {
                    let (x, y) = ((idx % map.width) as u32, (idx / map.width) as u32);
                    if x % stride.max(1) != 0 || y % stride.max(1) != 0 {
                        *p = NO_LABEL;
                    }
                }
                let mask = format!("{name}/labels.png");
                let bytes = png_bytes(&label_png(&sparse)).map_err(|e| {
                    Diagnostic::error(codes::SCENE_IO, format!("cannot encode a mask: {e}"))
                })?;
                let _ = write_atomic(&dir.join(&mask), &bytes).map_err(|e| {
                    Diagnostic::error(codes::SCENE_IO, format!("cannot write {mask}: {e}"))
                })?;
                demos.push(DemoSpec {
                    id: Some(name.clone()),
                    scene: Some(name),
                    mask: Some(mask),
                    ..DemoSpec::default()
                });
            }
            Labelling::Points { count } => {
                for (k, label) in labels.iter().enumerate() {
                    let where_: Vec<usize> = (0..map.pixels.len())
                        .filter(|i| map.pixels[*i] as usize == k)
                        .collect();
                    if where_.is_empty() {
                        continue;
                    }
                    // Evenly spaced through the pixels of the label: deterministic.
                    let step = (where_.len() / count.max(1)).max(1);
                    let points: Vec<[u32; 2]> = where_
                        .iter()
                        .step_by(step)
                        .take(count)
                        .map(|i| [(i % map.width) as u32, (i / map.width) as u32])
                        .collect();
                    demos.push(DemoSpec {
                        id: Some(format!("{name}-{label}")),
                        label: Some(label.clone()),
                        scene: Some(name.clone()),
                        points: Some(points),
                        ..DemoSpec::default()
                    });
                }
            }
        }
    }
    Ok(DemoFile { demos })
}

/// Pooled IoU per label and their mean over scenes, against the truth labels (pixels the
/// truth leaves unlabelled are ignored).
pub fn miou(predicted: &[LabelMap], truth: &[LabelMap], labels: usize) -> f64 {
    let mut inter = vec![0usize; labels];
    let mut union = vec![0usize; labels];
    for (p, t) in predicted.iter().zip(truth) {
        for (a, b) in p.pixels.iter().zip(&t.pixels) {
            if *b == NO_LABEL {
                continue;
            }
            for l in 0..labels {
                let (x, y) = (*a as usize == l, *b as usize == l);
                inter[l] += (x && y) as usize;
                union[l] += (x || y) as usize;
            }
        }
    }
    let ious: Vec<f64> = inter
        .iter()
        .zip(&union)
        .filter(|(_, u)| **u > 0)
        .map(|(i, u)| *i as f64 / *u as f64)
        .collect();
    if ious.is_empty() {
        0.0
    } else {
        ious.iter().sum::<f64>() / ious.len() as f64
    }
}

/// Clicks as a person gives them: `per_scene` single pixels on the scene with index
/// `scene_index` of a sequence. Labels take turns through the sequence (click `j` of scene
/// `i` asks for label `(i·per_scene + j) mod L`, or the next label the scene has, so both
/// labels of a two-label preference appear once two scenes are clicked); each pixel is
/// uniform among the truth's pixels of its label, from a stream seeded by `seed` and the
/// scene index. Returns `(x, y, label index)`.
pub fn clicks(
    truth: &LabelMap,
    scene_index: usize,
    per_scene: usize,
    seed: u64,
) -> Vec<(u32, u32, usize)> {
    let labels = truth.labels.len();
    let mut by_label: Vec<Vec<usize>> = vec![Vec::new(); labels];
    for (i, &p) in truth.pixels.iter().enumerate() {
        if (p as usize) < labels {
            by_label[p as usize].push(i);
        }
    }
    let mut rng = SplitMix64::new(seed ^ mix(scene_index as u64 + 1));
    let mut out = Vec::with_capacity(per_scene);
    for j in 0..per_scene {
        let wanted = (scene_index * per_scene + j) % labels.max(1);
        let Some(label) = (0..labels)
            .map(|d| (wanted + d) % labels)
            .find(|l| !by_label[*l].is_empty())
        else {
            break;
        };
        let pool = &by_label[label];
        let i = pool[(rng.next_u64() % pool.len() as u64) as usize];
        out.push(((i % truth.width) as u32, (i / truth.width) as u32, label));
    }
    out
}

/// Scenes kept in memory and served by path, so that a benchmark or test learning many
/// times from the same scenes computes each feature field once.
#[derive(Default)]
pub struct MemoryScenes {
    scenes: HashMap<PathBuf, Arc<Scene>>,
}

impl MemoryScenes {
    pub fn insert(&mut self, path: impl Into<PathBuf>, scene: Arc<Scene>) {
        self.scenes.insert(path.into(), scene);
    }

    pub fn get(&self, path: &Path) -> Option<&Arc<Scene>> {
        self.scenes.get(path)
    }
}

impl SceneProvider for MemoryScenes {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
        match self.scenes.get(dir) {
            Some(scene) => Ok(Box::new(Arc::clone(scene))),
            None => Err(Diagnostic::error(
                codes::DEMOS_INVALID,
                format!("no scene {} in memory", dir.display()),
            )),
        }
    }
}
