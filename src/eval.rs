//! The evaluator: a lowered preference over a scene's feature fields → a label per pixel.
//!
//! Every node of the DAG is computed once, as a whole image: numeric nodes are `f32`
//! fields (or scalars, which never get expanded), boolean nodes are byte masks. The
//! decision list is applied last: a pixel takes the label of the first rule whose mask
//! holds there; pixels no rule covers get [`NO_LABEL`].

use std::sync::Arc;

use ndarray::Array2;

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

enum Value {
    Scalar(f64),
    Field(Arc<Array2<f32>>),
    Owned(Vec<f32>),
    Mask(Vec<u8>),
}

impl Value {
    fn numeric(&self) -> Option<Numeric<'_>> {
        match self {
            Value::Scalar(v) => Some(Numeric::Scalar(*v as f32)),
            Value::Field(a) => a.as_slice().map(Numeric::Slice),
            Value::Owned(v) => Some(Numeric::Slice(v)),
            Value::Mask(m) => Some(Numeric::Mask(m)),
        }
    }
}

#[derive(Clone, Copy)]
enum Numeric<'a> {
    Scalar(f32),
    Slice(&'a [f32]),
    Mask(&'a [u8]),
}

impl Numeric<'_> {
    #[inline]
    fn at(&self, i: usize) -> f32 {
        match self {
            Numeric::Scalar(v) => *v,
            Numeric::Slice(s) => s[i],
            Numeric::Mask(m) => m[i] as f32,
        }
    }
}

/// Evaluates `program` over `scene` with hole values `holes[hole_id]`.
pub fn evaluate(
    program: &Lowered,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
) -> Result<LabelMap, Diagnostic> {
    let (height, width) = scene.shape();
    let n = height * width;
    let mut values: Vec<Option<Value>> = Vec::with_capacity(program.nodes.len());
    // Nodes are in topological order: children are always created before parents.
    for node in &program.nodes {
        let v = match node {
            Node::Feature(f) => {
                let field = scene.field(f)?;
                if field.len() != n {
                    return Err(Diagnostic::error(
                        codes::SCENE_SIZE_MISMATCH,
                        format!("the scene's `{f}` field does not have one value per pixel"),
                    ));
                }
                Value::Field(field)
            }
            Node::Const(b) => Value::Scalar(b.get()),
            Node::Class(kind, name) => Value::Scalar(
                scene
                    .class_value(*kind, name)
                    .map(f64::from)
                    .unwrap_or(f64::NAN),
            ),
            Node::Label(i) => Value::Scalar(*i as f64),
            Node::Hole(h) => match holes.get(*h).copied().flatten() {
                Some(v) => Value::Scalar(v),
                None => {
                    return Err(Diagnostic::error(
                        codes::UNFILLED_HOLES,
                        "a hole of the program has no value",
                    ))
                }
            },
            Node::Compare(op, a, b) => compare(*op, get(&values, *a)?, get(&values, *b)?, n),
            Node::Arith(op, a, b) => arith(*op, get(&values, *a)?, get(&values, *b)?, n),
            Node::Neg(a) => match get(&values, *a)?.numeric() {
                Some(Numeric::Scalar(v)) => Value::Scalar(-(v as f64)),
                Some(x) => Value::Owned((0..n).map(|i| -x.at(i)).collect()),
                None => Value::Scalar(f64::NAN),
            },
            Node::Not(a) => match get(&values, *a)? {
                Value::Mask(m) => Value::Mask(m.iter().map(|b| 1 - b).collect()),
                Value::Scalar(v) => Value::Scalar(if *v != 0.0 { 0.0 } else { 1.0 }),
                other => {
                    let x = other.numeric();
                    Value::Mask(
                        (0..n)
                            .map(|i| x.map(|x| (x.at(i) == 0.0) as u8).unwrap_or(0))
                            .collect(),
                    )
                }
            },
            Node::And(items) | Node::Or(items) => {
                let is_and = matches!(node, Node::And(_));
                let mut acc = vec![is_and as u8; n];
                for item in items {
                    match get(&values, *item)? {
                        Value::Mask(m) => {
                            if is_and {
                                acc.iter_mut().zip(m).for_each(|(a, b)| *a &= *b);
                            } else {
                                acc.iter_mut().zip(m).for_each(|(a, b)| *a |= *b);
                            }
                        }
                        other => {
                            let Some(x) = other.numeric() else { continue };
                            for (i, a) in acc.iter_mut().enumerate() {
                                let b = (x.at(i) != 0.0) as u8;
                                if is_and {
                                    *a &= b
                                } else {
                                    *a |= b
                                }
                            }
                        }
                    }
                }
                Value::Mask(acc)
            }
            Node::Select(c, t, f) => {
                let c = get(&values, *c)?.numeric();
                let t = get(&values, *t)?.numeric();
                let f = get(&values, *f)?.numeric();
                match (c, t, f) {
                    (Some(c), Some(t), Some(f)) => Value::Owned(
                        (0..n)
                            .map(|i| if c.at(i) != 0.0 { t.at(i) } else { f.at(i) })
                            .collect(),
                    ),
                    _ => Value::Scalar(f64::NAN),
                }
            }
        };
        values.push(Some(v));
    }
    let mut pixels = vec![NO_LABEL; n];
    let mut open = vec![1u8; n];
    for rule in &program.rules {
        let result = get(&values, rule.result)?.numeric();
        let cond = match rule.condition {
            Some(c) => get(&values, c)?.numeric(),
            None => Some(Numeric::Scalar(1.0)),
        };
        let (Some(result), Some(cond)) = (result, cond) else {
            continue;
        };
        for i in 0..n {
            if open[i] == 1 && cond.at(i) != 0.0 {
                let label = result.at(i);
                if label >= 0.0 && (label as usize) < program.labels.len() {
                    pixels[i] = label as u8;
                }
                open[i] = 0;
            }
        }
    }
    Ok(LabelMap {
        width,
        height,
        labels: program.labels.clone(),
        pixels,
    })
}

fn get(values: &[Option<Value>], id: usize) -> Result<&Value, Diagnostic> {
    values.get(id).and_then(|v| v.as_ref()).ok_or_else(|| {
        Diagnostic::error(
            codes::UNSUPPORTED_FEATURE,
            "internal error: IR node used before it was computed",
        )
    })
}

fn compare(op: CmpOp, a: &Value, b: &Value, n: usize) -> Value {
    let (Some(a), Some(b)) = (a.numeric(), b.numeric()) else {
        return Value::Scalar(0.0);
    };
    let test = |x: f32, y: f32| -> bool {
        match op {
            CmpOp::Lt => x < y,
            CmpOp::Le => x <= y,
            CmpOp::Gt => x > y,
            CmpOp::Ge => x >= y,
            CmpOp::Eq | CmpOp::Assign => x == y,
            CmpOp::Ne => x != y,
        }
    };
    match (a, b) {
        (Numeric::Scalar(x), Numeric::Scalar(y)) => Value::Scalar(test(x, y) as u8 as f64),
        // The hot path: a field against a threshold, written so the compiler vectorises it.
        (Numeric::Slice(s), Numeric::Scalar(y)) => {
            Value::Mask(s.iter().map(|x| test(*x, y) as u8).collect())
        }
        (Numeric::Scalar(x), Numeric::Slice(s)) => {
            Value::Mask(s.iter().map(|y| test(x, *y) as u8).collect())
        }
        (a, b) => Value::Mask((0..n).map(|i| test(a.at(i), b.at(i)) as u8).collect()),
    }
}

fn arith(op: ArithOp, a: &Value, b: &Value, n: usize) -> Value {
    let (Some(a), Some(b)) = (a.numeric(), b.numeric()) else {
        return Value::Scalar(f64::NAN);
    };
    let f = |x: f32, y: f32| match op {
        ArithOp::Add => x + y,
        ArithOp::Sub => x - y,
        ArithOp::Mul => x * y,
        ArithOp::Div => x / y,
    };
    match (a, b) {
        (Numeric::Scalar(x), Numeric::Scalar(y)) => Value::Scalar(f(x, y) as f64),
        (a, b) => Value::Owned((0..n).map(|i| f(a.at(i), b.at(i))).collect()),
    }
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
}
