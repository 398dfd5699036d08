//! Syntax: `.syn` text → [`ast::Module`] with spans, plus comments and syntax diagnostics.
//!
//! The lalrpop-generated parser stays behind [`parse_file`] and [`parse_expr`]: nothing else
//! in the crate sees lalrpop types, so a future parser rewrite touches this module only.

pub mod ast;
pub mod lexer;

use lalrpop_util::{lalrpop_mod, ErrorRecovery, ParseError};

use crate::diagnostics::{codes, Diagnostic};
use crate::source::FileId;
use ast::{Expr, Item, Module};
use lexer::{Comment, CommentKind, Tok};

lalrpop_mod!(
    #[allow(
        clippy::all,
        clippy::pedantic,
        unused_parens,
        dead_code,
        unused_imports
    )]
    grammar,
    "/synapse.rs"
);

/// What parsing one file produced. The module is always there: definitions the parser
/// could not read appear as [`Item::Error`] and their problems in `diagnostics`.
#[derive(Debug, Clone)]
pub struct Parsed {
    pub module: Module,
    pub comments: Vec<Comment>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Parsed {
    /// The `//!` comments of the file, joined: what the module is about.
    pub fn module_doc(&self) -> Option<String> {
        let lines: Vec<&str> = self
            .comments
            .iter()
            .filter(|c| c.kind == CommentKind::ModuleDoc)
            .map(|c| c.text.trim())
            .collect();
        (!lines.is_empty()).then(|| lines.join("\n"))
    }
}

/// Parses a whole `.syn` file. Never panics, whatever the input.
pub fn parse_file(file: FileId, text: &str) -> Parsed {
    let lexed = lexer::lex(file, text);
    let mut diagnostics = lexed.diagnostics;
    if lexed.too_deep {
        // The tree would be deep enough to threaten the stack of every later pass.
        return Parsed {
            module: Module::default(),
            comments: lexed.comments,
            diagnostics,
        };
    }
    let mut recovered = Vec::new();
    let result = grammar::ModuleParser::new().parse(&mut recovered, lexed.tokens);
    let mut module = match result {
        Ok(module) => module,
        Err(error) => {
            diagnostics.push(parse_error(file, text, error));
            Module::default()
        }
    };
    // After an error the parser skips ahead and often trips again on the same line;
    // only the first report per line says something useful.
    let mut reported_lines: std::collections::HashSet<usize> = diagnostics
        .iter()
        .filter_map(|d| d.primary.as_ref())
        .map(|p| crate::source::line_column(text, p.span.start).0)
        .collect();
    for ErrorRecovery { error, .. } in recovered {
        let d = parse_error(file, text, error);
        let start = d.primary.as_ref().map(|p| p.span.start).unwrap_or(0);
        let (line, _) = crate::source::line_column(text, start);
        if reported_lines.insert(line) {
            diagnostics.push(d);
        }
    }
    attach_docs(&mut module, &lexed.comments);
    Parsed {
        module,
        comments: lexed.comments,
        diagnostics,
    }
}

/// Parses a single expression (the REPL's `:type EXPR`, an LSP hover on a snippet).
pub fn parse_expr(file: FileId, text: &str) -> Result<Expr, Vec<Diagnostic>> {
    let lexed = lexer::lex(file, text);
    if !lexed.diagnostics.is_empty() {
        return Err(lexed.diagnostics);
    }
    let mut recovered = Vec::new();
    match grammar::ExprParser::new().parse(&mut recovered, lexed.tokens) {
        Ok(expr) if recovered.is_empty() => Ok(expr),
        Ok(_) => Err(recovered
            .into_iter()
            .map(|r| parse_error(file, text, r.error))
            .collect()),
        Err(e) => Err(vec![parse_error(file, text, e)]),
    }
}

/// Whether `text` looks like the start of a definition rather than an expression; the
/// REPL uses it to choose the parser.
pub fn starts_definition(text: &str) -> bool {
    let first = text.split_whitespace().next().unwrap_or("");
    matches!(
        first,
        "import" | "domain" | "concept" | "builtin" | "preference" | "learned"
    ) || first.starts_with("///")
}

/// Doc comments are the `///` lines directly above a definition (blank lines allowed,
/// plain `//` comments in between end the block).
fn attach_docs(module: &mut Module, comments: &[Comment]) {
    let mut previous_end = 0;
    for item in &mut module.items {
        let span = item.span();
        let doc_lines: Vec<&str> = comments
            .iter()
            .filter(|c| c.span.start >= previous_end && c.span.end <= span.start)
            .fold(Vec::new(), |mut acc, c| {
                if c.kind == CommentKind::Doc {
                    acc.push(c.text.strip_prefix(' ').unwrap_or(&c.text));
                } else {
                    acc.clear();
                }
                acc
            });
        previous_end = span.end;
        let doc = (!doc_lines.is_empty()).then(|| doc_lines.join("\n"));
        match item {
            Item::Concept(c) => c.doc = doc,
            Item::Builtin(b) => b.doc = doc,
            Item::Preference(p) => p.doc = doc,
            Item::Learned(l) => l.doc = doc,
            _ => {}
        }
    }
}

fn parse_error(file: FileId, text: &str, error: ParseError<usize, Tok, ()>) -> Diagnostic {
    match error {
        ParseError::UnrecognizedEof { location, expected } => {
            let at = location.min(text.len());
            Diagnostic::error(
                codes::UNEXPECTED_EOF,
                "the file ends in the middle of a definition",
            )
            .at(
                file,
                at..at,
                format!("expected {} here", describe(&expected)),
            )
            .with_hint("finish the definition or remove the incomplete part")
        }
        ParseError::UnrecognizedToken {
            token: (start, tok, end),
            expected,
        } => unexpected_token(file, start..end, &tok, &expected),
        ParseError::ExtraToken {
            token: (start, tok, end),
        } => Diagnostic::error(codes::SYNTAX_ERROR, format!("unexpected {tok}")).at(
            file,
            start..end,
            "not expected here",
        ),
        ParseError::InvalidToken { location } => Diagnostic::error(
            codes::SYNTAX_ERROR,
            "this text is not a token",
        )
        .at(file, location..location + 1, "here"),
        ParseError::User { .. } => {
            Diagnostic::error(codes::SYNTAX_ERROR, "the parser rejected this file")
        }
    }
}

fn unexpected_token(
    file: FileId,
    span: std::ops::Range<usize>,
    tok: &Tok,
    expected: &[String],
) -> Diagnostic {
    let wanted = describe(expected);
    let mut d = Diagnostic::error(
        codes::SYNTAX_ERROR,
        format!("expected {wanted}, found {tok}"),
    )
    .at(file, span, format!("expected {wanted}"));
    let expects = |t: &str| expected.iter().any(|e| e == &format!("\"{t}\""));
    if expects("when") && expects("otherwise") {
        d = d.with_hint(
            "each rule reads `LABEL when CONDITION` or `LABEL otherwise`; \
             conditions are joined with `and` / `or`",
        );
    } else if matches!(tok, Tok::Ident(_)) && expects("(") && expects("=") {
        d = d.with_hint("parameters are written `(name: type, ...)`");
    } else if matches!(tok, Tok::RBrace | Tok::RParen) {
        d = d.with_hint("check that every opening bracket has its partner");
    }
    d
}

/// Turns lalrpop's list of expected terminals into prose: "`when`, `otherwise` or a name".
fn describe(expected: &[String]) -> String {
    let mut words: Vec<String> = expected
        .iter()
        .map(|e| match e.as_str() {
            "Ident" => "a name".to_string(),
            "HoleTok" => "a hole".to_string(),
            "NumberTok" | "QuantityTok" => "a number".to_string(),
            "Str" => "a string".to_string(),
            quoted => format!("`{}`", quoted.trim_matches('"')),
        })
        .collect();
    words.dedup();
    words.sort_by_key(|w| !w.starts_with("a "));
    match words.len() {
        0 => "something else".to_string(),
        1 => words.remove(0),
        n if n > 6 => {
            let shown = words[..5].join(", ");
            format!("{shown} or one of {} other tokens", n - 5)
        }
        _ => {
            let last = words.pop().unwrap_or_default();
            format!("{} or {}", words.join(", "), last)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ast::*;

    #[test]
    fn parses_a_preference() {
        let text = "preference p -> {a, b} {\n a when x > ?d in 0..3 and not y\n b otherwise\n}";
        let parsed = parse_file(0, text);
        assert!(parsed.diagnostics.is_empty(), "{:?}", parsed.diagnostics);
        let Item::Preference(p) = &parsed.module.items[0] else {
            panic!("not a preference")
        };
        assert_eq!(p.rules.len(), 2);
        assert!(p.rules[1].condition.is_none());
    }

    #[test]
    fn recovers_and_reports_every_broken_rule() {
        let text = "preference p -> {a, b} {\n a when x > \n b when (y\n b otherwise\n}\nconcept c = 1 +\n";
        let parsed = parse_file(0, text);
        assert!(parsed.diagnostics.len() >= 2, "{:?}", parsed.diagnostics);
    }

    #[test]
    fn doc_comments_attach_to_the_next_definition() {
        let text = "/// far\n/// away\nconcept c = true\n// not doc\nconcept d = false";
        let parsed = parse_file(0, text);
        let docs: Vec<Option<String>> = parsed
            .module
            .items
            .iter()
            .map(|i| match i {
                Item::Concept(c) => c.doc.clone(),
                _ => None,
            })
            .collect();
        assert_eq!(docs, vec![Some("far\naway".to_string()), None]);
    }
}
