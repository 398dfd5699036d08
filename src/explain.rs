//! Explanations: why a program labels a pixel as it does, and why it gets a demonstration
//! wrong.
//!
//! A pixel's explanation is its decision path over the *checked* program (not the IR, so
//! concept names survive): each rule in order, each atom with its feature value, the
//! comparison and the threshold with the hole it came from, and the atom that decided.
//! For demonstrations the program gets wrong, the explanation backtracks through the
//! residual formulas of partial evaluation: which single threshold change would fix the
//! demonstration, what that change would break, and which groups of demonstrations no
//! choice of holes can satisfy together under this sketch (minimal conflicting sets).

use std::collections::BTreeSet;

use serde_json::{json, Value as Json};

use crate::cancel::{Cancel, Cancelled};
use crate::check::program::{Program, TExpr, TExprKind};
use crate::check::types::Type;
use crate::demos::{Demo, DemoKind, FeatureVector};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::ir::{lower, FeatureRef};
use crate::learn::{build_residuals, LearnOptions, Residuals, SceneProvider};
use crate::solve::{self, Formula, Limits};
use crate::source::SourceMap;
use crate::syntax::ast::{ClassKind, CmpOp};
use crate::writeback::number;

// ------------------------------------------------------------------ pixel explanations

/// One comparison of a feature with a threshold, at a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    /// The feature as written in the language: `distance_to(person)`, `terrain`.
    pub feature: String,
    /// Its value at the pixel (in metres / degrees; class id for `terrain`).
    pub value: f64,
    /// Its value as prose: `1.8 m`, `absent`, `sidewalk`.
    pub value_text: String,
    pub op: CmpOp,
    pub threshold_text: String,
    pub threshold: f64,
    /// The hole the threshold came from.
    pub hole: Option<String>,
    pub holds: bool,
    /// |value − threshold| for numeric comparisons: how far the pixel is from flipping.
    pub margin: Option<f64>,
}

impl Atom {
    fn prose(&self) -> String {
        let op = self.op.text();
        let threshold = match &self.hole {
            Some(h) => format!("{h} = {}", self.threshold_text),
            None => self.threshold_text.clone(),
        };
        if self.threshold_text == "true" {
            // A boolean feature read as a condition.
            return format!("{} is {}", self.feature, self.value_text);
        }
        if matches!(self.op, CmpOp::Eq | CmpOp::Ne | CmpOp::Assign) && self.margin.is_none() {
            let want = matches!(self.op, CmpOp::Eq | CmpOp::Assign);
            return match (want, self.holds) {
                (true, true) => format!("{} is {}", self.feature, self.value_text),
                (true, false) => {
                    format!("{} is {}, not {}", self.feature, self.value_text, threshold)
                }
                (false, true) => {
                    format!("{} is {}, not {}", self.feature, self.value_text, threshold)
                }
                (false, false) => format!("{} is {}", self.feature, self.value_text),
            };
        }
        if self.holds {
            format!("{} = {} is {op} {threshold}", self.feature, self.value_text)
        } else {
            format!(
                "{} = {} is not {op} {threshold}",
                self.feature, self.value_text
            )
        }
    }
}

/// The evaluation of a sub-expression, with its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The sub-expression's source text.
    pub text: String,
    pub value: bool,
    pub atom: Option<Atom>,
    pub parts: Vec<Trace>,
    /// `not …`: the part's value is flipped.
    pub negated: bool,
    /// An `and` that is false or an `or` that is true: its first part with that value
    /// decided it.
    pub short_circuit: bool,
}

impl Trace {
    /// The atoms that decided this value: for a false `and` its first false part, for a
    /// true `or` its first true part, otherwise every part.
    pub fn deciding(&self) -> Vec<&Atom> {
        if let Some(a) = &self.atom {
            return vec![a];
        }
        if self.negated {
            return self.parts.iter().flat_map(|p| p.deciding()).collect();
        }
        if self.short_circuit {
            if let Some(first) = self.parts.iter().find(|p| p.value == self.value) {
                return first.deciding();
            }
        }
        self.parts.iter().flat_map(|p| p.deciding()).collect()
    }

    fn all_atoms<'a>(&'a self, out: &mut Vec<&'a Atom>) {
        if let Some(a) = &self.atom {
            out.push(a);
        }
        for p in &self.parts {
            p.all_atoms(out);
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct RuleTrace {
    /// 1-based, as people count rules.
    pub number: usize,
    pub text: String,
    pub label: Option<String>,
    /// `None` for `otherwise`.
    pub condition: Option<Trace>,
    pub holds: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PixelExplanation {
    pub x: u32,
    pub y: u32,
    pub preference: String,
    pub label: Option<String>,
    /// The rules tried, in order, up to the one that applied.
    pub rules: Vec<RuleTrace>,
}

impl PixelExplanation {
    /// The rule that labelled the pixel (1-based), if any.
    pub fn deciding_rule(&self) -> Option<usize> {
        self.rules.iter().find(|r| r.holds).map(|r| r.number)
    }

    pub fn prose(&self) -> String {
        let mut out = format!(
            "({}, {}) is {}",
            self.x,
            self.y,
            self.label
                .as_deref()
                .unwrap_or("not labelled (no rule applies)")
        );
        let mut reasons = Vec::new();
        for rule in &self.rules {
            let label = rule.label.as_deref().unwrap_or("?");
            match &rule.condition {
                None => reasons.push(format!(
                    "rule {} gives {label} to every remaining pixel",
                    rule.number
                )),
                Some(c) => {
                    let why: Vec<String> = c.deciding().iter().map(|a| a.prose()).collect();
                    let verb = if rule.holds { "applies" } else { "failed" };
                    let why = match why.len() {
                        0 => format!(" {}", c.text),
                        1 | 2 => format!(" {}", why.join(" and ")),
                        // Many reasons read better one per line.
                        _ => format!("\n      - {}", why.join("\n      - ")),
                    };
                    reasons.push(format!("rule {} ({label}) {verb}:{why}", rule.number));
                }
            }
        }
        if !reasons.is_empty() {
            out.push_str(":\n  ");
            out.push_str(&reasons.join(";\n  "));
        }
        out
    }

    pub fn to_json(&self) -> Json {
        json!({
            "x": self.x,
            "y": self.y,
            "preference": self.preference,
            "label": self.label,
            "rule": self.deciding_rule(),
            "rules": self.rules.iter().map(rule_json).collect::<Vec<_>>(),
        })
    }
}

fn atom_json(a: &Atom) -> Json {
    json!({
        "feature": a.feature,
        "value": json_number(a.value),
        "value_text": a.value_text,
        "op": a.op.text(),
        "threshold": json_number(a.threshold),
        "threshold_text": a.threshold_text,
        "hole": a.hole,
        "holds": a.holds,
        "margin": a.margin.map(json_number),
    })
}

/// A number in explain's JSON. JSON has no NaN or infinity; they are the strings `"NaN"`,
/// `"inf"` and `"-inf"` (a missing feature must not read as `0` or as "no value").
fn json_number(v: f64) -> Json {
    if v.is_finite() {
        json!(v)
    } else {
        json!(number(v))
    }
}

fn trace_json(t: &Trace) -> Json {
    json!({
        "text": t.text,
        "value": t.value,
        "atom": t.atom.as_ref().map(atom_json),
        "parts": t.parts.iter().map(trace_json).collect::<Vec<_>>(),
    })
}

fn rule_json(r: &RuleTrace) -> Json {
    json!({
        "rule": r.number,
        "text": r.text,
        "label": r.label,
        "holds": r.holds,
        "otherwise": r.condition.is_none(),
        "condition": r.condition.as_ref().map(trace_json),
        "deciding": r.condition.as_ref().map(|c| c.deciding().into_iter().map(atom_json).collect::<Vec<_>>()),
    })
}

/// Values during tracing.
#[derive(Debug, Clone)]
enum V {
    Num(f64),
    Bool(bool),
    Class(String),
    Label(usize),
}

impl V {
    fn num(&self) -> f64 {
        match self {
            V::Num(x) => *x,
            V::Bool(b) => *b as u8 as f64,
            V::Class(_) => f64::NAN,
            V::Label(l) => *l as f64,
        }
    }
    fn truth(&self) -> bool {
        match self {
            V::Bool(b) => *b,
            other => other.num() != 0.0,
        }
    }
}

/// Where a number came from, for prose.
#[derive(Debug, Clone)]
enum Source {
    Feature(String, Type),
    Hole(String),
    Literal,
    Computed,
}

struct Tracer<'a> {
    program: &'a Program,
    sources: &'a SourceMap,
    scene: &'a dyn FeatureSource,
    holes: &'a [Option<f64>],
    pixel: usize,
    /// Fields already fetched from the scene: maps trace every pixel, and asking the
    /// scene each time (a lock and a hash lookup) would dominate.
    fields: &'a FieldCache,
    /// Source text of sub-expressions, for prose; maps of every pixel do without it.
    want_text: bool,
}

type FieldCache =
    std::cell::RefCell<std::collections::HashMap<FeatureRef, std::sync::Arc<ndarray::Array2<f32>>>>;

impl Tracer<'_> {
    fn text(&self, e: &TExpr) -> String {
        if !self.want_text {
            return String::new();
        }
        let t = self.sources.text(e.origin.file);
        t.get(e.origin.span.clone())
            .unwrap_or("")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn feature(&self, f: &FeatureRef) -> Result<f64, Diagnostic> {
        if let Some(v) = self.scene.exact(f) {
            return Ok(v);
        }
        let cached = self.fields.borrow().get(f).cloned();
        let field = match cached {
            Some(field) => field,
            None => {
                let field = self.scene.field(f)?;
                self.fields.borrow_mut().insert(f.clone(), field.clone());
                field
            }
        };
        field
            .as_slice()
            .and_then(|s| s.get(self.pixel).copied())
            .map(f64::from)
            .ok_or_else(|| {
                Diagnostic::error(
                    codes::SCENE_SIZE_MISMATCH,
                    format!("no `{f}` value at the pixel"),
                )
            })
    }

    /// Evaluates `e`, returning its value, where its number came from, and (for
    /// conditions) its trace.
    fn eval(
        &self,
        e: &TExpr,
        args: &[(V, Source)],
    ) -> Result<(V, Source, Option<Trace>), Diagnostic> {
        Ok(match &e.kind {
            TExprKind::Number(v) => (V::Num(*v), Source::Literal, None),
            TExprKind::Bool(b) => (V::Bool(*b), Source::Literal, None),
            TExprKind::Class(_, n) => (V::Class(n.clone()), Source::Literal, None),
            TExprKind::Label(l) => (V::Label(*l), Source::Literal, None),
            TExprKind::Param(i) => {
                let (v, s) = args
                    .get(*i)
                    .cloned()
                    .unwrap_or((V::Num(f64::NAN), Source::Computed));
                (v, s, None)
            }
            TExprKind::Hole(h) => {
                let hole = &self.program.holes.holes[*h];
                let v = self.holes.get(*h).copied().flatten().ok_or_else(|| {
                    Diagnostic::error(
                        codes::UNFILLED_HOLES,
                        format!("hole {} has no value", hole.display()),
                    )
                })?;
                (V::Num(v), Source::Hole(hole.display()), None)
            }
            TExprKind::Builtin(id, call) => {
                let b = &self.program.builtins[*id];
                let class = match call.first() {
                    Some(a) => match self.eval(a, args)?.0 {
                        V::Class(n) => Some(n),
                        _ => None,
                    },
                    None => None,
                };
                let f = FeatureRef {
                    builtin: b.name.clone(),
                    class,
                };
                let v = self.feature(&f)?;
                let value = if b.ret == Type::Bool {
                    V::Bool(v != 0.0)
                } else {
                    V::Num(v)
                };
                let trace = (b.ret == Type::Bool).then(|| Trace {
                    text: self.text(e),
                    value: v != 0.0,
                    atom: Some(Atom {
                        feature: f.to_string(),
                        value: v,
                        value_text: (v != 0.0).to_string(),
                        op: CmpOp::Eq,
                        threshold_text: "true".into(),
                        threshold: 1.0,
                        hole: None,
                        holds: v != 0.0,
                        margin: None,
                    }),
                    parts: Vec::new(),
                    negated: false,
                    short_circuit: false,
                });
                (value, Source::Feature(f.to_string(), b.ret), trace)
            }
            TExprKind::Concept(id, call) => {
                let mut a = Vec::new();
                for x in call {
                    let (v, s, _) = self.eval(x, args)?;
                    a.push((v, s));
                }
                let Some(body) = &self.program.concepts[*id].body else {
                    return Err(Diagnostic::error(
                        codes::UNSUPPORTED_FEATURE,
                        "a concept has errors",
                    ));
                };
                let (v, s, t) = self.eval(body, &a)?;
                let trace = t.map(|inner| Trace {
                    text: self.text(e),
                    value: inner.value,
                    atom: None,
                    parts: vec![inner],
                    negated: false,
                    short_circuit: false,
                });
                (v, s, trace)
            }
            TExprKind::Not(inner) => {
                let (v, _, t) = self.eval(inner, args)?;
                let value = !v.truth();
                let trace = Trace {
                    text: self.text(e),
                    value,
                    atom: None,
                    parts: t.into_iter().collect(),
                    negated: true,
                    short_circuit: false,
                };
                (V::Bool(value), Source::Computed, Some(trace))
            }
            TExprKind::And(items) | TExprKind::Or(items) => {
                let is_and = matches!(e.kind, TExprKind::And(_));
                let mut parts = Vec::new();
                let mut value = is_and;
                for i in items {
                    let (v, _, t) = self.eval(i, args)?;
                    let b = v.truth();
                    parts.push(t.unwrap_or(Trace {
                        text: self.text(i),
                        value: b,
                        atom: None,
                        parts: Vec::new(),
                        negated: false,
                        short_circuit: false,
                    }));
                    if is_and && !b {
                        value = false;
                    }
                    if !is_and && b {
                        value = true;
                    }
                }
                let text = self.text(e);
                let short_circuit = value != is_and;
                (
                    V::Bool(value),
                    Source::Computed,
                    Some(Trace {
                        text,
                        value,
                        atom: None,
                        parts,
                        negated: false,
                        short_circuit,
                    }),
                )
            }
            TExprKind::Compare(op, a, b) => {
                let (va, sa, _) = self.eval(a, args)?;
                let (vb, sb, _) = self.eval(b, args)?;
                let holds = self.compare(*op, &va, &vb);
                // Put the feature on the left, the threshold on the right.
                let (fv, fs, tv, ts, op2) = match (&sa, &sb) {
                    (Source::Feature(..), _) => (va, sa, vb, sb, *op),
                    (_, Source::Feature(..)) => (vb, sb, va, sa, op.mirrored()),
                    _ => (va, sa, vb, sb, *op),
                };
                let feature = match &fs {
                    Source::Feature(name, _) => name.clone(),
                    _ => self.text(a),
                };
                let unit = match &fs {
                    Source::Feature(_, Type::Meters) => " m",
                    Source::Feature(_, Type::Degrees) => " deg",
                    _ => "",
                };
                let show = |v: &V| -> String {
                    match v {
                        V::Class(n) => n.clone(),
                        V::Num(x) if x.is_infinite() && *x > 0.0 => "absent".to_string(),
                        V::Num(x) => format!("{}{unit}", number(*x)),
                        V::Bool(b) => b.to_string(),
                        V::Label(l) => l.to_string(),
                    }
                };
                let value_text = match (&fv, feature.as_str()) {
                    (V::Num(x), "terrain") => self.terrain_name(*x),
                    _ => show(&fv),
                };
                let numeric = !matches!(tv, V::Class(_))
                    && !matches!(fv, V::Class(_))
                    && feature != "terrain";
                let atom = Atom {
                    feature,
                    value: fv.num(),
                    value_text,
                    op: op2,
                    threshold_text: show(&tv),
                    threshold: tv.num(),
                    hole: match ts {
                        Source::Hole(h) => Some(h),
                        _ => None,
                    },
                    holds,
                    margin: numeric
                        .then(|| (fv.num() - tv.num()).abs())
                        .filter(|m| m.is_finite()),
                };
                let trace = Trace {
                    text: self.text(e),
                    value: holds,
                    atom: Some(atom),
                    parts: Vec::new(),
                    negated: false,
                    short_circuit: false,
                };
                (V::Bool(holds), Source::Computed, Some(trace))
            }
            TExprKind::Arith(op, a, b) => {
                let x = self.eval(a, args)?.0.num();
                let y = self.eval(b, args)?.0.num();
                let v = op.apply(x, y);
                (V::Num(v), Source::Computed, None)
            }
            TExprKind::Neg(a) => (V::Num(-self.eval(a, args)?.0.num()), Source::Computed, None),
            TExprKind::If(c, t, f) => {
                let (cv, _, ct) = self.eval(c, args)?;
                let (v, s, bt) = if cv.truth() {
                    self.eval(t, args)?
                } else {
                    self.eval(f, args)?
                };
                let trace = match (ct, bt) {
                    (Some(ct), Some(bt)) => Some(Trace {
                        text: self.text(e),
                        value: v.truth(),
                        atom: None,
                        parts: vec![ct, bt],
                        negated: false,
                        short_circuit: false,
                    }),
                    (ct, bt) => bt.or(ct),
                };
                (v, s, trace)
            }
        })
    }

    /// Compares two values; a class is compared with a feature through its scene id.
    fn compare(&self, op: CmpOp, a: &V, b: &V) -> bool {
        let id = |v: &V| -> V {
            match v {
                V::Class(n) => match self.scene.class_value(ClassKind::Terrain, n) {
                    Some(i) => V::Num(i as f64),
                    None => V::Class(n.clone()),
                },
                other => other.clone(),
            }
        };
        match (a, b) {
            (V::Class(_), V::Class(_)) => compare(op, a, b),
            _ => compare(op, &id(a), &id(b)),
        }
    }

    fn terrain_name(&self, id: f64) -> String {
        self.program
            .domain
            .terrains
            .iter()
            .find(|t| self.scene.class_value(ClassKind::Terrain, t).map(f64::from) == Some(id))
            .cloned()
            .unwrap_or_else(|| "a terrain outside the domain".to_string())
    }
}

fn compare(op: CmpOp, a: &V, b: &V) -> bool {
    if let (V::Class(x), V::Class(y)) = (a, b) {
        return match op {
            CmpOp::Ne => x != y,
            _ => x == y,
        };
    }
    op.holds(a.num(), b.num())
}

/// Explains the label of the pixel at `pixel` (row-major index).
fn explain_index(
    tracer: &Tracer<'_>,
    pref: usize,
) -> Result<(Option<String>, Vec<RuleTrace>), Diagnostic> {
    let (program, sources) = (tracer.program, tracer.sources);
    let p = &program.preferences[pref];
    let mut rules = Vec::new();
    for (i, rule) in p.rules.iter().enumerate() {
        let text = sources
            .text(rule.origin.file)
            .get(rule.origin.span.clone())
            .unwrap_or("")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let (condition, holds) = match &rule.condition {
            None => (None, true),
            Some(c) => {
                let (v, _, t) = tracer.eval(c, &[])?;
                let t = t.unwrap_or(Trace {
                    text: tracer.text(c),
                    value: v.truth(),
                    atom: None,
                    parts: Vec::new(),
                    negated: false,
                    short_circuit: false,
                });
                let holds = v.truth();
                (Some(t), holds)
            }
        };
        let label = match tracer.eval(&rule.result, &[])?.0 {
            V::Label(l) => p.labels.get(l).cloned(),
            _ => None,
        };
        rules.push(RuleTrace {
            number: i + 1,
            text,
            label: label.clone(),
            condition,
            holds,
        });
        if holds {
            return Ok((label, rules));
        }
    }
    Ok((None, rules))
}

/// The decision path at pixel `(x, y)` of `scene`.
pub fn explain_pixel(
    program: &Program,
    sources: &SourceMap,
    pref: usize,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
    x: u32,
    y: u32,
) -> Result<PixelExplanation, Diagnostic> {
    let (h, w) = scene.shape();
    if x as usize >= w || y as usize >= h {
        return Err(Diagnostic::error(
            codes::DEMOS_INVALID,
            format!("pixel ({x}, {y}) is outside the {w}×{h} scene"),
        ));
    }
    let fields = FieldCache::default();
    let tracer = Tracer {
        program,
        sources,
        scene,
        holes,
        pixel: y as usize * w + x as usize,
        fields: &fields,
        want_text: true,
    };
    let (label, rules) = explain_index(&tracer, pref)?;
    Ok(PixelExplanation {
        x,
        y,
        preference: program.preferences[pref].name.clone(),
        label,
        rules,
    })
}

/// Per pixel: which rule decided (1-based; 0 for none) and the margin of the deciding
/// atoms (the smallest distance of a feature to its threshold), for the explanation maps.
pub fn decision_maps(
    program: &Program,
    sources: &SourceMap,
    pref: usize,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
) -> Result<(Vec<u8>, Vec<f32>), Diagnostic> {
    let (h, w) = scene.shape();
    let mut rules = vec![0u8; h * w];
    let mut margins = vec![f32::INFINITY; h * w];
    let fields = FieldCache::default();
    for pixel in 0..h * w {
        let (_, trace) = explain_index(
            &Tracer {
                program,
                sources,
                scene,
                holes,
                pixel,
                fields: &fields,
                want_text: false,
            },
            pref,
        )?;
        let decided = trace.iter().find(|r| r.holds);
        rules[pixel] = decided.map(|r| r.number.min(254) as u8).unwrap_or(0);
        // The pixel flips when any deciding atom of any rule tried flips.
        let m = trace
            .iter()
            .filter_map(|r| r.condition.as_ref())
            .flat_map(|c| c.deciding().into_iter().filter_map(|a| a.margin))
            .fold(f64::INFINITY, f64::min);
        margins[pixel] = m as f32;
    }
    Ok((rules, margins))
}

// ------------------------------------------------------------------ demonstrations

/// A threshold change that would make a missed demonstration right.
#[derive(Debug, Clone, PartialEq)]
pub struct Fix {
    pub hole: String,
    pub from: f64,
    pub to: f64,
    /// Demonstrations right now that the change would make wrong.
    pub breaks: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct MissedDemo {
    pub id: String,
    pub label: Option<String>,
    pub predicted: Option<String>,
    pub sentence: Option<String>,
    /// The decision path (feature-vector demonstrations and single points).
    pub path: Option<PixelExplanation>,
    pub fixes: Vec<Fix>,
    /// A minimal set of demonstrations (including this one) that no choice of holes
    /// satisfies together; `None` when the time limit stopped the search before it.
    pub conflict: Option<Vec<String>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DemosExplanation {
    pub preference: String,
    pub total: usize,
    pub missed: Vec<MissedDemo>,
    /// Distinct minimal conflicting sets.
    pub conflicts: Vec<Vec<String>>,
    /// The time limit of the search for conflicts, when it stopped the search.
    pub cut_after: Option<std::time::Duration>,
    /// Pairs of demonstrations that label one location both ways.
    pub pairs: Vec<crate::learn::Conflict>,
}

impl DemosExplanation {
    pub fn prose(&self) -> String {
        let mut out = format!(
            "`{}` gets {} of {} demonstrations right.",
            self.preference,
            self.total - self.missed.len(),
            self.total
        );
        for m in &self.missed {
            out.push_str(&format!(
                "\n\ndemonstration {} is labelled {} but the program says {}.",
                m.id,
                m.label.as_deref().unwrap_or("(mixed)"),
                m.predicted.as_deref().unwrap_or("nothing")
            ));
            if let Some(s) = &m.sentence {
                out.push_str(&format!("\n  the person said: \"{s}\""));
            }
            if let Some(path) = &m.path {
                for r in &path.rules {
                    let Some(c) = &r.condition else {
                        out.push_str(&format!(
                            "\n  rule {} gives {} to everything left",
                            r.number,
                            r.label.as_deref().unwrap_or("?")
                        ));
                        continue;
                    };
                    let why: Vec<String> = c.deciding().iter().map(|a| a.prose()).collect();
                    out.push_str(&format!(
                        "\n  rule {} ({}) {}: {}",
                        r.number,
                        r.label.as_deref().unwrap_or("?"),
                        if r.holds { "applies" } else { "fails" },
                        why.join(" and ")
                    ));
                }
            }
            if m.fixes.is_empty() {
                out.push_str("\n  no change of a single threshold fixes it: the sketch's structure does not fit it");
            }
            for f in &m.fixes {
                let (from, to) = distinct(f.from, f.to);
                out.push_str(&format!(
                    "\n  changing {} from {from} to {to} would fix it",
                    f.hole
                ));
                if f.breaks.is_empty() {
                    out.push_str(" without breaking another demonstration");
                } else {
                    out.push_str(&format!(", but would break {}", f.breaks.join(", ")));
                }
            }
            if let Some(conflict) = m.conflict.as_ref().filter(|c| c.len() > 1) {
                out.push_str(&format!(
                    "\n  no values of the holes satisfy it together with {}",
                    conflict
                        .iter()
                        .filter(|c| **c != m.id)
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        }
        if !self.conflicts.is_empty() {
            out.push_str("\n\nminimal conflicting sets (no choice of holes satisfies all of a set under this sketch):");
            for c in &self.conflicts {
                out.push_str(&format!("\n  {{{}}}", c.join(", ")));
            }
        }
        if let Some(limit) = self.cut_after {
            let unanalysed: Vec<&str> = self
                .missed
                .iter()
                .filter(|m| m.conflict.is_none())
                .map(|m| m.id.as_str())
                .collect();
            out.push_str(&format!(
                "\n\nthe time limit ({} s) stopped the search for conflicting sets: {} of the {} \
                 missed demonstrations were not analysed ({}); the sets above may not be all",
                number(limit.as_secs_f64()),
                unanalysed.len(),
                self.missed.len(),
                unanalysed.join(", ")
            ));
        }
        if !self.pairs.is_empty() {
            out.push_str(
                "\n\ndemonstrations that contradict each other (no program satisfies both):",
            );
            for p in &self.pairs {
                out.push_str(&format!("\n  {}", p.summary()));
            }
        }
        out
    }

    pub fn to_json(&self) -> Json {
        json!({
            "preference": self.preference,
            "total": self.total,
            "correct": self.total - self.missed.len(),
            "missed": self.missed.iter().map(|m| json!({
                "id": m.id,
                "label": m.label,
                "predicted": m.predicted,
                "sentence": m.sentence,
                "path": m.path.as_ref().map(|p| p.to_json()),
                "fixes": m.fixes.iter().map(|f| json!({"hole": f.hole, "from": json_number(f.from), "to": json_number(f.to), "breaks": f.breaks})).collect::<Vec<_>>(),
                "conflict": m.conflict,
            })).collect::<Vec<_>>(),
            "conflicts": self.conflicts,
            "conflicts_complete": self.cut_after.is_none(),
            "contradicting_pairs": self.pairs.iter().map(|p| json!({
                "first": p.first,
                "second": p.second,
                "labels": [p.labels.0, p.labels.1],
                "scene": p.at.as_ref().map(|a| a.0.display().to_string()),
                "x": p.at.as_ref().map(|a| a.1),
                "y": p.at.as_ref().map(|a| a.2),
                "pixels": p.pixels,
            })).collect::<Vec<_>>(),
        })
    }
}

/// Two numbers written with just enough digits to tell them apart.
fn distinct(a: f64, b: f64) -> (String, String) {
    let (x, y) = (number(a), number(b));
    if x != y || a == b {
        return (x, y);
    }
    for digits in 7..17 {
        let (x, y) = (format!("{a:.digits$}"), format!("{b:.digits$}"));
        if x != y {
            return (x, y);
        }
    }
    (format!("{a}"), format!("{b}"))
}

/// Explains every demonstration `program` (with hole values `holes`) gets wrong.
pub fn explain_demos(
    program: &Program,
    sources: &SourceMap,
    pref: usize,
    demos: &[Demo],
    scenes: &dyn SceneProvider,
    holes: &[Option<f64>],
    limits: &Limits,
) -> Result<DemosExplanation, Diagnostic> {
    let never = Cancel::never();
    explain_demos_cancellable(program, sources, pref, demos, scenes, holes, limits, &never)
}

/// [`explain_demos`] that stops with an `E0805 interrupted` error, and no explanation,
/// soon after `cancel` is requested: before the next demonstration or solver question.
#[allow(clippy::too_many_arguments)] // explain_demos's, and the cancel
pub fn explain_demos_cancellable(
    program: &Program,
    sources: &SourceMap,
    pref: usize,
    demos: &[Demo],
    scenes: &dyn SceneProvider,
    holes: &[Option<f64>],
    limits: &Limits,
    cancel: &Cancel,
) -> Result<DemosExplanation, Diagnostic> {
    // One time limit for the whole search for conflicts, as for learning.
    let started = std::time::Instant::now();
    let deadline = solve::deadline_after(started, limits.time);
    let mut cut = false;
    let lowered = lower(program, pref)?;
    let residuals = build_residuals(program, &lowered, demos, scenes, &LearnOptions::default())?;
    let values: Vec<f64> = residuals
        .hole_ids
        .iter()
        .map(|h| holes.get(*h).copied().flatten().unwrap_or(f64::NAN))
        .collect();
    if let Some(i) = values.iter().position(|v| v.is_nan()) {
        return Err(Diagnostic::error(
            codes::UNFILLED_HOLES,
            format!(
                "hole {} has no value",
                program.holes.holes[residuals.hole_ids[i]].display()
            ),
        )
        .with_hint("learn the program first, or give the value"));
    }
    let right = |vals: &[f64]| -> Vec<bool> {
        residuals
            .demo_constraints
            .iter()
            .map(|cons| {
                cons.iter()
                    .all(|(c, _)| residuals.problem.soft[*c].formula.eval(vals))
            })
            .collect()
    };
    let now = right(&values);
    let pref_def = &program.preferences[pref];
    let mut missed = Vec::new();
    let mut conflicts: Vec<Vec<String>> = Vec::new();
    for (d, demo) in demos.iter().enumerate() {
        if now[d] {
            continue;
        }
        cancel.check()?;
        let path = match &demo.kind {
            DemoKind::Features { features, .. } => {
                let source = FeatureVector {
                    id: &demo.id,
                    features,
                    domain: &program.domain,
                };
                Some(explain_pixel(program, sources, pref, &source, holes, 0, 0)?)
            }
            DemoKind::Pixels { scene, pixels, .. } if pixels.len() == 1 => {
                let source = scenes.open(scene)?;
                Some(explain_pixel(
                    program,
                    sources,
                    pref,
                    source.as_ref(),
                    holes,
                    pixels[0].0,
                    pixels[0].1,
                )?)
            }
            DemoKind::Pixels { .. } => None,
        };
        let predicted = path.as_ref().and_then(|p| p.label.clone());
        let fixes = single_hole_fixes(&residuals, d, &values, &now, demos, program);
        let conflict = if cut {
            None
        } else {
            let stop = (deadline, cancel);
            match minimal_conflict(&residuals, d, &now, demos, stop, limits.memory_mb) {
                Ok(c) => Some(c),
                Err(Halt::Failed(e)) => return Err(e),
                Err(Halt::Interrupted) => return Err(Cancelled.into()),
                Err(Halt::TimeUp) => {
                    cut = true;
                    None
                }
            }
        };
        if let Some(c) = conflict.as_ref().filter(|c| c.len() > 1) {
            let mut sorted = c.clone();
            sorted.sort();
            if !conflicts.contains(&sorted) {
                conflicts.push(sorted);
            }
        }
        missed.push(MissedDemo {
            id: demo.id.clone(),
            label: demo.label().map(str::to_string),
            predicted,
            sentence: demo.sentence.clone(),
            path,
            fixes,
            conflict,
        });
    }
    Ok(DemosExplanation {
        preference: pref_def.name.clone(),
        total: demos.len(),
        missed,
        conflicts,
        cut_after: cut.then_some(limits.time),
        pairs: residuals.conflicts.clone(),
    })
}

/// For each hole, the nearest value that makes demonstration `d` right with the other
/// holes unchanged, and what it would break.
fn single_hole_fixes(
    residuals: &Residuals,
    d: usize,
    values: &[f64],
    now: &[bool],
    demos: &[Demo],
    program: &Program,
) -> Vec<Fix> {
    let mine: Vec<&Formula> = residuals.demo_constraints[d]
        .iter()
        .map(|(c, _)| &residuals.problem.soft[*c].formula)
        .collect();
    let mut fixes = Vec::new();
    for h in 0..values.len() {
        let mut constants: BTreeSet<u64> = BTreeSet::new();
        for f in &mine {
            f.for_each_atom(&mut |a| {
                if a.terms.len() == 1 && a.terms[0].0 == h && a.constant.is_finite() {
                    constants.insert((a.constant / a.terms[0].1).to_bits());
                }
            });
        }
        let spec = &residuals.problem.holes[h];
        // Candidates just either side of every constant the demonstration compares with.
        let mut candidates: Vec<f64> = Vec::new();
        for c in constants.iter().map(|b| f64::from_bits(*b)) {
            let eps = (c.abs() * 1e-6).max(1e-6);
            candidates.extend([c - eps, c, c + eps]);
        }
        candidates.retain(|v| *v >= spec.lo && *v <= spec.hi);
        candidates.sort_by(|a, b| (a - values[h]).abs().total_cmp(&(b - values[h]).abs()));
        for v in candidates {
            let mut trial = values.to_vec();
            trial[h] = v;
            if mine.iter().all(|f| f.eval(&trial)) {
                let after: Vec<bool> = residuals
                    .demo_constraints
                    .iter()
                    .map(|cons| {
                        cons.iter()
                            .all(|(c, _)| residuals.problem.soft[*c].formula.eval(&trial))
                    })
                    .collect();
                let breaks = (0..demos.len())
                    .filter(|&i| now[i] && !after[i])
                    .map(|i| demos[i].id.clone())
                    .collect();
                fixes.push(Fix {
                    hole: program.holes.holes[residuals.hole_ids[h]].display(),
                    from: values[h],
                    to: v,
                    breaks,
                });
                break;
            }
        }
    }
    fixes.sort_by_key(|f| f.breaks.len());
    fixes
}

/// Why the search for a conflict stopped early.
enum Halt {
    Failed(Diagnostic),
    /// The time limit ran out; the demonstrations left are reported as not analysed.
    TimeUp,
    /// Stopping was asked for: nothing is reported.
    Interrupted,
}

impl From<Diagnostic> for Halt {
    fn from(d: Diagnostic) -> Self {
        Halt::Failed(d)
    }
}

/// Whether some choice of holes satisfies every constraint of the demonstrations `set`: a
/// satisfiability question for the solver (the constraints as hard formulas), within what
/// is left of `deadline`, unless the cancel was requested.
fn satisfiable(
    residuals: &Residuals,
    set: &[usize],
    (deadline, cancel): (std::time::Instant, &Cancel),
    memory_mb: u64,
) -> Result<bool, Halt> {
    if cancel.is_requested() {
        return Err(Halt::Interrupted);
    }
    let chosen: BTreeSet<usize> = set
        .iter()
        .flat_map(|d| residuals.demo_constraints[*d].iter().map(|(c, _)| *c))
        .collect();
    let hard: Vec<Formula> = chosen
        .iter()
        .map(|c| residuals.problem.soft[*c].formula.clone())
        .collect();
    let left = deadline.saturating_duration_since(std::time::Instant::now());
    if left.is_zero() {
        return Err(Halt::TimeUp);
    }
    let limits = Limits {
        time: left,
        memory_mb,
    };
    match solve::feasible(&residuals.problem.holes, hard, &limits) {
        Ok(Some(answer)) => Ok(answer),
        Ok(None) => Err(Halt::TimeUp),
        Err(e) => Err(Halt::Failed(Diagnostic::error(
            codes::SOLVER_FAILED,
            format!("the solver failed: {e}"),
        ))),
    }
}

/// A minimal set of demonstrations containing `d` that no choice of holes satisfies
/// together, among `d` and every demonstration the program gets right now. Every
/// unsatisfiable subset of that set contains `d`, because the others are satisfiable
/// together (the current values satisfy them), so the result is a conflict *of `d`*. `[d]`
/// alone when `d` cannot be satisfied at all; empty when `d` can be satisfied along with
/// all of them (the values are just not optimal).
///
/// The search is QuickXplain (Junker, AAAI 2004): it halves the candidates rather than
/// dropping them one at a time, so a conflict of k demonstrations among n takes about
/// 2k·log₂(n/k) satisfiability questions instead of n. (Deletion one at a time made
/// `explain --demos` cubic: 1000 demonstrations took 242 s.)
fn minimal_conflict(
    residuals: &Residuals,
    d: usize,
    now: &[bool],
    demos: &[Demo],
    stop: (std::time::Instant, &Cancel),
    memory_mb: u64,
) -> Result<Vec<String>, Halt> {
    let sat = |set: &[usize]| satisfiable(residuals, set, stop, memory_mb);
    if !sat(&[d])? {
        return Ok(vec![demos[d].id.clone()]);
    }
    let right: Vec<usize> = (0..demos.len()).filter(|i| now[*i] && *i != d).collect();
    let mut all = right.clone();
    all.push(d);
    if sat(&all)? {
        return Ok(Vec::new());
    }
    let mut background = vec![d];
    let mut found = quick_xplain(&sat, &mut background, false, &right)?;
    found.push(d);
    found.sort_unstable();
    Ok(found.iter().map(|i| demos[*i].id.clone()).collect())
}

/// QuickXplain's recursion: a minimal subset of `candidates` that is unsatisfiable
/// together with `background`, given that `background` ∪ `candidates` is. `added` says
/// whether the caller just grew the background (only then can it alone be unsatisfiable).
/// The background is restored before returning.
fn quick_xplain(
    sat: &dyn Fn(&[usize]) -> Result<bool, Halt>,
    background: &mut Vec<usize>,
    added: bool,
    candidates: &[usize],
) -> Result<Vec<usize>, Halt> {
    if added && !sat(background)? {
        return Ok(Vec::new());
    }
    if candidates.len() == 1 {
        return Ok(candidates.to_vec());
    }
    let (first, second) = candidates.split_at(candidates.len() / 2);
    let base = background.len();
    background.extend_from_slice(first);
    let from_second = quick_xplain(sat, background, !first.is_empty(), second);
    background.truncate(base);
    let from_second = from_second?;
    background.extend_from_slice(&from_second);
    let from_first = quick_xplain(sat, background, !from_second.is_empty(), first);
    background.truncate(base);
    let mut found = from_first?;
    found.extend(from_second);
    Ok(found)
}

/// Collects every atom of an explanation (used by tests and the REPL).
pub fn atoms(e: &PixelExplanation) -> Vec<&Atom> {
    let mut out = Vec::new();
    for r in &e.rules {
        if let Some(c) = &r.condition {
            c.all_atoms(&mut out);
        }
    }
    out
}
