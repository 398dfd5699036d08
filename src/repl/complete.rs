//! Completion of the word before the cursor: commands at the start of a line, then
//! names the session knows (concepts, builtins, classes, labels, holes, keywords).
//! File names after `:load`, `:scene`, `:demos` and `:save` are the terminal's job.

/// Whether the text before the cursor is a file argument (completed as a path).
pub fn wants_file(before: &str) -> bool {
    let first = before.split_whitespace().next().unwrap_or("");
    matches!(first, ":load" | ":scene" | ":demos" | ":save") && before.contains(' ')
}

/// Where the word before the cursor starts in `before`, and `(display, replacement)`
/// for each word of `words` it could be.
pub fn complete(words: &[String], before: &str) -> (usize, Vec<(String, String)>) {
    let start = before
        .char_indices()
        .rev()
        .find(|(_, c)| !(c.is_alphanumeric() || matches!(c, '_' | '?' | ':' | '!')))
        .map(|(i, c)| i + c.len_utf8())
        .unwrap_or(0);
    let word = &before[start..];
    if word.is_empty() {
        return (before.len(), Vec::new());
    }
    let at_line_start = before[..start].trim().is_empty();
    let candidates = words
        .iter()
        .filter(|w| w.starts_with(word) && (at_line_start || !w.starts_with(':')))
        .map(|w| {
            // A command is followed by its argument.
            let replacement = if w.starts_with(':') {
                format!("{w} ")
            } else {
                w.clone()
            };
            (w.clone(), replacement)
        })
        .collect();
    (start, candidates)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words() -> Vec<String> {
        [
            ":scene",
            ":save",
            ":show",
            "is_on",
            "is_in_the_way",
            "?d_person",
            "sidewalk",
        ]
        .iter()
        .map(|w| w.to_string())
        .collect()
    }

    #[test]
    fn completes_commands_names_and_holes() {
        let (start, c) = complete(&words(), ":sc");
        assert_eq!((start, c), (0, vec![(":scene".into(), ":scene ".into())]));
        let (start, c) = complete(&words(), "good when is_");
        assert_eq!(start, 10);
        assert_eq!(c.len(), 2);
        let (start, c) = complete(&words(), "distance_to(person) > ?d");
        assert_eq!(start, 22);
        assert_eq!(c, vec![("?d_person".into(), "?d_person".into())]);
        // Commands only at the start of a line.
        assert!(complete(&words(), "is_on(:s").1.is_empty());
        assert!(complete(&words(), "x ").1.is_empty());
        let (_, c) = complete(&words(), "é sid");
        assert_eq!(c, vec![("sidewalk".into(), "sidewalk".into())]);
    }

    #[test]
    fn file_arguments() {
        assert!(wants_file(":load ex"));
        assert!(!wants_file(":load"));
        assert!(!wants_file(":type x"));
    }
}
