//! Distances with numbers: "at least 3 meters from the car", "within 2 m of a person".
//!
//! Takes normalised tokens and rewrites each measured distance phrase into the plain
//! predicate words the lexicon knows: `[comparator] NUMBER UNIT [away] from|of` becomes
//! "far from" or "close to". A comparator such as "less than", "within", "at most" or
//! "closer than" means close; "at least", "more than", "over" or none means far (a person
//! who names a distance names a margin to keep). The number itself is dropped on purpose:
//! thresholds are holes, learned from the demonstrations, not read from the sentence.
//! A bare distance ("far from the person (more than 5 m)") and an angle with a far-side or
//! no comparator ("more than 10 degrees", "a 10 degree slope") are dropped for the same
//! reason, leaving the predicate words around them; a close-side angle ("less than 5
//! degrees") is left alone, to be reported. Tokens outside such phrases
//! pass through unchanged.

const CLOSE_COMPARATORS: &[&[&str]] = &[
    &["less", "than"],
    &["no", "more", "than"],
    &["at", "most"],
    &["closer", "than"],
    &["under"],
    &["within"],
    &["only"],
];

const FAR_COMPARATORS: &[&[&str]] = &[
    &["at", "least"],
    &["more", "than"],
    &["over"],
    &["farther", "than"],
    &["further", "than"],
    &["a", "good"],
];

const NUMBER_WORDS: &[&str] = &[
    "a", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "few",
    "couple", "half",
];

const ANGLE_UNITS: &[&str] = &["degree", "degrees", "deg"];

const UNITS: &[&str] = &[
    "m", "meter", "meters", "metre", "metres", "ft", "foot", "feet", "yard", "yards", "cm", "step",
    "steps",
];

pub fn rewrite_measures(tokens: Vec<String>) -> Vec<String> {
    let mut out = Vec::with_capacity(tokens.len());
    let mut i = 0;
    while i < tokens.len() {
        match measure_at(&tokens, i) {
            Some((len, measure)) => {
                let words: &[&str] = match measure {
                    Measure::Far => &["far", "from"],
                    Measure::Close => &["close", "to"],
                    Measure::Dropped => &[],
                    Measure::Kept => {
                        out.extend(tokens[i..i + len].iter().cloned());
                        i += len;
                        continue;
                    }
                };
                out.extend(words.iter().map(|w| w.to_string()));
                i += len;
            }
            None => {
                out.push(tokens[i].clone());
                i += 1;
            }
        }
    }
    out
}

enum Measure {
    Far,
    Close,
    /// A number to drop: a bare distance or an angle.
    Dropped,
    /// A phrase to pass through whole, so that its tail is not read as a measure of its own.
    Kept,
}

/// A measure phrase starting at `i`: its length in tokens and what it means.
fn measure_at(tokens: &[String], i: usize) -> Option<(usize, Measure)> {
    let at = |k: usize| tokens.get(k).map(String::as_str);
    let starts_with =
        |k: usize, words: &[&str]| words.iter().enumerate().all(|(n, w)| at(k + n) == Some(*w));
    let mut k = i;
    let mut close = None;
    for (list, is_close) in [(CLOSE_COMPARATORS, true), (FAR_COMPARATORS, false)] {
        if close.is_none() {
            if let Some(c) = list.iter().find(|c| starts_with(i, c)) {
                k += c.len();
                close = Some(is_close);
            }
        }
    }
    let number = at(k)?;
    let is_number = number.parse::<f64>().is_ok() || NUMBER_WORDS.contains(&number);
    if !is_number {
        return None;
    }
    k += 1;
    // "a couple of meters", "a few feet"
    while matches!(at(k), Some("couple" | "few" | "of")) {
        k += 1;
    }
    if ANGLE_UNITS.contains(&at(k)?) {
        return match close {
            Some(true) => Some((k + 1 - i, Measure::Kept)),
            _ => Some((k + 1 - i, Measure::Dropped)),
        };
    }
    if !UNITS.contains(&at(k)?) {
        return None;
    }
    k += 1;
    if at(k) == Some("away") {
        k += 1;
    }
    match at(k) {
        Some("from" | "of") if close == Some(true) => Some((k + 1 - i, Measure::Close)),
        Some("from" | "of") => Some((k + 1 - i, Measure::Far)),
        // A bare distance ("(more than 5 m)") qualifies a predicate named nearby.
        _ => Some((k - i, Measure::Dropped)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rw(s: &str) -> String {
        rewrite_measures(s.split_whitespace().map(str::to_string).collect()).join(" ")
    }

    #[test]
    fn measures_become_predicate_words() {
        assert_eq!(
            rw("it is at least 3 meters from the car"),
            "it is far from the car"
        );
        assert_eq!(rw("within 2 m of a person"), "close to a person");
        assert_eq!(
            rw("less than a meter away from the wall"),
            "close to the wall"
        );
        assert_eq!(rw("a couple of meters from the pole"), "far from the pole");
        assert_eq!(rw("3 people from the car"), "3 people from the car");
        assert_eq!(
            rw("far from the person more than 5 m ."),
            "far from the person ."
        );
        assert_eq!(rw("the slope is more than 10 degrees"), "the slope is");
        assert_eq!(rw("a 10 degree slope"), "a slope");
        assert_eq!(rw("less than 5 degrees"), "less than 5 degrees");
    }
}
