//! Telling a missing *entity* from a missing *predicate* (the paper's ExtractEntities).
//!
//! "far from the dog" is not a new predicate: it is `is_far_away_from` over a class the
//! domain lacks. An entity needs no definition — perception can be asked for it — so the
//! dialogue should say "add `dog` to the domain" rather than ask for a concept. A phrase
//! is a missing entity when, with its last word added to the domain as an object (or, for
//! a phrase that starts with "on", a terrain), the parser reads it completely as literals
//! over that class. "in the shade" stays a predicate: a place one is *in* is not taken for
//! a terrain, since shade, traffic or a puddle's reach are not ground classes.

use crate::nl::{ExplanationParser, ParamKind, Vocabulary};

/// The class a phrase lacks, and its kind, when the phrase is a known predicate over a
/// class the domain does not have.
pub fn missing_entity(
    parser: &dyn ExplanationParser,
    vocab: &Vocabulary,
    phrase: &str,
) -> Option<(String, ParamKind)> {
    let last = phrase
        .split(|c: char| !c.is_alphanumeric())
        .rfind(|w| !w.is_empty())?
        .to_lowercase();
    let mut candidates = vec![last.clone()];
    if let Some(singular) = last.strip_suffix('s').filter(|s| s.len() > 1) {
        candidates.insert(0, singular.to_string());
    }
    let label = vocab.labels.first()?;
    for name in candidates {
        let on = phrase.trim_start().to_lowercase().starts_with("on ");
        let kinds: &[ParamKind] = if on {
            &[ParamKind::Terrain, ParamKind::Object]
        } else {
            &[ParamKind::Object]
        };
        for &kind in kinds {
            let mut extended = vocab.clone();
            match kind {
                ParamKind::Terrain => extended.terrains.push(name.clone()),
                _ => extended.objects.push(name.clone()),
            }
            let sentence = format!("It is {label} since it is {phrase}.");
            let Ok(parse) = parser.parse(&sentence, &extended, Some(label)) else {
                continue;
            };
            let uses = parse.cnf.iter().flatten().any(|l| {
                l.args
                    .iter()
                    .any(|a| matches!(a, crate::nl::LitArg::Class(c) if *c == name))
            });
            if uses && parse.unknown_predicates.is_empty() && parse.unknown.is_empty() {
                return Some((name, kind));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nl::{contingency_vocabulary, RuleParser};

    #[test]
    fn a_known_predicate_over_a_new_class_is_an_entity() {
        let v = contingency_vocabulary();
        assert_eq!(
            missing_entity(&RuleParser, &v, "far from the dog"),
            Some(("dog".into(), ParamKind::Object))
        );
        assert_eq!(missing_entity(&RuleParser, &v, "in the shade"), None);
        assert_eq!(
            missing_entity(&RuleParser, &v, "on the gravel"),
            Some(("gravel".into(), ParamKind::Terrain))
        );
    }
}
