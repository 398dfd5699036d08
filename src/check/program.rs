//! The checked program: names resolved, every expression typed, holes numbered. This is
//! what the IR lowering, the evaluator, the learner and the explainer consume; none of
//! them look at the AST again.

use crate::check::types::{ParamType, Type};
use crate::holes::{HoleId, HoleTable};
use crate::source::FileId;
use crate::syntax::ast::{ArithOp, ClassKind, CmpOp, Span};

pub type ConceptId = usize;
pub type BuiltinId = usize;

/// Where a definition or expression came from, for diagnostics and explanations.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    pub file: FileId,
    pub span: Span,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct DomainInfo {
    pub objects: Vec<String>,
    pub terrains: Vec<String>,
}

impl DomainInfo {
    pub fn kind_of(&self, name: &str) -> Option<ClassKind> {
        if self.objects.iter().any(|o| o == name) {
            Some(ClassKind::Object)
        } else if self.terrains.iter().any(|t| t == name) {
            Some(ClassKind::Terrain)
        } else {
            None
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ConceptDef {
    pub name: String,
    pub params: Vec<(String, ParamType)>,
    pub ret: Type,
    /// `None` when the body had errors or the concept is recursive.
    pub body: Option<TExpr>,
    pub doc: Option<String>,
    pub origin: Origin,
}

#[derive(Debug, Clone, PartialEq)]
pub struct BuiltinDef {
    pub name: String,
    pub params: Vec<(String, ParamType)>,
    pub ret: Type,
    pub doc: Option<String>,
    pub origin: Origin,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RuleDef {
    pub result: TExpr,
    /// `None` for `otherwise`.
    pub condition: Option<TExpr>,
    pub origin: Origin,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PreferenceDef {
    pub name: String,
    pub labels: Vec<String>,
    pub rules: Vec<RuleDef>,
    pub doc: Option<String>,
    pub origin: Origin,
}

impl PreferenceDef {
    pub fn has_otherwise(&self) -> bool {
        self.rules.iter().any(|r| r.condition.is_none())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    pub domain: DomainInfo,
    pub concepts: Vec<ConceptDef>,
    pub builtins: Vec<BuiltinDef>,
    pub preferences: Vec<PreferenceDef>,
    pub holes: HoleTable,
    /// The file the program was checked from (imports are other files).
    pub root: FileId,
}

impl Program {
    pub fn concept(&self, name: &str) -> Option<(ConceptId, &ConceptDef)> {
        self.concepts
            .iter()
            .enumerate()
            .find(|(_, c)| c.name == name)
    }

    pub fn builtin(&self, name: &str) -> Option<(BuiltinId, &BuiltinDef)> {
        self.builtins
            .iter()
            .enumerate()
            .find(|(_, b)| b.name == name)
    }

    pub fn preference(&self, name: &str) -> Option<(usize, &PreferenceDef)> {
        self.preferences
            .iter()
            .enumerate()
            .find(|(_, p)| p.name == name)
    }
}

/// A typed expression.
#[derive(Debug, Clone, PartialEq)]
pub struct TExpr {
    pub kind: TExprKind,
    pub ty: Type,
    pub origin: Origin,
}

#[derive(Debug, Clone, PartialEq)]
pub enum TExprKind {
    /// In the canonical unit of its type (metres, degrees).
    Number(f64),
    Bool(bool),
    Class(ClassKind, String),
    /// Index into the preference's label set.
    Label(usize),
    /// Index into the enclosing concept's parameters.
    Param(usize),
    Hole(HoleId),
    Concept(ConceptId, Vec<TExpr>),
    Builtin(BuiltinId, Vec<TExpr>),
    Not(Box<TExpr>),
    Neg(Box<TExpr>),
    And(Vec<TExpr>),
    Or(Vec<TExpr>),
    Compare(CmpOp, Box<TExpr>, Box<TExpr>),
    Arith(ArithOp, Box<TExpr>, Box<TExpr>),
    If(Box<TExpr>, Box<TExpr>, Box<TExpr>),
}

impl TExpr {
    /// Visits this expression and its sub-expressions, parents first.
    pub fn walk<'a>(&'a self, f: &mut impl FnMut(&'a TExpr)) {
        f(self);
        match &self.kind {
            TExprKind::Number(_)
            | TExprKind::Bool(_)
            | TExprKind::Class(..)
            | TExprKind::Label(_)
            | TExprKind::Param(_)
            | TExprKind::Hole(_) => {}
            TExprKind::Concept(_, args) | TExprKind::Builtin(_, args) => {
                args.iter().for_each(|a| a.walk(f))
            }
            TExprKind::Not(e) | TExprKind::Neg(e) => e.walk(f),
            TExprKind::And(es) | TExprKind::Or(es) => es.iter().for_each(|e| e.walk(f)),
            TExprKind::Compare(_, a, b) | TExprKind::Arith(_, a, b) => {
                a.walk(f);
                b.walk(f);
            }
            TExprKind::If(c, t, e) => {
                c.walk(f);
                t.walk(f);
                e.walk(f);
            }
        }
    }
}
