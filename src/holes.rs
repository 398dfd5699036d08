//! Hole numbering: gives every hole of a program its identity, before type checking.
//!
//! `?name` is one unknown shared by all its uses; each anonymous `?` is its own unknown,
//! named `_1`, `_2`… in order of appearance (skipping names the program already uses),
//! so that a learned value can be written back and found again. Bounds (`?d in 0..30`)
//! and learned values (`learned { ?d = 2.1 m optimal 1.9 .. 2.4 }`) are attached here;
//! the type checker later fills in each hole's type from its uses.
//!
//! A learned program is an ordinary program: its rules still say `?d_person`, and its
//! `learned` block says what value `?d_person` took and from which demonstrations. When
//! `synapse learn` writes a program it replaces every anonymous `?` by its canonical
//! name, so editing the file later cannot renumber the holes.

use std::collections::{BTreeSet, HashMap};

use crate::check::types::Type;
use crate::diagnostics::{codes, Diagnostic};
use crate::source::FileId;
use crate::syntax::ast::{Expr, ExprKind, Item, Module, Number, Span};

pub type HoleId = usize;

#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    pub lo: f64,
    pub hi: f64,
    pub file: FileId,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LearnedValue {
    /// In the canonical unit of the hole's type.
    pub value: f64,
    pub optimal: Option<(f64, f64)>,
    /// Whether each end of `optimal` belongs to it; `None` when written without brackets.
    pub optimal_closed: Option<(bool, bool)>,
    /// Written `optimal` (proven) rather than `within` (a time limit cut the search).
    pub proven: bool,
    /// The `from "…"` of its block: which demonstrations it was learned from.
    pub source: Option<String>,
    pub file: FileId,
    pub span: Span,
    /// The value as written, for the unit check.
    pub written: Number,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    pub id: HoleId,
    /// Name without `?`; `_N` for anonymous holes.
    pub name: String,
    pub anonymous: bool,
    /// Every place the hole is written, in order.
    pub uses: Vec<(FileId, Span)>,
    pub bounds: Option<Bounds>,
    /// Filled by the type checker; `Flex` until then, `Num` when no use fixes a unit.
    pub ty: Type,
    pub learned: Option<LearnedValue>,
}

impl Hole {
    /// How the hole is written in text: `?d_person`, `?_1`.
    pub fn display(&self) -> String {
        format!("?{}", self.name)
    }
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct HoleTable {
    pub holes: Vec<Hole>,
    /// Hole of each written occurrence, keyed by file and span start.
    sites: HashMap<(FileId, usize), HoleId>,
}

impl HoleTable {
    pub fn at_site(&self, file: FileId, start: usize) -> Option<HoleId> {
        self.sites.get(&(file, start)).copied()
    }

    pub fn by_name(&self, name: &str) -> Option<&Hole> {
        let name = name.strip_prefix('?').unwrap_or(name);
        self.holes.iter().find(|h| h.name == name)
    }

    pub fn get(&self, id: HoleId) -> Option<&Hole> {
        self.holes.get(id)
    }

    pub fn len(&self) -> usize {
        self.holes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.holes.is_empty()
    }

    /// Holes with no learned value.
    pub fn unfilled(&self) -> impl Iterator<Item = &Hole> {
        self.holes.iter().filter(|h| h.learned.is_none())
    }
}

/// Numbers the holes of the given modules (in order) and attaches bounds and learned
/// values. Reports reversed or conflicting bounds and learned-value problems that do
/// not need types.
pub fn number_holes(modules: &[(FileId, &Module)]) -> (HoleTable, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let mut table = HoleTable::default();
    let mut sites: Vec<(FileId, &Expr)> = Vec::new();
    for (file, module) in modules {
        for expr in module_exprs(module) {
            expr.walk(&mut |e| {
                if matches!(e.kind, ExprKind::Hole(_)) {
                    sites.push((*file, e));
                }
            });
        }
    }
    let taken: BTreeSet<String> = sites
        .iter()
        .filter_map(|(_, e)| match &e.kind {
            ExprKind::Hole(h) => h.name.clone(),
            _ => None,
        })
        .collect();
    let mut next_anonymous = 1;
    let mut by_name: HashMap<String, HoleId> = HashMap::new();
    for (file, expr) in sites {
        let ExprKind::Hole(hole) = &expr.kind else {
            continue;
        };
        let id = match &hole.name {
            Some(name) if by_name.contains_key(name) => by_name[name],
            named => {
                let (name, anonymous) = match named {
                    Some(n) => (n.clone(), false),
                    None => {
                        while taken.contains(&format!("_{next_anonymous}")) {
                            next_anonymous += 1;
                        }
                        next_anonymous += 1;
                        (format!("_{}", next_anonymous - 1), true)
                    }
                };
                let id = table.holes.len();
                table.holes.push(Hole {
                    id,
                    name: name.clone(),
                    anonymous,
                    uses: Vec::new(),
                    bounds: None,
                    ty: Type::Flex,
                    learned: None,
                });
                if !anonymous {
                    by_name.insert(name, id);
                }
                id
            }
        };
        table.sites.insert((file, expr.span.start), id);
        let entry = &mut table.holes[id];
        entry.uses.push((file, expr.span.clone()));
        if let Some((lo, hi)) = &hole.bounds {
            let bounds = Bounds {
                lo: lo.canonical(),
                hi: hi.canonical(),
                file,
                span: lo.span.start..hi.span.end,
            };
            if bounds.lo > bounds.hi {
                diagnostics.push(
                    Diagnostic::error(
                        codes::REVERSED_HOLE_BOUNDS,
                        format!(
                            "the bounds of `{}` are reversed: {} is greater than {}",
                            entry.display(),
                            lo.text,
                            hi.text
                        ),
                    )
                    .at(
                        file,
                        bounds.span.clone(),
                        "lower bound first, then upper bound",
                    )
                    .with_hint(format!(
                        "write `{} in {}..{}`",
                        entry.display(),
                        hi.text,
                        lo.text
                    )),
                );
            }
            match &entry.bounds {
                Some(previous) if previous.lo != bounds.lo || previous.hi != bounds.hi => {
                    diagnostics.push(
                        Diagnostic::error(
                            codes::CONFLICTING_HOLE_BOUNDS,
                            format!("`{}` is given two different ranges", entry.display()),
                        )
                        .at(file, bounds.span.clone(), "this range")
                        .with_secondary(
                            previous.file,
                            previous.span.clone(),
                            "differs from this one",
                        )
                        .with_hint("give the range once, at one use of the hole"),
                    );
                }
                Some(_) => {}
                None => entry.bounds = Some(bounds),
            }
        }
    }
    attach_learned(modules, &mut table, &mut diagnostics);
    (table, diagnostics)
}

fn attach_learned(
    modules: &[(FileId, &Module)],
    table: &mut HoleTable,
    diagnostics: &mut Vec<Diagnostic>,
) {
    for (file, module) in modules {
        for item in &module.items {
            let Item::Learned(block) = item else { continue };
            let source = block.source.as_ref().map(|(s, _)| s.clone());
            for entry in &block.entries {
                let Some(hole) = table.holes.iter_mut().find(|h| h.name == entry.hole.name) else {
                    diagnostics.push(
                        Diagnostic::warning(
                            codes::STALE_LEARNED,
                            format!(
                                "a value is learned for `?{}`, but the program has no such hole",
                                entry.hole.name
                            ),
                        )
                        .at(*file, entry.span.clone(), "this value is not used")
                        .with_hint("remove the line, or learn the program again"),
                    );
                    continue;
                };
                if let Some(previous) = &hole.learned {
                    diagnostics.push(
                        Diagnostic::error(
                            codes::DUPLICATE_LEARNED,
                            format!("`{}` has two learned values", hole.display()),
                        )
                        .at(*file, entry.span.clone(), "second value")
                        .with_secondary(previous.file, previous.span.clone(), "first value")
                        .with_hint("keep one of them"),
                    );
                    continue;
                }
                let value = entry.value.canonical();
                if let Some(b) = &hole.bounds {
                    if value < b.lo || value > b.hi {
                        diagnostics.push(
                            Diagnostic::error(
                                codes::LEARNED_OUTSIDE_BOUNDS,
                                format!(
                                    "the learned value {} of `{}` is outside its range {}..{}",
                                    entry.value.text,
                                    hole.display(),
                                    b.lo,
                                    b.hi
                                ),
                            )
                            .at(*file, entry.value.span.clone(), "outside the range")
                            .with_secondary(b.file, b.span.clone(), "the range")
                            .with_hint("learn the program again, or widen the range"),
                        );
                    }
                }
                hole.learned = Some(LearnedValue {
                    value,
                    optimal: entry
                        .optimal
                        .as_ref()
                        .map(|(lo, hi)| (lo.canonical(), hi.canonical())),
                    optimal_closed: entry.optimal_closed,
                    proven: entry.proven,
                    source: source.clone(),
                    file: *file,
                    span: entry.span.clone(),
                    written: entry.value.clone(),
                });
            }
        }
    }
}

/// The expressions of a module that may contain holes, in source order.
fn module_exprs(module: &Module) -> Vec<&Expr> {
    let mut out = Vec::new();
    for item in &module.items {
        match item {
            Item::Concept(c) => out.push(&c.body),
            Item::Preference(p) => {
                for rule in &p.rules {
                    out.push(&rule.result);
                    if let Some(c) = &rule.condition {
                        out.push(c);
                    }
                }
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::parse_file;

    fn table(text: &str) -> (HoleTable, Vec<Diagnostic>) {
        let parsed = parse_file(0, text);
        assert!(parsed.diagnostics.is_empty(), "{:?}", parsed.diagnostics);
        number_holes(&[(0, &parsed.module)])
    }

    #[test]
    fn named_holes_are_shared_and_anonymous_ones_numbered() {
        let (t, d) = table("concept a = x > ?d and y > ? and z > ?d and w > ? and v > ?_1");
        assert!(d.is_empty());
        let names: Vec<&str> = t.holes.iter().map(|h| h.name.as_str()).collect();
        // `?_1` is written explicitly, so the anonymous holes skip that name.
        assert_eq!(names, vec!["d", "_2", "_3", "_1"]);
        assert_eq!(t.holes[0].uses.len(), 2);
    }

    #[test]
    fn reversed_bounds_are_reported() {
        let (_, d) = table("concept a = x > ?d in 30..0");
        assert_eq!(d[0].code, codes::REVERSED_HOLE_BOUNDS);
    }

    #[test]
    fn learned_values_attach_by_name() {
        let (t, d) =
            table("concept a = x > ? \nlearned from \"demos.toml\" { ?_1 = 2.5 m optimal 2 .. 3 }");
        assert!(d.is_empty());
        let l = t.holes[0].learned.as_ref().unwrap();
        assert_eq!(l.value, 2.5);
        assert_eq!(l.optimal, Some((2.0, 3.0)));
        assert_eq!(l.source.as_deref(), Some("demos.toml"));
    }
}
