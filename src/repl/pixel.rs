//! One pixel of a lowered preference: the value of every IR node at `(x, y)`.
//!
//! The evaluator computes whole images; the REPL asks about one pixel at a time, where
//! computing a node per image would waste the fields' work. Values are `f32`, as in the
//! evaluator, so a pixel's answer here is the label `:show` paints there.

use crate::diagnostics::{codes, Diagnostic};
use crate::eval::FeatureSource;
use crate::ir::{Lowered, Node};

/// The value of each node of `program` at pixel `(x, y)`; booleans are 0 or 1.
pub fn node_values(
    program: &Lowered,
    scene: &dyn FeatureSource,
    holes: &[Option<f64>],
    x: u32,
    y: u32,
) -> Result<Vec<f32>, Diagnostic> {
    let (height, width) = scene.shape();
    if x as usize >= width || y as usize >= height {
        return Err(Diagnostic::error(
            codes::SCENE_SIZE_MISMATCH,
            format!("pixel ({x}, {y}) is outside the scene, which is {width}×{height}"),
        )
        .with_hint(format!(
            "x goes from 0 to {}, y from 0 to {}",
            width.saturating_sub(1),
            height.saturating_sub(1)
        )));
    }
    let mut values: Vec<f32> = Vec::with_capacity(program.nodes.len());
    for node in &program.nodes {
        let v = |id: usize| values.get(id).copied().unwrap_or(f32::NAN);
        let truth = |b: bool| if b { 1.0 } else { 0.0 };
        let value = match node {
            Node::Feature(f) => {
                let field = scene.field(f)?;
                field
                    .get((y as usize, x as usize))
                    .copied()
                    .unwrap_or(f32::NAN)
            }
            Node::Const(bits) => bits.get() as f32,
            Node::Class(kind, name) => scene.class_value(*kind, name).unwrap_or(f32::NAN),
            Node::Label(k) => *k as f32,
            Node::Hole(h) => match holes.get(*h).copied().flatten() {
                Some(v) => v as f32,
                None => {
                    return Err(
                        Diagnostic::error(codes::UNFILLED_HOLES, "a hole has no value yet")
                            .with_hint("learn it first, or give it a value in a `learned` block"),
                    )
                }
            },
            Node::Compare(op, a, b) => {
                let (a, b) = (v(*a), v(*b));
                truth(op.holds(a, b))
            }
            Node::Arith(op, a, b) => {
                let (a, b) = (v(*a), v(*b));
                op.apply(a, b)
            }
            Node::Neg(a) => -v(*a),
            Node::Not(a) => truth(v(*a) == 0.0),
            Node::And(xs) => truth(xs.iter().all(|&i| v(i) != 0.0)),
            Node::Or(xs) => truth(xs.iter().any(|&i| v(i) != 0.0)),
            Node::Select(c, t, f) => {
                if v(*c) != 0.0 {
                    v(*t)
                } else {
                    v(*f)
                }
            }
        };
        values.push(value);
    }
    Ok(values)
}

/// Which rule labels the pixel, and with which label index; `None` when no rule does.
pub fn label_at(program: &Lowered, values: &[f32]) -> Option<(usize, usize)> {
    program.rules.iter().enumerate().find_map(|(i, rule)| {
        let applies = rule
            .condition
            .is_none_or(|c| values.get(c).is_some_and(|v| *v != 0.0));
        applies.then(|| {
            let label = values.get(rule.result).copied().unwrap_or(f32::NAN);
            (i, label as usize)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::evaluate;
    use crate::ir::lower;
    use crate::load::compile_str;
    use crate::scene::Scene;
    use crate::scene_dirs::SceneDirs;
    use std::path::Path;

    /// Every pixel of a sampled grid gets the label the whole-image evaluator gives it.
    #[test]
    fn agrees_with_the_evaluator() {
        let c = compile_str("d.syn", include_str!("../../examples/dropoff.syn"));
        assert!(!c.has_errors());
        let program = &c.checked.program;
        let lowered = lower(program, 0).unwrap();
        let holes = crate::eval::hole_values(&program.holes, &lowered, &[]).unwrap();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/campus");
        let scene: std::sync::Arc<Scene> = SceneDirs::new(program).load(&dir).unwrap();
        let map = evaluate(&lowered, scene.as_ref(), &holes).unwrap();
        let mut seen = std::collections::HashSet::new();
        for y in (0..map.height).step_by(37) {
            for x in (0..map.width).step_by(41) {
                let values =
                    node_values(&lowered, scene.as_ref(), &holes, x as u32, y as u32).unwrap();
                let (_, label) = label_at(&lowered, &values).unwrap();
                assert_eq!(label as u8, map.pixels[y * map.width + x], "at {x} {y}");
                seen.insert(label);
            }
        }
        assert_eq!(seen.len(), 2, "the sample should see both labels");
        assert!(node_values(&lowered, scene.as_ref(), &holes, 5000, 0).is_err());
    }
}
