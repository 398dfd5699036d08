//! Names for the holes of new literals, and the literals' `.syn` text.
//!
//! A new hole is named after what it measures, so that learned values read well and stay
//! put when the sketch changes again: the unit's prefix (`d` metres, `deg` degrees, `n`
//! plain numbers), then the literal's classes (`is_far_away_from(person, ?)` →
//! `?d_person`), or the concept's name without its copula when it has no class argument
//! (`is_inclined(?)` → `?deg_inclined`). A concept with several numeric parameters numbers
//! the later ones (`?d_person_2nd`…). When the name is taken (another rule measures the
//! same thing), the rule's terrain joins the name (`?d_tiles_entrance`, as in the paper),
//! then a counter (`?d_entrance_2`). Holes already in the program keep their names.

use std::collections::HashSet;

use super::atoms::Atom;
use super::vocab::{SigParam, Signature};
use crate::check::types::Type;

/// Hands out hole names no one in the program uses yet.
#[derive(Debug, Clone, Default)]
pub struct HoleNamer {
    used: HashSet<String>,
}

impl HoleNamer {
    /// A namer that avoids `taken` (names without `?`).
    pub fn new(taken: impl IntoIterator<Item = String>) -> Self {
        HoleNamer {
            used: taken.into_iter().collect(),
        }
    }

    /// A fresh name for numeric parameter `param` of `atom`, inside a rule on `terrain`.
    pub fn fresh(
        &mut self,
        sig: &Signature,
        param: usize,
        atom: &Atom,
        terrain: Option<&str>,
    ) -> String {
        let prefix = match sig.params.get(param) {
            Some(SigParam::Number(Type::Meters)) => "d",
            Some(SigParam::Number(Type::Degrees)) => "deg",
            _ => "n",
        };
        let classes: Vec<&str> = atom.args.iter().filter_map(|a| a.as_deref()).collect();
        let mut tail = if classes.is_empty() {
            let stem = sig.name.strip_prefix("is_").unwrap_or(&sig.name);
            stem.to_string()
        } else {
            classes.join("_")
        };
        let ordinal = sig.params[..param.min(sig.params.len())]
            .iter()
            .filter(|p| matches!(p, SigParam::Number(_)))
            .count();
        if ordinal > 0 {
            tail = format!("{tail}_{}", ordinal_word(ordinal + 1));
        }
        let mut candidates = vec![format!("{prefix}_{tail}")];
        if let Some(t) = terrain {
            if !classes.contains(&t) {
                candidates.push(format!("{prefix}_{t}_{tail}"));
            }
        }
        let chosen = candidates
            .into_iter()
            .find(|c| !self.used.contains(c))
            .unwrap_or_else(|| {
                let base = format!("{prefix}_{tail}");
                (2..)
                    .map(|n| format!("{base}_{n}"))
                    .find(|c| !self.used.contains(c))
                    .unwrap_or(base)
            });
        self.used.insert(chosen.clone());
        chosen
    }

    /// The `.syn` text of `atom` with fresh named holes: `not is_in_front_of(entrance,
    /// ?d_entrance)`, `is_in_the_way()`.
    pub fn literal(&mut self, sig: &Signature, atom: &Atom, terrain: Option<&str>) -> String {
        let mut args = Vec::with_capacity(atom.args.len());
        for (i, arg) in atom.args.iter().enumerate() {
            match arg {
                Some(class) => args.push(class.clone()),
                None => args.push(format!("?{}", self.fresh(sig, i, atom, terrain))),
            }
        }
        format!(
            "{}{}({})",
            if atom.negated { "not " } else { "" },
            atom.concept,
            args.join(", ")
        )
    }
}

fn ordinal_word(n: usize) -> String {
    match n {
        2 => "2nd".into(),
        3 => "3rd".into(),
        n => format!("{n}th"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nl::ParamKind;

    fn sig(name: &str, params: Vec<SigParam>) -> Signature {
        Signature {
            name: name.into(),
            params,
            doc: String::new(),
            import: None,
        }
    }

    fn atom(concept: &str, args: &[Option<&str>]) -> Atom {
        Atom {
            negated: false,
            concept: concept.into(),
            args: args.iter().map(|a| a.map(str::to_string)).collect(),
        }
    }

    #[test]
    fn names_say_what_they_measure_and_never_clash() {
        let far = sig(
            "is_far_away_from",
            vec![
                SigParam::Class(ParamKind::Object),
                SigParam::Number(Type::Meters),
            ],
        );
        let inclined = sig("is_inclined", vec![SigParam::Number(Type::Degrees)]);
        let mut namer = HoleNamer::new(["d_car".to_string()]);
        let person = atom("is_far_away_from", &[Some("person"), None]);
        assert_eq!(
            namer.literal(&far, &person, None),
            "is_far_away_from(person, ?d_person)"
        );
        assert_eq!(
            namer.literal(&far, &person, Some("tiles")),
            "is_far_away_from(person, ?d_tiles_person)"
        );
        assert_eq!(
            namer.literal(&far, &person, Some("tiles")),
            "is_far_away_from(person, ?d_person_2)"
        );
        let car = atom("is_far_away_from", &[Some("car"), None]);
        assert_eq!(namer.fresh(&far, 1, &car, None), "d_car_2");
        let mut negated = atom("is_inclined", &[None]);
        negated.negated = true;
        assert_eq!(
            namer.literal(&inclined, &negated, None),
            "not is_inclined(?deg_inclined)"
        );
    }
}
