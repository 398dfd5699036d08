//! What is under the cursor: the root module's syntax tree and the checked program,
//! queried at a byte offset of the open document.
//!
//! Names are found in the AST (only it knows where a callee's name is, as opposed to the
//! whole call) and resolved against the checked program in the checker's order:
//! parameters, then concepts and builtins, then classes, then labels. When the cursor is
//! on no name, the answer is the innermost typed expression containing it, found by
//! walking the checked rules and concept bodies of the document. A position at the end
//! of a name still counts as on it, which is where the cursor is after typing it.

use crate::check::program::{BuiltinId, ConceptId, Program, TExpr};
use crate::check::types::Type;
use crate::holes::HoleId;
use crate::load::Compiled;
use crate::source::FileId;
use crate::syntax::ast::{self, ClassKind, Expr, ExprKind, Ident, Item, Span};

/// A thing the cursor can be on.
#[derive(Debug, Clone, PartialEq)]
pub enum Target<'p> {
    Concept(ConceptId),
    Builtin(BuiltinId),
    Hole(HoleId),
    Class(String, ClassKind),
    /// A label of the preference with this index.
    Label {
        preference: usize,
        label: usize,
    },
    /// A parameter of the concept or builtin `of`, with its type as written.
    Param {
        name: String,
        ty: String,
        of: String,
    },
    Preference(usize),
    /// Any other expression: only its type is known.
    Expr(&'p TExpr),
}

/// A target and the span of the text that denotes it in the document.
#[derive(Debug, Clone, PartialEq)]
pub struct Found<'p> {
    pub target: Target<'p>,
    pub span: Span,
}

/// The names an expression can refer to besides globals.
struct Scope<'a> {
    /// The concept whose body this is, and its parameters.
    owner: &'a str,
    params: &'a [ast::Param],
    /// The index of the enclosing preference in the checked program, and its labels.
    preference: Option<(usize, &'a [String])>,
}

/// Whether `offset` is in `span` or right at its end.
pub fn touches(span: &Span, offset: usize) -> bool {
    span.start <= offset && offset <= span.end
}

/// What is at `offset` in the document checked as `compiled`.
pub fn at(compiled: &Compiled, offset: usize) -> Option<Found<'_>> {
    let program = &compiled.checked.program;
    let root = compiled.root();
    let parsed = compiled.root_parsed()?;
    let lookup = Lookup {
        program,
        root,
        offset,
    };
    for item in &parsed.module.items {
        if !touches(&item.span(), offset) {
            continue;
        }
        if let Some(found) = lookup.item(item) {
            return Some(found);
        }
    }
    innermost_expr(program, root, offset).map(|e| Found {
        target: Target::Expr(e),
        span: e.origin.span.clone(),
    })
}

struct Lookup<'p> {
    program: &'p Program,
    root: FileId,
    offset: usize,
}

impl<'p> Lookup<'p> {
    fn on(&self, ident: &Ident) -> bool {
        touches(&ident.span, self.offset)
    }

    fn found(&self, target: Target<'p>, span: &Span) -> Option<Found<'p>> {
        Some(Found {
            target,
            span: span.clone(),
        })
    }

    fn item(&self, item: &Item) -> Option<Found<'p>> {
        match item {
            Item::Domain(d) => d
                .sections
                .iter()
                .flat_map(|s| s.classes.iter().map(move |c| (s.kind, c)))
                .find(|(_, c)| self.on(c))
                .and_then(|(kind, c)| self.found(Target::Class(c.name.clone(), kind), &c.span)),
            Item::Concept(c) => {
                if self.on(&c.name) {
                    let (id, _) = self
                        .program
                        .concepts
                        .iter()
                        .enumerate()
                        .find(|(_, d)| d.origin.file == self.root && d.origin.span == c.span)?;
                    return self.found(Target::Concept(id), &c.name.span);
                }
                if let Some(found) = self.param(&c.params, &c.name.name) {
                    return Some(found);
                }
                let scope = Scope {
                    owner: &c.name.name,
                    params: &c.params,
                    preference: None,
                };
                self.expr(&c.body, &scope)
            }
            Item::Builtin(b) => {
                if self.on(&b.name) {
                    let (id, _) = self
                        .program
                        .builtins
                        .iter()
                        .enumerate()
                        .find(|(_, d)| d.origin.file == self.root && d.origin.span == b.span)?;
                    return self.found(Target::Builtin(id), &b.name.span);
                }
                self.param(&b.params, &b.name.name)
            }
            Item::Preference(p) => {
                let (index, def) = self
                    .program
                    .preferences
                    .iter()
                    .enumerate()
                    .find(|(_, d)| d.origin.file == self.root && d.origin.span == p.span)?;
                if self.on(&p.name) {
                    return self.found(Target::Preference(index), &p.name.span);
                }
                if let Some(l) = p.labels.iter().find(|l| self.on(l)) {
                    let label = def.labels.iter().position(|n| *n == l.name)?;
                    return self.found(
                        Target::Label {
                            preference: index,
                            label,
                        },
                        &l.span,
                    );
                }
                let scope = Scope {
                    owner: "",
                    params: &[],
                    preference: Some((index, &def.labels)),
                };
                p.rules
                    .iter()
                    .filter(|r| touches(&r.span, self.offset))
                    .flat_map(|r| std::iter::once(&r.result).chain(r.condition.as_ref()))
                    .find_map(|e| self.expr(e, &scope))
            }
            Item::Learned(l) => {
                let entry = l.entries.iter().find(|e| self.on(&e.hole))?;
                let hole = self.program.holes.by_name(&entry.hole.name)?;
                self.found(Target::Hole(hole.id), &entry.hole.span)
            }
            Item::Import(_) | Item::Error(_) => None,
        }
    }

    fn param(&self, params: &[ast::Param], of: &str) -> Option<Found<'p>> {
        let p = params.iter().find(|p| self.on(&p.name))?;
        let target = Target::Param {
            name: p.name.name.clone(),
            ty: type_text(&p.ty),
            of: of.to_string(),
        };
        self.found(target, &p.name.span)
    }

    /// The name or hole at the cursor inside `e`, if any.
    fn expr(&self, e: &Expr, scope: &Scope<'_>) -> Option<Found<'p>> {
        if !touches(&e.span, self.offset) {
            return None;
        }
        match &e.kind {
            ExprKind::Call { callee, args } => {
                if self.on(callee) {
                    return self.global(callee);
                }
                args.iter().find_map(|a| self.expr(a, scope))
            }
            ExprKind::Name(ident) => self.name(ident, scope),
            ExprKind::Hole(_) => {
                let id = self.program.holes.at_site(self.root, e.span.start)?;
                self.found(Target::Hole(id), &e.span)
            }
            ExprKind::Not(inner) | ExprKind::Neg(inner) | ExprKind::Paren(inner) => {
                self.expr(inner, scope)
            }
            ExprKind::And(es) | ExprKind::Or(es) => es.iter().find_map(|x| self.expr(x, scope)),
            ExprKind::Compare { lhs, rhs, .. } | ExprKind::Arith { lhs, rhs, .. } => {
                self.expr(lhs, scope).or_else(|| self.expr(rhs, scope))
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => self
                .expr(cond, scope)
                .or_else(|| self.expr(then, scope))
                .or_else(|| self.expr(otherwise, scope)),
            ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Error => None,
        }
    }

    fn name(&self, ident: &Ident, scope: &Scope<'_>) -> Option<Found<'p>> {
        if let Some(p) = scope.params.iter().find(|p| p.name.name == ident.name) {
            let target = Target::Param {
                name: ident.name.clone(),
                ty: type_text(&p.ty),
                of: scope.owner.to_string(),
            };
            return self.found(target, &ident.span);
        }
        if let Some(found) = self.global(ident) {
            return Some(found);
        }
        let (preference, labels) = scope.preference?;
        let label = labels.iter().position(|l| *l == ident.name)?;
        self.found(Target::Label { preference, label }, &ident.span)
    }

    fn global(&self, ident: &Ident) -> Option<Found<'p>> {
        if let Some((id, _)) = self.program.concept(&ident.name) {
            return self.found(Target::Concept(id), &ident.span);
        }
        if let Some((id, _)) = self.program.builtin(&ident.name) {
            return self.found(Target::Builtin(id), &ident.span);
        }
        let kind = self.program.domain.kind_of(&ident.name)?;
        self.found(Target::Class(ident.name.clone(), kind), &ident.span)
    }
}

/// The smallest well-typed expression of the document containing `offset`.
fn innermost_expr(program: &Program, root: FileId, offset: usize) -> Option<&TExpr> {
    let concept_bodies = program
        .concepts
        .iter()
        .filter(|c| c.origin.file == root)
        .filter_map(|c| c.body.as_ref());
    let rule_parts = program
        .preferences
        .iter()
        .filter(|p| p.origin.file == root)
        .flat_map(|p| p.rules.iter())
        .flat_map(|r| std::iter::once(&r.result).chain(r.condition.as_ref()));
    let mut best: Option<&TExpr> = None;
    for top in concept_bodies.chain(rule_parts) {
        top.walk(&mut |e| {
            let span = &e.origin.span;
            if e.origin.file != root || !touches(span, offset) || !is_known(e.ty) {
                return;
            }
            if best.is_none_or(|b| span.len() <= b.origin.span.len()) {
                best = Some(e);
            }
        });
    }
    best
}

/// Whether a type says something: not an error, not an unresolved number.
fn is_known(ty: Type) -> bool {
    !matches!(ty, Type::Error | Type::Flex)
}

/// A parameter's type as written: `object | terrain`.
fn type_text(ty: &ast::TypeExpr) -> String {
    let names: Vec<&str> = ty.alternatives.iter().map(|t| t.name.as_str()).collect();
    names.join(" | ")
}
