//! Partial evaluation: a lowered preference at one labelled pixel → a residual formula
//! over the holes only (the paper's Algorithm 3, line 5).
//!
//! Every hole-free node is computed to a number; what depends on holes becomes a linear
//! form `Σ c·hole + k` (numbers) or a [`Formula`] (conditions). For a pixel labelled `r`
//! the residual is ⟦π⟧^r, the condition under which the decision list returns `r`:
//! `∨_i (result_i = r ∧ cond_i ∧ ∧_{j<i} ¬cond_j)`. Because a decision list gives each
//! pixel exactly one label, ⟦π⟧^r already implies ¬⟦π⟧^i for every other label i, so the
//! paper's extra conjuncts are implied and not added.

mod key;

use std::collections::HashMap;

use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::holes::HoleId;
use crate::ir::{Lowered, Node};
use crate::solve::{Atom, Cmp, Formula};
use crate::syntax::ast::{ArithOp, CmpOp};

pub use key::KeyScratch;

/// A node's value at one pixel.
#[derive(Debug, Clone)]
enum PVal {
    Num(f64),
    /// `Σ coeff·hole + constant`, with at least one hole.
    Linear(Vec<(usize, f64)>, f64),
    Cond(Formula),
}

/// Prepares a lowered program for partial evaluation over many pixels.
pub struct PartialEvaluator<'a> {
    program: &'a Lowered,
    /// Problem index of each hole id the program uses.
    hole_index: HashMap<HoleId, usize>,
}

/// The feature fields of one demonstration, as flat slices per feature node.
pub struct DemoFields {
    fields: Vec<Option<std::sync::Arc<ndarray::Array2<f32>>>>,
    /// Full-precision values of a one-location demonstration, per feature node.
    exact: Vec<Option<f64>>,
    /// True unless the source gave full-precision values.
    f32_semantics: bool,
    class_values: Vec<Option<f64>>,
    pub width: usize,
    pub height: usize,
}

impl<'a> PartialEvaluator<'a> {
    /// `holes` lists the problem's holes in order; every hole of the program must be in it.
    pub fn new(program: &'a Lowered, holes: &[HoleId]) -> Self {
        let hole_index = holes.iter().enumerate().map(|(i, h)| (*h, i)).collect();
        PartialEvaluator {
            program,
            hole_index,
        }
    }

    /// Loads the fields the program needs from one demonstration's scene.
    pub fn fields(&self, scene: &dyn FeatureSource) -> Result<DemoFields, Diagnostic> {
        let (height, width) = scene.shape();
        let mut fields = Vec::with_capacity(self.program.nodes.len());
        let mut class_values = Vec::with_capacity(self.program.nodes.len());
        let mut exact = Vec::with_capacity(self.program.nodes.len());
        for node in &self.program.nodes {
            exact.push(match node {
                Node::Feature(f) if width * height == 1 => scene.exact(f),
                _ => None,
            });
            fields.push(match node {
                Node::Feature(f) => Some(scene.field(f)?),
                _ => None,
            });
            class_values.push(match node {
                Node::Class(kind, name) => Some(
                    scene
                        .class_value(*kind, name)
                        .map(f64::from)
                        .unwrap_or(f64::NAN),
                ),
                _ => None,
            });
        }
        let f32_semantics = exact.iter().all(Option::is_none);
        Ok(DemoFields {
            fields,
            exact,
            f32_semantics,
            class_values,
            width,
            height,
        })
    }

    /// The residual formula for `pixel` (row-major index) being labelled `label`.
    pub fn residual(
        &self,
        demo: &DemoFields,
        pixel: usize,
        label: usize,
    ) -> Result<Formula, Diagnostic> {
        let values = self.values(demo, pixel)?;
        // A decision list gives `label` when some rule gives it and every earlier rule
        // fails. Written flat (one alternative per rule, each repeating the failures
        // before it) that is quadratic in the rules: 500 rules made residuals of 125,000
        // atoms and learning took 17 GB. Nested from the last rule back, each rule's
        // condition appears once: `c ? gives : rest`, i.e. `(c ∧ gives) ∨ (¬c ∧ rest)`,
        // which folds to `c ∨ rest` or `¬c ∧ rest` when the rule's result is known.
        let rules = &self.program.rules;
        // Rules after the first `otherwise` are never reached.
        let reached = rules
            .iter()
            .position(|r| r.condition.is_none())
            .map_or(rules.len(), |i| i + 1);
        let mut rest = Formula::Const(false);
        for rule in rules[..reached].iter().rev() {
            let gives = self.result_is(&values, rule.result, label);
            let Some(c) = rule.condition else {
                rest = gives;
                continue;
            };
            let cond = as_formula(&values[c]);
            rest = match gives {
                Formula::Const(true) => Formula::Or(vec![cond, rest]),
                Formula::Const(false) => Formula::And(vec![cond.not(), rest]),
                gives => Formula::Or(vec![
                    Formula::And(vec![cond.clone(), gives]),
                    Formula::And(vec![cond.not(), rest]),
                ]),
            };
        }
        Ok(rest)
    }

    /// Whether the rule result at `node` is `label` (results may be `if … then … else`).
    fn result_is(&self, values: &[PVal], node: usize, label: usize) -> Formula {
        match &self.program.nodes[node] {
            Node::Select(c, t, f) => {
                let c = as_formula(&values[*c]);
                Formula::Or(vec![
                    Formula::And(vec![c.clone(), self.result_is(values, *t, label)]),
                    Formula::And(vec![c.not(), self.result_is(values, *f, label)]),
                ])
            }
            _ => match &values[node] {
                PVal::Num(v) => Formula::Const(*v == label as f64),
                _ => Formula::Const(false),
            },
        }
    }

    fn values(&self, demo: &DemoFields, pixel: usize) -> Result<Vec<PVal>, Diagnostic> {
        let mut values: Vec<PVal> = Vec::with_capacity(self.program.nodes.len());
        for (i, node) in self.program.nodes.iter().enumerate() {
            let v = match node {
                Node::Feature(_) if demo.exact[i].is_some() => PVal::Num(demo.exact[i].unwrap_or(f64::NAN)),
                Node::Feature(_) => {
                    let field = demo.fields[i].as_ref().and_then(|f| f.as_slice().map(|s| s.get(pixel).copied()));
                    match field.flatten() {
                        Some(x) => PVal::Num(x as f64),
                        None => return Err(internal("feature field missing or too small")),
                    }
                }
                Node::Const(b) => PVal::Num(b.get()),
                Node::Class(..) => PVal::Num(demo.class_values[i].unwrap_or(f64::NAN)),
                Node::Label(l) => PVal::Num(*l as f64),
                Node::Hole(h) => match self.hole_index.get(h) {
                    Some(idx) => PVal::Linear(vec![(*idx, 1.0)], 0.0),
                    None => return Err(internal("hole missing from the problem")),
                },
                Node::Compare(op, a, b) => compare(*op, &values[*a], &values[*b], demo.f32_semantics)?,
                Node::Arith(op, a, b) => arith(*op, &values[*a], &values[*b])?,
                Node::Neg(a) => match &values[*a] {
                    PVal::Num(x) => PVal::Num(-x),
                    PVal::Linear(t, k) => PVal::Linear(t.iter().map(|(h, c)| (*h, -c)).collect(), -k),
                    PVal::Cond(_) => return Err(internal("negation of a condition")),
                },
                Node::Not(a) => PVal::Cond(as_formula(&values[*a]).not()),
                Node::And(xs) => PVal::Cond(Formula::And(xs.iter().map(|x| as_formula(&values[*x])).collect())),
                Node::Or(xs) => PVal::Cond(Formula::Or(xs.iter().map(|x| as_formula(&values[*x])).collect())),
                Node::Select(c, t, f) => match (&values[*c], &values[*t], &values[*f]) {
                    (PVal::Num(c), t, f) => {
                        if *c != 0.0 {
                            t.clone()
                        } else {
                            f.clone()
                        }
                    }
                    (c, t, f) if matches!(t, PVal::Cond(_) | PVal::Num(_)) && matches!(f, PVal::Cond(_) | PVal::Num(_)) => {
                        let c = as_formula(c);
                        PVal::Cond(Formula::Or(vec![
                            Formula::And(vec![c.clone(), as_formula(t)]),
                            Formula::And(vec![c.not(), as_formula(f)]),
                        ]))
                    }
                    _ => {
                        return Err(Diagnostic::error(
                            codes::SOLVER_FAILED,
                            "an `if` whose condition depends on a hole chooses between numbers that depend on holes; \
                             synapse can only learn holes that appear in comparisons",
                        ))
                    }
                },
            };
            values.push(v);
        }
        Ok(values)
    }
}

fn internal(what: &str) -> Diagnostic {
    Diagnostic::error(
        codes::SOLVER_FAILED,
        format!("internal error in partial evaluation: {what}"),
    )
}

fn as_formula(v: &PVal) -> Formula {
    match v {
        PVal::Cond(f) => f.clone(),
        PVal::Num(x) => Formula::Const(*x != 0.0),
        // A number used as a condition: true where it is not zero.
        PVal::Linear(t, k) => Formula::Atom(Atom {
            terms: t.clone(),
            cmp: Cmp::Ne,
            constant: -k,
        }),
    }
}

fn cmp_of(op: CmpOp) -> Cmp {
    match op {
        CmpOp::Lt => Cmp::Lt,
        CmpOp::Le => Cmp::Le,
        CmpOp::Gt => Cmp::Gt,
        CmpOp::Ge => Cmp::Ge,
        CmpOp::Eq | CmpOp::Assign => Cmp::Eq,
        CmpOp::Ne => Cmp::Ne,
    }
}

fn linear(v: &PVal) -> Option<(Vec<(usize, f64)>, f64)> {
    match v {
        PVal::Num(x) => Some((Vec::new(), *x)),
        PVal::Linear(t, k) => Some((t.clone(), *k)),
        PVal::Cond(_) => None,
    }
}

fn compare(op: CmpOp, a: &PVal, b: &PVal, f32_semantics: bool) -> Result<PVal, Diagnostic> {
    if let (PVal::Num(x), PVal::Num(y)) = (a, b) {
        // Scene fields are f32 and the evaluator compares in f32: match it exactly, so
        // that what learning counts as satisfied is what `run` computes.
        let (x, y) = if f32_semantics {
            (*x as f32 as f64, *y as f32 as f64)
        } else {
            (*x, *y)
        };
        return Ok(PVal::Num(cmp_of(op).holds(x, y) as u8 as f64));
    }
    match (linear(a), linear(b)) {
        (Some((ta, ka)), Some((tb, kb))) => {
            // a op b  ⇔  (ta − tb)·h op kb − ka
            let mut terms: Vec<(usize, f64)> = ta;
            for (h, c) in tb {
                match terms.iter_mut().find(|(x, _)| *x == h) {
                    Some(t) => t.1 -= c,
                    None => terms.push((h, -c)),
                }
            }
            terms.retain(|(_, c)| *c != 0.0);
            terms.sort_by_key(|(h, _)| *h);
            let constant = kb - ka;
            if terms.is_empty() {
                return Ok(PVal::Num(cmp_of(op).holds(0.0, constant) as u8 as f64));
            }
            let mut cmp = cmp_of(op);
            // Normalise one-hole atoms to `hole CMP constant`: the exact solver's shape.
            if terms.len() == 1 && terms[0].1 != 1.0 {
                let c = terms[0].1;
                terms[0].1 = 1.0;
                if c < 0.0 {
                    cmp = cmp.mirror();
                }
                return Ok(PVal::Cond(Formula::Atom(Atom {
                    terms,
                    cmp,
                    constant: constant / c,
                })));
            }
            Ok(PVal::Cond(Formula::Atom(Atom {
                terms,
                cmp,
                constant,
            })))
        }
        _ => {
            // Conditions compared with `==` / `!=` (e.g. `in_the_way == false`).
            let fa = as_formula(a);
            let fb = as_formula(b);
            let same = Formula::Or(vec![
                Formula::And(vec![fa.clone(), fb.clone()]),
                Formula::And(vec![fa.not(), fb.not()]),
            ]);
            Ok(PVal::Cond(match op {
                CmpOp::Ne => same.not(),
                _ => same,
            }))
        }
    }
}

fn arith(op: ArithOp, a: &PVal, b: &PVal) -> Result<PVal, Diagnostic> {
    let (Some((ta, ka)), Some((tb, kb))) = (linear(a), linear(b)) else {
        return Err(internal("arithmetic on a condition"));
    };
    let scale = |t: &[(usize, f64)], s: f64| t.iter().map(|(h, c)| (*h, c * s)).collect::<Vec<_>>();
    let result = match op {
        ArithOp::Add | ArithOp::Sub => {
            let sign = if op == ArithOp::Add { 1.0 } else { -1.0 };
            let mut terms = ta;
            for (h, c) in tb {
                match terms.iter_mut().find(|(x, _)| *x == h) {
                    Some(t) => t.1 += sign * c,
                    None => terms.push((h, sign * c)),
                }
            }
            (terms, ka + sign * kb)
        }
        ArithOp::Mul if ta.is_empty() => (scale(&tb, ka), ka * kb),
        ArithOp::Mul if tb.is_empty() => (scale(&ta, kb), ka * kb),
        ArithOp::Div if tb.is_empty() => (scale(&ta, 1.0 / kb), ka / kb),
        _ => {
            return Err(Diagnostic::error(
                codes::SOLVER_FAILED,
                "the program multiplies or divides by a hole; synapse learns holes only where they appear linearly",
            )
            .with_hint("rewrite the comparison so each hole is added or scaled by a number"))
        }
    };
    let (mut terms, k) = result;
    terms.retain(|(_, c)| *c != 0.0);
    // Feature values are f32 in the evaluator; keep hole-free arithmetic in the same precision.
    Ok(if terms.is_empty() {
        PVal::Num(k as f32 as f64)
    } else {
        PVal::Linear(terms, k)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{lower, FeatureRef};
    use crate::load::compile_str;
    use crate::syntax::ast::ClassKind;
    use ndarray::Array2;
    use std::sync::Arc;

    struct One(HashMap<String, f32>);
    impl FeatureSource for One {
        fn shape(&self) -> (usize, usize) {
            (1, 1)
        }
        fn field(&self, f: &FeatureRef) -> Result<Arc<Array2<f32>>, Diagnostic> {
            Ok(Arc::new(Array2::from_elem((1, 1), self.0[&f.to_string()])))
        }
        fn class_value(&self, _: ClassKind, name: &str) -> Option<f32> {
            ["road", "grass"]
                .iter()
                .position(|t| *t == name)
                .map(|i| i as f32)
        }
    }

    #[test]
    fn residuals_keep_only_the_holes() {
        let c = compile_str(
            "t.syn",
            "domain { objects car terrains road, grass }\n\
             preference p -> {ok, no} { ok when is_on(road) and distance_to(car) > ?d and slope < 2 * ?s\n no otherwise }",
        );
        assert!(!c.has_errors(), "{:?}", c.diagnostics);
        let l = lower(&c.checked.program, 0).unwrap();
        let holes = l.holes();
        let pe = PartialEvaluator::new(&l, &holes);
        let scene = One(HashMap::from([
            ("terrain".to_string(), 0.0),
            ("distance_to(car)".to_string(), 3.0),
            ("slope".to_string(), 4.0),
        ]));
        let fields = pe.fields(&scene).unwrap();
        let ok = pe.residual(&fields, 0, 0).unwrap();
        // ok ⇔ ?d < 3 ∧ ?s > 2
        for (d, s, want) in [(2.0, 3.0, true), (3.5, 3.0, false), (2.0, 1.0, false)] {
            let mut v = vec![0.0; 2];
            v[holes
                .iter()
                .position(|h| c.checked.program.holes.holes[*h].name == "d")
                .unwrap()] = d;
            v[holes
                .iter()
                .position(|h| c.checked.program.holes.holes[*h].name == "s")
                .unwrap()] = s;
            assert_eq!(ok.eval(&v), want, "d={d} s={s}");
            let no = pe.residual(&fields, 0, 1).unwrap();
            assert_eq!(no.eval(&v), !want);
        }
    }
}
