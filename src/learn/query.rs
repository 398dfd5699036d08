//! Active queries: which pixels a person should label next.
//!
//! Takes a preference, its demonstrations, what learning made of them ([`LearnResult`]:
//! a value and an optimal interval per hole) and the scenes to ask about; produces up to
//! N [`Proposal`]s — pixels whose label the demonstrations leave open, each with the
//! hole(s) its answer would pin down and the label the program guesses now.
//!
//! A pixel's label is open when one of its breakpoints (see `evidence`) lies strictly
//! inside its hole's optimal interval: some optimal value of the hole labels it one way,
//! another the other way. Among those, the best question is the one whose answer halves
//! the open pixels of its hole, whichever way it goes: its score is the smaller of the
//! open pixel weight below and above its breakpoint (a pixel at the median of a hole with
//! many open pixels scores highest; one at the edge of the interval, almost nothing).
//! Proposals are picked greedily by score; each one picked removes the candidates near it
//! in the image (within [`QueryOptions::spacing`] of the scene's diagonal) and those of
//! the same hole near it in the open weight, so N proposals spread over the image and over
//! the holes rather than piling onto one spot.

use std::collections::HashSet;
use std::path::PathBuf;

use super::evidence::{breakpoints, sites, Breakpoints, SampledScene};
use super::{LearnResult, SceneProvider};
use crate::check::program::Program;
use crate::demos::{Demo, DemoKind};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::evaluate;
use crate::ir::lower;

/// Pixels sampled per scene for queries: finer than learning's sample, since a query names
/// one pixel.
pub const QUERY_PIXELS: usize = 1 << 17;

#[derive(Debug, Clone)]
pub struct QueryOptions {
    /// How many pixels to propose.
    pub count: usize,
    /// Proposals in one scene keep at least this share of the scene's diagonal apart.
    pub spacing: f64,
    /// Pixels sampled per scene.
    pub sample_pixels: usize,
    /// Pixels never to propose (scene, x, y): ones the person declined to answer.
    pub exclude: Vec<(PathBuf, u32, u32)>,
}

impl Default for QueryOptions {
    fn default() -> Self {
        QueryOptions {
            count: 5,
            spacing: 0.05,
            sample_pixels: QUERY_PIXELS,
            exclude: Vec::new(),
        }
    }
}

/// A pixel to ask the person about.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    pub scene: PathBuf,
    pub x: u32,
    pub y: u32,
    /// The holes whose optimal interval the answer would cut (names with `?`).
    pub holes: Vec<String>,
    /// The label the program gives the pixel now.
    pub guess: String,
    /// The open pixel weight the answer settles at least (in pixels of the scenes).
    pub score: f64,
}

/// Proposes up to `options.count` pixels of `scenes` to label next (see the module docs).
/// `result` is what learning `program`'s preference `pref` from `demos` gave.
pub fn query(
    program: &Program,
    pref: usize,
    demos: &[Demo],
    result: &LearnResult,
    provider: &dyn SceneProvider,
    scenes: &[PathBuf],
    options: &QueryOptions,
) -> Result<Vec<Proposal>, Diagnostic> {
    if options.count == 0 {
        return Ok(Vec::new());
    }
    if scenes.is_empty() {
        return Err(Diagnostic::error(
            codes::DEMOS_INVALID,
            "there is no scene to ask about: the demonstrations label no scene pixels",
        )
        .with_hint("give a scene with --scene DIR"));
    }
    let lowered = lower(program, pref)?;
    let hole_ids: Vec<usize> = result.holes.iter().map(|h| h.id).collect();
    let values: Vec<f64> = result.holes.iter().map(|h| h.value).collect();
    let mut sampled = Vec::with_capacity(scenes.len());
    for dir in scenes {
        let source = provider.open(dir)?;
        sampled.push(SampledScene::new(
            dir,
            &lowered,
            source.as_ref(),
            options.sample_pixels,
        )?);
    }
    let sites = sites(&lowered, &hole_ids);
    let bounds: Vec<(f64, f64)> = hole_ids
        .iter()
        .map(|&h| {
            let spec = super::hole_spec(program, h);
            (spec.lo, spec.hi)
        })
        .collect();
    // No deadline (so never `None`): a query is one pass over a sample of pixels.
    let found = breakpoints(
        &sites,
        &hole_ids,
        &sampled,
        &values,
        &bounds,
        program.holes.len(),
        None,
    )?
    .unwrap_or_default();
    let mut labelled = labelled_pixels(demos);
    labelled.extend(options.exclude.iter().cloned());
    let mut hole_values = vec![None; program.holes.len()];
    for (i, &h) in hole_ids.iter().enumerate() {
        hole_values[h] = Some(values[i]);
    }
    let guesses = sampled
        .iter()
        .map(|s| evaluate(&lowered, s, &hole_values))
        .collect::<Result<Vec<_>, _>>()?;
    let mut candidates = open_pixels(&found, result, &sampled, &guesses, &labelled);
    let mut holes_at: std::collections::HashMap<(usize, usize), Vec<usize>> = Default::default();
    for c in &candidates {
        let at = holes_at.entry((c.scene, c.pixel)).or_default();
        if !at.contains(&c.hole) {
            at.push(c.hole);
        }
    }
    // A pixel open for several holes answers a disjunction: "unsafe" there may be any of
    // them. Its answer pins one hole down only as far as the others cannot explain it,
    // so its score is shared among them.
    for c in &mut candidates {
        let open = holes_at.get(&(c.scene, c.pixel)).map_or(1, Vec::len);
        c.score /= open as f64;
    }
    let mut proposals: Vec<Proposal> = Vec::new();
    while proposals.len() < options.count {
        let Some(best) = candidates
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.score.total_cmp(&b.1.score).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i)
        else {
            break;
        };
        let c = candidates.swap_remove(best);
        let scene = &sampled[c.scene];
        let (x, y) = scene.pixel(c.pixel);
        let (w, h) = scene.full;
        let radius = options.spacing * ((w * w + h * h) as f64).sqrt();
        candidates.retain(|o| {
            let (ox, oy) = sampled[o.scene].pixel(o.pixel);
            let near = o.scene == c.scene
                && (f64::from(ox) - f64::from(x)).hypot(f64::from(oy) - f64::from(y)) < radius;
            let same_split = o.hole == c.hole
                && (o.below - c.below).abs() < 1.0 / (2.0 * (options.count as f64 + 1.0));
            !near && !same_split
        });
        let map = &guesses[c.scene];
        let guess = map
            .pixels
            .get(c.pixel)
            .and_then(|l| map.labels.get(*l as usize))
            .cloned()
            .unwrap_or_else(|| "(none)".to_string());
        let mut holes: Vec<String> = holes_at
            .get(&(c.scene, c.pixel))
            .map(|hs| hs.iter().map(|h| result.holes[*h].name.clone()).collect())
            .unwrap_or_default();
        holes.sort();
        proposals.push(Proposal {
            scene: scene.path.clone(),
            x,
            y,
            holes,
            guess,
            score: c.score,
        });
    }
    Ok(proposals)
}

/// A sampled pixel whose label the demonstrations leave open.
struct Candidate {
    scene: usize,
    pixel: usize,
    hole: usize,
    /// Posterior weight of the hole's values below this pixel's breakpoint.
    below: f64,
    score: f64,
}

/// The open pixels of every hole, scored by how much their answer is expected to lower
/// the expected loss (the Bayes risk) of the hole's value.
///
/// The loss of a value is the weight of the pixels it labels differently from the truth.
/// A pixel's weight is what it does to the mIOU: flipping it between labels `a` and `b`
/// moves their IoUs by about `1/|a|` and `1/|b|` (region sizes in the scenes asked
/// about), so pixels of a small label count more. The posterior over the hole's value is
/// learning's ([`LearnedHole::posterior`](super::LearnedHole)), or, when learning had no
/// evidence inside the interval, the open pixels' own spread. For a breakpoint `b`, the
/// answer tells on which side of `b` the value is; the score is the risk now minus the
/// expected risk after the answer, each side with its own posterior median.
fn open_pixels(
    found: &Breakpoints,
    result: &LearnResult,
    scenes: &[SampledScene],
    guesses: &[crate::eval::LabelMap],
    labelled: &HashSet<(PathBuf, u32, u32)>,
) -> Vec<Candidate> {
    // Region size of each label over the scenes asked about, at the learned values.
    let labels = guesses.first().map(|m| m.labels.len()).unwrap_or(0);
    let mut region = vec![0.0f64; labels];
    for (map, scene) in guesses.iter().zip(scenes) {
        for &p in &map.pixels {
            if let Some(r) = region.get_mut(p as usize) {
                *r += scene.weight();
            }
        }
    }
    let sensitivity = |l: u8| 1.0 / region.get(l as usize).copied().unwrap_or(1.0).max(1.0);
    let mut out = Vec::new();
    for (h, list) in found.per_hole.iter().enumerate() {
        let iv = result.holes[h].interval;
        let inside: Vec<_> = list
            .iter()
            .filter(|b| b.now && b.value > iv.lo && b.value < iv.hi && b.below != b.above)
            .collect();
        if inside.is_empty() {
            continue;
        }
        // Loss weight along the axis: cumulative, at each open pixel.
        let loss: Vec<(f64, f64)> = inside
            .iter()
            .map(|b| {
                let w =
                    scenes[b.scene].weight() * (sensitivity(b.below) + sensitivity(b.above)) / 2.0;
                (b.value, w)
            })
            .collect();
        let atoms = posterior_atoms(&result.holes[h].posterior, &loss);
        let risk = Risk::new(&atoms, &loss);
        let now = risk.of(0, atoms.len());
        for b in inside {
            let scene = &scenes[b.scene];
            let (x, y) = scene.pixel(b.pixel);
            if labelled.contains(&(scene.path.clone(), x, y)) {
                continue;
            }
            let k = atoms.partition_point(|(v, _)| *v < b.value);
            let after = risk.of(0, k) + risk.of(k, atoms.len());
            out.push(Candidate {
                scene: b.scene,
                pixel: b.pixel,
                hole: h,
                below: risk.mass(0, k),
                score: (now - after).max(0.0),
            });
        }
    }
    out
}

/// The posterior as point masses on the hole's axis: learning's segments (a segment open
/// to infinity sits at its finite end), or, without them, the open pixels' loss weights.
fn posterior_atoms(segments: &[crate::solve::Segment], loss: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let atoms: Vec<(f64, f64)> = segments
        .iter()
        .filter(|s| s.mass > 0.0)
        .map(|s| {
            let at = match (s.lo.is_finite(), s.hi.is_finite()) {
                (true, true) => s.lo / 2.0 + s.hi / 2.0,
                (true, false) => s.lo,
                (false, true) => s.hi,
                (false, false) => 0.0,
            };
            (at, s.mass)
        })
        .collect();
    if !atoms.is_empty() {
        return atoms;
    }
    let total: f64 = loss.iter().map(|(_, w)| w).sum();
    loss.iter()
        .map(|(v, w)| (*v, w / total.max(f64::MIN_POSITIVE)))
        .collect()
}

/// Expected loss of the posterior median over runs of posterior atoms, by prefix sums.
struct Risk {
    /// Per atom: its value, and the cumulative loss weight of open pixels below it.
    at: Vec<f64>,
    /// Prefix sums of atom mass, and of mass × cumulative loss.
    mass: Vec<f64>,
    moment: Vec<f64>,
}

impl Risk {
    fn new(atoms: &[(f64, f64)], loss: &[(f64, f64)]) -> Risk {
        let mut cumulative = Vec::with_capacity(loss.len() + 1);
        cumulative.push(0.0);
        for (_, w) in loss {
            cumulative.push(cumulative[cumulative.len() - 1] + w);
        }
        let at: Vec<f64> = atoms
            .iter()
            .map(|(v, _)| cumulative[loss.partition_point(|(x, _)| x < v)])
            .collect();
        let (mut mass, mut moment) = (vec![0.0], vec![0.0]);
        for ((_, p), c) in atoms.iter().zip(&at) {
            mass.push(mass[mass.len() - 1] + p);
            moment.push(moment[moment.len() - 1] + p * c);
        }
        Risk { at, mass, moment }
    }

    fn mass(&self, a: usize, z: usize) -> f64 {
        self.mass[z] - self.mass[a]
    }

    /// `Σ_{a ≤ i < z} mass_i · |loss_i − loss_m|`, with `m` the weighted median of the run.
    fn of(&self, a: usize, z: usize) -> f64 {
        if z <= a {
            return 0.0;
        }
        let half = self.mass[a] + self.mass(a, z) / 2.0;
        let m = (self.mass[a + 1..=z].partition_point(|c| *c < half) + a).min(z - 1);
        let c = self.at[m];
        let below = c * (self.mass[m] - self.mass[a]) - (self.moment[m] - self.moment[a]);
        let above = (self.moment[z] - self.moment[m]) - c * (self.mass[z] - self.mass[m]);
        below + above
    }
}

fn labelled_pixels(demos: &[Demo]) -> HashSet<(PathBuf, u32, u32)> {
    let mut out = HashSet::new();
    for d in demos {
        if let DemoKind::Pixels { scene, pixels, .. } = &d.kind {
            for (x, y, _) in pixels {
                out.insert((scene.clone(), *x, *y));
            }
        }
    }
    out
}

/// The scenes the demonstrations label pixels of, each once, in order of appearance.
pub fn demonstrated_scenes(demos: &[Demo]) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = Vec::new();
    for d in demos {
        if let DemoKind::Pixels { scene, .. } = &d.kind {
            if !out.contains(scene) {
                out.push(scene.clone());
            }
        }
    }
    out
}
