//! Reading `.syn` literal text back into [`Literal`]s, validated against a vocabulary.
//!
//! Takes text such as `not is_far_away_from(bush, ?)` or a CNF such as
//! `is_on(sidewalk) and (is_on(tiles) or not is_inclined(?))` and produces literals whose
//! concept exists, whose arity matches, whose class arguments are classes of the right kind
//! and whose numeric arguments are holes (`?` or `?name`, both read as an anonymous hole).
//! This is how an answer from an untrusted backend (an LLM) is admitted: anything else is
//! an [`NlError`].

use super::error::NlError;
use super::types::{LitArg, Literal, ParamKind, Vocabulary};

/// Parses one literal.
pub fn parse_literal(text: &str, vocab: &Vocabulary) -> Result<Literal, NlError> {
    let malformed = |reason: &str| NlError::Malformed {
        text: text.to_string(),
        reason: reason.to_string(),
    };
    let mut rest = text.trim();
    let mut negated = false;
    while let Some(after) = rest.strip_prefix("not ").or_else(|| rest.strip_prefix('!')) {
        negated = !negated;
        rest = after.trim_start();
    }
    let (name, args) = match rest.find('(') {
        Some(open) => {
            let inner = rest[open + 1..]
                .strip_suffix(')')
                .ok_or_else(|| malformed("missing `)`"))?;
            (rest[..open].trim(), Some(inner))
        }
        None => (rest, None),
    };
    if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || c == '_') {
        return Err(malformed("expected a concept name"));
    }
    let concept = vocab
        .concepts
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| NlError::UnknownConcept {
            name: name.to_string(),
        })?;
    let args: Vec<&str> = match args.map(str::trim) {
        None | Some("") => Vec::new(),
        Some(inner) => inner.split(',').map(str::trim).collect(),
    };
    if args.len() != concept.params.len() {
        return Err(NlError::WrongArity {
            concept: concept.name.clone(),
            expected: concept.params.len(),
            found: args.len(),
        });
    }
    let mut out = Vec::new();
    for (arg, kind) in args.iter().zip(&concept.params) {
        let is_hole =
            arg.starts_with('?') && arg[1..].chars().all(|c| c.is_alphanumeric() || c == '_');
        let lit = match kind {
            ParamKind::Number if is_hole => LitArg::Hole,
            ParamKind::Number => return Err(malformed("a numeric argument must be a hole `?`")),
            class_kind => {
                let ok = match class_kind {
                    ParamKind::Object => vocab.objects.iter().any(|o| o == arg),
                    ParamKind::Terrain => vocab.terrains.iter().any(|t| t == arg),
                    _ => vocab
                        .objects
                        .iter()
                        .chain(&vocab.terrains)
                        .any(|c| c == arg),
                };
                if !ok {
                    return Err(NlError::UnknownClass {
                        name: arg.to_string(),
                        concept: concept.name.clone(),
                    });
                }
                LitArg::Class(arg.to_string())
            }
        };
        out.push(lit);
    }
    Ok(Literal {
        negated,
        concept: concept.name.clone(),
        args: out,
    })
}

/// Parses a CNF: clauses joined by `and`, each a literal or a parenthesised `or` of
/// literals. An empty text is the empty conjunction.
pub fn parse_cnf(text: &str, vocab: &Vocabulary) -> Result<Vec<Vec<Literal>>, NlError> {
    let mut clauses = Vec::new();
    for clause in split_top(text, " and ") {
        let clause = clause.trim();
        if clause.is_empty() {
            if text.trim().is_empty() {
                continue;
            }
            return Err(NlError::Malformed {
                text: text.to_string(),
                reason: "empty clause".to_string(),
            });
        }
        let inner = match clause.strip_prefix('(').and_then(|c| c.strip_suffix(')')) {
            Some(inner) if balanced(inner) => inner,
            _ => clause,
        };
        let lits = split_top(inner, " or ")
            .into_iter()
            .map(|l| parse_literal(l, vocab))
            .collect::<Result<Vec<_>, _>>()?;
        clauses.push(lits);
    }
    Ok(clauses)
}

fn balanced(s: &str) -> bool {
    let mut depth = 0i32;
    for c in s.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ => {}
        }
        if depth < 0 {
            return false;
        }
    }
    depth == 0
}

/// Splits at `sep` outside parentheses.
fn split_top<'a>(s: &'a str, sep: &str) -> Vec<&'a str> {
    let mut parts = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    let bytes = s.as_bytes();
    let mut i = 0;
    while i < s.len() {
        match bytes[i] {
            b'(' => depth += 1,
            b')' => depth -= 1,
            _ => {}
        }
        // Compare bytes: `i` may sit inside a multi-byte character, `sep` is ASCII.
        if depth == 0 && bytes[i..].starts_with(sep.as_bytes()) {
            parts.push(&s[start..i]);
            i += sep.len();
            start = i;
            continue;
        }
        i += 1;
    }
    parts.push(&s[start..]);
    parts
}

#[cfg(test)]
mod tests {
    use super::super::prelude::contingency_vocabulary;
    use super::*;

    #[test]
    fn round_trips_display() {
        let v = contingency_vocabulary();
        for text in [
            "not is_far_away_from(bush, ?)",
            "is_on(sidewalk)",
            "not is_in_the_way()",
        ] {
            assert_eq!(parse_literal(text, &v).unwrap().to_string(), text);
        }
    }

    #[test]
    fn rejects_bad_literals() {
        let v = contingency_vocabulary();
        assert!(matches!(
            parse_literal("is_shady()", &v),
            Err(NlError::UnknownConcept { .. })
        ));
        assert!(matches!(
            parse_literal("is_on(person)", &v),
            Err(NlError::UnknownClass { .. })
        ));
        assert!(matches!(
            parse_literal("is_close_to(car)", &v),
            Err(NlError::WrongArity { .. })
        ));
        assert!(matches!(
            parse_literal("is_close_to(car, 3)", &v),
            Err(NlError::Malformed { .. })
        ));
    }

    #[test]
    fn reads_a_cnf() {
        let v = contingency_vocabulary();
        let cnf = parse_cnf(
            "is_on(sidewalk) and (is_on(tiles) or not is_inclined(?slope))",
            &v,
        )
        .unwrap();
        assert_eq!(cnf.len(), 2);
        assert_eq!(cnf[1].len(), 2);
    }
}
