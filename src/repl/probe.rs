//! Expressions typed at the prompt: their type (`:type EXPR`) and their value at a pixel
//! (`EXPR at X Y`).
//!
//! The checker and the IR work on whole programs, so an expression is checked as the body
//! of a concept in a small module that imports the session's program (served from memory
//! by `SessionResolver`): it sees every concept, class and hole the program has, and
//! its diagnostics point into the typed text, not into the program. To evaluate it, that
//! module also gets a one-rule preference whose condition holds the expression; lowering
//! it gives the expression's IR node, which [`super::pixel::node_values`] evaluates.

use std::path::{Path, PathBuf};

use crate::cancel::Cancel;
use crate::check::program::TExprKind;
use crate::check::types::Type;
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::{hole_values, Cancellable};
use crate::ir::{lower, Node};
use crate::load::{compile, Compiled, FsResolver, ModuleText, Resolver};
use crate::repl::output::Reported;
use crate::repl::pixel::node_values;
use crate::scene::Scene;
use crate::source::SourceMap;
use crate::syntax::ast::ImportTarget;
use crate::syntax::parse_expr;
use crate::writeback::number;

/// The library name the probe module imports the session's program by. Not a name a
/// user can write by accident: it starts with two underscores.
pub const SESSION_MODULE: &str = "__repl_session";
const IT: &str = "__repl_it";
const PROBE: &str = "__repl_probe";

/// The session's program as a module: what `import __repl_session` reads.
#[derive(Debug, Clone)]
pub struct SessionModule {
    pub name: String,
    pub text: String,
    pub dir: Option<PathBuf>,
    pub library_dirs: Vec<PathBuf>,
}

impl SessionModule {
    pub fn module_text(&self) -> ModuleText {
        ModuleText {
            name: self.name.clone(),
            text: self.text.clone(),
            dir: self.dir.clone(),
            key: format!("repl:{}", self.name),
        }
    }

    /// Compiles the program by itself (as `synapse check` would).
    pub fn compile(&self) -> Compiled {
        compile(
            self.module_text(),
            &FsResolver::from_env(&self.library_dirs),
        )
    }
}

/// Serves the session's program from memory, and everything else from the file system.
struct SessionResolver<'a> {
    session: &'a SessionModule,
    fs: FsResolver,
}

impl Resolver for SessionResolver<'_> {
    fn resolve(&self, dir: Option<&Path>, target: &ImportTarget) -> Result<ModuleText, String> {
        match target {
            ImportTarget::Library(id) if id.name == SESSION_MODULE => {
                Ok(self.session.module_text())
            }
            _ => self.fs.resolve(dir, target),
        }
    }
}

/// A typed expression with its program.
struct Probe {
    compiled: Compiled,
    ty: Type,
    /// The class, when the expression is a class name (nothing to evaluate).
    class: Option<String>,
}

fn check(
    session: &SessionModule,
    expr: &str,
    with_preference: Option<&str>,
) -> Result<Probe, Reported> {
    // Syntax first, on the expression alone, so a typo is reported against exactly what
    // was typed.
    let mut sources = SourceMap::new();
    let file = sources.add("<input>", expr.to_string());
    if let Err(diagnostics) = parse_expr(file, expr) {
        return Err(Reported::new(sources, diagnostics));
    }
    // The expression sits on a line of its own so diagnostics show only it.
    let mut text = format!("import {SESSION_MODULE}\nconcept {IT} =\n{expr}\n");
    if let Some(condition) = with_preference {
        text.push_str(&format!(
            "preference {PROBE} -> {{__repl_yes, __repl_no}} {{\n  __repl_yes when {condition}\n  __repl_no otherwise\n}}\n"
        ));
    }
    let root = ModuleText {
        name: "<input>".into(),
        text,
        dir: session.dir.clone(),
        key: "repl:<input>".into(),
    };
    let resolver = SessionResolver {
        session,
        fs: FsResolver::from_env(&session.library_dirs),
    };
    let compiled = compile(root, &resolver);
    // Errors in the session's program were reported when it changed; what matters here
    // is what was typed. (The checker types everything it can despite them.)
    let input = compiled.root();
    let errors: Vec<Diagnostic> = compiled
        .diagnostics
        .iter()
        .filter(|d| d.is_error() && d.primary.as_ref().is_none_or(|p| p.file == input))
        .cloned()
        .collect();
    if !errors.is_empty() {
        return Err(Reported::new(compiled.sources, errors));
    }
    let concept = compiled.checked.program.concept(IT).map(|(_, c)| c.clone());
    let Some(concept) = concept else {
        return Err(Reported::bare(Diagnostic::error(
            codes::SYNTAX_ERROR,
            "this is not an expression",
        )));
    };
    let class = match concept.body.as_ref().map(|b| &b.kind) {
        Some(TExprKind::Class(_, name)) => Some(name.clone()),
        _ => None,
    };
    Ok(Probe {
        ty: concept.ret,
        class,
        compiled,
    })
}

/// The type of `expr` in the session's program.
pub fn type_of(session: &SessionModule, expr: &str) -> Result<Type, Reported> {
    check(session, expr, None).map(|p| p.ty)
}

/// `expr`'s value at pixel `(x, y)`, formatted with its unit (`3.2 m`, `true`, `tiles`);
/// an `E0805 interrupted` error once `cancel` is requested before the fields it reads are.
pub fn value_at(
    session: &SessionModule,
    expr: &str,
    scene: &Scene,
    x: u32,
    y: u32,
    cancel: &Cancel,
) -> Result<String, Reported> {
    let probe = check(session, expr, None)?;
    if let Some(class) = probe.class {
        return Ok(format!("{class} : {}", probe.ty));
    }
    let condition = if probe.ty == Type::Bool {
        IT.to_string()
    } else {
        // Comparing the value with itself puts it under the condition without changing
        // it; lowering hash-conses both sides into the one node we read.
        format!("{IT} == {IT}")
    };
    let probe = check(session, expr, Some(&condition))?;
    let program = &probe.compiled.checked.program;
    let fail = |d: Diagnostic| Reported::new(probe.compiled.sources.clone(), vec![d]);
    let (index, _) = program.preference(PROBE).ok_or_else(|| {
        fail(Diagnostic::error(
            codes::SYNTAX_ERROR,
            "cannot evaluate this expression",
        ))
    })?;
    let lowered = lower(program, index).map_err(fail)?;
    let holes = hole_values(&program.holes, &lowered, &[]).map_err(fail)?;
    let node = lowered
        .rules
        .first()
        .and_then(|r| r.condition)
        .map(|c| match (&lowered.nodes[c], probe.ty) {
            (Node::Compare(_, a, _), ty) if ty != Type::Bool => *a,
            _ => c,
        })
        .ok_or_else(|| {
            fail(Diagnostic::error(
                codes::SYNTAX_ERROR,
                "cannot evaluate this expression",
            ))
        })?;
    let fields = Cancellable::new(scene, cancel.clone());
    let values = node_values(&lowered, &fields, &holes, x, y).map_err(fail)?;
    let v = values.get(node).copied().unwrap_or(f32::NAN);
    Ok(format!(
        "{} : {}",
        format_value(v, probe.ty, scene),
        probe.ty
    ))
}

/// A value as the language writes it.
pub fn format_value(v: f32, ty: Type, scene: &Scene) -> String {
    let n = |v: f32| {
        if v.is_infinite() {
            if v > 0.0 { "+inf" } else { "-inf" }.to_string()
        } else {
            // Fields are f32: more than three decimals would show rounding noise.
            number((v as f64 * 1000.0).round() / 1000.0)
        }
    };
    match ty {
        Type::Bool => (v != 0.0).to_string(),
        Type::Meters if v.is_infinite() => format!("{} m (no such class in the scene)", n(v)),
        Type::Meters => format!("{} m", n(v)),
        Type::Degrees => format!("{} deg", n(v)),
        Type::Terrain => match scene.terrain_name(v as u8) {
            Some(name) if (0.0..256.0).contains(&v) => name.to_string(),
            _ => "no known terrain".to_string(),
        },
        _ => n(v),
    }
}
