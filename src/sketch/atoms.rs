//! Literals as the sketch update compares them: a rule's condition (AST) and a parse's
//! CNF both become [`Atom`]s, and an [`Algebra`] over the program's concepts says when two
//! atoms say the same thing or contradict each other.
//!
//! Numeric arguments (holes, numbers) are wildcards: `is_far_away_from(person, ?d_person)`
//! and `is_far_away_from(person, ?)` are the same atom. Two concepts are *complements* when
//! their bodies compare the same expression with complementary operators against the same
//! parameter (`distance_to(o) > alpha` and `distance_to(o) <= alpha`), so that
//! `not is_close_to(car, ?)` and `is_far_away_from(car, ?)` are one atom too. The canonical
//! form of an atom is positive whenever its concept has a complement.

use std::collections::HashMap;

use super::vocab::Signature;
use crate::check::program::{Program, TExpr, TExprKind};
use crate::nl::{LitArg, Literal};
use crate::syntax::ast::{CmpOp, Expr, ExprKind};

/// A possibly negated concept application; `None` arguments are numeric wildcards.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Atom {
    pub negated: bool,
    pub concept: String,
    pub args: Vec<Option<String>>,
}

impl Atom {
    pub fn from_literal(l: &Literal) -> Atom {
        Atom {
            negated: l.negated,
            concept: l.concept.clone(),
            args: l
                .args
                .iter()
                .map(|a| match a {
                    LitArg::Class(c) => Some(c.clone()),
                    LitArg::Hole => None,
                })
                .collect(),
        }
    }

    /// Reads a literal written in a rule: `f(a, ?)`, `not f(a, 2 m)`, `f()` or bare `f`.
    /// `None` for anything else (a comparison, an `if`): such conjuncts are kept as they are
    /// and take no part in matching.
    pub fn from_expr(e: &Expr) -> Option<Atom> {
        match &e.kind {
            ExprKind::Not(inner) => Atom::from_expr(inner).map(|a| a.negate()),
            ExprKind::Paren(inner) => Atom::from_expr(inner),
            ExprKind::Name(ident) => Some(Atom {
                negated: false,
                concept: ident.name.clone(),
                args: Vec::new(),
            }),
            ExprKind::Call { callee, args } => {
                let args = args
                    .iter()
                    .map(|a| match &a.kind {
                        ExprKind::Name(n) => Some(Some(n.name.clone())),
                        ExprKind::Hole(_) | ExprKind::Number(_) => Some(None),
                        _ => None,
                    })
                    .collect::<Option<Vec<_>>>()?;
                Some(Atom {
                    negated: false,
                    concept: callee.name.clone(),
                    args,
                })
            }
            _ => None,
        }
    }

    pub fn negate(&self) -> Atom {
        Atom {
            negated: !self.negated,
            ..self.clone()
        }
    }

    fn classes(&self) -> impl Iterator<Item = &str> {
        self.args.iter().filter_map(|a| a.as_deref())
    }
}

/// One conjunct of a rule's condition: a disjunction of atoms, or something else.
#[derive(Debug, Clone, PartialEq)]
pub enum Conjunct {
    Clause(Vec<Atom>),
    Opaque,
}

/// The conjuncts of a condition: nested `and`s (also inside parentheses) are flattened.
pub fn conjuncts(cond: &Expr) -> Vec<Conjunct> {
    let mut out = Vec::new();
    collect(cond, &mut out);
    out
}

fn collect(e: &Expr, out: &mut Vec<Conjunct>) {
    match &e.kind {
        ExprKind::And(parts) => parts.iter().for_each(|p| collect(p, out)),
        ExprKind::Paren(inner) if matches!(inner.kind, ExprKind::And(_)) => collect(inner, out),
        _ => out.push(clause(e).map_or(Conjunct::Opaque, Conjunct::Clause)),
    }
}

fn clause(e: &Expr) -> Option<Vec<Atom>> {
    match &e.kind {
        ExprKind::Or(parts) => parts.iter().map(Atom::from_expr).collect(),
        ExprKind::Paren(inner) if matches!(inner.kind, ExprKind::Or(_)) => clause(inner),
        _ => Atom::from_expr(e).map(|a| vec![a]),
    }
}

/// Sameness and contradiction of atoms over a program's concepts.
pub struct Algebra<'s> {
    sigs: &'s [Signature],
    /// Concept name → its complement's name.
    complements: HashMap<String, String>,
}

impl<'s> Algebra<'s> {
    pub fn new(program: &Program, sigs: &'s [Signature]) -> Self {
        Algebra {
            sigs,
            complements: complements(program),
        }
    }

    pub fn signature(&self, concept: &str) -> Option<&'s Signature> {
        self.sigs.iter().find(|s| s.name == concept)
    }

    /// The complement's name of a concept, when it has one.
    pub fn complement(&self, concept: &str) -> Option<&str> {
        self.complements.get(concept).map(String::as_str)
    }

    /// The atom with its negation folded into the complement concept, if any.
    pub fn canonical(&self, a: &Atom) -> Atom {
        match (a.negated, self.complement(&a.concept)) {
            (true, Some(other)) => Atom {
                negated: false,
                concept: other.to_string(),
                args: a.args.clone(),
            },
            _ => a.clone(),
        }
    }

    /// The canonical form of `not a`.
    pub fn negation(&self, a: &Atom) -> Atom {
        self.canonical(&a.negate())
    }

    pub fn same(&self, a: &Atom, b: &Atom) -> bool {
        self.canonical(a) == self.canonical(b)
    }

    /// Whether `a` is a positive location guard (`is_on(sidewalk)`).
    pub fn is_guard(&self, a: &Atom) -> bool {
        !a.negated && self.signature(&a.concept).is_some_and(Signature::is_guard)
    }

    /// Whether `a` and `b` cannot hold together: one is the other's negation, or they put
    /// the location on two different terrains.
    pub fn conflict(&self, a: &Atom, b: &Atom) -> bool {
        if self.same(a, &b.negate()) {
            return true;
        }
        self.is_guard(a) && self.is_guard(b) && a.concept == b.concept && a.args != b.args
    }

    /// The terrain a guard atom names.
    pub fn guard_class<'a>(&self, a: &'a Atom) -> Option<&'a str> {
        if self.is_guard(a) {
            a.classes().next()
        } else {
            None
        }
    }
}

/// Pairs of concepts whose bodies are complementary comparisons (see the module docs).
fn complements(program: &Program) -> HashMap<String, String> {
    let shapes: Vec<(usize, CmpOp, &TExpr, usize)> = program
        .concepts
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match &c.body.as_ref()?.kind {
            TExprKind::Compare(op, lhs, rhs) => match rhs.kind {
                TExprKind::Param(p) => Some((i, *op, lhs.as_ref(), p)),
                _ => None,
            },
            _ => None,
        })
        .collect();
    let mut out = HashMap::new();
    for (i, op_a, lhs_a, p_a) in &shapes {
        for (j, op_b, lhs_b, p_b) in &shapes {
            let (a, b) = (&program.concepts[*i], &program.concepts[*j]);
            if i != j
                && p_a == p_b
                && a.params == b.params
                && opposite(*op_a) == Some(*op_b)
                && same_shape(lhs_a, lhs_b)
            {
                out.insert(a.name.clone(), b.name.clone());
            }
        }
    }
    out
}

fn opposite(op: CmpOp) -> Option<CmpOp> {
    Some(match op {
        CmpOp::Lt => CmpOp::Ge,
        CmpOp::Ge => CmpOp::Lt,
        CmpOp::Gt => CmpOp::Le,
        CmpOp::Le => CmpOp::Gt,
        CmpOp::Eq => CmpOp::Ne,
        CmpOp::Ne => CmpOp::Eq,
        CmpOp::Assign => return None,
    })
}

/// Structural equality of two expressions, ignoring where they were written.
fn same_shape(a: &TExpr, b: &TExpr) -> bool {
    let all = |xs: &[TExpr], ys: &[TExpr]| {
        xs.len() == ys.len() && xs.iter().zip(ys).all(|(x, y)| same_shape(x, y))
    };
    match (&a.kind, &b.kind) {
        (TExprKind::Param(x), TExprKind::Param(y)) => x == y,
        (TExprKind::Number(x), TExprKind::Number(y)) => x == y,
        (TExprKind::Class(k, x), TExprKind::Class(l, y)) => k == l && x == y,
        (TExprKind::Builtin(f, xs), TExprKind::Builtin(g, ys))
        | (TExprKind::Concept(f, xs), TExprKind::Concept(g, ys)) => f == g && all(xs, ys),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;
    use crate::sketch::vocab::program_signatures;
    use crate::syntax::parse_expr;

    fn atom(text: &str) -> Atom {
        Atom::from_expr(&parse_expr(0, text).unwrap()).unwrap()
    }

    #[test]
    fn far_and_close_are_complements() {
        let c = compile_str(
            "t.syn",
            "domain {\n    objects car\n    terrains grass, road\n}\n",
        );
        let sigs = program_signatures(&c.checked.program);
        let alg = Algebra::new(&c.checked.program, &sigs);
        assert_eq!(alg.complement("is_close_to"), Some("is_far_away_from"));
        assert_eq!(alg.complement("is_far_away_from"), Some("is_close_to"));
        assert_eq!(alg.complement("is_on"), None);
        assert!(alg.same(
            &atom("not is_close_to(car, ?)"),
            &atom("is_far_away_from(car, ?d)")
        ));
        assert!(alg.conflict(
            &atom("is_close_to(car, ?)"),
            &atom("is_far_away_from(car, 2 m)")
        ));
        assert!(alg.conflict(&atom("is_on(grass)"), &atom("is_on(road)")));
        assert!(alg.conflict(&atom("is_on(grass)"), &atom("not is_on(grass)")));
        assert!(!alg.conflict(&atom("is_on(grass)"), &atom("not is_on(road)")));
        assert!(!alg.conflict(&atom("is_in_the_way()"), &atom("is_on(road)")));
    }

    #[test]
    fn conditions_flatten_into_clauses() {
        let e = parse_expr(
            0,
            "is_on(a) and (is_on(b) or not f(c, ?)) and (g() and h) and x > 1",
        );
        let cs = conjuncts(&e.unwrap());
        assert_eq!(cs.len(), 5);
        assert!(matches!(&cs[1], Conjunct::Clause(c) if c.len() == 2 && c[1].negated));
        assert_eq!(cs[4], Conjunct::Opaque);
    }
}
