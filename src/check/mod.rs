//! Name resolution and type checking: parsed modules → [`Program`] + diagnostics.
//!
//! All modules of a program (the prelude, imported libraries, the file itself) share one
//! namespace of classes, concepts and builtins. The checker keeps going after errors: an
//! expression with an error gets type [`Type::Error`], which silences follow-on reports.
//!
//! Units: `meters` and `degrees` never mix; a bare number or a hole takes the unit its
//! context needs (`distance_to(car) > 2` compares metres). A hole's type is fixed by its
//! first use that needs one; a later use that needs another is an error pointing at both.

pub mod program;
pub mod types;

use std::collections::HashMap;

use crate::diagnostics::{codes, Diagnostic};
use crate::holes::{number_holes, HoleTable};
use crate::source::FileId;
use crate::syntax::ast::{self, ArithOp, ClassKind, CmpOp, Expr, ExprKind, Item, Module};
use program::*;
use types::{ParamType, Type};

/// One parsed module to check, with the file it came from.
pub struct ModuleInput<'a> {
    pub file: FileId,
    pub module: &'a Module,
}

pub struct Checked {
    pub program: Program,
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }
}

/// What a name at top level refers to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Global {
    Class(ClassKind),
    Concept(ConceptId),
    Builtin(BuiltinId),
}

/// Checks a program made of `modules` (dependencies first, the root file last).
/// The depth of a concept refused for nesting too deep, and of those that call it.
const TOO_DEEP: usize = usize::MAX;

/// Concepts may call each other this deep (a chain `a` → `b` → `c` …): checking, lowering
/// and explaining inline a concept by recursion, one level per call.
pub const MAX_CONCEPT_DEPTH: usize = 256;

pub fn check(modules: &[ModuleInput<'_>]) -> Checked {
    let root = modules.last().map(|m| m.file).unwrap_or(0);
    let numbered: Vec<(FileId, &Module)> = modules.iter().map(|m| (m.file, m.module)).collect();
    let (holes, mut diagnostics) = number_holes(&numbered);
    let mut checker = Checker {
        diagnostics: Vec::new(),
        globals: HashMap::new(),
        global_origin: HashMap::new(),
        domain: DomainInfo::default(),
        concepts: Vec::new(),
        concept_asts: Vec::new(),
        builtins: Vec::new(),
        holes,
        hole_first_use: HashMap::new(),
    };
    checker.collect(modules);
    checker.check_concepts();
    let preferences = checker.check_preferences(modules);
    checker.finish_holes();
    diagnostics.append(&mut checker.diagnostics);
    diagnostics.sort_by_key(|d| {
        d.primary
            .as_ref()
            .map(|p| (p.file, p.span.start))
            .unwrap_or((usize::MAX, 0))
    });
    Checked {
        program: Program {
            domain: checker.domain,
            concepts: checker.concepts,
            builtins: checker.builtins,
            preferences,
            holes: checker.holes,
            root,
        },
        diagnostics,
    }
}

struct Checker<'a> {
    diagnostics: Vec<Diagnostic>,
    globals: HashMap<String, Global>,
    global_origin: HashMap<String, Origin>,
    domain: DomainInfo,
    concepts: Vec<ConceptDef>,
    concept_asts: Vec<&'a ast::Concept>,
    builtins: Vec<BuiltinDef>,
    holes: HoleTable,
    /// Where each hole's type was fixed, for the conflict diagnostic.
    hole_first_use: HashMap<usize, Origin>,
}

/// The names visible inside the expression being checked.
struct Scope<'s> {
    file: FileId,
    params: &'s [(String, ParamType)],
    /// The preference whose rule is being checked (for labels).
    preference: Option<(usize, &'s [String])>,
}

impl<'a> Checker<'a> {
    // ------------------------------------------------------------------ collection

    fn define(&mut self, name: &ast::Ident, file: FileId, what: Global) -> bool {
        if let Some(previous) = self.global_origin.get(&name.name) {
            // The same class declared again with the same kind (a library and a program
            // both listing `person`) is harmless.
            if let (Some(Global::Class(old)), Global::Class(new)) =
                (self.globals.get(&name.name), what)
            {
                if *old == new {
                    return false;
                }
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::DUPLICATE_CLASS,
                        format!(
                            "`{}` is declared both as an object and as a terrain",
                            name.name
                        ),
                    )
                    .at(file, name.span.clone(), "declared here")
                    .with_secondary(previous.file, previous.span.clone(), "and here")
                    .with_hint("a class is either an object or a terrain; rename one of them"),
                );
                return false;
            }
            self.diagnostics.push(
                Diagnostic::error(
                    codes::DUPLICATE_DEFINITION,
                    format!("`{}` is defined more than once", name.name),
                )
                .at(file, name.span.clone(), "defined again here")
                .with_secondary(previous.file, previous.span.clone(), "first defined here")
                .with_hint("rename one of the definitions, or remove the duplicate"),
            );
            return false;
        }
        self.globals.insert(name.name.clone(), what);
        self.global_origin.insert(
            name.name.clone(),
            Origin {
                file,
                span: name.span.clone(),
            },
        );
        true
    }

    fn collect(&mut self, modules: &[ModuleInput<'a>]) {
        for m in modules {
            for item in &m.module.items {
                if let Item::Domain(d) = item {
                    for section in &d.sections {
                        for class in &section.classes {
                            if self.define(class, m.file, Global::Class(section.kind)) {
                                match section.kind {
                                    ClassKind::Object => {
                                        self.domain.objects.push(class.name.clone())
                                    }
                                    ClassKind::Terrain => {
                                        self.domain.terrains.push(class.name.clone())
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        for m in modules {
            for item in &m.module.items {
                match item {
                    Item::Builtin(b) => {
                        let params = self.param_types(m.file, &b.params, true);
                        let ret = self.type_expr(m.file, &b.ret, false).unwrap_or(Type::Error);
                        let id = self.builtins.len();
                        if self.define(&b.name, m.file, Global::Builtin(id)) {
                            self.builtins.push(BuiltinDef {
                                name: b.name.name.clone(),
                                params,
                                ret,
                                doc: b.doc.clone(),
                                origin: Origin {
                                    file: m.file,
                                    span: b.span.clone(),
                                },
                            });
                        }
                    }
                    Item::Concept(c) => {
                        let params = self.param_types(m.file, &c.params, true);
                        let ret = c
                            .ret
                            .as_ref()
                            .and_then(|t| self.type_expr(m.file, t, false))
                            .unwrap_or(Type::Flex);
                        let id = self.concepts.len();
                        if self.define(&c.name, m.file, Global::Concept(id)) {
                            self.concepts.push(ConceptDef {
                                name: c.name.name.clone(),
                                params,
                                ret,
                                body: None,
                                doc: c.doc.clone(),
                                origin: Origin {
                                    file: m.file,
                                    span: c.span.clone(),
                                },
                            });
                            self.concept_asts.push(c);
                        }
                    }
                    _ => {}
                }
            }
        }
    }

    fn param_types(
        &mut self,
        file: FileId,
        params: &[ast::Param],
        allow_union: bool,
    ) -> Vec<(String, ParamType)> {
        let mut seen: HashMap<&str, &ast::Ident> = HashMap::new();
        let mut out = Vec::new();
        for p in params {
            if let Some(previous) = seen.insert(&p.name.name, &p.name) {
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::DUPLICATE_DEFINITION,
                        format!("parameter `{}` is declared twice", p.name.name),
                    )
                    .at(file, p.name.span.clone(), "declared again here")
                    .with_secondary(
                        file,
                        previous.span.clone(),
                        "first declared here",
                    ),
                );
            }
            let types: Vec<Type> =
                p.ty.alternatives
                    .iter()
                    .map(|alt| self.type_name(file, alt).unwrap_or(Type::Error))
                    .collect();
            if types.len() > 1 && !allow_union {
                self.diagnostics.push(
                    Diagnostic::error(codes::TYPE_MISMATCH, "a union type is not allowed here").at(
                        file,
                        p.ty.span.clone(),
                        "union type",
                    ),
                );
            }
            out.push((p.name.name.clone(), ParamType(types)));
        }
        out
    }

    fn type_expr(&mut self, file: FileId, t: &ast::TypeExpr, allow_union: bool) -> Option<Type> {
        if t.alternatives.len() > 1 && !allow_union {
            self.diagnostics.push(
                Diagnostic::error(codes::TYPE_MISMATCH, "a result type cannot be a union")
                    .at(file, t.span.clone(), "union type")
                    .with_hint("results have one type: write `bool`, `meters`, …"),
            );
            return None;
        }
        self.type_name(file, t.alternatives.first()?)
    }

    fn type_name(&mut self, file: FileId, name: &ast::Ident) -> Option<Type> {
        let t = Type::from_name(&name.name);
        if t.is_none() {
            let mut d = Diagnostic::error(
                codes::UNKNOWN_NAME,
                format!("`{}` is not a type", name.name),
            )
            .at(file, name.span.clone(), "unknown type")
            .with_note(format!("the types are {}", Type::NAMES.join(", ")));
            if let Some(best) = closest(&name.name, Type::NAMES.iter().copied()) {
                d = d.with_hint(format!("did you mean `{best}`?"));
            }
            self.diagnostics.push(d);
        }
        t
    }

    // ------------------------------------------------------------------ concepts

    /// Checks concept bodies callees first (concept chains deeper than [`MAX_CONCEPT_DEPTH`]
    /// are errors); a cycle of calls is an error at the call
    /// that closes it.
    fn check_concepts(&mut self) {
        let n = self.concepts.len();
        let mut state = vec![Visit::New; n];
        let mut depth = vec![0usize; n];
        for id in 0..n {
            self.visit_concept(id, &mut state, &mut Vec::new(), &mut depth);
        }
    }

    /// `depth[c]`: the longest chain of calls from concept `c` down (1 for a concept that
    /// calls none). Every later pass inlines concepts by recursion, one level per call, so
    /// a chain longer than [`MAX_CONCEPT_DEPTH`] is refused at the concept that makes it
    /// too long; it and its callers get [`TOO_DEEP`], and only the first is reported.
    fn visit_concept(
        &mut self,
        id: ConceptId,
        state: &mut [Visit],
        stack: &mut Vec<ConceptId>,
        depth: &mut [usize],
    ) {
        match state[id] {
            Visit::Done => return,
            Visit::Active => return,
            Visit::New => {}
        }
        if stack.len() >= MAX_CONCEPT_DEPTH {
            // Callees first would recurse deeper than any program may nest.
            state[id] = Visit::Done;
            self.too_deep(id);
            depth[id] = TOO_DEEP;
            return;
        }
        state[id] = Visit::Active;
        stack.push(id);
        let ast = self.concept_asts[id];
        let file = self.concepts[id].origin.file;
        let mut recursive = false;
        for (callee, span) in self.concept_calls(&ast.body) {
            match state[callee] {
                Visit::Active => {
                    recursive = true;
                    let cycle: Vec<String> = stack
                        .iter()
                        .skip_while(|c| **c != callee)
                        .chain(std::iter::once(&callee))
                        .map(|c| format!("`{}`", self.concepts[*c].name))
                        .collect();
                    let callee_origin = self.concepts[callee].origin.clone();
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::RECURSIVE_CONCEPT,
                            format!(
                                "concept `{}` calls itself: {}",
                                self.concepts[callee].name,
                                cycle.join(" → ")
                            ),
                        )
                        .at(file, span, "this call closes the cycle")
                        .with_secondary(callee_origin.file, callee_origin.span, "defined here")
                        .with_note("concepts are inlined into the program, so they cannot recurse")
                        .with_hint("express the condition without calling the concept from itself"),
                    );
                }
                Visit::New => self.visit_concept(callee, state, stack, depth),
                Visit::Done => {}
            }
        }
        stack.pop();
        state[id] = Visit::Done;
        if recursive {
            self.concepts[id].ret = Type::Error;
            return;
        }
        let deepest = self
            .concept_calls(&ast.body)
            .iter()
            .map(|(callee, _)| depth[*callee])
            .max()
            .unwrap_or(0);
        if deepest == TOO_DEEP {
            // A callee was refused already: so is this one, without saying it again.
            self.concepts[id].ret = Type::Error;
            depth[id] = TOO_DEEP;
            return;
        }
        if deepest + 1 > MAX_CONCEPT_DEPTH {
            self.too_deep(id);
            depth[id] = TOO_DEEP;
            return;
        }
        depth[id] = deepest + 1;
        let params = self.concepts[id].params.clone();
        let scope = Scope {
            file,
            params: &params,
            preference: None,
        };
        let declared = self.concepts[id].ret;
        let expected = (declared != Type::Flex).then_some(declared);
        let mut body = self.expr(&ast.body, expected, &scope);
        if body.ty == Type::Flex {
            self.coerce(&mut body, Type::Num);
        }
        if let Some(want) = expected {
            self.expect_type(&body, want, "the concept's declared result type");
        }
        self.concepts[id].ret = if declared == Type::Flex {
            body.ty
        } else {
            declared
        };
        self.concepts[id].body = Some(body);
    }

    fn too_deep(&mut self, id: ConceptId) {
        self.concepts[id].ret = Type::Error;
        // One chain too deep is one mistake, however many concepts it runs through.
        if self
            .diagnostics
            .iter()
            .any(|d| d.code == codes::CONCEPTS_TOO_DEEP)
        {
            return;
        }
        let origin = self.concepts[id].origin.clone();
        self.diagnostics.push(
            Diagnostic::error(
                codes::CONCEPTS_TOO_DEEP,
                format!(
                    "concept `{}` calls concepts more than {MAX_CONCEPT_DEPTH} levels deep",
                    self.concepts[id].name
                ),
            )
            .at(origin.file, origin.span, "one level too deep")
            .with_note("concepts are inlined into the program, one level per call")
            .with_hint("flatten the chain: call the concepts you need from fewer levels"),
        );
    }

    /// Calls of concepts in an expression, with the call's span.
    fn concept_calls(&self, body: &Expr) -> Vec<(ConceptId, ast::Span)> {
        let mut out = Vec::new();
        body.walk(&mut |e| {
            let name = match &e.kind {
                ExprKind::Call { callee, .. } => callee,
                ExprKind::Name(n) => n,
                _ => return,
            };
            if let Some(Global::Concept(id)) = self.globals.get(&name.name) {
                out.push((*id, e.span.clone()));
            }
        });
        out
    }

    // ------------------------------------------------------------------ preferences

    fn check_preferences(&mut self, modules: &[ModuleInput<'_>]) -> Vec<PreferenceDef> {
        let mut out: Vec<PreferenceDef> = Vec::new();
        let mut seen: HashMap<String, Origin> = HashMap::new();
        for m in modules {
            for item in &m.module.items {
                let Item::Preference(p) = item else { continue };
                let origin = Origin {
                    file: m.file,
                    span: p.span.clone(),
                };
                if let Some(previous) = seen.get(&p.name.name) {
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::DUPLICATE_DEFINITION,
                            format!("preference `{}` is defined more than once", p.name.name),
                        )
                        .at(m.file, p.name.span.clone(), "defined again here")
                        .with_secondary(
                            previous.file,
                            previous.span.clone(),
                            "first defined here",
                        ),
                    );
                    continue;
                }
                seen.insert(p.name.name.clone(), origin.clone());
                let index = out.len();
                let labels = self.labels(m.file, p);
                let mut rules = Vec::new();
                let mut otherwise_at: Option<ast::Span> = None;
                for rule in &p.rules {
                    if matches!(rule.result.kind, ExprKind::Error) {
                        continue;
                    }
                    if let Some(at) = &otherwise_at {
                        self.diagnostics.push(
                            Diagnostic::warning(
                                codes::UNREACHABLE_RULE,
                                "this rule can never apply: an `otherwise` rule comes before it",
                            )
                            .at(m.file, rule.span.clone(), "never reached")
                            .with_secondary(m.file, at.clone(), "every pixel stops here")
                            .with_hint("move the `otherwise` rule to the end"),
                        );
                    }
                    let scope = Scope {
                        file: m.file,
                        params: &[],
                        preference: Some((index, &labels)),
                    };
                    let result = self.expr(&rule.result, Some(Type::Label(index)), &scope);
                    self.expect_type(&result, Type::Label(index), "a rule's result");
                    let condition = rule.condition.as_ref().map(|c| {
                        let mut t = self.expr(c, Some(Type::Bool), &scope);
                        if t.ty == Type::Flex {
                            self.coerce(&mut t, Type::Num);
                        }
                        if t.ty != Type::Bool && t.ty != Type::Error {
                            self.diagnostics.push(
                                Diagnostic::error(
                                    codes::CONDITION_NOT_BOOL,
                                    format!(
                                        "a rule's condition must be true or false, but this is `{}`",
                                        t.ty
                                    ),
                                )
                                .at(m.file, c.span.clone(), format!("this is `{}`", t.ty))
                                .with_hint("compare it with something, e.g. `distance_to(car) > ?d`"),
                            );
                        }
                        t
                    });
                    if condition.is_none() && otherwise_at.is_none() {
                        otherwise_at = Some(rule.span.clone());
                    }
                    rules.push(RuleDef {
                        result,
                        condition,
                        origin: Origin {
                            file: m.file,
                            span: rule.span.clone(),
                        },
                    });
                }
                if otherwise_at.is_none() {
                    self.diagnostics.push(
                        Diagnostic::warning(
                            codes::NO_OTHERWISE,
                            format!(
                                "preference `{}` has no `otherwise` rule, so some pixels get no label",
                                p.name.name
                            ),
                        )
                        .at(m.file, p.name.span.clone(), "no rule for the remaining pixels")
                        .with_hint(format!(
                            "end the rules with `{} otherwise`",
                            labels.last().map(String::as_str).unwrap_or("LABEL")
                        )),
                    );
                }
                out.push(PreferenceDef {
                    name: p.name.name.clone(),
                    labels,
                    rules,
                    doc: p.doc.clone(),
                    origin,
                });
            }
        }
        out
    }

    fn labels(&mut self, file: FileId, p: &ast::Preference) -> Vec<String> {
        let mut labels: Vec<String> = Vec::new();
        for l in &p.labels {
            if labels.contains(&l.name) {
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::DUPLICATE_DEFINITION,
                        format!("label `{}` is listed twice", l.name),
                    )
                    .at(file, l.span.clone(), "listed again here"),
                );
            } else {
                labels.push(l.name.clone());
            }
        }
        labels
    }

    /// Gives holes their final type: a hole no use fixed is a plain number.
    fn finish_holes(&mut self) {
        for hole in &mut self.holes.holes {
            if hole.ty == Type::Flex {
                hole.ty = Type::Num;
            }
        }
        let learned: Vec<(usize, Type, crate::holes::LearnedValue)> = self
            .holes
            .holes
            .iter()
            .filter_map(|h| h.learned.clone().map(|l| (h.id, h.ty, l)))
            .collect();
        for (id, ty, l) in learned {
            if let Some((unit, span)) = &l.written.unit {
                let unit_ty = unit_type(*unit);
                if ty.is_numeric() && ty != unit_ty {
                    let name = self.holes.holes[id].display();
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::UNIT_MISMATCH,
                            format!("`{name}` is `{ty}`, but its learned value is in `{unit_ty}`"),
                        )
                        .at(
                            l.file,
                            span.clone(),
                            format!("`{}` is a unit of `{unit_ty}`", unit.suffix()),
                        )
                        .with_hint("write the value in the hole's unit"),
                    );
                }
            }
        }
    }

    // ------------------------------------------------------------------ expressions

    fn origin(&self, scope: &Scope<'_>, e: &Expr) -> Origin {
        Origin {
            file: scope.file,
            span: e.span.clone(),
        }
    }

    fn error_expr(&self, scope: &Scope<'_>, e: &Expr) -> TExpr {
        TExpr {
            kind: TExprKind::Bool(false),
            ty: Type::Error,
            origin: self.origin(scope, e),
        }
    }

    fn expect_type(&mut self, e: &TExpr, want: Type, context: &str) {
        if e.ty == Type::Error || want == Type::Error || e.ty == want {
            return;
        }
        if e.ty.is_numeric() && want.is_numeric() {
            self.unit_mismatch(e, want, context);
            return;
        }
        self.diagnostics.push(
            Diagnostic::error(
                codes::TYPE_MISMATCH,
                format!(
                    "{context} must be `{}`, but this is `{}`",
                    show(want),
                    show(e.ty)
                ),
            )
            .at(
                e.origin.file,
                e.origin.span.clone(),
                format!("this is `{}`", show(e.ty)),
            ),
        );
    }

    fn unit_mismatch(&mut self, e: &TExpr, want: Type, context: &str) {
        self.diagnostics.push(
            Diagnostic::error(
                codes::UNIT_MISMATCH,
                format!("{context} is in `{want}`, but this is in `{}`", e.ty),
            )
            .at(
                e.origin.file,
                e.origin.span.clone(),
                format!("this is `{}`", e.ty),
            )
            .with_hint("metres and degrees cannot be mixed; check the unit or the feature"),
        );
    }

    /// Fixes the type of a `Flex` expression (bare numbers and untyped holes).
    fn coerce(&mut self, e: &mut TExpr, target: Type) {
        if e.ty != Type::Flex {
            return;
        }
        match &mut e.kind {
            TExprKind::Hole(id) => {
                let id = *id;
                self.assign_hole(id, target, &e.origin);
            }
            TExprKind::Neg(inner) => self.coerce(inner, target),
            TExprKind::Arith(op, a, b) => {
                match op {
                    ArithOp::Add | ArithOp::Sub => {
                        self.coerce(a, target);
                        self.coerce(b, target);
                    }
                    // In a product the unit rides on one side; numbers stay plain.
                    ArithOp::Mul | ArithOp::Div => {
                        self.coerce(a, target);
                        self.coerce(b, Type::Num);
                    }
                }
            }
            TExprKind::If(_, t, f) => {
                self.coerce(t, target);
                self.coerce(f, target);
            }
            _ => {}
        }
        e.ty = target;
    }

    fn assign_hole(&mut self, id: usize, ty: Type, at: &Origin) {
        let Some(hole) = self.holes.holes.get_mut(id) else {
            return;
        };
        if ty == Type::Error {
            return;
        }
        if hole.ty == Type::Flex {
            hole.ty = ty;
            self.hole_first_use.insert(id, at.clone());
            return;
        }
        if hole.ty != ty {
            let name = hole.display();
            let first_ty = hole.ty;
            let mut d = Diagnostic::error(
                codes::HOLE_TYPE_CONFLICT,
                format!("`{name}` is used as `{first_ty}` and as `{ty}`"),
            )
            .at(at.file, at.span.clone(), format!("used as `{ty}` here"));
            if let Some(first) = self.hole_first_use.get(&id) {
                d = d.with_secondary(
                    first.file,
                    first.span.clone(),
                    format!("used as `{first_ty}` here"),
                );
            }
            self.diagnostics.push(d.with_hint(
                "a hole is one unknown number with one unit; use two holes if these are different quantities",
            ));
        }
    }

    fn expr(&mut self, e: &Expr, expected: Option<Type>, scope: &Scope<'_>) -> TExpr {
        let origin = self.origin(scope, e);
        let make = |kind, ty| TExpr {
            kind,
            ty,
            origin: origin.clone(),
        };
        match &e.kind {
            ExprKind::Error => self.error_expr(scope, e),
            ExprKind::Paren(inner) => self.expr(inner, expected, scope),
            ExprKind::Bool(b) => make(TExprKind::Bool(*b), Type::Bool),
            ExprKind::Number(n) => {
                let ty = match &n.unit {
                    Some((u, _)) => unit_type(*u),
                    None => match expected {
                        Some(t) if t.is_numeric() => t,
                        _ => Type::Flex,
                    },
                };
                make(TExprKind::Number(n.canonical()), ty)
            }
            ExprKind::Hole(_) => {
                let Some(id) = self.holes.at_site(scope.file, e.span.start) else {
                    return self.error_expr(scope, e);
                };
                let known = self.holes.holes[id].ty;
                let mut t = make(TExprKind::Hole(id), Type::Flex);
                match expected {
                    Some(want) if want.is_numeric() && want != Type::Flex => {
                        self.assign_hole(id, want, &origin);
                        t.ty = want;
                    }
                    Some(want) if want != Type::Flex && want != Type::Error => {
                        self.diagnostics.push(
                            Diagnostic::error(
                                codes::HOLE_NOT_NUMERIC,
                                format!("a hole stands for a number, but `{}` is needed here", show(want)),
                            )
                            .at(scope.file, e.span.clone(), "hole in a non-numeric place")
                            .with_hint("holes are learned thresholds; name the class or value here instead"),
                        );
                        t.ty = Type::Error;
                    }
                    _ => {
                        if known != Type::Flex {
                            t.ty = known;
                        }
                    }
                }
                t
            }
            ExprKind::Name(ident) => self.name(ident, e, expected, scope),
            ExprKind::Call { callee, args } => self.call(callee, args, e, scope),
            ExprKind::Not(inner) => {
                let t = self.expr(inner, Some(Type::Bool), scope);
                self.expect_type(&t, Type::Bool, "the operand of `not`");
                make(TExprKind::Not(Box::new(t)), Type::Bool)
            }
            ExprKind::Neg(inner) => {
                let t = self.expr(inner, expected, scope);
                if !t.ty.is_numeric() && t.ty != Type::Error {
                    self.expect_type(&t, Type::Num, "the operand of `-`");
                }
                let ty = t.ty;
                make(TExprKind::Neg(Box::new(t)), ty)
            }
            ExprKind::And(items) | ExprKind::Or(items) => {
                let word = if matches!(e.kind, ExprKind::And(_)) {
                    "and"
                } else {
                    "or"
                };
                let ts: Vec<TExpr> = items
                    .iter()
                    .map(|i| {
                        let t = self.expr(i, Some(Type::Bool), scope);
                        self.expect_type(&t, Type::Bool, &format!("each side of `{word}`"));
                        t
                    })
                    .collect();
                let kind = if word == "and" {
                    TExprKind::And(ts)
                } else {
                    TExprKind::Or(ts)
                };
                make(kind, Type::Bool)
            }
            ExprKind::Compare { op, lhs, rhs } => self.compare(*op, lhs, rhs, e, scope),
            ExprKind::Arith { op, lhs, rhs } => self.arith(*op, lhs, rhs, e, expected, scope),
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                let c = self.expr(cond, Some(Type::Bool), scope);
                self.expect_type(&c, Type::Bool, "the condition of `if`");
                let mut t = self.expr(then, expected, scope);
                let mut f = self.expr(otherwise, expected, scope);
                let ty = self.unify(&mut t, &mut f, "the two branches of `if`");
                make(TExprKind::If(Box::new(c), Box::new(t), Box::new(f)), ty)
            }
        }
    }

    /// Makes two expressions agree on a type (for `==`, `+`, branches), fixing bare
    /// numbers and holes from the other side.
    fn unify(&mut self, a: &mut TExpr, b: &mut TExpr, context: &str) -> Type {
        match (a.ty, b.ty) {
            (Type::Error, _) | (_, Type::Error) => Type::Error,
            (x, y) if x == y => x,
            (Type::Flex, y) if y.is_numeric() => {
                self.coerce(a, y);
                y
            }
            (x, Type::Flex) if x.is_numeric() => {
                self.coerce(b, x);
                x
            }
            (x, y) if x.is_numeric() && y.is_numeric() => {
                // A hole on one side: the real problem is the hole's two uses.
                if let TExprKind::Hole(id) = b.kind {
                    self.assign_hole(id, x, &b.origin.clone());
                    return Type::Error;
                }
                if let TExprKind::Hole(id) = a.kind {
                    self.assign_hole(id, y, &a.origin.clone());
                    return Type::Error;
                }
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::UNIT_MISMATCH,
                        format!("{context} have different units: `{x}` and `{y}`"),
                    )
                    .at(
                        b.origin.file,
                        b.origin.span.clone(),
                        format!("this is `{y}`"),
                    )
                    .with_secondary(
                        a.origin.file,
                        a.origin.span.clone(),
                        format!("this is `{x}`"),
                    )
                    .with_hint("metres and degrees cannot be compared or added"),
                );
                Type::Error
            }
            (x, y) => {
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::TYPE_MISMATCH,
                        format!(
                            "{context} have different types: `{}` and `{}`",
                            show(x),
                            show(y)
                        ),
                    )
                    .at(
                        b.origin.file,
                        b.origin.span.clone(),
                        format!("this is `{}`", show(y)),
                    )
                    .with_secondary(
                        a.origin.file,
                        a.origin.span.clone(),
                        format!("this is `{}`", show(x)),
                    ),
                );
                Type::Error
            }
        }
    }

    fn compare(&mut self, op: CmpOp, lhs: &Expr, rhs: &Expr, e: &Expr, scope: &Scope<'_>) -> TExpr {
        let origin = self.origin(scope, e);
        if op == CmpOp::Assign {
            // The `=` lies between the operands; pointing there beats the whole comparison.
            let text_span = lhs.span.end..rhs.span.start;
            self.diagnostics.push(
                Diagnostic::error(
                    codes::ASSIGN_INSTEAD_OF_EQ,
                    "`=` is not a comparison: conditions compare with `==`",
                )
                .at(scope.file, text_span, "write `==` here")
                .with_hint("`=` only introduces a concept's body or a learned value"),
            );
        }
        let mut a = self.expr(lhs, None, scope);
        let mut b = self.expr(rhs, None, scope);
        if a.ty == Type::Flex && b.ty == Type::Flex {
            self.coerce(&mut a, Type::Num);
            self.coerce(&mut b, Type::Num);
        }
        let ty = self.unify(&mut a, &mut b, "the two sides of a comparison");
        let ordered = matches!(op, CmpOp::Lt | CmpOp::Le | CmpOp::Gt | CmpOp::Ge);
        if ordered && ty != Type::Error && !ty.is_numeric() {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::NOT_COMPARABLE,
                    format!(
                        "`{}` values have no order, so `{}` cannot compare them",
                        show(ty),
                        op.text()
                    ),
                )
                .at(
                    scope.file,
                    e.span.clone(),
                    "ordered comparison of unordered values",
                )
                .with_hint("use `==` or `!=`"),
            );
        }
        let op = if op == CmpOp::Assign { CmpOp::Eq } else { op };
        TExpr {
            kind: TExprKind::Compare(op, Box::new(a), Box::new(b)),
            ty: Type::Bool,
            origin,
        }
    }

    fn arith(
        &mut self,
        op: ArithOp,
        lhs: &Expr,
        rhs: &Expr,
        e: &Expr,
        expected: Option<Type>,
        scope: &Scope<'_>,
    ) -> TExpr {
        let origin = self.origin(scope, e);
        let (mut a, mut b) = match op {
            ArithOp::Add | ArithOp::Sub => (
                self.expr(lhs, expected, scope),
                self.expr(rhs, expected, scope),
            ),
            ArithOp::Mul | ArithOp::Div => {
                (self.expr(lhs, None, scope), self.expr(rhs, None, scope))
            }
        };
        for t in [&a, &b] {
            if !t.ty.is_numeric() && t.ty != Type::Error {
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::TYPE_MISMATCH,
                        format!(
                            "`{}` needs numbers, but this is `{}`",
                            op.text(),
                            show(t.ty)
                        ),
                    )
                    .at(t.origin.file, t.origin.span.clone(), "not a number"),
                );
            }
        }
        if !a.ty.is_numeric() || !b.ty.is_numeric() {
            return TExpr {
                kind: TExprKind::Arith(op, Box::new(a), Box::new(b)),
                ty: Type::Error,
                origin,
            };
        }
        let ty = match op {
            ArithOp::Add | ArithOp::Sub => {
                self.unify(&mut a, &mut b, &format!("the two sides of `{}`", op.text()))
            }
            ArithOp::Mul | ArithOp::Div => {
                // A unit times a plain number keeps the unit; metres / metres is a ratio.
                match (a.ty, b.ty) {
                    (x, Type::Flex) => {
                        self.coerce(&mut b, Type::Num);
                        x
                    }
                    (Type::Flex, y) if op == ArithOp::Mul => {
                        self.coerce(&mut a, Type::Num);
                        y
                    }
                    (Type::Flex, Type::Num) => Type::Flex,
                    (x, Type::Num) => x,
                    (Type::Num, y) if op == ArithOp::Mul => y,
                    (x, y) if x == y && op == ArithOp::Div => Type::Num,
                    (x, y) => {
                        self.diagnostics.push(
                            Diagnostic::error(
                                codes::UNIT_MISMATCH,
                                format!("`{x} {} {y}` has no unit synapse knows", op.text()),
                            )
                            .at(scope.file, e.span.clone(), "unsupported unit")
                            .with_hint("multiply or divide a quantity by a plain number"),
                        );
                        Type::Error
                    }
                }
            }
        };
        if op == ArithOp::Div && constant_value(&b) == Some(0.0) {
            // The evaluator divides in IEEE arithmetic: x / 0 is ±inf, 0 / 0 is NaN, and
            // every comparison with NaN is false. That is never what was meant.
            self.diagnostics.push(
                Diagnostic::warning(
                    codes::DIVISION_BY_ZERO,
                    "this divides by zero: the result is infinite, or NaN (not a number) \
                     where the left side is 0, and every comparison with NaN is false",
                )
                .at(b.origin.file, b.origin.span.clone(), "always 0")
                .with_secondary(
                    origin.file,
                    origin.span.clone(),
                    "in this division",
                ),
            );
        }
        TExpr {
            kind: TExprKind::Arith(op, Box::new(a), Box::new(b)),
            ty,
            origin,
        }
    }

    fn name(
        &mut self,
        ident: &ast::Ident,
        e: &Expr,
        expected: Option<Type>,
        scope: &Scope<'_>,
    ) -> TExpr {
        let origin = self.origin(scope, e);
        if let Some(i) = scope.params.iter().position(|(n, _)| n == &ident.name) {
            let ty = scope.params[i].1.single().unwrap_or(Type::Error);
            // A union-typed parameter is only usable as an argument to a builtin that
            // accepts the same union; pass the first alternative's type along.
            let ty = if ty == Type::Error {
                scope.params[i].1 .0.first().copied().unwrap_or(Type::Error)
            } else {
                ty
            };
            return TExpr {
                kind: TExprKind::Param(i),
                ty,
                origin,
            };
        }
        if let Some((pref, labels)) = scope.preference {
            if expected == Some(Type::Label(pref)) {
                if let Some(i) = labels.iter().position(|l| l == &ident.name) {
                    return TExpr {
                        kind: TExprKind::Label(i),
                        ty: Type::Label(pref),
                        origin,
                    };
                }
                if !self.globals.contains_key(&ident.name) {
                    let mut d = Diagnostic::error(
                        codes::LABEL_NOT_IN_SET,
                        format!("`{}` is not one of this preference's labels", ident.name),
                    )
                    .at(scope.file, ident.span.clone(), "unknown label")
                    .with_note(format!("the labels are {}", quoted(labels)));
                    if let Some(best) = closest(&ident.name, labels.iter().map(String::as_str)) {
                        d = d.with_hint(format!("did you mean `{best}`?"));
                    } else {
                        d = d.with_hint(
                            "add it to the label set after `->`, or use one of the labels",
                        );
                    }
                    self.diagnostics.push(d);
                    return self.error_expr(scope, e);
                }
            }
        }
        match self.globals.get(&ident.name).copied() {
            Some(Global::Class(kind)) => TExpr {
                kind: TExprKind::Class(kind, ident.name.clone()),
                ty: class_type(kind),
                origin,
            },
            Some(Global::Concept(_)) | Some(Global::Builtin(_)) => self.call(ident, &[], e, scope),
            None => {
                self.unknown_name(ident, expected, scope);
                self.error_expr(scope, e)
            }
        }
    }

    fn unknown_name(&mut self, ident: &ast::Ident, expected: Option<Type>, scope: &Scope<'_>) {
        let class_kind = match expected {
            Some(Type::Object) => Some(ClassKind::Object),
            Some(Type::Terrain) => Some(ClassKind::Terrain),
            _ => None,
        };
        if let Some(kind) = class_kind {
            let classes = match kind {
                ClassKind::Object => &self.domain.objects,
                ClassKind::Terrain => &self.domain.terrains,
            };
            let what = if kind == ClassKind::Object {
                "an object"
            } else {
                "a terrain"
            };
            let mut d = Diagnostic::error(
                codes::UNKNOWN_CLASS,
                format!("`{}` is not {what} class of the domain", ident.name),
            )
            .at(
                scope.file,
                ident.span.clone(),
                format!(
                    "unknown {}",
                    if kind == ClassKind::Object {
                        "object"
                    } else {
                        "terrain"
                    }
                ),
            );
            d = if classes.is_empty() {
                d.with_note("the program declares no such classes: add a `domain { … }` block")
            } else {
                d.with_note(format!(
                    "the domain's {}s are {}",
                    if kind == ClassKind::Object {
                        "object"
                    } else {
                        "terrain"
                    },
                    quoted(classes)
                ))
            };
            if let Some(best) = closest(&ident.name, classes.iter().map(String::as_str)) {
                d = d.with_hint(format!("did you mean `{best}`?"));
            } else {
                d = d.with_hint("add it to the `domain` block if perception can see it");
            }
            self.diagnostics.push(d);
            return;
        }
        let mut candidates: Vec<&str> = self.globals.keys().map(String::as_str).collect();
        candidates.extend(scope.params.iter().map(|(n, _)| n.as_str()));
        if let Some((_, labels)) = scope.preference {
            candidates.extend(labels.iter().map(String::as_str));
        }
        let mut d = Diagnostic::error(
            codes::UNKNOWN_NAME,
            format!("`{}` is not defined", ident.name),
        )
        .at(scope.file, ident.span.clone(), "unknown name");
        if let Some(best) = closest(&ident.name, candidates.into_iter()) {
            d = d.with_hint(format!("did you mean `{best}`?"));
        } else {
            d = d.with_hint("define it as a concept, declare it in the domain, or import the library that has it");
        }
        self.diagnostics.push(d);
    }

    fn call(&mut self, callee: &ast::Ident, args: &[Expr], e: &Expr, scope: &Scope<'_>) -> TExpr {
        let origin = self.origin(scope, e);
        let (params, ret, target, def_origin) = match self.globals.get(&callee.name).copied() {
            Some(Global::Concept(id)) => {
                let c = &self.concepts[id];
                (
                    c.params.clone(),
                    c.ret,
                    Global::Concept(id),
                    c.origin.clone(),
                )
            }
            Some(Global::Builtin(id)) => {
                let b = &self.builtins[id];
                (
                    b.params.clone(),
                    b.ret,
                    Global::Builtin(id),
                    b.origin.clone(),
                )
            }
            other => {
                if scope.params.iter().any(|(n, _)| n == &callee.name)
                    || matches!(other, Some(Global::Class(_)))
                {
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::NOT_CALLABLE,
                            format!(
                                "`{}` is a value, not a concept, so it cannot be called",
                                callee.name
                            ),
                        )
                        .at(scope.file, callee.span.clone(), "called here")
                        .with_hint("remove the parentheses and arguments"),
                    );
                } else {
                    self.unknown_name(callee, None, scope);
                }
                for a in args {
                    self.expr(a, None, scope);
                }
                return self.error_expr(scope, e);
            }
        };
        if args.len() != params.len() {
            let signature: Vec<String> = params.iter().map(|(n, t)| format!("{n}: {t}")).collect();
            self.diagnostics.push(
                Diagnostic::error(
                    codes::WRONG_ARITY,
                    format!(
                        "`{}` takes {} argument{}, but {} {} given",
                        callee.name,
                        params.len(),
                        if params.len() == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .at(
                    scope.file,
                    e.span.clone(),
                    format!("expected `{}({})`", callee.name, signature.join(", ")),
                )
                .with_secondary(
                    def_origin.file,
                    def_origin.span.clone(),
                    "defined here",
                ),
            );
            for a in args {
                self.expr(a, None, scope);
            }
            return TExpr {
                kind: TExprKind::Bool(false),
                ty: if ret == Type::Flex { Type::Error } else { ret },
                origin,
            };
        }
        let mut targs = Vec::new();
        for (arg, (pname, ptype)) in args.iter().zip(&params) {
            let mut t = self.expr(arg, ptype.single(), scope);
            if t.ty == Type::Flex {
                let want = ptype
                    .single()
                    .filter(|t| t.is_numeric())
                    .unwrap_or(Type::Num);
                self.coerce(&mut t, want);
            }
            if !ptype.accepts(t.ty) {
                if let Some(single) = ptype.single() {
                    self.expect_type(
                        &t,
                        single,
                        &format!("argument `{pname}` of `{}`", callee.name),
                    );
                } else {
                    self.diagnostics.push(
                        Diagnostic::error(
                            codes::TYPE_MISMATCH,
                            format!(
                                "argument `{pname}` of `{}` must be `{ptype}`, but this is `{}`",
                                callee.name,
                                show(t.ty)
                            ),
                        )
                        .at(
                            t.origin.file,
                            t.origin.span.clone(),
                            format!("this is `{}`", show(t.ty)),
                        ),
                    );
                }
            }
            targs.push(t);
        }
        let kind = match target {
            Global::Concept(id) => TExprKind::Concept(id, targs),
            Global::Builtin(id) => TExprKind::Builtin(id, targs),
            Global::Class(_) => return self.error_expr(scope, e),
        };
        TExpr {
            kind,
            ty: if ret == Type::Flex { Type::Error } else { ret },
            origin,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Visit {
    New,
    Active,
    Done,
}

fn unit_type(u: ast::Unit) -> Type {
    match u {
        ast::Unit::Meters | ast::Unit::Centimeters => Type::Meters,
        ast::Unit::Degrees => Type::Degrees,
    }
}

fn class_type(kind: ClassKind) -> Type {
    match kind {
        ClassKind::Object => Type::Object,
        ClassKind::Terrain => Type::Terrain,
    }
}

fn show(t: Type) -> String {
    t.to_string()
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The most similar name, when it is similar enough to be a plausible typo.
pub fn closest<'n>(name: &str, candidates: impl Iterator<Item = &'n str>) -> Option<&'n str> {
    candidates
        .filter(|c| *c != name)
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|(d, c)| *d <= (name.len().max(c.len()) / 3).max(1))
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(b.1)))
        .map(|(_, c)| c)
}

/// The value of an expression made only of numbers, signs and arithmetic, if it is one.
fn constant_value(e: &TExpr) -> Option<f64> {
    match &e.kind {
        TExprKind::Number(v) => Some(*v),
        TExprKind::Neg(inner) => constant_value(inner).map(|v| -v),
        TExprKind::Arith(op, a, b) => Some(op.apply(constant_value(a)?, constant_value(b)?)),
        _ => None,
    }
}
