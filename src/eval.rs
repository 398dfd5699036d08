//! The evaluator: a lowered preference over a scene's feature fields → a label per pixel.
//!
//! Every node of the DAG is computed once, as a whole image: numeric nodes are `f32`
//! fields (or scalars, which never get expanded), boolean nodes are byte masks. The
//! decision list is applied last: a pixel takes the label of the first rule whose mask
//! holds there; pixels no rule covers get [`NO_LABEL`].
//!
//! Evaluation can be cancelled ([`evaluate_cancellable`]): between tiles, and before each
//! feature field through [`Cancellable`], which any other reader of fields can use too.

use std::sync::Arc;

use ndarray::Array2;

use crate::cancel::Cancel;
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::{FeatureRef, Lowered, Node};
use crate::syntax::ast::{ArithOp, ClassKind, CmpOp};

/// The label value of pixels no rule covers (a preference without `otherwise`).
pub const NO_LABEL: u8 = 255;

/// What the evaluator needs from a scene.
pub trait FeatureSource {
    /// `(height, width)`.
    fn shape(&self) -> (usize, usize);
    /// The field of a builtin feature, in row-major order.
    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic>;
    /// The value the `terrain` field uses for a terrain class; `None` when the scene does
    /// not know the class (no pixel can then be on it).
    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32>;
    /// A one-location source (a feature-vector demonstration) may know a feature more
    /// precisely than `f32`; learning uses it so thresholds next to a data point are
    /// decided as the data says.
    fn exact(&self, _feature: &FeatureRef) -> Option<f64> {
        None
    }
}

/// A label per pixel, row-major, indices into `labels`.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelMap {
    pub width: usize,
    pub height: usize,
    pub labels: Vec<String>,
    pub pixels: Vec<u8>,
}

impl LabelMap {
    /// Share of pixels per label (and of unlabelled pixels, last), in [0, 1].
    pub fn shares(&self) -> Vec<(String, f64)> {
        let mut counts = vec![0usize; self.labels.len() + 1];
        for &p in &self.pixels {
            let i = if (p as usize) < self.labels.len() {
                p as usize
            } else {
                self.labels.len()
            };
            counts[i] += 1;
        }
        let total = self.pixels.len().max(1) as f64;
        let mut out: Vec<(String, f64)> = self
            .labels
            .iter()
            .zip(&counts)
            .map(|(l, c)| (l.clone(), *c as f64 / total))
            .collect();
        if counts[self.labels.len()] > 0 {
            out.push((
                "(none)".to_string(),
                counts[self.labels.len()] as f64 / total,
            ));
        }
        out
    }
}

/// Pixels evaluated together: every intermediate value of a tile stays in cache, so the
/// DAG is effectively fused and nothing image-sized is allocated besides the result.
const TILE: usize = 4096;

/// How a node is computed: once for the whole image (a scalar), read from a feature
/// field, or per tile into a buffer of its own.
#[derive(Clone, Copy)]
enum Slot {
    Scalar(f32),
    Field(usize),
    Numbers(usize),
    Mask(usize),
}

/// A node's value over the current tile.
#[derive(Clone, Copy)]
enum Tile<'a> {
    Scalar(f32),
    Numbers(&'a [f32]),
    Mask(&'a [u8]),
}

impl Tile<'_> {
    #[inline]
    fn at(&self, i: usize) -> f32 {
        match self {
            Tile::Scalar(v) => *v,
            Tile::Numbers(s) => s[i],
            Tile::Mask(m) => m[i] as f32,
        }
    }
}

/// Evaluates `program` over `scene` with hole values `holes[hole_id]`.
pub fn evaluate(
    program: &Lowered,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
) -> Result<LabelMap, Diagnostic> {
    evaluate_cancellable(program, scene, holes, &Cancel::never())
}

/// [`evaluate`] that stops with an `E0805 interrupted` error, and no label map, soon after
/// `cancel` is requested: before the next feature field or the next tile.
pub fn evaluate_cancellable(
    program: &Lowered,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
    cancel: &Cancel,
) -> Result<LabelMap, Diagnostic> {
    let (height, width) = scene.shape();
    let n = height * width;
    let scene = Cancellable::new(scene, cancel.clone());
    let plan = Plan::new(program, &scene, holes)?;
    let mut tiles = plan.tiles(program);
    let mut pixels = vec![NO_LABEL; n];
    let labels = program.labels.len();
    let as_label = |l: f32| {
        if l >= 0.0 && (l as usize) < labels {
            l as u8
        } else {
            NO_LABEL
        }
    };
    let mut start = 0;
    while start < n {
        cancel.check()?;
        let len = TILE.min(n - start);
        tiles.begin(start, len);
        // The decision list: the first rule that holds labels the pixel. Conditions are
        // computed only while some pixel of the tile is still open, and only as far as
        // they need to be (see `Tiles::ensure`).
        let out = &mut pixels[start..start + len];
        let mut open = [1u8; TILE];
        let mut remaining = len;
        for rule in &program.rules {
            if remaining == 0 {
                break;
            }
            if let Some(c) = rule.condition {
                tiles.ensure(c);
            }
            tiles.ensure(rule.result);
            let cond = match rule.condition {
                Some(c) => tiles.view(c),
                None => Tile::Scalar(1.0),
            };
            if let Tile::Scalar(c) = cond {
                if c == 0.0 {
                    continue;
                }
            }
            let result = tiles.view(rule.result);
            match (cond, result) {
                // The common case, kept branch-free: a mask selects one constant label.
                (Tile::Mask(m), Tile::Scalar(l)) => {
                    let label = as_label(l);
                    for ((o, p), c) in open[..len].iter_mut().zip(out.iter_mut()).zip(m) {
                        let take = *o & *c;
                        *p = if take != 0 { label } else { *p };
                        *o ^= take;
                    }
                }
                // `otherwise` (or any rule that holds everywhere) with a constant label.
                (Tile::Scalar(_), Tile::Scalar(l)) => {
                    let label = as_label(l);
                    for (o, p) in open[..len].iter_mut().zip(out.iter_mut()) {
                        *p = if *o != 0 { label } else { *p };
                        *o = 0;
                    }
                }
                (cond, result) => {
                    for i in 0..len {
                        if open[i] == 1 && cond.at(i) != 0.0 {
                            out[i] = as_label(result.at(i));
                            open[i] = 0;
                        }
                    }
                }
            }
            remaining = open[..len].iter().map(|o| *o as usize).sum();
        }
        start += len;
    }
    Ok(LabelMap {
        width,
        height,
        labels: program.labels.clone(),
        pixels,
    })
}

/// What evaluation decides before touching a pixel: each node's slot, the feature fields
/// it reads, and how many per-tile buffers it needs. Everything constant is folded here.
struct Plan {
    slots: Vec<Slot>,
    fields: Vec<Arc<Array2<f32>>>,
    numbers: usize,
    masks: usize,
}

impl Plan {
    fn new(
        program: &Lowered,
        scene: &dyn FeatureSource,
        holes: &[Option<f64>],
    ) -> Result<Plan, Diagnostic> {
        let (height, width) = scene.shape();
        let n = height * width;
        let mut fields: Vec<Arc<Array2<f32>>> = Vec::new();
        let mut slots: Vec<Slot> = Vec::with_capacity(program.nodes.len());
        let mut numbers = 0usize;
        let mut masks = 0usize;
        for node in &program.nodes {
            let scalar = |id: usize| match slots[id] {
                Slot::Scalar(v) => Some(v),
                _ => None,
            };
            let slot = match node {
                Node::Feature(f) => {
                    let field = scene.field(f)?;
                    if field.len() != n || field.as_slice().is_none() {
                        return Err(Diagnostic::error(
                            codes::SCENE_SIZE_MISMATCH,
                            format!("the scene's `{f}` field does not have one value per pixel"),
                        ));
                    }
                    fields.push(field);
                    Slot::Field(fields.len() - 1)
                }
                Node::Const(b) => Slot::Scalar(b.get() as f32),
                Node::Class(kind, name) => {
                    Slot::Scalar(scene.class_value(*kind, name).unwrap_or(f32::NAN))
                }
                Node::Label(i) => Slot::Scalar(*i as f32),
                Node::Hole(h) => match holes.get(*h).copied().flatten() {
                    Some(v) => Slot::Scalar(v as f32),
                    None => {
                        return Err(Diagnostic::error(
                            codes::UNFILLED_HOLES,
                            "a hole of the program has no value",
                        ))
                    }
                },
                Node::Compare(op, a, b) => match (scalar(*a), scalar(*b)) {
                    (Some(x), Some(y)) => Slot::Scalar(test(*op, x, y) as u8 as f32),
                    _ => next(&mut masks, Slot::Mask),
                },
                Node::Arith(op, a, b) => match (scalar(*a), scalar(*b)) {
                    (Some(x), Some(y)) => Slot::Scalar(apply(*op, x, y)),
                    _ => next(&mut numbers, Slot::Numbers),
                },
                Node::Neg(a) => match scalar(*a) {
                    Some(x) => Slot::Scalar(-x),
                    None => next(&mut numbers, Slot::Numbers),
                },
                Node::Not(a) => match scalar(*a) {
                    Some(x) => Slot::Scalar((x == 0.0) as u8 as f32),
                    None => next(&mut masks, Slot::Mask),
                },
                Node::And(items) | Node::Or(items) => {
                    let is_and = matches!(node, Node::And(_));
                    let consts: Vec<Option<f32>> = items.iter().map(|i| scalar(*i)).collect();
                    if consts
                        .iter()
                        .any(|c| c.is_some_and(|v| (v != 0.0) != is_and))
                    {
                        Slot::Scalar((!is_and) as u8 as f32)
                    } else if consts.iter().all(Option::is_some) {
                        Slot::Scalar(is_and as u8 as f32)
                    } else {
                        next(&mut masks, Slot::Mask)
                    }
                }
                Node::Select(c, t, f) => match (scalar(*c), scalar(*t), scalar(*f)) {
                    (Some(c), Some(t), Some(f)) => Slot::Scalar(if c != 0.0 { t } else { f }),
                    _ => next(&mut numbers, Slot::Numbers),
                },
            };
            slots.push(slot);
        }
        Ok(Plan {
            slots,
            fields,
            numbers,
            masks,
        })
    }

    fn tiles<'a>(&'a self, program: &'a Lowered) -> Tiles<'a> {
        Tiles {
            program,
            slots: &self.slots,
            fields: &self.fields,
            numbers: vec![vec![0f32; TILE]; self.numbers],
            masks: vec![vec![0u8; TILE]; self.masks],
            done: vec![false; program.nodes.len()],
            start: 0,
            len: 0,
        }
    }
}

/// The value of node `node` of `program` at every pixel of `scene` (row-major), with hole
/// values `holes[hole_id]`: the same arithmetic as [`evaluate`], for callers that need a
/// numeric sub-expression rather than labels (conditions read 0 or 1).
pub fn evaluate_node(
    program: &Lowered,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
    node: usize,
) -> Result<Vec<f32>, Diagnostic> {
    if node >= program.nodes.len() {
        return Err(Diagnostic::error(
            codes::SOLVER_FAILED,
            "internal error: evaluating a node the program does not have",
        ));
    }
    let (height, width) = scene.shape();
    let n = height * width;
    let plan = Plan::new(program, scene, holes)?;
    let mut tiles = plan.tiles(program);
    let mut out = Vec::with_capacity(n);
    let mut start = 0;
    while start < n {
        let len = TILE.min(n - start);
        tiles.begin(start, len);
        tiles.ensure(node);
        let view = tiles.view(node);
        out.extend((0..len).map(|i| view.at(i)));
        start += len;
    }
    Ok(out)
}

/// The per-tile state of an evaluation: one buffer per node that needs one, and which
/// nodes the current tile has computed.
struct Tiles<'a> {
    program: &'a Lowered,
    slots: &'a [Slot],
    fields: &'a [Arc<Array2<f32>>],
    numbers: Vec<Vec<f32>>,
    masks: Vec<Vec<u8>>,
    done: Vec<bool>,
    start: usize,
    len: usize,
}

impl Tiles<'_> {
    fn begin(&mut self, start: usize, len: usize) {
        self.start = start;
        self.len = len;
        self.done.iter_mut().for_each(|d| *d = false);
    }

    fn view(&self, id: usize) -> Tile<'_> {
        view(
            self.slots,
            self.fields,
            &self.numbers,
            &self.masks,
            id,
            self.start,
            self.len,
        )
    }

    /// Computes node `id` over the current tile, children first. `and` stops at the first
    /// part that is false over the whole tile (`or` at one that is true): the parts after
    /// it — and the feature fields only they read — are never touched for that tile.
    /// Recursion depth is the DAG's depth, which the lexer bounds.
    fn ensure(&mut self, id: usize) {
        if self.done[id] {
            return;
        }
        self.done[id] = true;
        let node = &self.program.nodes[id];
        match self.slots[id] {
            Slot::Scalar(_) | Slot::Field(_) => {}
            Slot::Mask(k) => {
                if let Node::And(items) | Node::Or(items) = node {
                    let is_and = matches!(node, Node::And(_));
                    let mut out = std::mem::take(&mut self.masks[k]);
                    out[..self.len].fill(is_and as u8);
                    for item in items {
                        self.ensure(*item);
                        combine(is_and, self.view(*item), &mut out[..self.len]);
                        let decided = if is_and {
                            out[..self.len].iter().all(|v| *v == 0)
                        } else {
                            out[..self.len].iter().all(|v| *v == 1)
                        };
                        if decided {
                            break;
                        }
                    }
                    self.masks[k] = out;
                    return;
                }
                self.children(node);
                let mut out = std::mem::take(&mut self.masks[k]);
                {
                    let view = |i: usize| self.view(i);
                    mask_tile(node, &view, &mut out[..self.len]);
                }
                self.masks[k] = out;
            }
            Slot::Numbers(k) => {
                self.children(node);
                let mut out = std::mem::take(&mut self.numbers[k]);
                {
                    let view = |i: usize| self.view(i);
                    numbers_tile(node, &view, &mut out[..self.len]);
                }
                self.numbers[k] = out;
            }
        }
    }

    fn children(&mut self, node: &Node) {
        match node {
            Node::Compare(_, a, b) | Node::Arith(_, a, b) => {
                self.ensure(*a);
                self.ensure(*b);
            }
            Node::Neg(a) | Node::Not(a) => self.ensure(*a),
            Node::Select(c, t, f) => {
                self.ensure(*c);
                self.ensure(*t);
                self.ensure(*f);
            }
            Node::And(items) | Node::Or(items) => items.iter().for_each(|i| self.ensure(*i)),
            Node::Feature(_)
            | Node::Const(_)
            | Node::Class(..)
            | Node::Label(_)
            | Node::Hole(_) => {}
        }
    }
}

/// `out &= part` (or `|=`) over a tile.
fn combine(is_and: bool, part: Tile<'_>, out: &mut [u8]) {
    match part {
        // Constants were folded when planning: a scalar here is neutral.
        Tile::Scalar(_) => {}
        Tile::Mask(m) if is_and => out.iter_mut().zip(m).for_each(|(o, x)| *o &= x),
        Tile::Mask(m) => out.iter_mut().zip(m).for_each(|(o, x)| *o |= x),
        Tile::Numbers(xs) if is_and => out
            .iter_mut()
            .zip(xs)
            .for_each(|(o, x)| *o &= (*x != 0.0) as u8),
        Tile::Numbers(xs) => out
            .iter_mut()
            .zip(xs)
            .for_each(|(o, x)| *o |= (*x != 0.0) as u8),
    }
}

fn next(counter: &mut usize, make: fn(usize) -> Slot) -> Slot {
    *counter += 1;
    make(*counter - 1)
}

fn view<'a>(
    slots: &[Slot],
    fields: &'a [Arc<Array2<f32>>],
    numbers: &'a [Vec<f32>],
    masks: &'a [Vec<u8>],
    id: usize,
    start: usize,
    len: usize,
) -> Tile<'a> {
    match slots[id] {
        Slot::Scalar(v) => Tile::Scalar(v),
        Slot::Field(k) => Tile::Numbers(&fields[k].as_slice().unwrap_or(&[])[start..start + len]),
        Slot::Numbers(k) => Tile::Numbers(&numbers[k][..len]),
        Slot::Mask(k) => Tile::Mask(&masks[k][..len]),
    }
}

#[inline]
fn test(op: CmpOp, x: f32, y: f32) -> bool {
    op.holds(x, y)
}

#[inline]
fn apply(op: ArithOp, x: f32, y: f32) -> f32 {
    op.apply(x, y)
}

/// `out[i] = xs[i] OP y`, one loop per operator so that the compiler vectorises it: the
/// hot path, a feature field against a threshold.
fn compare_field(op: CmpOp, xs: &[f32], y: f32, out: &mut [u8]) {
    macro_rules! each {
        ($t:tt) => {
            out.iter_mut().zip(xs).for_each(|(o, x)| *o = (*x $t y) as u8)
        };
    }
    match op {
        CmpOp::Lt => each!(<),
        CmpOp::Le => each!(<=),
        CmpOp::Gt => each!(>),
        CmpOp::Ge => each!(>=),
        CmpOp::Eq | CmpOp::Assign => each!(==),
        CmpOp::Ne => each!(!=),
    }
}

fn mask_tile<'a>(node: &Node, view: &dyn Fn(usize) -> Tile<'a>, out: &mut [u8]) {
    match node {
        Node::Compare(op, a, b) => match (view(*a), view(*b)) {
            (Tile::Numbers(xs), Tile::Scalar(y)) => compare_field(*op, xs, y, out),
            (Tile::Scalar(x), Tile::Numbers(ys)) => compare_field(op.mirrored(), ys, x, out),
            (a, b) => out
                .iter_mut()
                .enumerate()
                .for_each(|(i, o)| *o = test(*op, a.at(i), b.at(i)) as u8),
        },
        Node::Not(a) => match view(*a) {
            Tile::Mask(m) => out.iter_mut().zip(m).for_each(|(o, x)| *o = x ^ 1),
            t => out
                .iter_mut()
                .enumerate()
                .for_each(|(i, o)| *o = (t.at(i) == 0.0) as u8),
        },
        Node::And(items) | Node::Or(items) => {
            let is_and = matches!(node, Node::And(_));
            out.fill(is_and as u8);
            for item in items {
                combine(is_and, view(*item), out);
            }
        }
        _ => out.fill(0),
    }
}

fn numbers_tile<'a>(node: &Node, view: &dyn Fn(usize) -> Tile<'a>, out: &mut [f32]) {
    match node {
        Node::Arith(op, a, b) => {
            let (a, b) = (view(*a), view(*b));
            out.iter_mut()
                .enumerate()
                .for_each(|(i, o)| *o = apply(*op, a.at(i), b.at(i)));
        }
        Node::Neg(a) => {
            let a = view(*a);
            out.iter_mut().enumerate().for_each(|(i, o)| *o = -a.at(i));
        }
        Node::Select(c, t, f) => {
            let (c, t, f) = (view(*c), view(*t), view(*f));
            out.iter_mut()
                .enumerate()
                .for_each(|(i, o)| *o = if c.at(i) != 0.0 { t.at(i) } else { f.at(i) });
        }
        _ => out.fill(f32::NAN),
    }
}

/// Hole values for running `program`: learned values, replaced by `overrides` (by name,
/// with or without `?`). Every hole the program uses must end up with a value; the error
/// names those that do not.
pub fn hole_values(
    holes: &crate::holes::HoleTable,
    program: &Lowered,
    overrides: &[(String, f64)],
) -> Result<Vec<Option<f64>>, Diagnostic> {
    let mut values: Vec<Option<f64>> = holes
        .holes
        .iter()
        .map(|h| h.learned.as_ref().map(|l| l.value))
        .collect();
    for (name, v) in overrides {
        let Some(h) = holes.by_name(name) else {
            let known: Vec<String> = holes.holes.iter().map(|h| h.display()).collect();
            return Err(Diagnostic::error(
                codes::UNFILLED_HOLES,
                format!("the program has no hole `{name}`"),
            )
            .with_note(format!(
                "its holes are {}",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            )));
        };
        values[h.id] = Some(*v);
    }
    let missing: Vec<String> = program
        .holes()
        .into_iter()
        .filter(|h| values[*h].is_none())
        .map(|h| holes.holes[h].display())
        .collect();
    if !missing.is_empty() {
        let mut d = Diagnostic::error(
            codes::UNFILLED_HOLES,
            format!(
                "the program cannot run: {} {} no value: {}",
                missing.len(),
                if missing.len() == 1 {
                    "hole has"
                } else {
                    "holes have"
                },
                missing.join(", ")
            ),
        )
        .with_hint(format!(
            "learn them with `synapse learn`, or give them with `--holes {}`",
            missing
                .iter()
                .map(|m| format!("{}=VALUE", m.trim_start_matches('?')))
                .collect::<Vec<_>>()
                .join(",")
        ));
        if let Some((file, span)) = program
            .holes()
            .into_iter()
            .find(|h| values[*h].is_none())
            .and_then(|h| holes.holes[h].uses.first().cloned())
        {
            d = d.at(file, span, "first unfilled hole");
        }
        return Err(d);
    }
    Ok(values)
}

/// A loaded scene provides the builtin features through its (lazily computed, cached)
/// feature fields.
impl FeatureSource for crate::scene::Scene {
    fn shape(&self) -> (usize, usize) {
        (self.height() as usize, self.width() as usize)
    }

    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
        let key = crate::scene::FeatureKey::parse(&feature.to_string()).ok_or_else(|| {
            Diagnostic::error(
                codes::UNSUPPORTED_FEATURE,
                format!("scenes do not provide the builtin feature `{feature}`"),
            )
            .with_hint(
                "declare only the builtins of the standard library, or compute it into a scene map",
            )
        })?;
        self.feature(&key).map_err(Diagnostic::from)
    }

    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        match kind {
            ClassKind::Terrain => self.terrain_id(name).map(f32::from),
            ClassKind::Object => None,
        }
    }
}

/// A feature source that refuses every field (an `E0805 interrupted` error) once `cancel`
/// is requested: fields are what costs, so whatever reads them stops before the next one.
pub struct Cancellable<S> {
    source: S,
    cancel: Cancel,
}

impl<S: FeatureSource> Cancellable<S> {
    pub fn new(source: S, cancel: Cancel) -> Self {
        Cancellable { source, cancel }
    }
}

impl<S: FeatureSource> FeatureSource for Cancellable<S> {
    fn shape(&self) -> (usize, usize) {
        self.source.shape()
    }
    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
        self.cancel.check()?;
        self.source.field(feature)
    }
    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        self.source.class_value(kind, name)
    }
    fn exact(&self, feature: &FeatureRef) -> Option<f64> {
        self.source.exact(feature)
    }
}

impl<T: FeatureSource + ?Sized> FeatureSource for &T {
    fn shape(&self) -> (usize, usize) {
        (**self).shape()
    }
    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
        (**self).field(feature)
    }
    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        (**self).class_value(kind, name)
    }
    fn exact(&self, feature: &FeatureRef) -> Option<f64> {
        (**self).exact(feature)
    }
}

impl<T: FeatureSource + ?Sized> FeatureSource for Arc<T> {
    fn shape(&self) -> (usize, usize) {
        (**self).shape()
    }
    fn field(&self, feature: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
        (**self).field(feature)
    }
    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        (**self).class_value(kind, name)
    }
    fn exact(&self, feature: &FeatureRef) -> Option<f64> {
        (**self).exact(feature)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::lower;
    use crate::load::compile_str;
    use std::collections::HashMap;

    /// A tiny scene given directly as fields.
    struct Fields {
        h: usize,
        w: usize,
        fields: HashMap<String, Arc<Array2<f32>>>,
        terrains: Vec<String>,
    }

    impl FeatureSource for Fields {
        fn shape(&self) -> (usize, usize) {
            (self.h, self.w)
        }
        fn field(&self, f: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
            self.fields
                .get(&f.to_string())
                .cloned()
                .ok_or_else(|| Diagnostic::error(codes::UNSUPPORTED_FEATURE, format!("no {f}")))
        }
        fn class_value(&self, _: ClassKind, name: &str) -> Option<f32> {
            self.terrains
                .iter()
                .position(|t| t == name)
                .map(|i| i as f32)
        }
    }

    #[test]
    fn decision_list_takes_the_first_rule_that_holds() {
        let c = compile_str(
            "t.syn",
            "domain { objects car terrains road, grass }\n\
             preference p -> {near, far, other} {\n\
               near when is_on(road) and distance_to(car) < ?d\n\
               far when is_on(road)\n\
               other otherwise\n}",
        );
        assert!(!c.has_errors(), "{:?}", c.diagnostics);
        let l = lower(&c.checked.program, 0).unwrap();
        let mut fields = HashMap::new();
        fields.insert(
            "terrain".to_string(),
            Arc::new(Array2::from_shape_vec((1, 4), vec![0., 0., 1., 0.]).unwrap()),
        );
        fields.insert(
            "distance_to(car)".to_string(),
            Arc::new(Array2::from_shape_vec((1, 4), vec![1., 5., 1., f32::INFINITY]).unwrap()),
        );
        let scene = Fields {
            h: 1,
            w: 4,
            fields,
            terrains: vec!["road".into(), "grass".into()],
        };
        let map = evaluate(&l, &scene, &[Some(2.0)]).unwrap();
        assert_eq!(map.pixels, vec![0, 1, 2, 1]);
        assert!(evaluate(&l, &scene, &[None]).is_err());
    }

    /// A cancelled evaluation gives no label map, and neither does reading its fields.
    #[test]
    fn a_requested_cancel_stops_evaluation() {
        let c = compile_str(
            "t.syn",
            "domain { objects car terrains road }\n\
             preference p -> {near, far} { near when distance_to(car) < 2 m  far otherwise }",
        );
        assert!(!c.has_errors(), "{:?}", c.diagnostics);
        let l = lower(&c.checked.program, 0).unwrap();
        let field = Array2::from_shape_vec((100, 100), vec![1.0; 10_000]).unwrap();
        let scene = Fields {
            h: 100,
            w: 100,
            fields: HashMap::from([("distance_to(car)".to_string(), Arc::new(field))]),
            terrains: vec!["road".into()],
        };
        let cancel = Cancel::new();
        let map = evaluate_cancellable(&l, &scene, &[], &cancel).unwrap();
        assert_eq!(map, evaluate(&l, &scene, &[]).unwrap());
        cancel.request();
        let stopped = evaluate_cancellable(&l, &scene, &[], &cancel).unwrap_err();
        assert_eq!(stopped.code, codes::INTERRUPTED);
        let reader = Cancellable::new(&scene, cancel);
        let feature = FeatureRef {
            builtin: "distance_to".into(),
            class: Some("car".into()),
        };
        assert!(scene.field(&feature).is_ok());
        assert_eq!(reader.shape(), (100, 100));
        assert_eq!(reader.field(&feature).unwrap_err().code, codes::INTERRUPTED);
    }
}
