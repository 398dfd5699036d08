//! The logos lexer: `.syn` text → tokens with byte spans, comments kept aside.
//!
//! Comments are not tokens for the parser, but the formatter needs them, so
//! [`lex`] returns them separately as [`Comment`]s. Lexical mistakes are reported as
//! diagnostics and the offending bytes skipped, so that one file reports everything.
//!
//! The lexer also bounds how deeply a program can nest (brackets, `not`, `if`, unary
//! minus): every later stage walks the tree recursively, and a hostile file with a
//! million `(` must get a diagnostic, not a stack overflow.

use logos::Logos;
use std::fmt;

use crate::diagnostics::{codes, Diagnostic};
use crate::source::FileId;
use crate::syntax::ast::Unit;

/// Deepest nesting a single definition may have. Real programs stay below ten.
pub const MAX_NESTING: usize = 128;

#[derive(Logos, Debug, Clone, PartialEq)]
#[logos(skip r"[ \t\r\n\f]+")]
pub enum Tok {
    #[token("import")]
    Import,
    #[token("domain")]
    Domain,
    #[token("objects")]
    Objects,
    #[token("terrains")]
    Terrains,
    #[token("concept")]
    Concept,
    #[token("builtin")]
    Builtin,
    #[token("preference")]
    Preference,
    #[token("when")]
    When,
    #[token("otherwise")]
    Otherwise,
    #[token("and")]
    And,
    #[token("or")]
    Or,
    #[token("not")]
    Not,
    #[token("if")]
    If,
    #[token("then")]
    Then,
    #[token("else")]
    Else,
    #[token("in")]
    In,
    #[token("learned")]
    Learned,
    #[token("from")]
    From,
    #[token("optimal")]
    Optimal,
    /// `within`: a learned interval the search did not prove optimal (a time limit).
    #[token("within")]
    Within,
    #[token("true")]
    True,
    #[token("false")]
    False,
    #[token("inf")]
    Inf,

    #[regex(r"[A-Za-z_][A-Za-z0-9_]*", |lex| lex.slice().to_string())]
    Ident(String),
    /// `?name` or `?` (anonymous); the payload is the name without `?`.
    #[regex(r"\?[A-Za-z0-9_]*", |lex| lex.slice()[1..].to_string())]
    Hole(String),
    #[regex(r"[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?", |lex| lex.slice().to_string())]
    Number(String),
    /// A number followed by a unit (`2.5 m`); made by [`lex`] from two raw tokens.
    Quantity((String, Unit)),
    #[regex(r#""([^"\\\n]|\\.)*""#, |lex| { let s = lex.slice(); s[1..s.len()-1].to_string() })]
    Str(String),

    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("[")]
    LBracket,
    #[token("]")]
    RBracket,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token(",")]
    Comma,
    #[token(":")]
    Colon,
    #[token("->")]
    Arrow,
    #[token("|")]
    Pipe,
    #[token("..")]
    DotDot,
    #[token("<")]
    Lt,
    #[token("<=")]
    Le,
    #[token(">")]
    Gt,
    #[token(">=")]
    Ge,
    #[token("==")]
    EqEq,
    #[token("!=")]
    Ne,
    #[token("=")]
    Assign,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,

    #[regex(r"//[^\n]*", allow_greedy = true)]
    Comment,
}

impl fmt::Display for Tok {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Tok::Ident(name) => return write!(f, "name `{name}`"),
            Tok::Hole(name) => return write!(f, "hole `?{name}`"),
            Tok::Number(n) => return write!(f, "number `{n}`"),
            Tok::Quantity((n, u)) => return write!(f, "number `{n} {}`", u.suffix()),
            Tok::Str(s) => return write!(f, "string \"{s}\""),
            Tok::Comment => "comment",
            other => return write!(f, "`{}`", other.text()),
        };
        f.write_str(s)
    }
}

impl Tok {
    /// The token's source text, for fixed tokens.
    pub fn text(&self) -> &'static str {
        match self {
            Tok::Import => "import",
            Tok::Domain => "domain",
            Tok::Objects => "objects",
            Tok::Terrains => "terrains",
            Tok::Concept => "concept",
            Tok::Builtin => "builtin",
            Tok::Preference => "preference",
            Tok::When => "when",
            Tok::Otherwise => "otherwise",
            Tok::And => "and",
            Tok::Or => "or",
            Tok::Not => "not",
            Tok::If => "if",
            Tok::Then => "then",
            Tok::Else => "else",
            Tok::In => "in",
            Tok::Learned => "learned",
            Tok::From => "from",
            Tok::Optimal => "optimal",
            Tok::Within => "within",
            Tok::True => "true",
            Tok::False => "false",
            Tok::Inf => "inf",
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBracket => "[",
            Tok::RBracket => "]",
            Tok::LBrace => "{",
            Tok::RBrace => "}",
            Tok::Comma => ",",
            Tok::Colon => ":",
            Tok::Arrow => "->",
            Tok::Pipe => "|",
            Tok::DotDot => "..",
            Tok::Lt => "<",
            Tok::Le => "<=",
            Tok::Gt => ">",
            Tok::Ge => ">=",
            Tok::EqEq => "==",
            Tok::Ne => "!=",
            Tok::Assign => "=",
            Tok::Plus => "+",
            Tok::Minus => "-",
            Tok::Star => "*",
            Tok::Slash => "/",
            Tok::Ident(_)
            | Tok::Hole(_)
            | Tok::Number(_)
            | Tok::Quantity(..)
            | Tok::Str(_)
            | Tok::Comment => "",
        }
    }

    /// Starts a top-level definition (used to bound nesting per definition).
    fn starts_item(&self) -> bool {
        matches!(
            self,
            Tok::Import
                | Tok::Domain
                | Tok::Concept
                | Tok::Builtin
                | Tok::Preference
                | Tok::Learned
        )
    }
}

/// What kind of comment: `//`, `///` (documents the next definition) or `//!` (the module).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommentKind {
    Line,
    Doc,
    ModuleDoc,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Comment {
    pub kind: CommentKind,
    /// The text after the `//`, `///` or `//!` marker.
    pub text: String,
    pub span: std::ops::Range<usize>,
}

/// A token with its byte span, as lalrpop wants it.
pub type Spanned = (usize, Tok, usize);

/// The lexer's result: tokens for the parser, comments for the formatter and doc
/// extraction, and diagnostics for the bytes it could not read.
pub struct Lexed {
    pub tokens: Vec<Spanned>,
    pub comments: Vec<Comment>,
    pub diagnostics: Vec<Diagnostic>,
    /// Set when nesting exceeded [`MAX_NESTING`]: the parser must not run.
    pub too_deep: bool,
}

pub fn lex(file: FileId, text: &str) -> Lexed {
    let mut tokens = Vec::new();
    let mut comments = Vec::new();
    let mut diagnostics = Vec::new();
    let mut depth = NestingGuard::default();
    let mut lexer = Tok::lexer(text);
    while let Some(result) = lexer.next() {
        let span = lexer.span();
        match result {
            Ok(Tok::Comment) => comments.push(comment(lexer.slice(), span)),
            Ok(tok) => {
                if depth.observe(&tok) && !depth.reported {
                    depth.reported = true;
                    diagnostics.push(
                        Diagnostic::error(
                            codes::NESTING_TOO_DEEP,
                            format!("this definition nests more than {MAX_NESTING} levels deep"),
                        )
                        .at(file, span.clone(), "nesting limit reached here")
                        .with_hint("split the expression into smaller concepts"),
                    );
                }
                tokens.push((span.start, tok, span.end));
            }
            Err(()) => {
                // A run of unreadable characters (`&&`, `≤≤`) is one mistake.
                if let Some(last) = diagnostics.last_mut() {
                    if let Some(primary) = last.primary.as_mut() {
                        if last.code == codes::UNEXPECTED_CHARACTER
                            && primary.span.end == span.start
                        {
                            primary.span.end = span.end;
                            continue;
                        }
                    }
                }
                diagnostics.push(lex_error(file, text, span))
            }
        }
    }
    let tokens = attach_units(file, text, tokens, &mut diagnostics);
    Lexed {
        tokens,
        comments,
        diagnostics,
        too_deep: depth.reported,
    }
}

/// Joins a number and the unit after it on the same line (`2.5 m`, `10deg`) into one
/// [`Tok::Quantity`]. Doing it here rather than in the grammar keeps the grammar LR(1):
/// a rule may end in a number and the next rule start with a label name.
fn attach_units(
    file: FileId,
    text: &str,
    raw: Vec<Spanned>,
    diagnostics: &mut Vec<Diagnostic>,
) -> Vec<Spanned> {
    let mut out: Vec<Spanned> = Vec::with_capacity(raw.len());
    let mut iter = raw.into_iter().peekable();
    while let Some((start, tok, end)) = iter.next() {
        let Tok::Number(number) = tok else {
            out.push((start, tok, end));
            continue;
        };
        if !number.parse::<f64>().is_ok_and(f64::is_finite) {
            diagnostics.push(
                Diagnostic::error(
                    codes::INVALID_NUMBER,
                    format!("`{number}` is too large to be a number"),
                )
                .at(file, start..end, "out of range")
                .with_hint("write `inf` for an unbounded value"),
            );
        }
        if let Some((ustart, Tok::Ident(word), uend)) = iter.peek() {
            let between = text.get(end..*ustart).unwrap_or("\n");
            let same_line = !between.contains('\n');
            if same_line {
                if let Some(unit) = Unit::from_suffix(word) {
                    let uend = *uend;
                    iter.next();
                    out.push((start, Tok::Quantity((number, unit)), uend));
                    continue;
                }
                if *ustart == end {
                    diagnostics.push(
                        Diagnostic::error(
                            codes::UNKNOWN_UNIT,
                            format!("`{word}` is not a unit synapse knows"),
                        )
                        .at(file, *ustart..*uend, "unknown unit")
                        .with_hint("distances are written in `m` or `cm`, angles in `deg`"),
                    );
                    iter.next();
                }
            }
        }
        out.push((start, Tok::Number(number), end));
    }
    out
}

fn comment(slice: &str, span: std::ops::Range<usize>) -> Comment {
    let (kind, text) = if let Some(rest) = slice.strip_prefix("///") {
        if rest.starts_with('/') {
            (CommentKind::Line, &slice[2..])
        } else {
            (CommentKind::Doc, rest)
        }
    } else if let Some(rest) = slice.strip_prefix("//!") {
        (CommentKind::ModuleDoc, rest)
    } else {
        (CommentKind::Line, &slice[2..])
    };
    Comment {
        kind,
        text: text.trim_end().to_string(),
        span,
    }
}

/// A diagnostic for bytes no token matches, anticipating the usual mistakes.
fn lex_error(file: FileId, text: &str, span: std::ops::Range<usize>) -> Diagnostic {
    let slice = text.get(span.clone()).unwrap_or("");
    if slice.starts_with('"') {
        return Diagnostic::error(codes::UNTERMINATED_STRING, "this string is never closed")
            .at(file, span, "string starts here")
            .with_hint("add a closing `\"` before the end of the line");
    }
    let ch = slice.chars().next().unwrap_or('?');
    let (message, hint) = match ch {
        '&' => (
            "`&` is not an operator in synapse".to_string(),
            Some("write `and` to combine conditions"),
        ),
        '|' => (
            "`||` is not an operator in synapse".to_string(),
            Some("write `or` to combine conditions"),
        ),
        '!' => (
            "`!` is not an operator in synapse".to_string(),
            Some("write `not` to negate a condition, or `!=` for inequality"),
        ),
        '≤' | '≥' | '≠' => (
            format!("`{ch}` is not an operator in synapse"),
            Some("write `<=`, `>=` or `!=`"),
        ),
        '“' | '”' => (
            format!("`{ch}` is a typographic quote"),
            Some("use a plain `\"`"),
        ),
        '.' => (
            "a lone `.` is not valid here".to_string(),
            Some("numbers need a digit before the point (`0.5`); ranges are written `lo..hi`"),
        ),
        _ => (
            format!("unexpected character `{}`", ch.escape_debug()),
            None,
        ),
    };
    let mut d = Diagnostic::error(codes::UNEXPECTED_CHARACTER, message).at(
        file,
        span,
        "not part of any token",
    );
    if let Some(h) = hint {
        d = d.with_hint(h);
    }
    d
}

/// Tracks an upper bound of the nesting depth of the current definition.
///
/// Brackets nest. So do prefix operators (`not`, unary `-`) and arithmetic (`a + b + c`
/// is a left-leaning tree), but only up to the end of their operand: a connective (`and`,
/// `or`), a comparison, a comma, `then`, `else` or a new rule closes them, which the count
/// of the current bracket level forgets. `if` counts until its rule ends or its bracket
/// closes. So a preference of 500 rules with a `not` each is not "500 deep", while
/// `not not … x`, `a + b + …` and `if … else if …` chains are counted in full.
#[derive(Default)]
struct NestingGuard {
    brackets: usize,
    /// Open operators per bracket level (index 0: outside every bracket), and their sum.
    levels: Vec<Level>,
    open: usize,
    reported: bool,
}

#[derive(Default, Clone, Copy)]
struct Level {
    operators: usize,
    ifs: usize,
}

impl NestingGuard {
    fn level(&mut self) -> &mut Level {
        if self.levels.is_empty() {
            self.levels.push(Level::default());
        }
        self.levels.last_mut().expect("a level was just pushed")
    }

    /// Forgets the operators of the current level (their operands ended).
    fn close_operators(&mut self) {
        let level = self.level();
        let closed = std::mem::take(&mut level.operators);
        self.open -= closed;
    }

    /// Returns true when the bound exceeds [`MAX_NESTING`].
    fn observe(&mut self, tok: &Tok) -> bool {
        match tok {
            Tok::LParen | Tok::LBrace | Tok::LBracket => {
                self.level();
                self.brackets += 1;
                self.levels.push(Level::default());
            }
            Tok::RParen | Tok::RBrace | Tok::RBracket => {
                self.brackets = self.brackets.saturating_sub(1);
                if self.levels.len() > 1 {
                    let closed = self.levels.pop().expect("more than one level");
                    self.open -= closed.operators + closed.ifs;
                }
            }
            Tok::Not | Tok::Minus | Tok::Plus | Tok::Star | Tok::Slash => {
                self.level().operators += 1;
                self.open += 1;
            }
            Tok::If => {
                self.level().ifs += 1;
                self.open += 1;
            }
            Tok::And
            | Tok::Or
            | Tok::Comma
            | Tok::Then
            | Tok::Else
            | Tok::Lt
            | Tok::Le
            | Tok::Gt
            | Tok::Ge
            | Tok::EqEq
            | Tok::Ne
            | Tok::Assign => self.close_operators(),
            Tok::When | Tok::Otherwise => {
                self.close_operators();
                let level = self.level();
                let ifs = std::mem::take(&mut level.ifs);
                self.open -= ifs;
            }
            t if t.starts_item() && self.brackets == 0 => {
                self.levels.clear();
                self.open = 0;
            }
            _ => {}
        }
        self.brackets + self.open > MAX_NESTING
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<Tok> {
        lex(0, text).tokens.into_iter().map(|(_, t, _)| t).collect()
    }

    #[test]
    fn lexes_holes_numbers_and_units() {
        assert_eq!(
            kinds("?d_person ? 2.5 m"),
            vec![
                Tok::Hole("d_person".into()),
                Tok::Hole(String::new()),
                Tok::Quantity(("2.5".into(), Unit::Meters))
            ]
        );
    }

    #[test]
    fn separates_comment_kinds() {
        let lexed = lex(0, "//! module\n/// doc\n// plain\n//// also plain\nx");
        let k: Vec<_> = lexed.comments.iter().map(|c| c.kind).collect();
        assert_eq!(
            k,
            vec![
                CommentKind::ModuleDoc,
                CommentKind::Doc,
                CommentKind::Line,
                CommentKind::Line
            ]
        );
        assert_eq!(lexed.comments[1].text, " doc");
    }

    #[test]
    fn deep_nesting_is_reported_once() {
        let text = "(".repeat(10_000);
        let lexed = lex(0, &text);
        assert!(lexed.too_deep);
        assert_eq!(lexed.diagnostics.len(), 1);
    }

    #[test]
    fn operators_nest_only_within_their_operand() {
        // 500 rules with a `not` and a sum each: wide, not deep.
        let rules: String = (0..500)
            .map(|i| format!("    a when not x > ?h{i} + 1 and not (y < 2 or not z)\n"))
            .collect();
        let wide = format!("preference p -> {{a, b}} {{\n{rules}    b otherwise\n}}\n");
        assert!(!lex(0, &wide).too_deep);
        // Chains that really nest are counted in full.
        for deep in [
            format!("concept c() -> bool = {}x", "not ".repeat(200)),
            format!("concept c() -> num = 1{}", " + 1".repeat(200)),
            format!("concept c() -> num = {}0", "if x then 1 else ".repeat(200)),
        ] {
            assert!(lex(0, &deep).too_deep, "{}", &deep[..40]);
        }
    }

    #[test]
    fn units_join_numbers_on_the_same_line() {
        assert_eq!(
            kinds("2.5 m 10deg 3\nm"),
            vec![
                Tok::Quantity(("2.5".into(), Unit::Meters)),
                Tok::Quantity(("10".into(), Unit::Degrees)),
                Tok::Number("3".into()),
                Tok::Ident("m".into())
            ]
        );
        let lexed = lex(0, "2km");
        assert_eq!(lexed.diagnostics[0].code, codes::UNKNOWN_UNIT);
    }

    #[test]
    fn ranges_lex_as_dotdot() {
        assert_eq!(
            kinds("0..30"),
            vec![
                Tok::Number("0".into()),
                Tok::DotDot,
                Tok::Number("30".into())
            ]
        );
    }
}
