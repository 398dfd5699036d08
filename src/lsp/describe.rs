//! How the server writes definitions and values in hovers, completion details and
//! symbols: the signature as it would be written in a `.syn` file.

use crate::check::program::{BuiltinDef, ConceptDef, PreferenceDef, Program};
use crate::check::types::{ParamType, Type};
use crate::holes::Hole;

pub fn concept_signature(c: &ConceptDef) -> String {
    format!("concept {}{} -> {}", c.name, params(&c.params, true), c.ret)
}

pub fn builtin_signature(b: &BuiltinDef) -> String {
    format!(
        "builtin {}{} -> {}",
        b.name,
        params(&b.params, false),
        b.ret
    )
}

pub fn preference_signature(p: &PreferenceDef) -> String {
    format!("preference {} -> {{{}}}", p.name, p.labels.join(", "))
}

/// `(o: object, alpha: meters)`; `()` only where the language writes it (concepts may
/// declare an empty list, builtins without parameters have none).
fn params(params: &[(String, ParamType)], empty_parens: bool) -> String {
    if params.is_empty() && !empty_parens {
        return String::new();
    }
    let list: Vec<String> = params.iter().map(|(n, t)| format!("{n}: {t}")).collect();
    format!("({})", list.join(", "))
}

/// A type in words the user wrote: a label type is its preference's label set.
pub fn type_name(program: &Program, ty: Type) -> String {
    match ty {
        Type::Label(index) => match program.preferences.get(index) {
            Some(p) => format!("{{{}}}", p.labels.join(", ")),
            None => "label".to_string(),
        },
        other => other.to_string(),
    }
}

/// A value of a numeric type with its canonical unit: `2.15 m`, `30 deg`, `0.5`.
pub fn quantity(value: f64, ty: Type) -> String {
    match unit_suffix(ty) {
        Some(unit) => format!("{value} {unit}"),
        None => value.to_string(),
    }
}

fn unit_suffix(ty: Type) -> Option<&'static str> {
    match ty {
        Type::Meters => Some("m"),
        Type::Degrees => Some("deg"),
        _ => None,
    }
}

/// What is known about a hole, one fact per line.
pub fn hole_facts(hole: &Hole) -> Vec<String> {
    let mut facts = Vec::new();
    if let Some(b) = &hole.bounds {
        facts.push(format!(
            "range: {} .. {}",
            b.lo,
            quantity(b.hi, hole.ty).as_str()
        ));
    }
    match &hole.learned {
        Some(l) => {
            let mut line = format!("learned value: {}", quantity(l.value, hole.ty));
            if let Some((lo, hi)) = l.optimal {
                line.push_str(&format!(
                    ", {} {lo} .. {}",
                    crate::writeback::range_word(l.proven),
                    quantity(hi, hole.ty)
                ));
            }
            facts.push(line);
            if let Some(source) = &l.source {
                facts.push(format!("learned from: {source}"));
            }
        }
        None => {
            facts.push("not learned yet: `synapse learn` fills it from demonstrations".to_string())
        }
    }
    let uses = hole.uses.len();
    facts.push(format!(
        "{uses} use{}{}",
        if uses == 1 { "" } else { "s" },
        if hole.anonymous {
            " (anonymous `?`, numbered in order of appearance)"
        } else {
            ""
        }
    ));
    facts
}
