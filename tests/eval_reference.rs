//! The vectorised evaluator agrees with a straightforward per-pixel interpreter of the
//! checked program (no IR, no inlining: concepts are called like functions), on random
//! programs over random feature fields.

use std::collections::HashMap;
use std::sync::Arc;

use ndarray::Array2;
use proptest::prelude::*;
use synapse::check::program::{Program, TExpr, TExprKind};
use synapse::diagnostics::{codes, Diagnostic};
use synapse::eval::{evaluate, FeatureSource, NO_LABEL};
use synapse::ir::{lower, FeatureRef};
use synapse::load::compile_str;
use synapse::syntax::ast::{ArithOp, ClassKind, CmpOp};

const OBJECTS: &[&str] = &["person", "pole", "car"];
const TERRAINS: &[&str] = &["sidewalk", "grass", "road"];

struct Fields {
    h: usize,
    w: usize,
    fields: HashMap<String, Arc<Array2<f32>>>,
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
    fn class_value(&self, kind: ClassKind, name: &str) -> Option<f32> {
        match kind {
            ClassKind::Terrain => TERRAINS.iter().position(|t| *t == name).map(|i| i as f32),
            ClassKind::Object => None,
        }
    }
}

/// Per-pixel values of the reference interpreter.
#[derive(Clone, Copy, Debug)]
enum V {
    Num(f64),
    Bool(bool),
    Class(usize),
    Label(usize),
}

impl V {
    fn num(self) -> f64 {
        match self {
            V::Num(v) => v,
            V::Bool(b) => b as u8 as f64,
            V::Class(c) => c as f64,
            V::Label(l) => l as f64,
        }
    }
    fn truth(self) -> bool {
        self.num() != 0.0
    }
}

struct Reference<'a> {
    program: &'a Program,
    scene: &'a Fields,
    holes: &'a [Option<f64>],
}

impl Reference<'_> {
    fn field(&self, name: &str, pixel: usize) -> f64 {
        self.scene.fields[name].as_slice().unwrap()[pixel] as f64
    }

    fn eval(&self, e: &TExpr, args: &[V], pixel: usize) -> V {
        match &e.kind {
            TExprKind::Number(v) => V::Num(*v),
            TExprKind::Bool(b) => V::Bool(*b),
            TExprKind::Class(ClassKind::Terrain, n) => {
                V::Class(TERRAINS.iter().position(|t| t == n).unwrap())
            }
            TExprKind::Class(ClassKind::Object, n) => {
                V::Class(100 + OBJECTS.iter().position(|t| t == n).unwrap())
            }
            TExprKind::Label(l) => V::Label(*l),
            TExprKind::Param(i) => args[*i],
            TExprKind::Hole(h) => V::Num(self.holes[*h].unwrap()),
            TExprKind::Concept(id, call) => {
                let a: Vec<V> = call.iter().map(|x| self.eval(x, args, pixel)).collect();
                let body = self.program.concepts[*id].body.as_ref().unwrap();
                self.eval(body, &a, pixel)
            }
            TExprKind::Builtin(id, call) => {
                let name = &self.program.builtins[*id].name;
                let key = match call.first().map(|x| self.eval(x, args, pixel)) {
                    Some(V::Class(c)) if c >= 100 => format!("{name}({})", OBJECTS[c - 100]),
                    Some(V::Class(c)) => format!("{name}({})", TERRAINS[c]),
                    _ => name.clone(),
                };
                let v = self.field(&key, pixel);
                if self.program.builtins[*id].ret == synapse::check::types::Type::Bool {
                    V::Bool(v != 0.0)
                } else {
                    V::Num(v)
                }
            }
            TExprKind::Not(a) => V::Bool(!self.eval(a, args, pixel).truth()),
            TExprKind::Neg(a) => V::Num(-self.eval(a, args, pixel).num()),
            TExprKind::And(xs) => V::Bool(xs.iter().all(|x| self.eval(x, args, pixel).truth())),
            TExprKind::Or(xs) => V::Bool(xs.iter().any(|x| self.eval(x, args, pixel).truth())),
            TExprKind::Compare(op, a, b) => {
                // The evaluator works in f32, as feature fields are f32.
                let x = self.eval(a, args, pixel).num() as f32;
                let y = self.eval(b, args, pixel).num() as f32;
                V::Bool(match op {
                    CmpOp::Lt => x < y,
                    CmpOp::Le => x <= y,
                    CmpOp::Gt => x > y,
                    CmpOp::Ge => x >= y,
                    CmpOp::Eq | CmpOp::Assign => x == y,
                    CmpOp::Ne => x != y,
                })
            }
            TExprKind::Arith(op, a, b) => {
                let x = self.eval(a, args, pixel).num() as f32;
                let y = self.eval(b, args, pixel).num() as f32;
                V::Num(match op {
                    ArithOp::Add => x + y,
                    ArithOp::Sub => x - y,
                    ArithOp::Mul => x * y,
                    ArithOp::Div => x / y,
                } as f64)
            }
            TExprKind::If(c, t, f) => {
                if self.eval(c, args, pixel).truth() {
                    self.eval(t, args, pixel)
                } else {
                    self.eval(f, args, pixel)
                }
            }
        }
    }

    fn label(&self, pixel: usize) -> u8 {
        let pref = &self.program.preferences[0];
        for rule in &pref.rules {
            let holds = rule
                .condition
                .as_ref()
                .is_none_or(|c| self.eval(c, &[], pixel).truth());
            if holds {
                return self.eval(&rule.result, &[], pixel).num() as u8;
            }
        }
        NO_LABEL
    }
}

/// Random conditions over the prelude and the built-in features.
fn condition() -> impl Strategy<Value = String> {
    let object = proptest::sample::select(OBJECTS);
    let terrain = proptest::sample::select(TERRAINS);
    let threshold = (0u32..60).prop_map(|t| format!("{}", t as f64 / 4.0));
    let hole = proptest::sample::select(&["?a", "?b", "?c"][..]);
    let leaf = prop_oneof![
        terrain.prop_map(|t| format!("is_on({t})")),
        (object.clone(), threshold.clone())
            .prop_map(|(o, t)| format!("is_far_away_from({o}, {t})")),
        (object.clone(), hole.clone()).prop_map(|(o, h)| format!("is_close_to({o}, {h})")),
        (object.clone(), hole).prop_map(|(o, h)| format!("distance_to({o}) * 2 - 1 > {h}")),
        object.prop_map(|o| format!("not is_in_front_of({o}, 3 m)")),
        Just("is_in_the_way()".to_string()),
        threshold.prop_map(|t| format!("is_inclined({t} deg)")),
        Just("(if is_on(road) then slope else -slope) < 5".to_string()),
    ];
    leaf.prop_recursive(3, 12, 3, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} and {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} or {b})")),
            inner.prop_map(|a| format!("not ({a})")),
        ]
    })
}

fn random_fields(seed: u64, h: usize, w: usize) -> Fields {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let n = h * w;
    let mut fields = HashMap::new();
    let mut put = |name: String, values: Vec<f32>| {
        fields.insert(
            name,
            Arc::new(Array2::from_shape_vec((h, w), values).unwrap()),
        );
    };
    put(
        "terrain".into(),
        (0..n).map(|_| (next() % 3) as f32).collect(),
    );
    put(
        "in_the_way".into(),
        (0..n).map(|_| (next() % 2) as f32).collect(),
    );
    put(
        "slope".into(),
        (0..n).map(|_| (next() % 200) as f32 / 20.0).collect(),
    );
    for o in OBJECTS {
        // Quarter-metre steps make ties with thresholds common, which is where `<` vs
        // `<=` bugs hide; some pixels see no object at all.
        put(
            format!("distance_to({o})"),
            (0..n)
                .map(|_| {
                    if next() % 10 == 0 {
                        f32::INFINITY
                    } else {
                        (next() % 60) as f32 / 4.0
                    }
                })
                .collect(),
        );
        put(
            format!("frontal_distance({o})"),
            (0..n).map(|_| (next() % 24) as f32 / 4.0).collect(),
        );
    }
    Fields { h, w, fields }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn vectorised_evaluation_matches_the_reference(
        rules in proptest::collection::vec((0usize..3, condition()), 1..4),
        with_otherwise in any::<bool>(),
        seed in any::<u64>(),
        holes in proptest::collection::vec(0u32..40, 3),
    ) {
        let mut text = String::from(
            "domain { objects person, pole, car terrains sidewalk, grass, road }\n\
             preference p -> {a, b, c} {\n",
        );
        for (label, cond) in &rules {
            text.push_str(&format!("    {} when {cond}\n", ["a", "b", "c"][*label]));
        }
        if with_otherwise {
            text.push_str("    c otherwise\n");
        }
        text.push_str("}\n");
        let compiled = compile_str("random.syn", &text);
        prop_assert!(!compiled.has_errors(), "{text}\n{:?}", compiled.diagnostics);
        let program = &compiled.checked.program;
        let lowered = lower(program, 0).unwrap();
        let scene = random_fields(seed, 7, 9);
        let values: Vec<Option<f64>> = program
            .holes
            .holes
            .iter()
            .map(|h| Some(holes[["a", "b", "c"].iter().position(|n| *n == h.name).unwrap()] as f64 / 4.0))
            .collect();
        let map = evaluate(&lowered, &scene, &values).unwrap();
        let reference = Reference { program, scene: &scene, holes: &values };
        for pixel in 0..scene.h * scene.w {
            prop_assert_eq!(map.pixels[pixel], reference.label(pixel), "pixel {} of\n{}", pixel, text);
        }
    }
}
