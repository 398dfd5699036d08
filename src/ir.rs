//! The pixel-vectorised IR: a checked preference with every concept inlined, lowered to a
//! DAG of whole-image operations over feature fields.
//!
//! Nodes are hash-consed, so a sub-expression used twice (the same `distance_to(person)`
//! in two rules, or a concept called twice with the same arguments) is one node and is
//! computed once. Class arguments of builtins must be known at lowering time (they name
//! which feature field to load); holes stay symbolic and are bound when evaluating (or
//! left as unknowns by the partial evaluator).

use std::collections::HashMap;

use crate::check::program::{Program, TExpr, TExprKind};
use crate::check::types::Type;
use crate::diagnostics::{codes, Diagnostic};
use crate::holes::HoleId;
use crate::syntax::ast::{ArithOp, ClassKind, CmpOp};

pub type NodeId = usize;

/// A per-pixel feature the scene must provide: a builtin applied to its class argument.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FeatureRef {
    pub builtin: String,
    pub class: Option<String>,
}

impl std::fmt::Display for FeatureRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.class {
            Some(c) => write!(f, "{}({c})", self.builtin),
            None => f.write_str(&self.builtin),
        }
    }
}

/// A constant bit pattern of an `f64`, so constants can be hash-consed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Bits(u64);

impl Bits {
    pub fn new(v: f64) -> Self {
        Bits(v.to_bits())
    }
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Node {
    /// A numeric field (booleans are 0/1, terrain is the scene's class id).
    Feature(FeatureRef),
    Const(Bits),
    /// A class constant; its id is looked up in the scene at evaluation time.
    Class(ClassKind, String),
    Label(usize),
    Hole(HoleId),
    Compare(CmpOp, NodeId, NodeId),
    Arith(ArithOp, NodeId, NodeId),
    Neg(NodeId),
    Not(NodeId),
    And(Vec<NodeId>),
    Or(Vec<NodeId>),
    Select(NodeId, NodeId, NodeId),
}

/// One rule of the decision list: `result` where `condition` holds (always, when
/// `None`) and no earlier rule applied.
#[derive(Debug, Clone, PartialEq)]
pub struct LoweredRule {
    pub condition: Option<NodeId>,
    pub result: NodeId,
}

/// A preference, lowered.
#[derive(Debug, Clone, PartialEq)]
pub struct Lowered {
    pub name: String,
    pub labels: Vec<String>,
    pub nodes: Vec<Node>,
    pub rules: Vec<LoweredRule>,
}

impl Lowered {
    /// The feature fields the program reads, each once.
    pub fn features(&self) -> Vec<&FeatureRef> {
        let mut out: Vec<&FeatureRef> = self
            .nodes
            .iter()
            .filter_map(|n| match n {
                Node::Feature(f) => Some(f),
                _ => None,
            })
            .collect();
        out.sort();
        out.dedup();
        out
    }

    /// Holes the program uses.
    pub fn holes(&self) -> Vec<HoleId> {
        let mut out: Vec<HoleId> = self
            .nodes
            .iter()
            .filter_map(|n| match n {
                Node::Hole(h) => Some(*h),
                _ => None,
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// Lowers the preference at `index` of a checked program (which must have no errors).
pub fn lower(program: &Program, index: usize) -> Result<Lowered, Diagnostic> {
    let pref = program.preferences.get(index).ok_or_else(|| {
        Diagnostic::error(
            codes::AMBIGUOUS_PREFERENCE,
            "the program has no such preference",
        )
    })?;
    let mut b = Builder {
        program,
        nodes: Vec::new(),
        interned: HashMap::new(),
    };
    let mut rules = Vec::new();
    for rule in &pref.rules {
        let condition = match &rule.condition {
            Some(c) => Some(b.expr(c, &[])?),
            None => None,
        };
        let result = b.expr(&rule.result, &[])?;
        rules.push(LoweredRule { condition, result });
    }
    Ok(Lowered {
        name: pref.name.clone(),
        labels: pref.labels.clone(),
        nodes: b.nodes,
        rules,
    })
}

struct Builder<'p> {
    program: &'p Program,
    nodes: Vec<Node>,
    interned: HashMap<Node, NodeId>,
}

impl Builder<'_> {
    fn add(&mut self, node: Node) -> NodeId {
        if let Some(id) = self.interned.get(&node) {
            return *id;
        }
        let id = self.nodes.len();
        self.nodes.push(node.clone());
        self.interned.insert(node, id);
        id
    }

    /// Lowers `e`, where parameter `i` of the enclosing concept stands for `args[i]`.
    fn expr(&mut self, e: &TExpr, args: &[NodeId]) -> Result<NodeId, Diagnostic> {
        if e.ty == Type::Error {
            return Err(
                Diagnostic::error(codes::UNSUPPORTED_FEATURE, "the program has errors").at(
                    e.origin.file,
                    e.origin.span.clone(),
                    "here",
                ),
            );
        }
        Ok(match &e.kind {
            TExprKind::Number(v) => self.add(Node::Const(Bits::new(*v))),
            TExprKind::Bool(v) => self.add(Node::Const(Bits::new(if *v { 1.0 } else { 0.0 }))),
            TExprKind::Class(kind, name) => self.add(Node::Class(*kind, name.clone())),
            TExprKind::Label(i) => self.add(Node::Label(*i)),
            TExprKind::Param(i) => *args.get(*i).ok_or_else(|| {
                Diagnostic::error(
                    codes::UNSUPPORTED_FEATURE,
                    "parameter used outside its concept",
                )
                .at(e.origin.file, e.origin.span.clone(), "here")
            })?,
            TExprKind::Hole(h) => self.add(Node::Hole(*h)),
            TExprKind::Concept(id, call_args) => {
                let lowered: Vec<NodeId> = call_args
                    .iter()
                    .map(|a| self.expr(a, args))
                    .collect::<Result<_, _>>()?;
                let concept = &self.program.concepts[*id];
                let body = concept.body.as_ref().ok_or_else(|| {
                    Diagnostic::error(
                        codes::UNSUPPORTED_FEATURE,
                        format!("concept `{}` has errors", concept.name),
                    )
                    .at(e.origin.file, e.origin.span.clone(), "called here")
                })?;
                self.expr(body, &lowered)?
            }
            TExprKind::Builtin(id, call_args) => {
                let builtin = &self.program.builtins[*id];
                let class = match call_args.first() {
                    None => None,
                    Some(a) => {
                        let node = self.expr(a, args)?;
                        match &self.nodes[node] {
                            Node::Class(_, name) => Some(name.clone()),
                            _ => {
                                return Err(Diagnostic::error(
                                    codes::UNSUPPORTED_FEATURE,
                                    format!(
                                    "the class given to `{}` must be known before the program runs",
                                    builtin.name
                                ),
                                )
                                .at(a.origin.file, a.origin.span.clone(), "not a fixed class")
                                .with_hint("name the class directly, e.g. `distance_to(car)`"))
                            }
                        }
                    }
                };
                self.add(Node::Feature(FeatureRef {
                    builtin: builtin.name.clone(),
                    class,
                }))
            }
            TExprKind::Not(a) => {
                let a = self.expr(a, args)?;
                self.add(Node::Not(a))
            }
            TExprKind::Neg(a) => {
                let a = self.expr(a, args)?;
                self.add(Node::Neg(a))
            }
            TExprKind::And(items) | TExprKind::Or(items) => {
                let mut ids = Vec::new();
                for i in items {
                    let id = self.expr(i, args)?;
                    // Flatten nested chains that inlining produced.
                    match (&e.kind, &self.nodes[id]) {
                        (TExprKind::And(_), Node::And(inner))
                        | (TExprKind::Or(_), Node::Or(inner)) => ids.extend(inner.iter().copied()),
                        _ => ids.push(id),
                    }
                }
                if matches!(e.kind, TExprKind::And(_)) {
                    self.add(Node::And(ids))
                } else {
                    self.add(Node::Or(ids))
                }
            }
            TExprKind::Compare(op, a, b) => {
                let a = self.expr(a, args)?;
                let b = self.expr(b, args)?;
                self.add(Node::Compare(*op, a, b))
            }
            TExprKind::Arith(op, a, b) => {
                let a = self.expr(a, args)?;
                let b = self.expr(b, args)?;
                self.add(Node::Arith(*op, a, b))
            }
            TExprKind::If(c, t, f) => {
                let c = self.expr(c, args)?;
                let t = self.expr(t, args)?;
                let f = self.expr(f, args)?;
                self.add(Node::Select(c, t, f))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;

    #[test]
    fn concepts_inline_and_shared_subexpressions_merge() {
        let c = compile_str("t.syn", include_str!("../examples/contingency.syn"));
        assert!(!c.has_errors());
        let l = lower(&c.checked.program, 0).unwrap();
        assert_eq!(l.rules.len(), 3);
        let features: Vec<String> = l.features().iter().map(|f| f.to_string()).collect();
        assert!(features.contains(&"distance_to(person)".to_string()));
        assert!(features.contains(&"terrain".to_string()));
        // frontal_distance(entrance) is used by both rules but loaded once.
        assert_eq!(
            features
                .iter()
                .filter(|f| *f == "frontal_distance(entrance)")
                .count(),
            1
        );
        assert_eq!(l.holes().len(), 12);
    }
}
