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
//! Where inside its optimal interval each value goes is decided by evidence beyond the
//! labelled pixels (`solve::solve_guided`, `solve::values`): the demonstrated scenes'
//! unlabelled pixels and where each would change label (`evidence`; a feature-vector
//! demonstration counts as a one-pixel scene), the clicks read as examples of their labels,
//! and the values the sentences state (`stated`). `report` turns what learning noticed into
//! warnings; `query` proposes what to label next.
//!
//! Learning again keeps the values a program already has where they are still optimal:
//! after solving, each previously learned value that lies in its new optimal interval is
//! restored (one hole at a time, keeping the objective) — where the scenes give a posterior,
//! only when no pixel of them would be labelled differently — so re-learning with more
//! demonstrations changes only what the new demonstrations require.

mod evidence;
mod query;
mod report;
mod stated;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cancel::Cancel;
use crate::check::program::Program;
use crate::check::types::Type;
use crate::demos::{Demo, DemoKind, FeatureVector};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::holes::HoleId;
use crate::ir::{lower, Lowered};
use crate::partial::{KeyScratch, PartialEvaluator};
use crate::solve::{
    self, Backend, HoleSpec, Interval, Limits, Merger, Problem, Segment, Solution, ValueEvidence,
};

pub use evidence::{
    breakpoints, sites, value_evidence, Breakpoint, Breakpoints, Click, SampledScene, Site,
};
pub use query::{demonstrated_scenes, query, Proposal, QueryOptions};
pub use report::warnings;
pub use stated::{stated_values, Stated};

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
    /// When the whole of learning must be over: turning demonstrations into constraints,
    /// the search and placing the values. `None`: `limits.time` from the start of
    /// [`learn`]. A command sets it from its own start, so that reading and compiling count.
    pub deadline: Option<Instant>,
    /// Stops the search as its time limit would (the REPL's Ctrl-C; never on the command
    /// line). The caller that asked drops the result.
    pub cancel: Cancel,
}

impl Default for LearnOptions {
    fn default() -> Self {
        LearnOptions {
            backend: Backend::Auto,
            limits: Limits::default(),
            recency_half_life: None,
            deadline: None,
            cancel: Cancel::never(),
        }
    }
}

impl LearnOptions {
    /// The deadline of learning that starts now.
    fn deadline_from(&self, now: Instant) -> Instant {
        self.deadline
            .unwrap_or_else(|| solve::deadline_after(now, self.limits.time))
    }
}

/// Pixels turned into constraints between two looks at the clock.
const PIXELS_PER_CLOCK_CHECK: usize = 64;

/// The error when the time limit runs out before the search could start.
fn out_of_time_building(
    options: &LearnOptions,
    done: usize,
    total: usize,
    pixels: usize,
) -> Diagnostic {
    Diagnostic::error(
        codes::TIME_LIMIT_BEFORE_SEARCH,
        format!(
            "the time limit ({} s) ran out while the demonstrations were turned into \
             constraints ({done} of {total} demonstrations, {pixels} labelled pixels done); \
             nothing was learned",
            crate::writeback::number(options.limits.time.as_secs_f64())
        ),
    )
    .with_hint("raise --time-limit, or learn from fewer or smaller demonstrations")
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
    /// Where in the interval the value probably is (`solve::posterior`); empty when the
    /// demonstrated scenes say nothing about it.
    pub posterior: Vec<Segment>,
}

/// A value a demonstration's sentence states, and what learning made of it.
#[derive(Debug, Clone, PartialEq)]
pub struct StatedUse {
    pub hole: HoleId,
    pub value: f64,
    pub demo: String,
    pub text: String,
    /// The hole took this value.
    pub used: bool,
    /// The value lies in the hole's optimal interval (when not, the demonstrations
    /// contradict the sentence).
    pub inside: bool,
}

/// A learned value held at a bound the program declares (`?d in 0..5`) although a value
/// past it would satisfy more of the demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub struct AtBound {
    pub hole: String,
    pub ty: Type,
    /// The declared bound the value is held at, and whether it is the upper one.
    pub bound: f64,
    pub upper: bool,
    /// A value past the bound that does better, and how much more demonstration weight it
    /// satisfies (in labelled pixels of weight 1).
    pub better: f64,
    pub gain: f64,
}

#[derive(Debug, Clone)]
pub struct LearnResult {
    /// Values the sentences state, per hole they were matched to.
    pub stated: Vec<StatedUse>,
    /// Pairs of demonstrations that label one location both ways.
    pub conflicts: Vec<Conflict>,
    /// Values held at a declared bound that a wider bound would improve.
    pub at_bound: Vec<AtBound>,
    /// Holes no demonstration constrains: their value is a default.
    pub unconstrained: Vec<String>,
    pub preference: String,
    pub holes: Vec<LearnedHole>,
    pub demos: Vec<DemoOutcome>,
    pub solution: Solution,
    /// Distinct residuals after merging, and labelled pixels before.
    pub constraints: usize,
    pub labelled_pixels: usize,
    /// The time limit came before the unlabelled pixels were read as evidence: the values
    /// were placed inside their intervals by the rule alone.
    pub evidence_skipped: bool,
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
                    proven: self.proven(),
                };
                (h.name.trim_start_matches('?').to_string(), value)
            })
            .collect()
    }

    /// Whether the search proved the objective optimal and every interval was widened
    /// to its maximal range: only then are the intervals called "optimal".
    pub fn proven(&self) -> bool {
        self.solution.optimal && self.solution.intervals_maximal
    }

    /// What the learned block's summary adds when the result is not [`proven`](Self::proven).
    pub fn limit_note(&self) -> &'static str {
        match (self.solution.optimal, self.solution.intervals_maximal) {
            (true, true) => "",
            (true, false) => {
                " The time limit stopped widening the intervals: they keep the objective, \
                 but may be narrower than the optimal ones (`within`)."
            }
            (false, _) => {
                " The time limit cut the search: the values are the best found, not proven \
                 optimal (`within`)."
            }
        }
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
    /// The demonstrated scenes, sampled (see `evidence`), each once; and each
    /// feature-vector demonstration as a one-pixel scene of its own.
    pub scenes: Vec<SampledScene>,
    /// Pairs of demonstrations that label the same location both ways.
    pub conflicts: Vec<Conflict>,
}

/// Two demonstrations that label one location differently: no program can satisfy both.
#[derive(Debug, Clone, PartialEq)]
pub struct Conflict {
    pub first: String,
    pub second: String,
    /// The labels, in the order of the demonstrations.
    pub labels: (String, String),
    /// The scene and pixel, for pixel demonstrations (feature vectors: identical features).
    pub at: Option<(PathBuf, u32, u32)>,
    /// How many pixels the two label both ways (1 for points and feature vectors).
    pub pixels: usize,
}

impl Conflict {
    /// "A and B label pixel (x, y) of S both ways (safe and unsafe)".
    pub fn summary(&self) -> String {
        let (a, b) = &self.labels;
        let place = match &self.at {
            Some((scene, x, y)) if self.pixels > 1 => format!(
                "{} pixels of {}, the first at ({x}, {y})",
                self.pixels,
                scene.display()
            ),
            Some((scene, x, y)) => format!("pixel ({x}, {y}) of {}", scene.display()),
            None => "the same location (identical features)".to_string(),
        };
        format!(
            "{} and {} label {place} both ways ({a} and {b})",
            self.first, self.second
        )
    }

    pub fn diagnostic(&self) -> Diagnostic {
        Diagnostic::warning(
            codes::CONFLICTING_DEMOS,
            format!(
                "demonstrations {}; no program satisfies both",
                self.summary()
            ),
        )
        .with_hint("remove or correct one of them, or give the one you trust a higher `weight`")
    }
}

/// Which demonstration labelled each pixel of a scene first: finds conflicting pairs.
struct Owners {
    width: usize,
    /// Per pixel: 0 unlabelled, else 1 + index into `claims`.
    grid: Vec<u32>,
}

/// The first pixel two demonstrations disagree on, their labels there, and how many
/// pixels they disagree on.
struct Disagreement {
    x: u32,
    y: u32,
    labels: (usize, usize),
    pixels: usize,
}

/// Claims the pixels of demonstration `demo`; a pixel an earlier demonstration gave
/// another label is a disagreement of the pair.
fn record_conflicts(
    owners: &mut Owners,
    claims: &mut Vec<(usize, usize)>,
    demo: usize,
    pixels: &[(u32, u32, String)],
    label_index: &HashMap<&str, usize>,
    found: &mut HashMap<(usize, usize), Disagreement>,
) {
    for (x, y, label) in pixels {
        let l = label_index[label.as_str()];
        let cell = &mut owners.grid[*y as usize * owners.width + *x as usize];
        if *cell == 0 {
            claims.push((demo, l));
            *cell = claims.len() as u32;
            continue;
        }
        let (other, other_label) = claims[*cell as usize - 1];
        if other_label != l && other != demo {
            found
                .entry((other, demo))
                .or_insert(Disagreement {
                    x: *x,
                    y: *y,
                    labels: (other_label, l),
                    pixels: 0,
                })
                .pixels += 1;
        }
    }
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
    let mut sampled: Vec<SampledScene> = Vec::new();
    let mut owners: HashMap<PathBuf, Owners> = HashMap::new();
    let mut claims: Vec<(usize, usize)> = Vec::new();
    let mut found: HashMap<(usize, usize), Disagreement> = HashMap::new();
    let mut seen_features: Vec<(usize, &BTreeMap<String, crate::demos::FeatureValue>)> = Vec::new();
    let mut feature_conflicts: Vec<(usize, usize)> = Vec::new();
    let n = demos.len();
    let deadline = options.deadline;
    let time_up = || deadline.is_some_and(|d| Instant::now() >= d);
    for (i, demo) in demos.iter().enumerate() {
        options.cancel.check()?;
        if time_up() {
            return Err(out_of_time_building(options, i, n, labelled_pixels));
        }
        let recency = recency(options, i, n);
        // Integer weights for the solver: three decimals of the demonstration's weight.
        let weight = ((demo.weight * recency * 1000.0).round() as u64).max(1);
        let mut counts: HashMap<usize, usize> = HashMap::new();
        match &demo.kind {
            DemoKind::Features { label, features } => {
                if let Some((other, _)) = seen_features
                    .iter()
                    .find(|(j, f)| *f == features && demos[*j].label() != Some(label.as_str()))
                {
                    feature_conflicts.push((*other, i));
                }
                seen_features.push((i, features));
                let source = FeatureVector {
                    id: &demo.id,
                    features,
                    domain: &program.domain,
                };
                // The location is evidence like a scene's unlabelled pixels: for the holes
                // that do not decide its label, it shows where their values occur.
                sampled.push(SampledScene::new(
                    &PathBuf::from(format!("<features of {}>", demo.id)),
                    lowered,
                    &source,
                    1,
                )?);
                let fields = evaluator.fields(&source)?;
                let formula = evaluator.residual(&fields, 0, label_index[label.as_str()])?;
                *counts.entry(merger.add(&formula, weight, i)).or_default() += 1;
                labelled_pixels += 1;
            }
            DemoKind::Pixels {
                scene,
                pixels,
                mask,
            } => {
                let source = scenes.open(scene)?;
                let fields = evaluator.fields(source.as_ref())?;
                if let Some(mask) = mask {
                    check_mask_size(demo, mask, scene, fields.width, fields.height)?;
                }
                if !sampled.iter().any(|s| s.path == *scene) {
                    sampled.push(SampledScene::new(
                        scene,
                        lowered,
                        source.as_ref(),
                        evidence::SAMPLE_PIXELS,
                    )?);
                }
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
                    if labelled_pixels.is_multiple_of(PIXELS_PER_CLOCK_CHECK) {
                        options.cancel.check()?;
                        if time_up() {
                            return Err(out_of_time_building(options, i, n, labelled_pixels));
                        }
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
                let grid = owners.entry(scene.clone()).or_insert_with(|| Owners {
                    width: fields.width,
                    grid: vec![0; fields.width * fields.height],
                });
                record_conflicts(grid, &mut claims, i, pixels, &label_index, &mut found);
            }
        }
        let mut list: Vec<(usize, usize)> = counts.into_iter().collect();
        list.sort_unstable();
        demo_constraints.push(list);
    }
    let holes = hole_ids.iter().map(|&h| hole_spec(program, h)).collect();
    let label_name = |l: usize| lowered.labels.get(l).cloned().unwrap_or_default();
    let mut conflicts: Vec<Conflict> = found
        .into_iter()
        .map(|((a, b), d)| Conflict {
            first: demos[a].id.clone(),
            second: demos[b].id.clone(),
            labels: (label_name(d.labels.0), label_name(d.labels.1)),
            at: match &demos[b].kind {
                DemoKind::Pixels { scene, .. } => Some((scene.clone(), d.x, d.y)),
                DemoKind::Features { .. } => None,
            },
            pixels: d.pixels,
        })
        .collect();
    conflicts.extend(feature_conflicts.into_iter().map(|(a, b)| Conflict {
        first: demos[a].id.clone(),
        second: demos[b].id.clone(),
        labels: (
            demos[a].label().unwrap_or_default().to_string(),
            demos[b].label().unwrap_or_default().to_string(),
        ),
        at: None,
        pixels: 1,
    }));
    conflicts.sort_by(|a, b| (&a.first, &a.second).cmp(&(&b.first, &b.second)));
    Ok(Residuals {
        problem: Problem {
            holes,
            soft: merger.finish(),
            hard: Vec::new(),
        },
        hole_ids,
        demo_constraints,
        labelled_pixels,
        scenes: sampled,
        conflicts,
    })
}

/// The solver's view of a hole: its declared bounds, or `0..∞` for distances and angles.
pub fn hole_spec(program: &Program, h: HoleId) -> HoleSpec {
    let hole = &program.holes.holes[h];
    match &hole.bounds {
        Some(b) => HoleSpec::bounded(hole.display(), b.lo, b.hi),
        None if matches!(hole.ty, Type::Meters | Type::Degrees) => {
            HoleSpec::bounded(hole.display(), 0.0, f64::INFINITY)
        }
        None => HoleSpec::unbounded(hole.display()),
    }
}

/// The holes whose value sits at a bound the program declares while a value past it
/// would satisfy more (`solve::gain_past_bounds`); the default bound of distances and
/// angles (0) is not a declared one and is never reported.
fn held_at_bounds(program: &Program, residuals: &Residuals, solution: &Solution) -> Vec<AtBound> {
    let mut out = Vec::new();
    for (i, &h) in residuals.hole_ids.iter().enumerate() {
        let hole = &program.holes.holes[h];
        let Some(bounds) = &hole.bounds else {
            continue;
        };
        let iv = solution.intervals[i];
        let relaxed = match hole.ty {
            Type::Meters | Type::Degrees => (0.0_f64.min(bounds.lo), f64::INFINITY),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        for (upper, bound, touches) in [
            (false, bounds.lo, iv.lo <= bounds.lo),
            (true, bounds.hi, iv.hi >= bounds.hi),
        ] {
            let room = if upper {
                relaxed.1 > bound
            } else {
                relaxed.0 < bound
            };
            if !touches || !room {
                continue;
            }
            let side = if upper {
                (bound, relaxed.1)
            } else {
                (relaxed.0, bound)
            };
            if let Some((better, gain)) =
                solve::gain_past_bounds(&residuals.problem, &solution.values, i, side)
            {
                let past = if upper {
                    better > bound
                } else {
                    better < bound
                };
                if past && gain > 0 {
                    out.push(AtBound {
                        hole: hole.display(),
                        ty: hole.ty,
                        bound,
                        upper,
                        better,
                        gain: gain as f64 / 1000.0,
                    });
                }
            }
        }
    }
    out
}

/// A label mask must cover its scene exactly: a smaller one would label the top-left
/// corner of the scene, a larger one pixels that are not there.
fn check_mask_size(
    demo: &Demo,
    mask: &Path,
    scene: &Path,
    width: usize,
    height: usize,
) -> Result<(), Diagnostic> {
    let (mw, mh) = image::image_dimensions(mask).map_err(|e| {
        Diagnostic::error(
            codes::DEMOS_INVALID,
            format!("cannot read the label mask {}: {e}", mask.display()),
        )
    })?;
    if (mw as usize, mh as usize) != (width, height) {
        return Err(Diagnostic::error(
            codes::MASK_SIZE_MISMATCH,
            format!(
                "the label mask {} of demonstration {} is {mw}×{mh}, but its scene {} is {width}×{height}",
                mask.display(),
                demo.id,
                scene.display()
            ),
        )
        .with_hint("a mask has one value per pixel of its scene: make it again at the scene's size"));
    }
    Ok(())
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
    let deadline = options.deadline_from(Instant::now());
    let options = &LearnOptions {
        deadline: Some(deadline),
        ..options.clone()
    };
    let lowered = lower(program, pref)?;
    let residuals = build_residuals(program, &lowered, demos, scenes, options)?;
    let sites = sites(&lowered, &residuals.hole_ids);
    let clicks = clicks(demos, &lowered, &residuals.scenes, options);
    let stated = stated_values(demos, program, &residuals.hole_ids, &sites);
    let mut guide_error = None;
    let mut evidence_cut = false;
    let mut guide = |values: &[f64]| -> Vec<ValueEvidence> {
        if guide_error.is_some() || (residuals.scenes.is_empty() && stated.is_empty()) {
            return Vec::new();
        }
        if Instant::now() >= deadline {
            // Evidence only moves values within their intervals: without it they are
            // placed by the rule alone, and the report says so.
            evidence_cut = true;
            return Vec::new();
        }
        let mut evidence = if residuals.scenes.is_empty() {
            vec![ValueEvidence::default(); residuals.hole_ids.len()]
        } else {
            match guide_evidence(
                program, &lowered, &sites, &residuals, &clicks, values, deadline,
            ) {
                Ok(Some(e)) => e,
                Ok(None) => {
                    evidence_cut = true;
                    return Vec::new();
                }
                Err(d) => {
                    guide_error = Some(d);
                    return Vec::new();
                }
            }
        };
        for s in &stated {
            if let Some(e) = evidence.get_mut(s.hole) {
                e.stated.push(s.value);
            }
        }
        evidence
    };
    // The search gets what is left of the time limit.
    let limits = Limits {
        time: deadline
            .saturating_duration_since(Instant::now())
            .max(std::time::Duration::from_millis(1)),
        ..options.limits
    };
    let mut solution = solve::solve_cancellable(
        &residuals.problem,
        options.backend,
        &limits,
        &mut guide,
        &options.cancel,
    )
    .map_err(|e| Diagnostic::error(codes::SOLVER_FAILED, format!("the solver failed: {e}")))?;
    if let Some(d) = guide_error {
        return Err(d);
    }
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
            posterior: solution.posteriors.get(i).cloned().unwrap_or_default(),
        })
        .collect();
    let stated = stated
        .iter()
        .map(|s| StatedUse {
            hole: residuals.hole_ids[s.hole],
            value: s.value,
            demo: s.demo.clone(),
            text: s.text.clone(),
            used: solution.values[s.hole] == s.value,
            inside: solution.intervals[s.hole].contains(s.value),
        })
        .collect();
    let at_bound = held_at_bounds(program, &residuals, &solution);
    let unconstrained = residuals
        .hole_ids
        .iter()
        .enumerate()
        .filter(|(i, _)| {
            let (iv, spec) = (solution.intervals[*i], &residuals.problem.holes[*i]);
            iv.lo <= spec.lo && iv.hi >= spec.hi
        })
        .map(|(_, &h)| program.holes.holes[h].display())
        .collect();
    let demos = outcomes(demos, &residuals, &solution.satisfied);
    Ok(LearnResult {
        stated,
        conflicts: residuals.conflicts.clone(),
        at_bound,
        unconstrained,
        preference: lowered.name.clone(),
        holes,
        demos,
        constraints: residuals.problem.soft.len(),
        labelled_pixels: residuals.labelled_pixels,
        solution,
        evidence_skipped: evidence_cut,
    })
}

/// The evidence the value rule gets at `values` (problem order): see `evidence`.
/// `None` when `deadline` came first.
fn guide_evidence(
    program: &Program,
    lowered: &Lowered,
    sites: &[Site],
    residuals: &Residuals,
    clicks: &[Click],
    values: &[f64],
    deadline: Instant,
) -> Result<Option<Vec<ValueEvidence>>, Diagnostic> {
    let bounds: Vec<(f64, f64)> = residuals
        .problem
        .holes
        .iter()
        .map(|h| (h.lo, h.hi))
        .collect();
    let found = breakpoints(
        sites,
        &residuals.hole_ids,
        &residuals.scenes,
        values,
        &bounds,
        program.holes.len(),
        Some(deadline),
    )?;
    let Some(found) = found else {
        return Ok(None);
    };
    if Instant::now() >= deadline {
        return Ok(None);
    }
    let mut holes = vec![None; program.holes.len()];
    for (i, &h) in residuals.hole_ids.iter().enumerate() {
        holes[h] = values.get(i).copied();
    }
    let current = residuals
        .scenes
        .iter()
        .map(|s| crate::eval::evaluate(lowered, s, &holes))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Some(value_evidence(
        &found,
        &residuals.scenes,
        &current,
        clicks,
        values,
    )))
}

/// The labelled points of point demonstrations, as clicks on the sampled scenes.
fn clicks(
    demos: &[Demo],
    lowered: &Lowered,
    scenes: &[SampledScene],
    options: &LearnOptions,
) -> Vec<Click> {
    let n = demos.len();
    let mut out = Vec::new();
    for (i, demo) in demos.iter().enumerate() {
        let DemoKind::Pixels {
            scene,
            pixels,
            mask: None,
        } = &demo.kind
        else {
            continue;
        };
        let Some(s) = scenes.iter().position(|s| s.path == *scene) else {
            continue;
        };
        let weight = demo.weight * recency(options, i, n);
        for (_, _, label) in pixels {
            if let Some(l) = lowered.labels.iter().position(|x| x == label) {
                out.push(Click {
                    scene: s,
                    label: l as u8,
                    weight,
                });
            }
        }
    }
    out
}

fn recency(options: &LearnOptions, i: usize, n: usize) -> f64 {
    options
        .recency_half_life
        .map(|h| 0.5f64.powf((n - 1 - i) as f64 / h.max(1e-9)))
        .unwrap_or(1.0)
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

/// Restores previously learned values that are still optimal (see the module docs). Where
/// the demonstrated scenes give a posterior, a previous value is restored only inside the
/// same segment as the new one: then no pixel of those scenes is labelled differently, and
/// a value the new demonstrations have made implausible is not kept for stability's sake.
fn keep_previous_values(program: &Program, residuals: &Residuals, solution: &mut Solution) {
    let best = solution.satisfied_weight;
    for (i, &h) in residuals.hole_ids.iter().enumerate() {
        let Some(previous) = program.holes.holes[h].learned.as_ref().map(|l| l.value) else {
            continue;
        };
        if previous == solution.values[i] || !solution.intervals[i].contains(previous) {
            continue;
        }
        let posterior = solution.posteriors.get(i).map(Vec::as_slice).unwrap_or(&[]);
        let now = solution.values[i];
        let same_segment = posterior
            .iter()
            .any(|s| s.lo <= now.min(previous) && now.max(previous) <= s.hi);
        if !posterior.is_empty() && !same_segment {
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
    /// the half-open optimal interval [1.5675…, ∞). It must not sit on its closed end; with
    /// the scenes' pixels as evidence it goes where they split (the truth is 3 m), with
    /// either backend, and every demonstration stays satisfied.
    #[test]
    fn pixel_points_place_d_entrance_off_the_data_point() {
        let sketch = compile_str(
            "sketch.syn",
            include_str!("../../examples/pixel_learning/sketch.syn"),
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
            assert!(
                iv.contains(hole.value),
                "{backend:?}: {} {iv:?}",
                hole.value
            );
            assert!(
                hole.value > iv.lo + 0.5,
                "{backend:?}: {} {iv:?}",
                hole.value
            );
            assert!(!hole.posterior.is_empty(), "{backend:?}: no posterior");
            assert_eq!(result.satisfied_demos(), result.demos.len());
        }
    }
}
