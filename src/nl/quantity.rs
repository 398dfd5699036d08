//! Quantities a person states: "keep 3 metres from cars", "within 2 m of a person",
//! "150 cm from the wall", "not steeper than 5 degrees".
//!
//! Takes a sentence and the domain's classes; produces each measured quantity in the
//! language's canonical unit (metres or degrees) with the class it is measured from, when
//! the sentence names one next to it. The sentence parser turns "3 m from the car" into
//! "far from the car" and leaves the number to learning (`measure`); this module keeps the
//! number, as evidence for the hole that threshold fills: learning prefers a stated value
//! that lies in the hole's optimal interval (`solve::values`), and reports one that does
//! not. Vague amounts ("a few metres", "some distance") are not quantities.

use super::lexicon::{Entry, Lexicon};
use super::normalize::tokenize;
use super::types::Vocabulary;

/// The unit a quantity is measured in, after conversion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuantityUnit {
    Meters,
    Degrees,
}

/// A stated quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// In metres or degrees.
    pub value: f64,
    pub unit: QuantityUnit,
    /// The class the distance is measured from ("3 m from the car" → `car`), if named.
    pub class: Option<String>,
    /// The words it was read from, for messages ("3 metres").
    pub text: String,
}

/// Units and their size in the canonical unit.
const LENGTHS: &[(&str, f64)] = &[
    ("m", 1.0),
    ("meter", 1.0),
    ("meters", 1.0),
    ("metre", 1.0),
    ("metres", 1.0),
    ("cm", 0.01),
    ("centimeter", 0.01),
    ("centimeters", 0.01),
    ("centimetre", 0.01),
    ("centimetres", 0.01),
    ("mm", 0.001),
    ("km", 1000.0),
    ("ft", 0.3048),
    ("foot", 0.3048),
    ("feet", 0.3048),
    ("yard", 0.9144),
    ("yards", 0.9144),
    ("yd", 0.9144),
    ("inch", 0.0254),
    ("inches", 0.0254),
    ("in", 0.0254),
];
const ANGLES: &[&str] = &["deg", "degree", "degrees", "°"];

const NUMBER_WORDS: &[(&str, f64)] = &[
    ("zero", 0.0),
    ("one", 1.0),
    ("a", 1.0),
    ("an", 1.0),
    ("two", 2.0),
    ("three", 3.0),
    ("four", 4.0),
    ("five", 5.0),
    ("six", 6.0),
    ("seven", 7.0),
    ("eight", 8.0),
    ("nine", 9.0),
    ("ten", 10.0),
    ("eleven", 11.0),
    ("twelve", 12.0),
    ("fifteen", 15.0),
    ("twenty", 20.0),
    ("thirty", 30.0),
    ("fifty", 50.0),
    ("hundred", 100.0),
    ("half", 0.5),
];

/// Words between "from" and the class that do not change what is measured.
const DETERMINERS: &[&str] = &[
    "the", "a", "an", "any", "all", "every", "each", "other", "nearby", "nearest", "closest",
    "parked", "that", "this", "those", "these",
];

/// The quantities of `sentence`, in order; `vocab` gives the domain's classes.
pub fn quantities(sentence: &str, vocab: &Vocabulary) -> Vec<Quantity> {
    let classes = Vocabulary {
        concepts: Vec::new(),
        objects: vocab.objects.clone(),
        terrains: vocab.terrains.clone(),
        labels: Vec::new(),
    };
    let lexicon = Lexicon::new(&classes);
    let tokens = split_units(tokenize(sentence));
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let Some((value, len)) = number_at(&tokens, i) else {
            i += 1;
            continue;
        };
        let unit_at = i + len;
        let Some(unit) = tokens.get(unit_at) else {
            break;
        };
        let (value, unit) = if let Some((_, scale)) = LENGTHS.iter().find(|(u, _)| u == unit) {
            (value * scale, QuantityUnit::Meters)
        } else if ANGLES.contains(&unit.as_str()) {
            (value, QuantityUnit::Degrees)
        } else {
            i += 1;
            continue;
        };
        // "in" as a unit only right after a digit-written number ("6 in from the curb").
        if tokens[unit_at] == "in" && tokens[i].parse::<f64>().is_err() {
            i += 1;
            continue;
        }
        let text = tokens[i..=unit_at].join(" ");
        let class = class_after(&tokens, unit_at + 1, &lexicon)
            .or_else(|| class_before(&tokens, i, &lexicon));
        out.push(Quantity {
            value,
            unit,
            class: if unit == QuantityUnit::Meters {
                class
            } else {
                None
            },
            text,
        });
        i = unit_at + 1;
    }
    out
}

/// "3m" → "3", "m"; "2.5metres" → "2.5", "metres".
fn split_units(tokens: Vec<String>) -> Vec<String> {
    let mut out = Vec::with_capacity(tokens.len());
    for t in tokens {
        let digits = t
            .char_indices()
            .take_while(|(_, c)| c.is_ascii_digit() || *c == '.')
            .last()
            .map(|(i, c)| i + c.len_utf8());
        match digits {
            Some(end) if end < t.len() && t[..end].parse::<f64>().is_ok() => {
                out.push(t[..end].to_string());
                out.push(t[end..].to_string());
            }
            _ => out.push(t),
        }
    }
    out
}

/// A number at `i`: digits, a number word, "half a", "one and a half", "a couple of".
fn number_at(tokens: &[String], i: usize) -> Option<(f64, usize)> {
    let at = |k: usize| tokens.get(k).map(String::as_str);
    if let Ok(v) = tokens[i].parse::<f64>() {
        if v.is_finite() && v >= 0.0 {
            return Some((v, 1));
        }
        return None;
    }
    if at(i) == Some("half") && matches!(at(i + 1), Some("a" | "an")) {
        return Some((0.5, 2));
    }
    if at(i) == Some("a") && at(i + 1) == Some("couple") && at(i + 2) == Some("of") {
        return Some((2.0, 3));
    }
    let (_, v) = NUMBER_WORDS.iter().find(|(w, _)| at(i) == Some(w))?;
    // "one and a half"
    if at(i + 1) == Some("and") && at(i + 2) == Some("a") && at(i + 3) == Some("half") {
        return Some((v + 0.5, 4));
    }
    Some((*v, 1))
}

/// The class named right after a quantity: "[away] from|of|to [the] CLASS".
fn class_after(tokens: &[String], mut k: usize, lexicon: &Lexicon) -> Option<String> {
    if tokens.get(k).map(String::as_str) == Some("away") {
        k += 1;
    }
    if !matches!(
        tokens.get(k).map(String::as_str),
        Some("from" | "of" | "to" | "between")
    ) {
        return None;
    }
    k += 1;
    while tokens
        .get(k)
        .is_some_and(|t| DETERMINERS.contains(&t.as_str()))
    {
        k += 1;
    }
    class_at(tokens, k, lexicon)
}

/// A class named just before a quantity: "keep cars 3 m away", "the wall, at least 2 m".
fn class_before(tokens: &[String], i: usize, lexicon: &Lexicon) -> Option<String> {
    (i.saturating_sub(4)..i)
        .rev()
        .find_map(|k| class_at(tokens, k, lexicon))
}

fn class_at(tokens: &[String], k: usize, lexicon: &Lexicon) -> Option<String> {
    match lexicon.longest_match(tokens.get(k..)?) {
        Some((_, Entry::Class { name, .. })) => Some(name.clone()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vocab() -> Vocabulary {
        Vocabulary {
            objects: ["car", "person", "pole", "wall", "bush"]
                .map(String::from)
                .to_vec(),
            terrains: ["sidewalk", "road"].map(String::from).to_vec(),
            ..Vocabulary::default()
        }
    }

    fn read(s: &str) -> Vec<(f64, QuantityUnit, Option<String>)> {
        quantities(s, &vocab())
            .into_iter()
            .map(|q| (q.value, q.unit, q.class))
            .collect()
    }

    #[test]
    fn distances_with_their_class() {
        use QuantityUnit::*;
        assert_eq!(
            read("Keep 3 metres from cars"),
            [(3.0, Meters, Some("car".into()))]
        );
        assert_eq!(
            read("it's within 2m of a person"),
            [(2.0, Meters, Some("person".into()))]
        );
        assert_eq!(
            read("at least 150 cm away from the wall"),
            [(1.5, Meters, Some("wall".into()))]
        );
        assert_eq!(
            read("two metres from the nearest people"),
            [(2.0, Meters, Some("person".into()))]
        );
        assert_eq!(
            read("keep the bushes one and a half meters away"),
            [(1.5, Meters, Some("bush".into()))]
        );
        assert_eq!(read("10 ft to the road")[0].2.as_deref(), Some("road"));
        assert!((read("10 ft to the road")[0].0 - 3.048).abs() < 1e-12);
    }

    #[test]
    fn angles_and_vague_amounts() {
        assert_eq!(
            read("not steeper than 5 degrees"),
            [(5.0, QuantityUnit::Degrees, None)]
        );
        assert!(read("a few metres from the car").is_empty());
        assert!(read("3 people from the car").is_empty());
        assert!(read("it is in front of the door").is_empty());
        assert!(read("safe").is_empty());
    }
}
