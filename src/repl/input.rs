//! When is typed input complete? The terminal front end asks this on every Enter to
//! decide between running the input and continuing on a new line.
//!
//! Input continues while a bracket is open, while a `preference`/`domain`/`learned`
//! definition has not closed its block, or while the last line ends in the middle of a
//! rule (`and`, `or`, `not`, `when`, an operator, `=`, `->`, a comma). Commands (`:…`) are
//! one line. Two empty lines in a row always end the input, so nothing can trap the user
//! in continuation lines; the parser then reports what is missing.

/// Whether `text` should be run now (true) or continued on another line (false).
pub fn is_complete(text: &str) -> bool {
    let trimmed = text.trim_start();
    if trimmed.is_empty() || trimmed.starts_with(':') {
        return true;
    }
    if text.ends_with("\n\n") || text.ends_with("\r\n\r\n") {
        return true;
    }
    let scan = scan(text);
    if scan.depth > 0 || scan.open_string {
        return false;
    }
    let first = trimmed.split_whitespace().next().unwrap_or("");
    let blocks_needed = match first {
        "preference" => 2,
        "domain" | "learned" => 1,
        _ => 0,
    };
    if scan.closed_top_level_blocks < blocks_needed {
        return false;
    }
    if first == "concept" && !scan.code.contains('=') {
        return false;
    }
    !ends_mid_rule(&scan.code)
}

struct Scan {
    depth: usize,
    open_string: bool,
    closed_top_level_blocks: usize,
    /// The text without comments and string contents.
    code: String,
}

fn scan(text: &str) -> Scan {
    let mut depth = 0usize;
    let mut closed = 0usize;
    let mut code = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let mut in_string = false;
    while let Some(c) = chars.next() {
        if in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => {
                    in_string = false;
                    code.push('"');
                }
                '\n' => {
                    // Strings cannot span lines: the lexer reports it; do not wait.
                    in_string = false;
                    code.push('\n');
                }
                _ => {}
            }
            continue;
        }
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        code.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                in_string = true;
                code.push('"');
            }
            '(' | '{' | '[' => {
                depth += 1;
                code.push(c);
            }
            ')' | ']' => {
                depth = depth.saturating_sub(1);
                code.push(c);
            }
            '}' => {
                if depth == 1 {
                    closed += 1;
                }
                depth = depth.saturating_sub(1);
                code.push(c);
            }
            _ => code.push(c),
        }
    }
    Scan {
        depth,
        open_string: in_string,
        closed_top_level_blocks: closed,
        code,
    }
}

fn ends_mid_rule(code: &str) -> bool {
    let last = code.trim_end();
    const WORDS: [&str; 6] = ["and", "or", "not", "when", "if", "then"];
    const SYMBOLS: [&str; 13] = [
        "=", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/", "->", ",",
    ];
    let word = last
        .rsplit(|c: char| !(c.is_alphanumeric() || c == '_'))
        .next()
        .unwrap_or("");
    if WORDS.contains(&word) {
        return true;
    }
    // `else` ends a line only when the expression continues below it.
    if word == "else" {
        return true;
    }
    SYMBOLS.iter().any(|s| last.ends_with(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_and_expressions_are_one_line() {
        assert!(is_complete(":load examples/dropoff.syn"));
        assert!(is_complete(":type distance_to(car"));
        assert!(is_complete("distance_to(car) at 3 4"));
        assert!(is_complete(""));
    }

    #[test]
    fn open_brackets_continue() {
        assert!(!is_complete("distance_to(car"));
        assert!(!is_complete("preference p -> {a, b} {\n a when x"));
        assert!(is_complete("preference p -> {a, b} {\n a otherwise\n}"));
        assert!(!is_complete("preference p -> {a, b}"));
        assert!(!is_complete("domain"));
        assert!(is_complete("domain { objects car }"));
    }

    #[test]
    fn unfinished_rules_continue() {
        assert!(!is_complete("concept c = is_on(tiles) and"));
        assert!(!is_complete("concept c ="));
        assert!(!is_complete("concept c"));
        assert!(is_complete(
            "concept c = is_on(tiles) and not is_in_the_way()"
        ));
    }

    #[test]
    fn brackets_in_comments_and_strings_do_not_count() {
        assert!(is_complete("concept c = true // (unclosed"));
        assert!(is_complete(":demo 1 2 good \"a (b\""));
        assert!(is_complete("learned from \"x{\" { ?d = 1 m }"));
    }

    #[test]
    fn two_empty_lines_always_end_the_input() {
        assert!(is_complete("concept c = (((\n\n"));
    }
}
