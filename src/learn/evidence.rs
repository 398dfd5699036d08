//! What the demonstrated scenes say about each hole besides their labelled pixels.
//!
//! A person who clicks one pixel of a scene shows the whole scene. The unlabelled pixels do
//! not say which label they have, but they do say *where labels can change*: for a
//! threshold atom `distance_to(person) > ?d`, the pixels whose label flips as `?d` moves
//! are those whose label this atom decides (with the other holes where they are), and
//! each flips at its own distance. Those values — the hole's **breakpoints** — are how
//! the pixels of the scene are spread along the hole's axis, and the value rule in
//! `solve::values` uses them to split the pixels whose label the demonstrations leave open
//! in half rather than to sit at an end of the optimal interval.
//!
//! Takes the lowered preference, the problem's holes and a few sampled scenes (kept by
//! learning while it has each demonstrated scene open, [`SampledScene`]); produces, for
//! given hole values, the breakpoints of every hole ([`Breakpoints`]), each with the
//! sampled pixel it came from (active queries use the pixels, the value rule the values).
//!
//! How: the *sites* of a hole are the comparisons that depend on that hole alone, linearly
//! (`feature > ?d`, `depth < 2 * ?r + 1`). For each site the evaluator computes, over the
//! whole sampled image, the label map with the comparison forced true and forced false
//! (the pixels where they differ are the ones the site decides) and the comparison's
//! difference `lhs - rhs` at the hole = 0 and = 1 (linear, so the breakpoint is where it
//! crosses zero). Everything is whole-image evaluation; nothing is traced pixel by pixel.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use ndarray::Array2;

use crate::diagnostics::Diagnostic;
use crate::eval::{evaluate, evaluate_node, FeatureSource, LabelMap};
use crate::holes::HoleId;
use crate::ir::{Bits, FeatureRef, Lowered, Node, NodeId};
use crate::syntax::ast::{ArithOp, ClassKind, CmpOp};

/// Pixels kept per sampled scene: enough for the shape of each feature's distribution,
/// few enough that thirty scenes cost a few tens of megabytes.
pub const SAMPLE_PIXELS: usize = 1 << 15;

/// A demonstrated scene's feature fields on a regular grid of its pixels (every
/// `stride`-th pixel along each axis): a [`FeatureSource`] of its own.
pub struct SampledScene {
    pub path: PathBuf,
    /// Size of the original scene.
    pub full: (usize, usize),
    pub stride: usize,
    pub width: usize,
    pub height: usize,
    fields: HashMap<FeatureRef, Arc<Array2<f32>>>,
    classes: HashMap<(ClassKind, String), Option<f32>>,
}

impl SampledScene {
    /// Samples the fields `program` reads from an open scene, keeping at most about
    /// `budget` pixels.
    pub fn new(
        path: &Path,
        program: &Lowered,
        scene: &dyn FeatureSource,
        budget: usize,
    ) -> Result<SampledScene, Diagnostic> {
        let (height, width) = scene.shape();
        let mut stride = 1;
        while width.div_ceil(stride) * height.div_ceil(stride) > budget.max(1) {
            stride += 1;
        }
        let (sw, sh) = (width.div_ceil(stride), height.div_ceil(stride));
        let mut fields = HashMap::new();
        let mut classes = HashMap::new();
        for node in &program.nodes {
            match node {
                Node::Feature(f) if !fields.contains_key(f) => {
                    let full = scene.field(f)?;
                    let sampled = if stride == 1 {
                        full
                    } else {
                        Arc::new(Array2::from_shape_fn((sh, sw), |(y, x)| {
                            full[(y * stride, x * stride)]
                        }))
                    };
                    fields.insert(f.clone(), sampled);
                }
                Node::Class(kind, name) => {
                    classes.insert((*kind, name.clone()), scene.class_value(*kind, name));
                }
                _ => {}
            }
        }
        Ok(SampledScene {
            path: path.to_path_buf(),
            full: (width, height),
            stride,
            width: sw,
            height: sh,
            fields,
            classes,
        })
    }

    /// The original scene's pixel of sampled pixel `i`.
    pub fn pixel(&self, i: usize) -> (u32, u32) {
        let (x, y) = (i % self.width, i / self.width);
        ((x * self.stride) as u32, (y * self.stride) as u32)
    }

    /// How many original pixels one sampled pixel stands for.
    pub fn weight(&self) -> f64 {
        (self.stride * self.stride) as f64
    }
}

impl FeatureSource for SampledScene {
    fn shape(&self) -> (usize, usize) {
        (self.height, self.width)
    }

    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
        self.fields.get(feature).cloned().ok_or_else(|| {
            Diagnostic::error(
                crate::diagnostics::codes::SOLVER_FAILED,
                format!("internal error: the sampled scene lacks `{feature}`"),
            )
        })
    }

    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        self.classes
            .get(&(kind, name.to_string()))
            .copied()
            .flatten()
    }
}

/// A comparison that depends on one hole alone.
#[derive(Debug, Clone)]
pub struct Site {
    /// The comparison node.
    pub node: NodeId,
    pub op: CmpOp,
    /// The hole, as an index into the problem's holes.
    pub hole: usize,
    /// The features the comparison reads (for matching sentences to holes).
    pub features: Vec<FeatureRef>,
    /// `program` with the node forced true, and forced false.
    forced: [Lowered; 2],
    /// `program` with one more node, `lhs - rhs` of the comparison.
    difference: (Lowered, NodeId),
}

/// The sites of every hole of `program`; `holes` lists the problem's holes in order.
pub fn sites(program: &Lowered, holes: &[HoleId]) -> Vec<Site> {
    let index: HashMap<HoleId, usize> = holes.iter().enumerate().map(|(i, h)| (*h, i)).collect();
    // Per node: the holes it depends on (None once it depends on several), whether it is
    // linear in them, and the features it reads.
    #[derive(Clone)]
    struct Dep {
        hole: Option<usize>,
        many: bool,
        linear: bool,
        features: Vec<FeatureRef>,
    }
    let mut deps: Vec<Dep> = Vec::with_capacity(program.nodes.len());
    let join = |deps: &[Dep], kids: &[NodeId]| {
        let mut d = Dep {
            hole: None,
            many: false,
            linear: true,
            features: Vec::new(),
        };
        for &k in kids {
            let c = &deps[k];
            d.many |= c.many || (c.hole.is_some() && d.hole.is_some() && c.hole != d.hole);
            d.hole = d.hole.or(c.hole);
            d.linear &= c.linear;
            for f in &c.features {
                if !d.features.contains(f) {
                    d.features.push(f.clone());
                }
            }
        }
        d
    };
    let mut out = Vec::new();
    for (id, node) in program.nodes.iter().enumerate() {
        let dep = match node {
            Node::Feature(f) => Dep {
                hole: None,
                many: false,
                linear: true,
                features: vec![f.clone()],
            },
            Node::Hole(h) => Dep {
                hole: index.get(h).copied(),
                many: false,
                linear: true,
                features: Vec::new(),
            },
            Node::Const(_) | Node::Class(..) | Node::Label(_) => join(&deps, &[]),
            Node::Arith(op, a, b) => {
                let mut d = join(&deps, &[*a, *b]);
                // A product or quotient is linear only when one side is hole-free (and
                // the divisor is).
                let free = |k: NodeId| deps[k].hole.is_none() && !deps[k].many;
                d.linear &= match op {
                    ArithOp::Add | ArithOp::Sub => true,
                    ArithOp::Mul => free(*a) || free(*b),
                    ArithOp::Div => free(*b),
                };
                d
            }
            Node::Neg(a) => join(&deps, &[*a]),
            Node::Compare(op, a, b) => {
                let d = join(&deps, &[*a, *b]);
                if let (Some(hole), false, true) = (d.hole, d.many, d.linear) {
                    out.push((id, *op, hole, *a, *b, d.features.clone()));
                }
                // A condition is not a number: comparisons of it are never linear.
                Dep { linear: false, ..d }
            }
            Node::Not(a) => Dep {
                linear: false,
                ..join(&deps, &[*a])
            },
            Node::And(xs) | Node::Or(xs) => Dep {
                linear: false,
                ..join(&deps, xs)
            },
            Node::Select(c, t, f) => Dep {
                linear: false,
                ..join(&deps, &[*c, *t, *f])
            },
        };
        deps.push(dep);
    }
    out.into_iter()
        .map(|(node, op, hole, a, b, features)| {
            let forced = |v: f64| {
                let mut p = program.clone();
                p.nodes[node] = Node::Const(Bits::new(v));
                p
            };
            let mut diff = program.clone();
            diff.nodes.push(Node::Arith(ArithOp::Sub, a, b));
            let diff_node = diff.nodes.len() - 1;
            Site {
                node,
                op,
                hole,
                features,
                forced: [forced(1.0), forced(0.0)],
                difference: (diff, diff_node),
            }
        })
        .collect()
}

/// One unlabelled pixel whose label a hole decides: the hole's value at which it flips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breakpoint {
    pub value: f64,
    /// Index into the sampled scenes.
    pub scene: usize,
    /// Sampled pixel, row-major.
    pub pixel: usize,
    /// The pixel's label for hole values below `value`, and above it (equal for `==` and
    /// `!=` sites, which flip the pixel only at `value` itself).
    pub below: u8,
    pub above: u8,
    /// The pixel changes label as the hole moves with the other holes where they are
    /// (rather than only with the others at their bounds).
    pub now: bool,
}

/// Per hole (problem order), its breakpoints sorted by value.
#[derive(Default)]
pub struct Breakpoints {
    pub per_hole: Vec<Vec<Breakpoint>>,
}

/// The breakpoints of every hole at hole values `values` (problem order). `hole_ids`
/// maps problem indices to the program's hole ids; `bounds` are the holes' bounds.
///
/// Which pixels a hole decides depends on where the other holes are, and those are as
/// uncertain as this one. So besides the pixels it decides at `values` (marked
/// [`Breakpoint::now`]: only those change label as the hole moves from here), a hole
/// also gets those it decides with every other hole at its lower bound, and with every
/// other hole at its upper bound: between them, the pixels where the hole can matter at
/// all, whichever way the others go. That is the spread the value rule's prior takes; the
/// likelihood of the clicks and active queries use only the pixels decided now.
pub fn breakpoints(
    sites: &[Site],
    hole_ids: &[HoleId],
    scenes: &[SampledScene],
    values: &[f64],
    bounds: &[(f64, f64)],
    hole_count: usize,
    deadline: Option<std::time::Instant>,
) -> Result<Option<Breakpoints>, Diagnostic> {
    let mut per_hole: Vec<Vec<Breakpoint>> = vec![Vec::new(); hole_ids.len()];
    let setting = |pick: &dyn Fn(usize) -> f64| {
        let mut holes: Vec<Option<f64>> = vec![None; hole_count];
        for (i, &h) in hole_ids.iter().enumerate() {
            holes[h] = Some(pick(i));
        }
        holes
    };
    let now = setting(&|i| values.get(i).copied().unwrap_or(f64::NAN));
    let low = setting(&|i| bounds.get(i).map_or(f64::NEG_INFINITY, |b| b.0));
    let high = setting(&|i| bounds.get(i).map_or(f64::INFINITY, |b| b.1));
    for (s, scene) in scenes.iter().enumerate() {
        for site in sites {
            if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                return Ok(None);
            }
            let hole_id = hole_ids[site.hole];
            let mut seen = vec![false; scene.width * scene.height];
            for (k, others) in [&now, &low, &high].into_iter().enumerate() {
                // The site's own hole stays where it is: the forced node no longer reads it,
                // and its other sites (if any) should see their current value.
                let mut holes = others.clone();
                holes[hole_id] = now[hole_id];
                let [on, off] = &site.forced;
                let with_true = evaluate(on, scene, &holes)?;
                let with_false = evaluate(off, scene, &holes)?;
                let decided: Vec<usize> = decided_pixels(&with_true, &with_false)
                    .into_iter()
                    .filter(|p| !seen[*p])
                    .collect();
                if decided.is_empty() {
                    continue;
                }
                let (program, node) = &site.difference;
                let mut at = holes.clone();
                at[hole_id] = Some(0.0);
                let zero = evaluate_node(program, scene, &at, *node)?;
                at[hole_id] = Some(1.0);
                let one = evaluate_node(program, scene, &at, *node)?;
                for p in decided {
                    seen[p] = true;
                    let slope = f64::from(one[p]) - f64::from(zero[p]);
                    let value = -f64::from(zero[p]) / slope;
                    if slope == 0.0 || !value.is_finite() {
                        continue;
                    }
                    // `lhs - rhs = slope·(hole - value)`: below `value` it has the sign of
                    // `-slope`, so the comparison holds below for `>` with a falling
                    // difference and for `<` with a rising one.
                    let holds_below = match site.op {
                        CmpOp::Gt | CmpOp::Ge => slope < 0.0,
                        CmpOp::Lt | CmpOp::Le => slope > 0.0,
                        CmpOp::Ne => true,
                        CmpOp::Eq | CmpOp::Assign => false,
                    };
                    let holds_above = match site.op {
                        CmpOp::Eq | CmpOp::Assign | CmpOp::Ne => holds_below,
                        _ => !holds_below,
                    };
                    let label = |holds: bool| {
                        if holds {
                            with_true.pixels[p]
                        } else {
                            with_false.pixels[p]
                        }
                    };
                    per_hole[site.hole].push(Breakpoint {
                        value,
                        scene: s,
                        pixel: p,
                        below: label(holds_below),
                        above: label(holds_above),
                        now: k == 0,
                    });
                }
            }
        }
    }
    for list in &mut per_hole {
        list.sort_by(|a, b| a.value.total_cmp(&b.value));
    }
    Ok(Some(Breakpoints { per_hole }))
}

fn decided_pixels(a: &LabelMap, b: &LabelMap) -> Vec<usize> {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .enumerate()
        .filter(|(_, (x, y))| x != y)
        .map(|(i, _)| i)
        .collect()
}

/// A labelled point of a demonstration, read as an example of its label: a person who
/// shows a "safe" spot picks it from the safe region, so values of the holes that make
/// that region smaller explain the click better (the size principle of Bayesian concept
/// learning). Masks are not examples in this sense and give no clicks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Click {
    /// Index into the sampled scenes.
    pub scene: usize,
    pub label: u8,
    pub weight: f64,
}

/// For each hole: its breakpoints merged by value with the pixel weight at each, and the
/// log-likelihood of the clicks on each segment between them (segment `i` lies below
/// breakpoint `i`; the last lies above the last breakpoint), the other holes where they
/// are. `current` holds each sampled scene's label map at `values`.
pub fn value_evidence(
    found: &Breakpoints,
    scenes: &[SampledScene],
    current: &[LabelMap],
    clicks: &[Click],
    values: &[f64],
) -> Vec<crate::solve::ValueEvidence> {
    let labels = current.first().map(|m| m.labels.len()).unwrap_or(0);
    // Click weight per (scene, label).
    let mut shown = vec![vec![0.0f64; labels]; scenes.len()];
    for c in clicks {
        if let Some(n) = shown
            .get_mut(c.scene)
            .and_then(|row| row.get_mut(c.label as usize))
        {
            *n += c.weight;
        }
    }
    let any_clicks = shown.iter().flatten().any(|n| *n > 0.0);
    found
        .per_hole
        .iter()
        .enumerate()
        .map(|(h, list)| {
            let mut breakpoints: Vec<(f64, f64)> = Vec::new();
            for b in list {
                let w = scenes[b.scene].weight();
                match breakpoints.last_mut() {
                    Some((v, total)) if *v == b.value => *total += w,
                    _ => breakpoints.push((b.value, w)),
                }
            }
            let log_likelihood = if any_clicks {
                click_log_likelihood(list, scenes, current, &shown, values[h])
            } else {
                Vec::new()
            };
            crate::solve::ValueEvidence {
                breakpoints,
                log_likelihood,
                stated: Vec::new(),
            }
        })
        .collect()
}

/// `Σ_clicks −weight · log |region of the click's label in its scene|` on every segment
/// of the hole's axis, by one sweep over its breakpoints (sorted by value).
fn click_log_likelihood(
    list: &[Breakpoint],
    scenes: &[SampledScene],
    current: &[LabelMap],
    shown: &[Vec<f64>],
    at: f64,
) -> Vec<f64> {
    // Region sizes at the current value, then moved to "below every breakpoint".
    let mut counts: Vec<Vec<f64>> = current
        .iter()
        .zip(scenes)
        .map(|(map, scene)| {
            let mut c = vec![0.0; map.labels.len()];
            for &p in &map.pixels {
                if let Some(n) = c.get_mut(p as usize) {
                    *n += scene.weight();
                }
            }
            c
        })
        .collect();
    let shift = |counts: &mut Vec<Vec<f64>>, b: &Breakpoint, from: u8, to: u8| {
        let w = scenes[b.scene].weight();
        let row = &mut counts[b.scene];
        if let (Some(_), Some(_)) = (row.get(from as usize), row.get(to as usize)) {
            row[from as usize] -= w;
            row[to as usize] += w;
        }
    };
    // Only pixels decided with the other holes where they are change label as this hole
    // moves from here.
    for b in list.iter().filter(|b| b.now && b.value < at) {
        shift(&mut counts, b, b.above, b.below);
    }
    let term = |count: f64, n: f64, floor: f64| -n * count.max(floor).ln();
    let mut ll: f64 = 0.0;
    for (s, row) in counts.iter().enumerate() {
        for (r, &count) in row.iter().enumerate() {
            if shown[s][r] > 0.0 {
                ll += term(count, shown[s][r], scenes[s].weight());
            }
        }
    }
    let mut out = Vec::with_capacity(list.len() + 1);
    let mut i = 0;
    while i < list.len() {
        out.push(ll);
        let v = list[i].value;
        while i < list.len() && list[i].value == v {
            let b = &list[i];
            i += 1;
            if !b.now {
                continue;
            }
            let s = b.scene;
            let floor = scenes[s].weight();
            for r in [b.below, b.above] {
                if let Some(&n) = shown[s].get(r as usize).filter(|n| **n > 0.0) {
                    ll -= term(counts[s][r as usize], n, floor);
                }
            }
            shift(&mut counts, b, b.below, b.above);
            for r in [b.below, b.above] {
                if let Some(&n) = shown[s].get(r as usize).filter(|n| **n > 0.0) {
                    ll += term(counts[s][r as usize], n, floor);
                }
            }
        }
    }
    out.push(ll);
    out
}
