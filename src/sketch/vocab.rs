//! The sentence parser's view of a program: a checked [`Program`] (plus the user's concept
//! library) → [`Signature`]s → an [`nl::Vocabulary`].
//!
//! Only boolean concepts whose parameters are classes or numbers can appear in a sentence's
//! literals, so only those become vocabulary entries. A [`Signature`] keeps what the
//! sketch update needs beyond the vocabulary: the unit of each numeric parameter (to name
//! holes) and, for a library concept the program does not have yet, the module to import.

use crate::check::program::Program;
use crate::check::types::{ParamType, Type};
use crate::nl::{ConceptInfo, ParamKind, Vocabulary};

/// One parameter of a concept as the sketch update sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SigParam {
    /// A class argument of this kind (object, terrain or either).
    Class(ParamKind),
    /// A numeric argument in this type (`meters`, `degrees`, `num`): a hole goes here.
    Number(Type),
}

/// A concept a sentence may name.
#[derive(Debug, Clone, PartialEq)]
pub struct Signature {
    pub name: String,
    pub params: Vec<SigParam>,
    pub doc: String,
    /// The library module (`import NAME`) that defines it, when the program lacks it.
    pub import: Option<String>,
}

impl Signature {
    pub fn info(&self) -> ConceptInfo {
        let params = self
            .params
            .iter()
            .map(|p| match p {
                SigParam::Class(kind) => *kind,
                SigParam::Number(_) => ParamKind::Number,
            })
            .collect();
        ConceptInfo::new(&self.name, params, &self.doc)
    }

    /// Whether the concept is a location guard: one terrain argument (`is_on(t)`). Two
    /// different terrains exclude each other, which is how rules are told apart.
    pub fn is_guard(&self) -> bool {
        matches!(
            self.params.as_slice(),
            [SigParam::Class(ParamKind::Terrain)]
        )
    }
}

/// The kind of a parameter from its declared type; `None` for types no sentence fills.
pub fn sig_param(ty: &ParamType) -> Option<SigParam> {
    let has = |t| ty.0.contains(&t);
    match (has(Type::Object), has(Type::Terrain)) {
        (true, true) => return Some(SigParam::Class(ParamKind::Class)),
        (true, false) => return Some(SigParam::Class(ParamKind::Object)),
        (false, true) => return Some(SigParam::Class(ParamKind::Terrain)),
        (false, false) => {}
    }
    match ty.single() {
        Some(t @ (Type::Meters | Type::Degrees | Type::Num)) => Some(SigParam::Number(t)),
        _ => None,
    }
}

/// The signatures of the program's boolean concepts that a sentence can use, in
/// definition order (prelude first). Concepts whose bodies failed to check are left out.
pub fn program_signatures(program: &Program) -> Vec<Signature> {
    program
        .concepts
        .iter()
        .filter(|c| c.ret == Type::Bool && c.body.is_some())
        .filter_map(|c| {
            let params = c
                .params
                .iter()
                .map(|(_, ty)| sig_param(ty))
                .collect::<Option<Vec<_>>>()?;
            Some(Signature {
                name: c.name.clone(),
                params,
                doc: one_line(c.doc.as_deref().unwrap_or("")),
                import: None,
            })
        })
        .collect()
}

/// The vocabulary for parsing a sentence about `program`: its concepts followed by
/// `extra` (library concepts it does not define), its domain's classes, and `labels`.
pub fn vocabulary(program: &Program, extra: &[Signature], labels: &[String]) -> Vocabulary {
    let mut concepts: Vec<ConceptInfo> = program_signatures(program)
        .iter()
        .map(Signature::info)
        .collect();
    for sig in extra {
        if !concepts.iter().any(|c| c.name == sig.name) {
            concepts.push(sig.info());
        }
    }
    Vocabulary {
        concepts,
        objects: program.domain.objects.clone(),
        terrains: program.domain.terrains.clone(),
        labels: labels.to_vec(),
    }
}

/// The labels of preference `pref` of `program`.
pub fn labels_of(program: &Program, pref: usize) -> Vec<String> {
    program
        .preferences
        .get(pref)
        .map(|p| p.labels.clone())
        .unwrap_or_default()
}

fn one_line(doc: &str) -> String {
    doc.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;

    #[test]
    fn the_prelude_gives_the_papers_six_concepts() {
        let c = compile_str(
            "t.syn",
            "domain {\n    objects person\n    terrains sidewalk\n}\n",
        );
        assert!(!c.has_errors(), "{:?}", c.diagnostics);
        let v = vocabulary(&c.checked.program, &[], &["safe".into(), "unsafe".into()]);
        let names: Vec<&str> = v.concepts.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "is_on",
                "is_far_away_from",
                "is_close_to",
                "is_in_front_of",
                "is_in_the_way",
                "is_inclined"
            ]
        );
        assert_eq!(
            v.concepts[1].params,
            vec![ParamKind::Object, ParamKind::Number]
        );
        assert!(v.concepts[1].doc.contains("far enough"));
        assert_eq!(v.objects, ["person"]);
        assert_eq!(v.terrains, ["sidewalk"]);
        let sigs = program_signatures(&c.checked.program);
        assert!(sigs[0].is_guard());
        assert_eq!(sigs[5].params, vec![SigParam::Number(Type::Degrees)]);
    }
}
