//! Writing learned values back into a program's text.
//!
//! The rules keep their holes; anonymous `?` become their canonical names (`?_1`, …) so
//! that later edits cannot renumber them. The first `learned` block (with the doc comment
//! just above it) is replaced in place by one block listing each hole's value, its optimal
//! interval and the demonstrations it came from; any further blocks are removed; with no
//! block, the new one goes at the end of the file. Nothing else in the text changes — its
//! layout and comments are the author's — and the new block is in the formatter's layout.
//! Values of holes that were not learned this time (e.g. of another preference) are kept.
//! The result is re-checked before it is returned, so a caller never writes a program
//! that does not check.

use std::collections::BTreeMap;

use crate::check::types::Type;
use crate::diagnostics::{codes, Diagnostic};
use crate::format::format;
use crate::holes::HoleTable;
use crate::load::Compiled;
use crate::solve::Interval;
use crate::syntax::ast::Item;
use crate::syntax::{parse_file, Parsed};

/// One hole's learned value, in the hole's canonical unit.
#[derive(Debug, Clone, PartialEq)]
pub struct NewValue {
    pub value: f64,
    pub interval: Option<Interval>,
    /// Whether the interval is proven: the search finished and widened it fully (written
    /// `optimal`; otherwise `within`).
    pub proven: bool,
}

/// Returns the program text with `values` (by hole name, without `?`) written back.
pub fn write_back(
    compiled: &Compiled,
    values: &BTreeMap<String, NewValue>,
    source: &str,
    summary: &str,
) -> Result<String, Diagnostic> {
    let Some(parsed) = compiled.root_parsed() else {
        return Err(Diagnostic::error(
            codes::SOLVER_FAILED,
            "no program to write",
        ));
    };
    // A value that is not a number has no `.syn` spelling; writing anything else for it
    // would be a silent change of meaning.
    if let Some((name, _)) = values.iter().find(|(_, v)| v.value.is_nan()) {
        return Err(Diagnostic::error(
            codes::SOLVER_FAILED,
            format!("hole ?{name} has no numeric value (NaN), so nothing was written"),
        ));
    }
    let root = compiled.root();
    let text = compiled.sources.text(root);
    let holes = &compiled.checked.program.holes;
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    // Anonymous holes get their canonical names.
    for hole in holes.holes.iter().filter(|h| h.anonymous) {
        for (file, span) in &hole.uses {
            if *file == root {
                edits.push((span.start..span.start + 1, format!("?{}", hole.name)));
            }
        }
    }
    // The first old block makes way for the new one; the others go, with their doc comments.
    let block = formatted_block(&learned_block(holes, values, source, summary))?;
    let mut placed = false;
    for item in &parsed.module.items {
        if let Item::Learned(old) = item {
            let start = doc_start(parsed, text, old.span.start);
            let replacement = if placed {
                String::new()
            } else {
                block.trim_end().to_string()
            };
            placed = true;
            edits.push((start..old.span.end, replacement));
        }
    }
    edits.sort_by_key(|(r, _)| r.start);
    let mut out = String::with_capacity(text.len() + 512);
    let mut at = 0;
    for (range, replacement) in edits {
        if range.start < at {
            continue;
        }
        out.push_str(&text[at..range.start]);
        out.push_str(&replacement);
        at = range.end;
    }
    out.push_str(&text[at..]);
    if !placed && !block.is_empty() {
        let kept = out.trim_end_matches(['\n', ' ', '\t']).len();
        out.truncate(kept);
        out.push_str("\n\n");
        out.push_str(&block);
    }
    let check = crate::load::compile_str("learned.syn", &out);
    if check.has_errors() {
        // Imports relative to the file may not resolve from memory; only report
        // problems the rewrite could have caused.
        let ours = check.diagnostics.iter().any(|d| {
            d.is_error()
                && d.code != codes::UNKNOWN_IMPORT
                && d.code != codes::UNKNOWN_NAME
                && d.code != codes::UNKNOWN_CLASS
        });
        if ours {
            return Err(Diagnostic::error(
                codes::SOLVER_FAILED,
                "internal error: the learned program does not check",
            ));
        }
    }
    Ok(out)
}

/// The block in the formatter's layout (aligned columns), ending with one newline.
fn formatted_block(block: &str) -> Result<String, Diagnostic> {
    if block.is_empty() {
        return Ok(String::new());
    }
    format(&parse_file(0, block), block).ok_or_else(|| {
        Diagnostic::error(
            codes::SOLVER_FAILED,
            "internal error: the learned block does not parse",
        )
    })
}

/// Start of the `///` comment lines directly above `start` (or `start` itself).
fn doc_start(parsed: &Parsed, text: &str, start: usize) -> usize {
    let mut begin = start;
    for c in parsed.comments.iter().rev() {
        if c.span.end > begin {
            continue;
        }
        let between = &text[c.span.end..begin];
        if c.kind == crate::syntax::lexer::CommentKind::Doc
            && between.trim().is_empty()
            && between.matches('\n').count() <= 1
        {
            begin = c.span.start;
        } else {
            break;
        }
    }
    begin
}

fn learned_block(
    holes: &HoleTable,
    values: &BTreeMap<String, NewValue>,
    source: &str,
    summary: &str,
) -> String {
    let mut lines = Vec::new();
    for hole in &holes.holes {
        let (value, interval, proven) = match values.get(&hole.name) {
            Some(v) => (v.value, v.interval, v.proven),
            None => match &hole.learned {
                Some(l) => (
                    l.value,
                    l.optimal.map(|(lo, hi)| {
                        let (lo_closed, hi_closed) = l.optimal_closed.unwrap_or((true, true));
                        Interval {
                            lo,
                            hi,
                            lo_closed,
                            hi_closed,
                        }
                    }),
                    l.proven,
                ),
                None => continue,
            },
        };
        let unit = match hole.ty {
            Type::Meters => " m",
            Type::Degrees => " deg",
            _ => "",
        };
        // Six decimals read well, but a value at the very edge of its interval must not
        // be rounded out of it (that would change which demonstrations it satisfies).
        let written = match interval {
            Some(i) if !i.contains(number(value).parse().unwrap_or(f64::NAN)) => format!("{value}"),
            _ => number(value),
        };
        let mut line = format!("    ?{} = {written}{unit}", hole.name);
        if let Some(i) = interval {
            line.push(' ');
            line.push_str(&interval_text(&i, proven));
        }
        lines.push(line);
    }
    if lines.is_empty() {
        return String::new();
    }
    let quoted = source.replace('\\', "/").replace('"', "'");
    format!(
        "/// {summary}\nlearned from \"{quoted}\" {{\n{}\n}}\n",
        lines.join("\n")
    )
}

/// A learned interval as the learned block writes it: `optimal [1.9 .. 2.4)`, or
/// `within …` when not proven (see [`range_word`]).
pub fn interval_text(i: &Interval, proven: bool) -> String {
    format!(
        "{} {}{} .. {}{}",
        range_word(proven),
        if i.lo_closed { "[" } else { "(" },
        number(i.lo),
        number(i.hi),
        if i.hi_closed { "]" } else { ")" }
    )
}

/// The word before a learned interval: `optimal` when the search proved it, `within` when
/// a time limit cut the search (the range keeps the best objective found).
pub fn range_word(proven: bool) -> &'static str {
    if proven {
        "optimal"
    } else {
        "within"
    }
}

/// A number as `.syn` text: short, exact enough, `inf` for infinity. NaN (a feature with
/// no value) shows as `NaN`, which no program can contain: it is never written to a
/// file ([`write_back`] refuses it), only shown.
pub fn number(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v.is_nan() {
        return "NaN".into();
    }
    let rounded = (v * 1e6).round() / 1e6;
    let s = format!("{rounded}");
    if s.contains('e') {
        format!("{rounded:.6}")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;

    #[test]
    fn writes_values_and_names_anonymous_holes() {
        let text = "domain { objects car terrains road }\n\npreference p -> {ok, no} {\n    ok when distance_to(car) > ? and slope < ?s\n    no otherwise\n}\n\n/// old\nlearned {\n    ?s = 1 deg\n}\n";
        let c = compile_str("p.syn", text);
        assert!(!c.has_errors());
        let mut values = BTreeMap::new();
        values.insert(
            "_1".to_string(),
            NewValue {
                value: 2.5,
                interval: Some(Interval {
                    lo: 2.0,
                    hi: 3.0,
                    lo_closed: false,
                    hi_closed: true,
                }),
                proven: true,
            },
        );
        let out = write_back(&c, &values, "demos.toml", "Learned from 3 demonstrations.").unwrap();
        assert!(out.contains("distance_to(car) > ?_1"), "{out}");
        assert!(out.contains("?_1 = 2.5 m optimal (2 .. 3]"), "{out}");
        // A value the time limit cut is written `within`, and reads back as not proven.
        values.get_mut("_1").unwrap().proven = false;
        let cut = write_back(&c, &values, "demos.toml", "Cut.").unwrap();
        assert!(cut.contains("?_1 = 2.5 m within (2 .. 3]"), "{cut}");
        let again = compile_str("p.syn", &cut);
        assert!(!again.has_errors(), "{:?}", again.diagnostics);
        let learned = again
            .checked
            .program
            .holes
            .holes
            .iter()
            .find_map(|h| h.learned.as_ref());
        assert!(learned.is_some_and(|l| !l.proven), "{cut}");
        assert!(out.contains("?s  = 1 deg"), "{out}");
        assert!(!out.contains("/// old"), "{out}");
        let again = compile_str("p.syn", &out);
        assert!(!again.has_errors());
        assert_eq!(
            again
                .checked
                .program
                .holes
                .by_name("_1")
                .unwrap()
                .learned
                .as_ref()
                .unwrap()
                .value,
            2.5
        );
    }
}
