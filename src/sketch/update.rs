//! Sketch update (the paper's SketchSynth, done deterministically): a program's text and a
//! parsed explanation (label + CNF) → new program text that checks and is formatted.
//!
//! The preference is a decision list; a sentence changes it in exactly one of these ways:
//! - **extend**: the sentence argues for a label `L` that has a rule, and the first such rule
//!   whose condition is *compatible* with the CNF (same location guards — the positive
//!   `is_on(terrain)` conjuncts — and no conjunct contradicting one of the sentence's facts)
//!   gets the clauses it lacks, as conjuncts (a clause of several literals becomes a
//!   parenthesised `or`);
//! - **add a rule**: no rule of `L` is compatible: `L when CNF` goes just before
//!   `otherwise` (or last);
//! - **strengthen** (a negative example): `L` is the `otherwise` label. Each reason (a
//!   clause that is not concessive context) would on its own have made the location `L`,
//!   so every rule for another label that could have fired here (no conjunct contradicts
//!   the sentence) gains the negation of each reason — `unsafe since it is close to the
//!   car` adds `is_far_away_from(car, ?)`. Negated literals that contradict the rule itself
//!   are the context it already requires (`not is_on(sidewalk)` for a sidewalk rule) and
//!   are skipped. When no such rule exists but the context names a location, a rule for
//!   the other label is added: the context and the negated reasons (the paper's tiles rule
//!   comes from "unsafe as even though not in front of entrance and on tiles, it is not far
//!   from the wall");
//! - **create**: the program has no preference (or not the one asked for):
//!   `preference NAME -> {labels}` with `L when CNF` and the other label `otherwise`.
//!
//! Literals are compared as [`Atom`]s (holes are wildcards, complementary concepts fold:
//! see [`super::atoms`]); new literals are written in canonical form and get named holes
//! ([`super::naming`]). Existing holes, learned values and comments are untouched: edits
//! are insertions into the original text, which is then formatted and checked.

use std::ops::Range;

use super::atoms::{conjuncts, Algebra, Atom, Conjunct};
use super::naming::HoleNamer;
use super::vocab::{program_signatures, Signature};
use crate::diagnostics::{codes, Diagnostic};
use crate::format::format;
use crate::learn::pick_preference;
use crate::load::Compiled;
use crate::nl::Parse;
use crate::syntax::ast::{Expr, ExprKind, Item, Preference, Rule};
use crate::syntax::parse_file;

/// What to merge into the sketch.
#[derive(Debug, Clone)]
pub struct SketchRequest<'a> {
    pub parse: &'a Parse,
    /// The preference to update; by default the program's only one.
    pub preference: Option<&'a str>,
    /// Name and labels for the preference to create when the program has none. The labels
    /// must include the parse's label; the first other label becomes `otherwise`.
    pub new_preference: Option<(&'a str, &'a [String])>,
}

/// How the sketch changed. Rule indices count the preference's rules from 0 in the result.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Change {
    Extended {
        rule: usize,
        added: Vec<String>,
    },
    AddedRule {
        rule: usize,
        condition: String,
    },
    Strengthened {
        rules: Vec<(usize, Vec<String>)>,
    },
    Created {
        preference: String,
    },
    /// Nothing to do; the reason says why.
    Unchanged(String),
}

impl std::fmt::Display for Change {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Change::Extended { rule, added } => {
                write!(f, "extended rule {} with {}", rule + 1, added.join(", "))
            }
            Change::AddedRule { rule, condition } => {
                write!(f, "added rule {}: when {condition}", rule + 1)
            }
            Change::Strengthened { rules } => {
                let parts: Vec<String> = rules
                    .iter()
                    .map(|(r, lits)| format!("rule {} with {}", r + 1, lits.join(", ")))
                    .collect();
                write!(f, "strengthened {}", parts.join("; "))
            }
            Change::Created { preference } => write!(f, "created preference `{preference}`"),
            Change::Unchanged(reason) => write!(f, "unchanged: {reason}"),
        }
    }
}

/// The updated program.
#[derive(Debug, Clone)]
pub struct SketchUpdate {
    /// Formatted text that checks.
    pub text: String,
    pub change: Change,
    /// Library modules the update imported for concepts the program did not have.
    pub imports: Vec<String>,
}

/// Merges `request` into the program `compiled` (whose root text is the sketch).
/// `library` lists concepts the program may import; `recompile` checks the result text
/// with the caller's resolver. Fails when the result does not check.
pub fn update_sketch(
    compiled: &Compiled,
    library: &[Signature],
    request: &SketchRequest<'_>,
    recompile: &dyn Fn(&str) -> Compiled,
) -> Result<SketchUpdate, Diagnostic> {
    let root = compiled.root();
    let text = compiled.sources.text(root).to_string();
    let parsed = compiled
        .root_parsed()
        .ok_or_else(|| failed("there is no program text"))?;
    if compiled.has_errors() {
        return Err(failed(
            "the sketch has errors; fix them first (`synapse check`)",
        ));
    }
    let program = &compiled.checked.program;
    let mut sigs = program_signatures(program);
    for sig in library {
        if !sigs.iter().any(|s| s.name == sig.name) {
            sigs.push(sig.clone());
        }
    }
    let alg = Algebra::new(program, &sigs);
    let Some(label) = request.parse.label.clone() else {
        return Err(failed("the sentence names no label").with_hint("give one with --label"));
    };
    let cnf: Vec<Vec<Atom>> = request
        .parse
        .cnf
        .iter()
        .map(|c| {
            c.iter()
                .map(|l| alg.canonical(&Atom::from_literal(l)))
                .collect()
        })
        .collect();
    let mut unknown_concepts: Vec<&str> = cnf
        .iter()
        .flatten()
        .map(|a| a.concept.as_str())
        .filter(|c| alg.signature(c).is_none())
        .collect();
    unknown_concepts.dedup();
    if !unknown_concepts.is_empty() {
        return Err(Diagnostic::error(
            codes::UNKNOWN_NAME,
            format!(
                "the sentence uses concepts the program cannot use: {}",
                unknown_concepts.join(", ")
            ),
        ));
    }
    let namer = HoleNamer::new(program.holes.holes.iter().map(|h| h.name.clone()));
    let mut editor = Editor {
        alg: &alg,
        namer,
        edits: Vec::new(),
        used: Vec::new(),
    };
    let missing_named = request
        .preference
        .is_some_and(|p| program.preference(p).is_none());
    let change = if program.preferences.is_empty() || missing_named {
        let (default_name, labels) = request.new_preference.ok_or_else(|| {
            failed("the program has no preference yet, and no labels to create one with")
                .with_hint("give the label set, e.g. --labels safe,unsafe")
        })?;
        let name = request.preference.unwrap_or(default_name);
        editor.create(&text, name, labels, &label, &cnf)?
    } else {
        let pref = pick_preference(program, request.preference)?;
        let name = &program.preferences[pref].name;
        let ast = parsed
            .module
            .items
            .iter()
            .find_map(|item| match item {
                Item::Preference(p) if &p.name.name == name => Some(p),
                _ => None,
            })
            .ok_or_else(|| {
                failed(format!(
                    "preference `{name}` is defined in an imported file; update that file instead"
                ))
            })?;
        if !ast.labels.iter().any(|l| l.name == label) {
            return Err(Diagnostic::error(
                codes::LABEL_NOT_IN_SET,
                format!("`{label}` is not a label of preference `{name}`"),
            ));
        }
        editor.merge(&text, ast, &label, &cnf, request.parse.context)
    };
    if matches!(change, Change::Unchanged(_)) {
        return Ok(SketchUpdate {
            text: formatted(&text)?,
            change,
            imports: Vec::new(),
        });
    }
    let imports = editor.imports(parsed, &text);
    let edited = apply(&text, editor.edits);
    let out = formatted(&edited)?;
    let check = recompile(&out);
    if check.has_errors() {
        let notes: Vec<String> = check
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.message.clone())
            .collect();
        let mut d = failed("the updated sketch does not check");
        for n in notes {
            d = d.with_note(n);
        }
        return Err(d);
    }
    Ok(SketchUpdate {
        text: out,
        change,
        imports,
    })
}

fn failed(message: impl Into<String>) -> Diagnostic {
    // No code is reserved for the sketch update; a result that does not check is a
    // program problem, and the rest are requests the program cannot satisfy.
    Diagnostic::error(codes::SYNTAX_ERROR, message)
}

fn formatted(text: &str) -> Result<String, Diagnostic> {
    let parsed = parse_file(0, text);
    format(&parsed, text).ok_or_else(|| failed("the updated sketch does not parse"))
}

fn apply(text: &str, mut edits: Vec<(Range<usize>, String)>) -> String {
    // Later edits first, so earlier offsets stay valid; equal offsets keep their order.
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_string();
    for (range, replacement) in edits {
        out.replace_range(range, &replacement);
    }
    out
}

fn rule_label(rule: &Rule) -> Option<&str> {
    match &rule.result.kind {
        ExprKind::Name(n) => Some(&n.name),
        _ => None,
    }
}

/// Where a new line may go after `pos`: just past the end of its line.
fn after_line(text: &str, pos: usize) -> usize {
    text[pos..].find('\n').map_or(text.len(), |i| pos + i + 1)
}

fn line_start(text: &str, pos: usize) -> usize {
    text[..pos].rfind('\n').map_or(0, |i| i + 1)
}

struct Editor<'a, 's> {
    alg: &'a Algebra<'s>,
    namer: HoleNamer,
    edits: Vec<(Range<usize>, String)>,
    /// Concepts the new literals use (for imports).
    used: Vec<String>,
}

impl Editor<'_, '_> {
    fn clause_text(&mut self, clause: &[Atom], terrain: Option<&str>) -> String {
        let lits: Vec<String> = clause
            .iter()
            .map(|a| {
                self.used.push(a.concept.clone());
                match self.alg.signature(&a.concept) {
                    Some(sig) => self.namer.literal(sig, a, terrain),
                    None => a.concept.clone(),
                }
            })
            .collect();
        if lits.len() > 1 {
            format!("({})", lits.join(" or "))
        } else {
            lits.concat()
        }
    }

    /// A condition from clauses, location guards first.
    fn condition(&mut self, clauses: &[Vec<Atom>]) -> (String, Vec<String>) {
        let is_guard = |c: &Vec<Atom>| c.len() == 1 && self.alg.is_guard(&c[0]);
        let mut ordered: Vec<&Vec<Atom>> = clauses.iter().filter(|c| is_guard(c)).collect();
        ordered.extend(clauses.iter().filter(|c| !is_guard(c)));
        let terrain = ordered
            .first()
            .and_then(|c| self.alg.guard_class(&c[0]))
            .map(str::to_string);
        let parts: Vec<String> = ordered
            .into_iter()
            .map(|c| self.clause_text(c, terrain.as_deref()))
            .collect();
        (parts.join(" and "), parts)
    }

    fn create(
        &mut self,
        text: &str,
        name: &str,
        labels: &[String],
        label: &str,
        cnf: &[Vec<Atom>],
    ) -> Result<Change, Diagnostic> {
        if !labels.iter().any(|l| l == label) {
            return Err(Diagnostic::error(
                codes::LABEL_NOT_IN_SET,
                format!("`{label}` is not one of the labels {}", labels.join(", ")),
            ));
        }
        let Some(other) = labels.iter().find(|l| *l != label) else {
            return Err(failed("a preference needs at least two labels"));
        };
        if cnf.is_empty() {
            return Ok(Change::Unchanged(
                "the sentence gives no reasons to build a rule from".into(),
            ));
        }
        let (cond, _) = self.condition(cnf);
        let block = format!(
            "\npreference {name} -> {{{}}} {{\n    {label} when {cond}\n    {other} otherwise\n}}\n",
            labels.join(", ")
        );
        self.edits.push((text.len()..text.len(), block));
        Ok(Change::Created {
            preference: name.to_string(),
        })
    }

    fn merge(
        &mut self,
        text: &str,
        pref: &Preference,
        label: &str,
        cnf: &[Vec<Atom>],
        context: usize,
    ) -> Change {
        if cnf.is_empty() {
            return Change::Unchanged("the sentence gives no reasons".into());
        }
        let otherwise = pref
            .rules
            .iter()
            .find(|r| r.condition.is_none())
            .and_then(rule_label);
        if otherwise == Some(label) {
            self.negative(text, pref, label, cnf, context.min(cnf.len()))
        } else {
            self.positive(text, pref, label, cnf)
        }
    }

    /// The single-atom clauses of the sentence: its facts.
    fn facts(cnf: &[Vec<Atom>]) -> impl Iterator<Item = &Atom> {
        cnf.iter().filter(|c| c.len() == 1).map(|c| &c[0])
    }

    fn rule_atoms(rule: &Rule) -> (Vec<Conjunct>, Vec<Atom>) {
        let cs = rule.condition.as_ref().map(conjuncts).unwrap_or_default();
        let singles = cs
            .iter()
            .filter_map(|c| match c {
                Conjunct::Clause(atoms) if atoms.len() == 1 => Some(atoms[0].clone()),
                _ => None,
            })
            .collect();
        (cs, singles)
    }

    fn contradicts(&self, rule_atoms: &[Atom], cnf: &[Vec<Atom>]) -> bool {
        rule_atoms
            .iter()
            .any(|r| Self::facts(cnf).any(|f| self.alg.conflict(r, f)))
    }

    fn has_clause(&self, conjuncts: &[Conjunct], clause: &[Atom]) -> bool {
        conjuncts.iter().any(|c| match c {
            Conjunct::Clause(atoms) => {
                atoms.len() == clause.len()
                    && clause
                        .iter()
                        .all(|a| atoms.iter().any(|b| self.alg.same(a, b)))
            }
            Conjunct::Opaque => false,
        })
    }

    fn guards(&self, atoms: impl Iterator<Item = Atom>) -> Vec<Atom> {
        let mut g: Vec<Atom> = atoms.filter(|a| self.alg.is_guard(a)).collect();
        g.sort_by(|a, b| a.args.cmp(&b.args).then(a.concept.cmp(&b.concept)));
        g.dedup();
        g
    }

    fn terrain_of(&self, atoms: &[Atom]) -> Option<String> {
        atoms
            .iter()
            .find_map(|a| self.alg.guard_class(a))
            .map(str::to_string)
    }

    fn positive(
        &mut self,
        text: &str,
        pref: &Preference,
        label: &str,
        cnf: &[Vec<Atom>],
    ) -> Change {
        let sentence_guards = self.guards(Self::facts(cnf).cloned());
        for (i, rule) in pref.rules.iter().enumerate() {
            let Some(cond) = &rule.condition else {
                continue;
            };
            if rule_label(rule) != Some(label) {
                continue;
            }
            let (cs, singles) = Self::rule_atoms(rule);
            if self.guards(singles.iter().cloned()) != sentence_guards
                || self.contradicts(&singles, cnf)
            {
                continue;
            }
            let missing: Vec<&Vec<Atom>> =
                cnf.iter().filter(|c| !self.has_clause(&cs, c)).collect();
            if missing.is_empty() {
                return Change::Unchanged(format!("rule {} already says this", i + 1));
            }
            let terrain = self.terrain_of(&singles);
            let added: Vec<String> = missing
                .into_iter()
                .map(|c| self.clause_text(c, terrain.as_deref()))
                .collect();
            self.extend(cond, &added);
            return Change::Extended { rule: i, added };
        }
        let (condition, _) = self.condition(cnf);
        let rule = self.insert_rule(text, pref, &format!("{label} when {condition}"));
        Change::AddedRule { rule, condition }
    }

    fn negative(
        &mut self,
        text: &str,
        pref: &Preference,
        label: &str,
        cnf: &[Vec<Atom>],
        context: usize,
    ) -> Change {
        let reasons = &cnf[context..];
        if reasons.is_empty() {
            return Change::Unchanged("the sentence gives only context, no reasons".into());
        }
        let mut strengthened = Vec::new();
        let mut candidates = 0;
        for (i, rule) in pref.rules.iter().enumerate() {
            let Some(cond) = &rule.condition else {
                continue;
            };
            if rule_label(rule) == Some(label) {
                continue;
            }
            let (cs, singles) = Self::rule_atoms(rule);
            if self.contradicts(&singles, &cnf[..context]) {
                continue; // it is about another place
            }
            candidates += 1;
            if self.contradicts(&singles, reasons) {
                continue; // it already excludes this
            }
            let mut new_atoms: Vec<Atom> = Vec::new();
            for atom in reasons.iter().flatten() {
                let negated = self.alg.negation(atom);
                let against_rule = singles.iter().any(|r| self.alg.conflict(r, &negated));
                let present = self.has_clause(&cs, std::slice::from_ref(&negated))
                    || new_atoms.iter().any(|n| self.alg.same(n, &negated));
                if !against_rule && !present {
                    new_atoms.push(negated);
                }
            }
            if new_atoms.is_empty() {
                continue;
            }
            let terrain = self.terrain_of(&singles);
            let added: Vec<String> = new_atoms
                .iter()
                .map(|a| self.clause_text(std::slice::from_ref(a), terrain.as_deref()))
                .collect();
            self.extend(cond, &added);
            strengthened.push((i, added));
        }
        if !strengthened.is_empty() {
            return Change::Strengthened {
                rules: strengthened,
            };
        }
        if candidates > 0 {
            return Change::Unchanged("the rules that could apply already exclude this".into());
        }
        // No rule for another label applies here: if the context says where, a rule for
        // the other label there is what the person described.
        let context_atoms: Vec<Atom> = cnf[..context].iter().flatten().cloned().collect();
        if !context_atoms.iter().any(|a| self.alg.is_guard(a)) {
            return Change::Unchanged(
                "no rule for another label applies here, and the sentence gives no location to make one for".into(),
            );
        }
        let others: Vec<&str> = pref
            .labels
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| *l != label)
            .collect();
        let [other] = others.as_slice() else {
            return Change::Unchanged("cannot tell which other label the rule is for".into());
        };
        let mut clauses: Vec<Vec<Atom>> = cnf[..context].to_vec();
        for atom in reasons.iter().flatten() {
            let negated = self.alg.negation(atom);
            if !clauses
                .iter()
                .any(|c| c.len() == 1 && self.alg.same(&c[0], &negated))
            {
                clauses.push(vec![negated]);
            }
        }
        let (condition, _) = self.condition(&clauses);
        let rule = self.insert_rule(text, pref, &format!("{other} when {condition}"));
        Change::AddedRule { rule, condition }
    }

    fn extend(&mut self, cond: &Expr, added: &[String]) {
        let tail: String = added.iter().map(|a| format!(" and {a}")).collect();
        if matches!(cond.kind, ExprKind::Or(_) | ExprKind::If { .. }) {
            // `a or b and c` would read as `a or (b and c)`.
            self.edits
                .push((cond.span.start..cond.span.start, "(".into()));
            self.edits
                .push((cond.span.end..cond.span.end, format!("){tail}")));
        } else {
            self.edits.push((cond.span.end..cond.span.end, tail));
        }
    }

    /// Inserts a rule before `otherwise` (or last); returns its index.
    fn insert_rule(&mut self, text: &str, pref: &Preference, rule: &str) -> usize {
        let at_otherwise = pref.rules.iter().position(|r| r.condition.is_none());
        let index = at_otherwise.unwrap_or(pref.rules.len());
        // Rules usually sit one per line, but a preference may be written on one line
        // (`{ unsafe otherwise }`): then the new rule goes right next to its neighbour
        // rather than at a line boundary outside the block (the formatter lays it out).
        let (at, edit) = match (index.checked_sub(1).map(|i| &pref.rules[i]), at_otherwise) {
            (Some(prev), _) => {
                let end = prev.span.end;
                let rest = &text[end..after_line(text, end)];
                if rest.trim().is_empty() || rest.trim_start().starts_with("//") {
                    (after_line(text, end), format!("{rule}\n"))
                } else {
                    (end, format!("\n{rule}"))
                }
            }
            (None, Some(o)) => {
                let start = pref.rules[o].span.start;
                let ls = line_start(text, start);
                if text[ls..start].trim().is_empty() {
                    (ls, format!("{rule}\n"))
                } else {
                    (start, format!("{}\n", rule.trim_start()))
                }
            }
            // No rules at all: before the closing brace.
            (None, None) => (pref.span.end.saturating_sub(1), format!("{rule}\n")),
        };
        self.edits.push((at..at, edit));
        index
    }

    /// `import NAME` lines for the library concepts the new literals use.
    fn imports(&mut self, parsed: &crate::syntax::Parsed, text: &str) -> Vec<String> {
        let mut modules: Vec<String> = Vec::new();
        for concept in &self.used {
            if let Some(module) = self.alg.signature(concept).and_then(|s| s.import.clone()) {
                if !modules.contains(&module) {
                    modules.push(module);
                }
            }
        }
        if modules.is_empty() {
            return modules;
        }
        let lines: String = modules.iter().map(|m| format!("import {m}\n")).collect();
        let last_import = parsed.module.items.iter().rev().find_map(|i| match i {
            Item::Import(imp) => Some(imp.span.end),
            _ => None,
        });
        let at = match last_import {
            Some(end) => after_line(text, end),
            None => module_doc_end(text),
        };
        let block = if last_import.is_some() {
            lines
        } else {
            format!("{lines}\n")
        };
        self.edits.push((at..at, block));
        modules
    }
}

/// The offset just past the file's leading `//!` lines (and blank lines among them).
fn module_doc_end(text: &str) -> usize {
    let mut at = 0;
    let mut end = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with("//!") {
            end = at + line.len();
        } else if !t.is_empty() {
            break;
        }
        at += line.len();
    }
    end
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::compile_str;
    use crate::nl::{ExplanationParser, RuleParser};
    use crate::sketch::vocab::{labels_of, vocabulary};

    const DOMAIN: &str = "domain {\n    objects  bush, car, entrance, person, pole, wall\n    terrains sidewalk, grass, tiles\n}\n";

    fn labels() -> Vec<String> {
        vec!["safe".into(), "unsafe".into()]
    }

    fn update(text: &str, sentence: &str, label: &str) -> SketchUpdate {
        let compiled = compile_str("t.syn", text);
        assert!(!compiled.has_errors(), "{:?}", compiled.diagnostics);
        let program = &compiled.checked.program;
        let labels = if program.preferences.is_empty() {
            labels()
        } else {
            labels_of(program, 0)
        };
        let vocab = vocabulary(program, &[], &labels);
        let parse = RuleParser.parse(sentence, &vocab, Some(label)).unwrap();
        let request = SketchRequest {
            parse: &parse,
            preference: None,
            new_preference: Some(("is_safe", &labels)),
        };
        update_sketch(&compiled, &[], &request, &|t| compile_str("t.syn", t)).unwrap()
    }

    fn rules(text: &str) -> String {
        let start = text.find("preference").unwrap();
        text[start..].to_string()
    }

    #[test]
    fn the_first_sentence_creates_the_preference() {
        let u = update(
            DOMAIN,
            "It is safe since it is on a sidewalk and far from the person.",
            "safe",
        );
        assert_eq!(
            u.change,
            Change::Created {
                preference: "is_safe".into()
            }
        );
        assert_eq!(
            rules(&u.text),
            "preference is_safe -> {safe, unsafe} {\n    safe   when is_on(sidewalk) and is_far_away_from(person, ?d_person)\n    unsafe otherwise\n}\n"
        );
    }

    const SKETCH: &str = "domain {\n    objects  bush, car, entrance, person, pole, wall\n    terrains sidewalk, grass, tiles\n}\n\npreference is_safe -> {safe, unsafe} {\n    // the sidewalk rule\n    safe   when is_on(sidewalk) and is_far_away_from(person, ?d_person) // people\n    unsafe otherwise\n}\n\nlearned {\n    ?d_person = 2.5 m\n}\n";

    #[test]
    fn a_compatible_rule_is_extended_keeping_comments_and_values() {
        let u = update(
            SKETCH,
            "Safe since it is on a sidewalk, far from the pole and not in front of the entrance.",
            "safe",
        );
        assert_eq!(
            u.change,
            Change::Extended {
                rule: 0,
                added: vec![
                    "is_far_away_from(pole, ?d_pole)".into(),
                    "not is_in_front_of(entrance, ?d_entrance)".into()
                ]
            }
        );
        assert!(u.text.contains("// the sidewalk rule"), "{}", u.text);
        assert!(u.text.contains("// people"), "{}", u.text);
        assert!(u.text.contains("?d_person = 2.5 m"), "{}", u.text);
        assert!(
            u.text
                .contains("and is_far_away_from(pole, ?d_pole) and not is_in_front_of"),
            "{}",
            u.text
        );
    }

    #[test]
    fn a_preference_on_one_line_gets_its_rule_inside_the_block() {
        let one_line = "domain {\n    objects  car, person\n    terrains sidewalk, road\n}\n\npreference is_safe -> {safe, unsafe} { unsafe otherwise }\n";
        let u = update(
            one_line,
            "It is safe because it is on the sidewalk and far from cars.",
            "safe",
        );
        let r = rules(&u.text);
        assert!(r.contains("safe   when is_on(sidewalk)"), "{r}");
        assert!(
            r.find("is_on(sidewalk)").unwrap() < r.find("unsafe otherwise").unwrap(),
            "{r}"
        );
    }

    #[test]
    fn another_location_gets_a_new_rule_before_otherwise() {
        let u = update(
            SKETCH,
            "It is safe because it is on grass and far from the car.",
            "safe",
        );
        assert_eq!(
            u.change,
            Change::AddedRule {
                rule: 1,
                condition: "is_on(grass) and is_far_away_from(car, ?d_car)".into()
            }
        );
        let r = rules(&u.text);
        let grass = r.find("safe   when is_on(grass)").unwrap();
        assert!(
            r.find("is_on(sidewalk)").unwrap() < grass
                && grass < r.find("unsafe otherwise").unwrap(),
            "{r}"
        );
    }

    #[test]
    fn a_disjunction_becomes_a_parenthesised_or() {
        let u = update(
            SKETCH,
            "Safe since it is on a sidewalk and far from the bushes or the pole.",
            "safe",
        );
        let Change::Extended { added, .. } = &u.change else {
            panic!("{:?}", u.change)
        };
        assert_eq!(
            added,
            &["(is_far_away_from(bush, ?d_bush) or is_far_away_from(pole, ?d_pole))"]
        );
    }

    #[test]
    fn a_negative_example_strengthens_the_positive_rule_with_the_negated_reason() {
        let u = update(
            SKETCH,
            "Not safe as it is too close to the car, even though on a sidewalk.",
            "unsafe",
        );
        assert_eq!(
            u.change,
            Change::Strengthened {
                rules: vec![(0, vec!["is_far_away_from(car, ?d_car)".into()])]
            }
        );
        // The context (on a sidewalk) is not negated into the rule.
        assert!(!u.text.contains("not is_on(sidewalk)"), "{}", u.text);
        // Saying it again changes nothing: the rule already excludes it.
        let again = update(
            &u.text,
            "Unsafe as it is close to the car, even if on the sidewalk.",
            "unsafe",
        );
        assert!(
            matches!(again.change, Change::Unchanged(_)),
            "{:?}",
            again.change
        );
        assert_eq!(again.text, u.text);
    }

    #[test]
    fn a_negative_example_elsewhere_adds_the_rule_it_implies() {
        let u = update(SKETCH, "Unsafe as even though not in front of entrance and on tiles, it is not far from the wall.", "unsafe");
        assert_eq!(
            u.change,
            Change::AddedRule {
                rule: 1,
                condition: "is_on(tiles) and not is_in_front_of(entrance, ?d_entrance) and is_far_away_from(wall, ?d_wall)".into()
            }
        );
    }

    #[test]
    fn a_positive_sentence_already_said_changes_nothing() {
        let u = update(
            SKETCH,
            "Safe, it is on the sidewalk and far from people.",
            "safe",
        );
        assert!(matches!(u.change, Change::Unchanged(_)), "{:?}", u.change);
    }

    #[test]
    fn a_contradicting_positive_sentence_gets_its_own_rule() {
        let u = update(SKETCH, "Safe since it is on a sidewalk even though it is close to a person, as it is far from the car.", "safe");
        assert!(
            matches!(u.change, Change::AddedRule { rule: 1, .. }),
            "{:?}\n{}",
            u.change,
            u.text
        );
        assert!(
            u.text.contains("is_close_to(person, ?d_sidewalk_person)"),
            "{}",
            u.text
        );
    }

    #[test]
    fn a_disjunctive_condition_is_parenthesised_before_extending() {
        let text = format!(
            "{DOMAIN}\npreference is_safe -> {{safe, unsafe}} {{\n    safe when is_on(sidewalk) or is_on(grass)\n    unsafe otherwise\n}}\n"
        );
        let u = update(
            &text,
            "Safe as it is on the sidewalk and far from the car.",
            "safe",
        );
        assert!(
            matches!(u.change, Change::AddedRule { .. }),
            "{:?}",
            u.change
        );
        let text = format!(
            "{DOMAIN}\npreference is_safe -> {{safe, unsafe}} {{\n    safe when is_far_away_from(car, ?) or is_far_away_from(person, ?)\n    unsafe otherwise\n}}\n"
        );
        let u = update(&text, "Safe as it is far from the bushes.", "safe");
        assert!(
            u.text.contains("safe   when (is_far_away_from(car, ?) or is_far_away_from(person, ?))\n                and is_far_away_from(bush, ?d_bush)"),
            "{}",
            u.text
        );
    }

    #[test]
    fn an_empty_preference_gets_its_first_rule() {
        let text = format!("{DOMAIN}\npreference is_safe -> {{safe, unsafe}} {{\n}}\n");
        let u = update(&text, "Safe as it is on grass.", "safe");
        assert_eq!(
            u.change,
            Change::AddedRule {
                rule: 0,
                condition: "is_on(grass)".into()
            }
        );
        assert!(u.text.contains("safe when is_on(grass)\n}"), "{}", u.text);
    }
}
