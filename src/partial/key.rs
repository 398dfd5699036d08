//! Residual keys: a pixel's residual named by a short vector of numbers, without building it.
//!
//! Takes the lowered program, one demonstration's fields, a pixel and its label, and
//! produces a sequence of `u64` tokens — the *key* — such that two pixels with equal keys
//! have residuals that simplify ([`crate::solve::Formula::simplify`]) to the identical
//! formula. Learning uses it as a memo in front of partial evaluation and merging: a pixel
//! whose key was seen before only adds its weight to that constraint, so on whole masks
//! (10⁶ pixels, ~10⁴ distinct residuals) nearly no formula is built.
//!
//! How: one allocation-free pass computes, per node, what [`super::PartialEvaluator`] would
//! (a number, a hole, or a condition) and, for conditions, the constant they simplify to
//! when it is known (a hole-free number `x` is `x != 0`; an `and` with a false child is
//! false whatever the others are; an atom against ±∞ is decided for every finite value;
//! `not` flips). Then the rules are walked as the evaluator builds ⟦π⟧^label; every
//! decision of the walk and every number that ends up in the formula is pushed, and
//! subformulas whose simplified form is a known constant push only that constant (their
//! other inputs cannot change the simplified residual, which is what makes keys repeat).
//! The token sequence is prefix-decodable (each node's first token says which case
//! follows), so equal keys mean equal walks over equal inputs.
//!
//! Invariant: the key is only a name. Programs or pixels outside the supported shape (a
//! hole under arithmetic, a hole compared with a hole, a hole used as a condition, an
//! `if` that chooses between holes) make [`KeyScratch::compute`] return `false`, and the
//! caller uses the general path; that path also reports every error.

use super::{DemoFields, PartialEvaluator};
use crate::ir::Node;
use crate::syntax::ast::CmpOp;

/// What a node is at one pixel, as far as the key needs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Num,
    /// A hole node itself (coefficient 1, no constant).
    Hole,
    Cond,
}

/// Tokens for the cases of a condition's walk (numbers follow as raw `f64` bits).
const FALSE: u64 = 0;
const TRUE: u64 = 1;
const OPEN: u64 = 2;

/// Reusable buffers for computing keys, one per thread of work.
#[derive(Debug, Default)]
pub struct KeyScratch {
    kind: Vec<Kind>,
    num: Vec<f64>,
    /// The constant a condition simplifies to, when known.
    konst: Vec<Option<bool>>,
    key: Vec<u64>,
}

impl KeyScratch {
    pub fn new() -> Self {
        KeyScratch::default()
    }

    /// The key computed by the last successful [`KeyScratch::compute`].
    pub fn key(&self) -> &[u64] {
        &self.key
    }

    /// Computes the key of `pixel` labelled `label`; `false` when the pixel or program is
    /// outside the supported shape (see the module docs) and the general path must be used.
    pub fn compute(
        &mut self,
        pe: &PartialEvaluator<'_>,
        demo: &DemoFields,
        pixel: usize,
        label: usize,
    ) -> bool {
        self.key.clear();
        self.numbers(pe, demo, pixel) && self.rules(pe, label)
    }

    /// The per-node pass: mirrors `PartialEvaluator::values` (same arithmetic, same f32
    /// rounding) without building formulas.
    fn numbers(&mut self, pe: &PartialEvaluator<'_>, demo: &DemoFields, pixel: usize) -> bool {
        let nodes = &pe.program.nodes;
        self.kind.clear();
        self.num.clear();
        self.konst.clear();
        for (i, node) in nodes.iter().enumerate() {
            let (kind, num, konst) = match node {
                Node::Feature(_) => {
                    let v = match demo.exact[i] {
                        Some(v) => v,
                        None => {
                            let value = demo.fields[i]
                                .as_ref()
                                .and_then(|f| f.as_slice().and_then(|s| s.get(pixel).copied()));
                            match value {
                                Some(x) => x as f64,
                                None => return false,
                            }
                        }
                    };
                    num_of(v)
                }
                Node::Const(b) => num_of(b.get()),
                Node::Class(..) => num_of(demo.class_values[i].unwrap_or(f64::NAN)),
                Node::Label(l) => num_of(*l as f64),
                Node::Hole(h) => {
                    if !pe.hole_index.contains_key(h) {
                        return false;
                    }
                    (Kind::Hole, 0.0, None)
                }
                Node::Compare(op, a, b) => {
                    let (a, b) = (*a, *b);
                    match (self.kind[a], self.kind[b]) {
                        (Kind::Num, Kind::Num) => {
                            let (x, y) = if demo.f32_semantics {
                                (self.num[a] as f32 as f64, self.num[b] as f32 as f64)
                            } else {
                                (self.num[a], self.num[b])
                            };
                            num_of(super::cmp_of(*op).holds(x, y) as u8 as f64)
                        }
                        (Kind::Hole, Kind::Num) | (Kind::Num, Kind::Hole) => {
                            // `hole CMP x` after the evaluator's normalisation.
                            let hole_left = self.kind[a] == Kind::Hole;
                            let (x, cmp) = if hole_left {
                                (self.num[b], super::cmp_of(*op))
                            } else {
                                (self.num[a], super::cmp_of(*op).mirror())
                            };
                            let konst = x.is_infinite().then(|| cmp.holds(0.0, x));
                            (Kind::Cond, x, konst)
                        }
                        (Kind::Hole, _) | (_, Kind::Hole) => return false,
                        _ => {
                            // Conditions compared with `==` / `!=`.
                            let konst = match (self.konst[a], self.konst[b]) {
                                (Some(p), Some(q)) => Some((p == q) != (*op == CmpOp::Ne)),
                                _ => None,
                            };
                            (Kind::Cond, 0.0, konst)
                        }
                    }
                }
                Node::Arith(op, a, b) => {
                    if self.kind[*a] != Kind::Num || self.kind[*b] != Kind::Num {
                        return false;
                    }
                    let (x, y) = (self.num[*a], self.num[*b]);
                    // As `arith`: hole-free arithmetic rounded to f32, like the evaluator.
                    let k = op.apply(x, y);
                    num_of(k as f32 as f64)
                }
                Node::Neg(a) => {
                    if self.kind[*a] != Kind::Num {
                        return false;
                    }
                    num_of(-self.num[*a])
                }
                Node::Not(a) => {
                    if self.kind[*a] == Kind::Hole {
                        return false;
                    }
                    (Kind::Cond, 0.0, self.konst[*a].map(|b| !b))
                }
                Node::And(xs) | Node::Or(xs) => {
                    let conj = matches!(node, Node::And(_));
                    let absorbing = !conj;
                    let mut konst = Some(!absorbing);
                    for &x in xs {
                        if self.kind[x] == Kind::Hole {
                            return false;
                        }
                        match self.konst[x] {
                            Some(b) if b == absorbing => {
                                konst = Some(absorbing);
                                break;
                            }
                            Some(_) => {}
                            None => konst = None,
                        }
                    }
                    // `None` can have been overwritten by a later absorbing child: fine,
                    // the absorbing child decides the junction alone.
                    (Kind::Cond, 0.0, konst)
                }
                Node::Select(c, t, f) => {
                    let (c, t, f) = (*c, *t, *f);
                    match self.kind[c] {
                        Kind::Num => {
                            let pick = if self.num[c] != 0.0 { t } else { f };
                            if self.kind[pick] == Kind::Hole {
                                return false;
                            }
                            (self.kind[pick], self.num[pick], self.konst[pick])
                        }
                        Kind::Cond if self.kind[t] != Kind::Hole && self.kind[f] != Kind::Hole => {
                            let konst =
                                self.konst[c].and_then(|b| self.konst[if b { t } else { f }]);
                            (Kind::Cond, 0.0, konst)
                        }
                        _ => return false,
                    }
                }
            };
            self.kind.push(kind);
            self.num.push(num);
            self.konst.push(konst);
        }
        true
    }

    /// The walk of ⟦π⟧^label over the rules (see `PartialEvaluator::residual`).
    fn rules(&mut self, pe: &PartialEvaluator<'_>, label: usize) -> bool {
        for rule in &pe.program.rules {
            let known = match rule.condition {
                Some(c) => self.konst.get(c).copied().flatten(),
                None => Some(true),
            };
            match (known, rule.condition) {
                // This alternative is false and its negation drops out of later ones.
                (Some(false), _) => self.key.push(FALSE),
                (Some(true), _) => {
                    // Later alternatives contain ¬true: they are all false.
                    self.key.push(TRUE);
                    return self.result(pe, rule.result, label);
                }
                (None, Some(c)) => {
                    if !self.cond(pe, c) || !self.result(pe, rule.result, label) {
                        return false;
                    }
                }
                (None, None) => return false,
            }
        }
        true
    }

    /// The walk of `result_is`: `if` results by structure, leaves compared with the label.
    fn result(&mut self, pe: &PartialEvaluator<'_>, node: usize, label: usize) -> bool {
        match &pe.program.nodes[node] {
            Node::Select(c, t, f) => {
                let (c, t, f) = (*c, *t, *f);
                match self.konst[c] {
                    Some(b) => {
                        self.key.push(b as u64);
                        self.result(pe, if b { t } else { f }, label)
                    }
                    None => {
                        self.cond(pe, c) && self.result(pe, t, label) && self.result(pe, f, label)
                    }
                }
            }
            _ => {
                let gives = self.kind[node] == Kind::Num && self.num[node] == label as f64;
                self.key.push(gives as u64);
                true
            }
        }
    }

    /// The walk of one condition (the evaluator's `as_formula` of node `i`).
    fn cond(&mut self, pe: &PartialEvaluator<'_>, i: usize) -> bool {
        if let Some(b) = self.konst[i] {
            self.key.push(b as u64);
            return true;
        }
        self.key.push(OPEN);
        match &pe.program.nodes[i] {
            Node::Not(a) => self.cond(pe, *a),
            Node::And(xs) | Node::Or(xs) => xs.iter().all(|&x| self.cond(pe, x)),
            Node::Compare(_, a, b) => match (self.kind[*a], self.kind[*b]) {
                (Kind::Hole, Kind::Num) | (Kind::Num, Kind::Hole) => {
                    self.key.push(self.num[i].to_bits());
                    true
                }
                _ => self.cond(pe, *a) && self.cond(pe, *b),
            },
            Node::Select(c, t, f) => {
                let (c, t, f) = (*c, *t, *f);
                match self.kind[c] {
                    Kind::Num => {
                        let pick = self.num[c] != 0.0;
                        self.key.push(pick as u64);
                        self.cond(pe, if pick { t } else { f })
                    }
                    _ => self.cond(pe, c) && self.cond(pe, t) && self.cond(pe, f),
                }
            }
            // Numbers always have a known constant; holes as conditions are unsupported.
            _ => false,
        }
    }
}

fn num_of(v: f64) -> (Kind, f64, Option<bool>) {
    (Kind::Num, v, Some(v != 0.0))
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;
    use crate::ir::lower;
    use crate::load::compile_str;
    use crate::scenegen::{generate, SceneSpec};
    use crate::solve::Formula;

    /// Over every pixel and label of generated scenes: equal keys ⇒ identical simplified
    /// residuals; reports how many pixels were keyed and how many distinct keys there were.
    fn check(source: &str) -> (usize, usize, usize) {
        let c = compile_str("t.syn", source);
        assert!(!c.has_errors(), "{:?}", c.diagnostics);
        let lowered = lower(&c.checked.program, 0).unwrap();
        let holes = lowered.holes();
        let pe = PartialEvaluator::new(&lowered, &holes);
        let mut scratch = KeyScratch::new();
        let mut seen: HashMap<Vec<u64>, Formula> = HashMap::new();
        let (mut pixels, mut keyed) = (0, 0);
        for seed in [3, 4] {
            let scene = generate(&SceneSpec::new(96, 60, seed)).unwrap();
            let fields = pe.fields(&scene).unwrap();
            for pixel in 0..fields.width * fields.height {
                for label in 0..lowered.labels.len() {
                    pixels += 1;
                    let simplified = pe.residual(&fields, pixel, label).unwrap().simplify();
                    if !scratch.compute(&pe, &fields, pixel, label) {
                        continue;
                    }
                    keyed += 1;
                    match seen.get(scratch.key()) {
                        Some(f) => assert_eq!(f, &simplified, "pixel {pixel}, label {label}"),
                        None => {
                            seen.insert(scratch.key().to_vec(), simplified);
                        }
                    }
                }
            }
        }
        (pixels, keyed, seen.len())
    }

    #[test]
    fn equal_keys_mean_equal_residuals_on_the_pixel_sketch() {
        let (pixels, keyed, distinct) =
            check(include_str!("../../examples/pixel_learning/sketch.syn"));
        assert_eq!(keyed, pixels);
        assert!(distinct * 4 < pixels, "{distinct} keys for {pixels} pixels");
    }

    #[test]
    fn equal_keys_mean_equal_residuals_on_the_contingency_sketch() {
        let (pixels, keyed, distinct) =
            check(include_str!("../../examples/contingency_sketch.syn"));
        assert_eq!(keyed, pixels);
        assert!(distinct < pixels, "{distinct} keys for {pixels} pixels");
    }

    #[test]
    fn conditions_compared_with_conditions_are_keyed_exactly() {
        let (pixels, keyed, _) = check(
            "domain { objects car, person terrains sidewalk, road }\n\
             preference p -> {ok, no} {\n\
               ok when (is_on(sidewalk) or distance_to(car) > ?d) and in_the_way == false\n\
                    and (distance_to(person) < ?p) == (not is_on(road))\n\
               no otherwise\n\
             }",
        );
        assert_eq!(keyed, pixels);
    }

    #[test]
    fn holes_under_arithmetic_take_the_general_path() {
        let (pixels, keyed, _) = check(
            "domain { objects car terrains sidewalk }\n\
             preference p -> {ok, no} { ok when slope < 2 * ?s\n no otherwise }",
        );
        assert_eq!((pixels > 0, keyed), (true, 0));
    }
}
