//! The canonical formatter: parsed module + comments → canonical `.syn` text.
//!
//! Layout rules: one blank line between definitions (consecutive imports and builtins
//! stay together); four-space indentation; rule labels padded so that `when` lines up;
//! lines longer than [`WIDTH`] break before `and`/`or`, continuation lines aligned with
//! the start of the condition. Numbers keep the text they were written with.
//!
//! Comments are never lost: a comment on the line of a construct stays at the end of
//! that line; any other comment is printed on its own line before the next construct
//! (rule, learned value, domain section or definition). Formatting its own output
//! changes nothing (tested on every example and on generated programs).

use crate::syntax::ast::*;
use crate::syntax::lexer::{Comment, CommentKind};
use crate::syntax::Parsed;

/// Preferred maximum line width.
pub const WIDTH: usize = 100;

/// Formats a parsed file. Returns `None` when the file has syntax errors: a formatter
/// must not guess what broken text meant.
pub fn format(parsed: &Parsed, text: &str) -> Option<String> {
    if parsed.diagnostics.iter().any(|d| d.is_error()) {
        return None;
    }
    let mut p = Printer {
        out: String::new(),
        text,
        comments: &parsed.comments,
        next: 0,
    };
    p.module(&parsed.module);
    Some(p.out)
}

struct Printer<'a> {
    out: String,
    text: &'a str,
    comments: &'a [Comment],
    next: usize,
}

impl<'a> Printer<'a> {
    fn module(&mut self, module: &Module) {
        // Module docs come first, wherever they were.
        let module_docs: Vec<&Comment> = self
            .comments
            .iter()
            .filter(|c| c.kind == CommentKind::ModuleDoc)
            .collect();
        for c in &module_docs {
            self.out.push_str(&format!("//!{}\n", c.text));
        }
        let mut previous: Option<&Item> = None;
        for item in &module.items {
            let separate = match (previous, item) {
                (None, _) => !module_docs.is_empty(),
                (Some(Item::Import(_)), Item::Import(_)) => false,
                _ => true,
            };
            if separate {
                self.out.push('\n');
            }
            let start = item.span().start;
            self.leading(start, 0);
            self.item(item);
            self.trailing(item.span().end);
            self.out.push('\n');
            previous = Some(item);
        }
        // Comments after the last definition.
        let rest = self.pending(usize::MAX);
        if !rest.is_empty() {
            if !module.items.is_empty() {
                self.out.push('\n');
            }
            for c in rest {
                self.comment_line(c, 0);
            }
        }
        while self.out.ends_with("\n\n") {
            self.out.pop();
        }
        if self.out.starts_with('\n') {
            self.out.remove(0);
        }
    }

    /// Comments before `offset` not printed yet (module docs are printed up front).
    fn pending(&mut self, offset: usize) -> Vec<&'a Comment> {
        let mut out = Vec::new();
        while let Some(c) = self.comments.get(self.next) {
            if c.span.start >= offset {
                break;
            }
            self.next += 1;
            if c.kind != CommentKind::ModuleDoc {
                out.push(c);
            }
        }
        out
    }

    fn leading(&mut self, offset: usize, indent: usize) {
        let comments = self.pending(offset);
        for (i, c) in comments.iter().enumerate() {
            self.comment_line(c, indent);
            // Keep one blank line where the author left one after a comment block.
            let next_start = comments.get(i + 1).map(|n| n.span.start).unwrap_or(offset);
            let gap = self.text.get(c.span.end..next_start).unwrap_or("");
            if gap.matches('\n').count() >= 2 {
                self.out.push('\n');
            }
        }
    }

    fn comment_line(&mut self, c: &Comment, indent: usize) {
        let marker = match c.kind {
            CommentKind::Line => "//",
            CommentKind::Doc => "///",
            CommentKind::ModuleDoc => "//!",
        };
        self.out.push_str(&" ".repeat(indent));
        self.out.push_str(marker);
        self.out.push_str(&c.text);
        self.out.push('\n');
    }

    /// A comment that starts on the line where a construct ends stays on that line.
    fn trailing(&mut self, end: usize) {
        while let Some(c) = self.comments.get(self.next) {
            let gap = self.text.get(end..c.span.start).unwrap_or("\n");
            if c.span.start < end || gap.contains('\n') || !gap.trim().is_empty() {
                break;
            }
            self.next += 1;
            let marker = match c.kind {
                CommentKind::Doc => "///",
                CommentKind::ModuleDoc => "//!",
                CommentKind::Line => "//",
            };
            self.out.push_str(&format!("  {marker}{}", c.text));
        }
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Import(i) => match &i.target {
                ImportTarget::Library(n) => self.out.push_str(&format!("import {}", n.name)),
                ImportTarget::Path(p, _) => self.out.push_str(&format!("import \"{p}\"")),
            },
            Item::Domain(d) => self.domain(d),
            Item::Concept(c) => self.concept(c),
            Item::Builtin(b) => {
                let params = if b.params.is_empty() {
                    String::new()
                } else {
                    params(&b.params)
                };
                self.out.push_str(&format!(
                    "builtin {}{params} -> {}",
                    b.name.name,
                    type_expr(&b.ret)
                ));
            }
            Item::Preference(p) => self.preference(p),
            Item::Learned(l) => self.learned(l),
            Item::Error(_) => {}
        }
    }

    fn domain(&mut self, d: &Domain) {
        self.out.push_str("domain {\n");
        for s in &d.sections {
            self.leading(s.span.start, 4);
            let keyword = match s.kind {
                ClassKind::Object => "objects ",
                ClassKind::Terrain => "terrains",
            };
            let names: Vec<String> = s.classes.iter().map(|c| c.name.clone()).collect();
            let prefix = format!("    {keyword} ");
            self.out.push_str(&prefix);
            let items: Vec<String> = names
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    if i + 1 < names.len() {
                        format!("{n},")
                    } else {
                        n.clone()
                    }
                })
                .collect();
            self.fill(&items, prefix.len());
            self.trailing(s.span.end);
            self.out.push('\n');
        }
        self.leading(d.span.end, 4);
        self.out.push('}');
    }

    /// Writes words separated by spaces, wrapping at [`WIDTH`] to `indent` columns.
    fn fill(&mut self, words: &[String], indent: usize) {
        let mut column = self.column();
        for (i, w) in words.iter().enumerate() {
            if i > 0 {
                if column + 1 + w.len() > WIDTH {
                    self.out.push('\n');
                    self.out.push_str(&" ".repeat(indent));
                    column = indent;
                } else {
                    self.out.push(' ');
                    column += 1;
                }
            }
            self.out.push_str(w);
            column += w.len();
        }
    }

    fn column(&self) -> usize {
        self.out.len() - self.out.rfind('\n').map(|i| i + 1).unwrap_or(0)
    }

    fn concept(&mut self, c: &Concept) {
        let ret = c
            .ret
            .as_ref()
            .map(|r| format!(" -> {}", type_expr(r)))
            .unwrap_or_default();
        let params = if c.params.is_empty() && !self.had_parens(c) {
            String::new()
        } else {
            params(&c.params)
        };
        let head = format!("concept {}{params}{ret} =", c.name.name);
        self.out.push_str(&head);
        let body = expr(&c.body);
        if head.len() + 1 + body.len() <= WIDTH {
            self.out.push(' ');
            self.out.push_str(&body);
        } else {
            self.out.push_str("\n    ");
            self.condition(&c.body, 4);
        }
    }

    /// `concept f() = …` keeps its empty parentheses; `concept f = …` stays without.
    fn had_parens(&self, c: &Concept) -> bool {
        let head = self
            .text
            .get(c.name.span.end..c.body.span.start)
            .unwrap_or("");
        head.trim_start().starts_with('(')
    }

    fn preference(&mut self, p: &Preference) {
        let labels: Vec<&str> = p.labels.iter().map(|l| l.name.as_str()).collect();
        self.out.push_str(&format!(
            "preference {} -> {{{}}} {{\n",
            p.name.name,
            labels.join(", ")
        ));
        let width = p
            .rules
            .iter()
            .filter(|r| matches!(r.result.kind, ExprKind::Name(_)))
            .map(|r| expr(&r.result).len())
            .max()
            .unwrap_or(0);
        for rule in &p.rules {
            self.leading(rule.span.start, 4);
            let result = expr(&rule.result);
            let padded = if matches!(rule.result.kind, ExprKind::Name(_)) {
                format!("{result:width$}")
            } else {
                result
            };
            match &rule.condition {
                None => self.out.push_str(&format!("    {padded} otherwise")),
                Some(c) => {
                    let head = format!("    {padded} when ");
                    self.out.push_str(&head);
                    self.condition(c, head.len());
                }
            }
            self.trailing(rule.span.end);
            self.out.push('\n');
        }
        self.leading(p.span.end, 4);
        self.out.push('}');
    }

    /// Prints a condition, breaking a top-level `and`/`or` chain across lines when it
    /// does not fit.
    fn condition(&mut self, e: &Expr, indent: usize) {
        let flat = expr(e);
        if self.column() + flat.len() <= WIDTH {
            self.out.push_str(&flat);
            return;
        }
        let (parts, word) = match &e.kind {
            ExprKind::And(items) => (items, "and"),
            ExprKind::Or(items) => (items, "or"),
            _ => {
                self.out.push_str(&flat);
                return;
            }
        };
        let words: Vec<String> = parts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if i == 0 {
                    expr(p)
                } else {
                    format!("{word} {}", expr(p))
                }
            })
            .collect();
        self.fill(&words, indent);
    }

    fn learned(&mut self, l: &Learned) {
        match &l.source {
            Some((s, _)) => self.out.push_str(&format!("learned from \"{s}\" {{\n")),
            None => self.out.push_str("learned {\n"),
        }
        let width = l
            .entries
            .iter()
            .map(|e| e.hole.name.len() + 1)
            .max()
            .unwrap_or(0);
        let value_width = l
            .entries
            .iter()
            .map(|e| number(&e.value).len())
            .max()
            .unwrap_or(0);
        for e in &l.entries {
            self.leading(e.span.start, 4);
            let hole = format!("?{}", e.hole.name);
            let value = number(&e.value);
            let mut line = format!("    {hole:width$} = {value}");
            if let Some((lo, hi)) = &e.optimal {
                let (open, close) = match e.optimal_closed {
                    Some((a, b)) => (if a { "[" } else { "(" }, if b { "]" } else { ")" }),
                    None => ("", ""),
                };
                line = format!(
                    "{line:w$} {} {open}{} .. {}{close}",
                    crate::writeback::range_word(e.proven),
                    number(lo),
                    number(hi),
                    w = 4 + width + 3 + value_width
                );
            }
            self.out.push_str(&line);
            self.trailing(e.span.end);
            self.out.push('\n');
        }
        self.leading(l.span.end, 4);
        self.out.push('}');
    }
}

fn params(ps: &[Param]) -> String {
    let inner: Vec<String> = ps
        .iter()
        .map(|p| format!("{}: {}", p.name.name, type_expr(&p.ty)))
        .collect();
    format!("({})", inner.join(", "))
}

fn type_expr(t: &TypeExpr) -> String {
    t.alternatives
        .iter()
        .map(|a| a.name.as_str())
        .collect::<Vec<_>>()
        .join(" | ")
}

fn number(n: &Number) -> String {
    match &n.unit {
        Some((u, _)) => format!("{} {}", n.text, u.suffix()),
        None => n.text.clone(),
    }
}

/// An expression on one line, exactly as the tree says (parentheses are in the tree).
pub fn expr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(n) => number(n),
        ExprKind::Bool(b) => b.to_string(),
        ExprKind::Name(n) => n.name.clone(),
        ExprKind::Call { callee, args } => {
            let args: Vec<String> = args.iter().map(expr).collect();
            format!("{}({})", callee.name, args.join(", "))
        }
        ExprKind::Hole(h) => {
            let mut s = format!("?{}", h.name.as_deref().unwrap_or(""));
            if let Some((lo, hi)) = &h.bounds {
                s.push_str(&format!(" in {}..{}", number(lo), number(hi)));
            }
            s
        }
        ExprKind::Not(inner) => format!("not {}", expr(inner)),
        ExprKind::Neg(inner) => format!("-{}", expr(inner)),
        ExprKind::And(items) => items.iter().map(expr).collect::<Vec<_>>().join(" and "),
        ExprKind::Or(items) => items.iter().map(expr).collect::<Vec<_>>().join(" or "),
        ExprKind::Compare { op, lhs, rhs } => format!("{} {} {}", expr(lhs), op.text(), expr(rhs)),
        ExprKind::Arith { op, lhs, rhs } => format!("{} {} {}", expr(lhs), op.text(), expr(rhs)),
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => format!(
            "if {} then {} else {}",
            expr(cond),
            expr(then),
            expr(otherwise)
        ),
        ExprKind::Paren(inner) => format!("({})", expr(inner)),
        ExprKind::Error => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::parse_file;

    fn fmt(text: &str) -> String {
        let parsed = parse_file(0, text);
        format(&parsed, text).expect("formats")
    }

    #[test]
    fn keeps_comments_and_is_idempotent() {
        let text = "//! doc\n// lead\nconcept a=x>1 // trailing\n\n\n/// d\npreference p->{a,b}{\n// about a\na when x>2 and y\nb otherwise\n// end\n}\n// tail\n";
        let once = fmt(text);
        assert_eq!(fmt(&once), once);
        for needle in [
            "// lead",
            "// trailing",
            "/// d",
            "// about a",
            "// end",
            "// tail",
            "//! doc",
        ] {
            assert!(once.contains(needle), "{needle} lost in:\n{once}");
        }
        assert!(once.contains("concept a = x > 1  // trailing"), "{once}");
    }

    #[test]
    fn long_conditions_break_before_and() {
        let conds: Vec<String> = (0..12)
            .map(|i| format!("is_far_away_from(person, ?d{i})"))
            .collect();
        let text = format!(
            "preference p -> {{safe, unsafe}} {{ safe when {} unsafe otherwise }}",
            conds.join(" and ")
        );
        let once = fmt(&text);
        assert!(once.lines().all(|l| l.len() <= WIDTH), "{once}");
        assert!(once.contains("\n                and "), "{once}");
        assert_eq!(fmt(&once), once);
    }

    #[test]
    fn refuses_broken_files() {
        let parsed = parse_file(0, "concept = ");
        assert!(format(&parsed, "concept = ").is_none());
    }
}
