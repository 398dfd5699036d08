//! Tokenisation and normalisation of a sentence.
//!
//! Takes free text and produces lowercase word tokens plus two punctuation tokens:
//! [`COMMA`] (for `,`, `;`, `:`) and [`STOP`] (for `.`, `!`, `?`). Contractions are expanded
//! ("it's"/"its" → "it is", "isn't" → "is not", "nobody" → "no anybody"), possessive `'s`
//! is dropped, hyphens split words ("close-by" → "close by"). Invariant: no token is empty
//! and no token contains whitespace; the function never fails.

/// The token standing for a clause-internal punctuation mark.
pub const COMMA: &str = ",";
/// The token standing for the end of a sentence.
pub const STOP: &str = ".";

/// Splits `sentence` into normalised tokens.
pub fn tokenize(sentence: &str) -> Vec<String> {
    let mut raw: Vec<String> = Vec::new();
    let mut word = String::new();
    let chars: Vec<char> = sentence.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        let c = match c {
            '\u{2019}' | '\u{2018}' | '`' => '\'',
            other => other,
        };
        if c.is_alphanumeric() || c == '\'' {
            word.extend(c.to_lowercase());
            continue;
        }
        // A decimal point inside a number stays part of it ("2.5").
        let between_digits = c == '.'
            && word.chars().last().is_some_and(|d| d.is_ascii_digit())
            && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit());
        if between_digits {
            word.push('.');
            continue;
        }
        flush(&mut word, &mut raw);
        match c {
            ',' | ';' | ':' => raw.push(COMMA.to_string()),
            '.' | '!' | '?' => raw.push(STOP.to_string()),
            _ => {}
        }
    }
    flush(&mut word, &mut raw);
    // "no one" is the two-word form of "nobody".
    for i in 1..raw.len() {
        if raw[i] == "one" && raw[i - 1] == "no" {
            raw[i] = "anybody".to_string();
        }
    }
    raw
}

fn flush(word: &mut String, out: &mut Vec<String>) {
    if word.is_empty() {
        return;
    }
    let w = std::mem::take(word);
    let w = w.trim_matches('\'');
    if w.is_empty() {
        return;
    }
    for expanded in expand(w) {
        out.push(expanded.to_string());
    }
}

/// Expands one lowercase word (apostrophes kept) into normalised tokens.
fn expand(w: &str) -> Vec<String> {
    let fixed: &[&str] = match w {
        // In explanations "its" is nearly always a misspelt "it's" ("its on a sidewalk").
        "it's" | "its" => &["it", "is"],
        "that's" | "thats" => &["that", "is"],
        "there's" | "theres" => &["there", "is"],
        "here's" => &["here", "is"],
        "what's" => &["what", "is"],
        "isn't" | "isnt" => &["is", "not"],
        "aren't" | "arent" => &["are", "not"],
        "wasn't" | "wasnt" => &["was", "not"],
        "weren't" => &["were", "not"],
        "doesn't" | "doesnt" => &["does", "not"],
        "don't" | "dont" => &["do", "not"],
        "didn't" | "didnt" => &["did", "not"],
        "can't" | "cant" | "cannot" => &["can", "not"],
        "won't" | "wont" => &["will", "not"],
        "wouldn't" => &["would", "not"],
        "shouldn't" => &["should", "not"],
        "i'm" => &["i", "am"],
        "nobody" | "noone" => &["no", "anybody"],
        // "nothing in the way" is "not in the way".
        "nothing" => &["no"],
        _ => &[],
    };
    if !fixed.is_empty() {
        return fixed.iter().map(|s| s.to_string()).collect();
    }
    let w = w.strip_suffix("'s").unwrap_or(w);
    let w: String = w.chars().filter(|&c| c != '\'').collect();
    if w.is_empty() {
        Vec::new()
    } else {
        vec![w]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_punctuation_and_expands_contractions() {
        assert_eq!(
            tokenize("Its safe, isn't it? The car's 2.5 m close-by."),
            vec![
                "it", "is", "safe", ",", "is", "not", "it", ".", "the", "car", "2.5", "m", "close",
                "by", "."
            ]
        );
    }

    #[test]
    fn curly_apostrophes_and_no_one() {
        assert_eq!(
            tokenize("It\u{2019}s nobody"),
            vec!["it", "is", "no", "anybody"]
        );
    }
}
