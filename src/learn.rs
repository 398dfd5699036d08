//! Parameter synthesis (the paper's Algorithm 3): a sketch + demonstrations → hole values.
//!
//! Each labelled pixel of each demonstration is partially evaluated to a residual formula
//! over the holes ([`crate::partial`]); identical residuals are merged with summed weights
//! (a pixel whose residual key, [`crate::partial::KeyScratch`], was seen before only adds
//! its weight, so whole masks build one formula per distinct residual);
//! the MaxSMT problem goes to [`crate::solve`]. Holes measured in metres or degrees are
//! bounded below by 0 unless the program bounds them; a program's own `?d in lo..hi` bounds
//! are hard constraints.
//!
//! Learning again keeps the values a program already has where they are still optimal:
//! after solving, each previously learned value that lies in its new optimal interval is
//! restored (one hole at a time, keeping the objective), so re-learning with more
//! demonstrations changes only what the new demonstrations require.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::check::program::Program;
use crate::check::types::Type;
use crate::demos::{Demo, DemoKind, FeatureVector};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::holes::HoleId;
use crate::ir::{lower, Lowered};
use crate::partial::{KeyScratch, PartialEvaluator};
use crate::solve::{self, Backend, HoleSpec, Interval, Limits, Merger, Problem, Solution};

/// Opens the scene of a pixel demonstration.
pub trait SceneProvider {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic>;
}

/// For programs whose demonstrations are all feature vectors.
pub struct NoScenes;

impl SceneProvider for NoScenes {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
        Err(Diagnostic::error(
            codes::DEMOS_INVALID,
            format!(
                "cannot open scene {}: scenes are not available here",
                dir.display()
            ),
        ))
    }
}

#[derive(Debug, Clone)]
pub struct LearnOptions {
    pub backend: Backend,
    pub limits: Limits,
    /// Weight demonstration i (of n) by 2^-((n-1-i)/h): the newest count most.
    pub recency_half_life: Option<f64>,
}

impl Default for LearnOptions {
    fn default() -> Self {
        LearnOptions {
            backend: Backend::Auto,
            limits: Limits::default(),
            recency_half_life: None,
        }
    }
}

/// How the learned program does on one demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoOutcome {
    pub id: String,
    pub label: Option<String>,
    pub pixels: usize,
    pub satisfied_pixels: usize,
}

impl DemoOutcome {
    pub fn satisfied(&self) -> bool {
        self.satisfied_pixels == self.pixels
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct LearnedHole {
    pub id: HoleId,
    pub name: String,
    pub ty: Type,
    pub value: f64,
    pub interval: Interval,
}

#[derive(Debug, Clone)]
pub struct LearnResult {
    pub preference: String,
    pub holes: Vec<LearnedHole>,
    pub demos: Vec<DemoOutcome>,
    pub solution: Solution,
    /// Distinct residuals after merging, and labelled pixels before.
    pub constraints: usize,
    pub labelled_pixels: usize,
}

impl LearnResult {
    /// The learned values by hole name (without `?`), for [`crate::writeback::write_back`].
    pub fn new_values(&self) -> std::collections::BTreeMap<String, crate::writeback::NewValue> {
        self.holes
            .iter()
            .map(|h| {
                let value = crate::writeback::NewValue {
                    value: h.value,
                    interval: Some(h.interval),
                };
                (h.name.trim_start_matches('?').to_string(), value)
            })
            .collect()
    }

    pub fn satisfied_demos(&self) -> usize {
        self.demos.iter().filter(|d| d.satisfied()).count()
    }
    pub fn satisfied_pixels(&self) -> usize {
        self.demos.iter().map(|d| d.satisfied_pixels).sum()
    }
}

/// The preference to work on: the named one, or the only one.
pub fn pick_preference(program: &Program, name: Option<&str>) -> Result<usize, Diagnostic> {
    match name {
        Some(n) => program.preference(n).map(|(i, _)| i).ok_or_else(|| {
            Diagnostic::error(
                codes::AMBIGUOUS_PREFERENCE,
                format!("the program has no preference `{n}`"),
            )
        }),
        None => match program.preferences.len() {
            1 => Ok(0),
            0 => Err(Diagnostic::error(
                codes::AMBIGUOUS_PREFERENCE,
                "the program defines no preference",
            )),
            _ => Err(Diagnostic::error(
                codes::AMBIGUOUS_PREFERENCE,
                "the program defines several preferences; choose one with --preference NAME",
            )),
        },
    }
}

/// Residuals of every labelled pixel, merged; and for each demonstration, the merged
/// constraint of each of its pixels.
pub struct Residuals {
    pub problem: Problem,
    pub hole_ids: Vec<HoleId>,
    /// Per demonstration: (constraint index, pixel count) pairs.
    pub demo_constraints: Vec<Vec<(usize, usize)>>,
    pub labelled_pixels: usize,
}

pub fn build_residuals(
    program: &Program,
    lowered: &Lowered,
    demos: &[Demo],
    scenes: &dyn SceneProvider,
    options: &LearnOptions,
) -> Result<Residuals, Diagnostic> {
    let hole_ids = lowered.holes();
    let evaluator = PartialEvaluator::new(lowered, &hole_ids);
    let label_index: HashMap<&str, usize> = lowered
        .labels
        .iter()
        .enumerate()
        .map(|(i, l)| (l.as_str(), i))
        .collect();
    let mut merger = Merger::new();
    let mut scratch = KeyScratch::new();
    let mut seen: crate::solve::FastMap<Box<[u64]>, usize> = Default::default();
    let mut demo_constraints = Vec::with_capacity(demos.len());
    let mut labelled_pixels = 0usize;
    let n = demos.len();
    for (i, demo) in demos.iter().enumerate() {
        let recency = options
            .recency_half_life
            .map(|h| 0.5f64.powf((n - 1 - i) as f64 / h.max(1e-9)))
            .unwrap_or(1.0);
        // Integer weights for the solver: three decimals of the demonstration's weight.
        let weight = ((demo.weight * recency * 1000.0).round() as u64).max(1);
        let mut counts: HashMap<usize, usize> = HashMap::new();
        match &demo.kind {
            DemoKind::Features { label, features } => {
                let source = FeatureVector {
                    id: &demo.id,
                    features,
                    domain: &program.domain,
                };
                let fields = evaluator.fields(&source)?;
                let formula = evaluator.residual(&fields, 0, label_index[label.as_str()])?;
                *counts.entry(merger.add(&formula, weight, i)).or_default() += 1;
                labelled_pixels += 1;
            }
            DemoKind::Pixels { scene, pixels, .. } => {
                let source = scenes.open(scene)?;
                let fields = evaluator.fields(source.as_ref())?;
                for (x, y, label) in pixels {
                    if *x as usize >= fields.width || *y as usize >= fields.height {
                        return Err(Diagnostic::error(
                            codes::DEMOS_INVALID,
                            format!(
                                "demonstration {} labels pixel ({x}, {y}), outside its {}×{} scene {}",
                                demo.id,
                                fields.width,
                                fields.height,
                                scene.display()
                            ),
                        ));
                    }
                    let pixel = *y as usize * fields.width + *x as usize;
                    let label = label_index[label.as_str()];
                    // Pixels whose residuals are known equal skip partial evaluation and
                    // merging (see `partial::KeyScratch`); the rest take the general path.
                    let keyed = scratch.compute(&evaluator, &fields, pixel, label);
                    let known = if keyed {
                        seen.get(scratch.key()).copied()
                    } else {
                        None
                    };
                    let index = match known {
                        Some(index) if merger.add_weight(index, weight) => index,
                        _ => {
                            let formula = evaluator.residual(&fields, pixel, label)?;
                            let index = merger.add_owned(formula, weight, i);
                            if keyed {
                                seen.insert(scratch.key().into(), index);
                            }
                            index
                        }
                    };
                    *counts.entry(index).or_default() += 1;
                    labelled_pixels += 1;
                }
            }
        }
        let mut list: Vec<(usize, usize)> = counts.into_iter().collect();
        list.sort_unstable();
        demo_constraints.push(list);
    }
    let holes = hole_ids
        .iter()
        .map(|&h| {
            let hole = &program.holes.holes[h];
            match &hole.bounds {
                Some(b) => HoleSpec::bounded(hole.display(), b.lo, b.hi),
                None if matches!(hole.ty, Type::Meters | Type::Degrees) => {
                    HoleSpec::bounded(hole.display(), 0.0, f64::INFINITY)
                }
                None => HoleSpec::unbounded(hole.display()),
            }
        })
        .collect();
    Ok(Residuals {
        problem: Problem {
            holes,
            soft: merger.finish(),
            hard: Vec::new(),
        },
        hole_ids,
        demo_constraints,
        labelled_pixels,
    })
}

/// Learns the holes of preference `pref` from `demos`.
pub fn learn(
    program: &Program,
    pref: usize,
    demos: &[Demo],
    scenes: &dyn SceneProvider,
    options: &LearnOptions,
) -> Result<LearnResult, Diagnostic> {
    if demos.is_empty() {
        return Err(Diagnostic::error(
            codes::DEMOS_INVALID,
            "there are no demonstrations to learn from",
        ));
    }
    let lowered = lower(program, pref)?;
    let residuals = build_residuals(program, &lowered, demos, scenes, options)?;
    let mut solution = solve::solve(&residuals.problem, options.backend, &options.limits)
        .map_err(|e| Diagnostic::error(codes::SOLVER_FAILED, format!("the solver failed: {e}")))?;
    keep_previous_values(program, &residuals, &mut solution);
    let holes = residuals
        .hole_ids
        .iter()
        .enumerate()
        .map(|(i, &h)| LearnedHole {
            id: h,
            name: program.holes.holes[h].display(),
            ty: program.holes.holes[h].ty,
            value: solution.values[i],
            interval: solution.intervals[i],
        })
        .collect();
    let demos = outcomes(demos, &residuals, &solution.satisfied);
    Ok(LearnResult {
        preference: lowered.name.clone(),
        holes,
        demos,
        constraints: residuals.problem.soft.len(),
        labelled_pixels: residuals.labelled_pixels,
        solution,
    })
}

fn outcomes(demos: &[Demo], residuals: &Residuals, satisfied: &[bool]) -> Vec<DemoOutcome> {
    demos
        .iter()
        .zip(&residuals.demo_constraints)
        .map(|(d, cons)| DemoOutcome {
            id: d.id.clone(),
            label: d.label().map(str::to_string),
            pixels: cons.iter().map(|(_, n)| n).sum(),
            satisfied_pixels: cons
                .iter()
                .filter(|(c, _)| satisfied[*c])
                .map(|(_, n)| n)
                .sum(),
        })
        .collect()
}

/// Restores previously learned values that are still optimal (see the module docs).
fn keep_previous_values(program: &Program, residuals: &Residuals, solution: &mut Solution) {
    let best = solution.satisfied_weight;
    for (i, &h) in residuals.hole_ids.iter().enumerate() {
        let Some(previous) = program.holes.holes[h].learned.as_ref().map(|l| l.value) else {
            continue;
        };
        if previous == solution.values[i] || !solution.intervals[i].contains(previous) {
            continue;
        }
        let mut values = solution.values.clone();
        values[i] = previous;
        let (weight, satisfied) = residuals.problem.evaluate(&values);
        if weight >= best {
            solution.values = values;
            solution.satisfied = satisfied;
            solution.satisfied_weight = weight;
        }
    }
}

/// Evaluates a complete program on demonstrations (no solving): which ones it satisfies.
pub fn evaluate_demos(
    program: &Program,
    pref: usize,
    demos: &[Demo],
    scenes: &dyn SceneProvider,
) -> Result<Vec<DemoOutcome>, Diagnostic> {
    let lowered = lower(program, pref)?;
    let unfilled: Vec<String> = lowered
        .holes()
        .iter()
        .filter(|h| program.holes.holes[**h].learned.is_none())
        .map(|h| program.holes.holes[*h].display())
        .collect();
    if !unfilled.is_empty() {
        return Err(Diagnostic::error(
            codes::UNFILLED_HOLES,
            format!(
                "the program has holes with no value: {}",
                unfilled.join(", ")
            ),
        )
        .with_hint("learn them first with `synapse learn`"));
    }
    let residuals = build_residuals(program, &lowered, demos, scenes, &LearnOptions::default())?;
    let values: Vec<f64> = residuals
        .hole_ids
        .iter()
        .map(|h| {
            program.holes.holes[*h]
                .learned
                .as_ref()
                .map(|l| l.value)
                .unwrap_or(f64::NAN)
        })
        .collect();
    let (_, satisfied) = residuals.problem.evaluate(&values);
    Ok(outcomes(demos, &residuals, &satisfied))
}

/// Where demonstrations' relative paths start: beside the demonstrations file.
pub fn demos_base(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;

    struct Dirs;
    impl SceneProvider for Dirs {
        fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
            Ok(Box::new(
                crate::scene::Scene::load(dir, None).map_err(Diagnostic::from)?,
            ))
        }
    }

    /// The reported case: `?d_entrance` learned from the bundled point demonstrations has
    /// the half-open optimal interval [1.5675…, ∞) and must not sit on its closed end.
    #[test]
    fn pixel_points_place_d_entrance_off_the_data_point() {
        let sketch = compile_str(
            "sketch.syn",
            include_str!("../examples/pixel_learning/sketch.syn"),
        );
        let program = &sketch.checked.program;
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/pixel_learning/points/demos.toml");
        let demos = crate::demos::load(&path, &program.preferences[0].labels).unwrap();
        for backend in [Backend::Exact, Backend::Z3] {
            let options = LearnOptions {
                backend,
                ..LearnOptions::default()
            };
            let result = learn(program, 0, &demos, &Dirs, &options).unwrap();
            let hole = result
                .holes
                .iter()
                .find(|h| h.name == "?d_entrance" || h.name == "d_entrance")
                .unwrap();
            let iv = hole.interval;
            assert!(iv.lo.is_finite() && iv.hi.is_infinite(), "{iv:?}");
            assert_eq!(hole.value, iv.lo + 1.0, "{backend:?}: {iv:?}");
            assert_eq!(result.satisfied_demos(), result.demos.len());
        }
    }
}
