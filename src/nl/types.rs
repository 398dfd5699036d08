//! The parser's input (a [`Vocabulary`]) and output (a [`Parse`]) types.
//!
//! These are deliberately independent of the `.syn` AST: the front end converts its checked
//! concept library into a [`Vocabulary`], and turns a [`Parse`] back into `.syn` rules. A
//! [`Literal`] prints as the `.syn` expression it stands for, so the two sides meet in text.

use std::fmt;

/// The kind of one parameter of a concept, as far as the sentence parser cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamKind {
    /// An object class, e.g. `person`.
    Object,
    /// A terrain class, e.g. `sidewalk`.
    Terrain,
    /// Either an object or a terrain class.
    Class,
    /// A number; a sentence never names one, so a hole goes here.
    Number,
}

impl ParamKind {
    /// Whether an argument of this kind is a class (filled from the sentence) rather than a
    /// hole.
    pub fn is_class(self) -> bool {
        !matches!(self, ParamKind::Number)
    }
}

/// One concept of the library, e.g. `is_far_away_from(o: object, alpha: meters)` with doc
/// "True where the nearest o is farther than alpha".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConceptInfo {
    pub name: String,
    pub params: Vec<ParamKind>,
    pub doc: String,
}

impl ConceptInfo {
    pub fn new(name: impl Into<String>, params: Vec<ParamKind>, doc: impl Into<String>) -> Self {
        ConceptInfo {
            name: name.into(),
            params,
            doc: doc.into(),
        }
    }
}

/// Everything the parser may name: the concept library, the domain's classes and the
/// preference's labels. Lexical entries are derived from it on every parse.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Vocabulary {
    pub concepts: Vec<ConceptInfo>,
    pub objects: Vec<String>,
    pub terrains: Vec<String>,
    /// The preference's labels, e.g. `["safe", "unsafe"]`.
    pub labels: Vec<String>,
}

impl Vocabulary {
    /// Checks a label the caller imposes on a parse: it must be one of the preference's.
    pub fn check_forced_label(&self, forced: Option<&str>) -> Result<(), super::NlError> {
        match forced {
            Some(label) if !self.labels.iter().any(|l| l == label) => {
                Err(super::NlError::UnknownLabel {
                    label: label.to_string(),
                    labels: self.labels.clone(),
                })
            }
            _ => Ok(()),
        }
    }
}

/// One argument of a literal: a class name from the domain, or an anonymous hole `?`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum LitArg {
    Class(String),
    Hole,
}

/// A possibly negated application of a concept, e.g. `not is_far_away_from(bush, ?)`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Literal {
    pub negated: bool,
    pub concept: String,
    pub args: Vec<LitArg>,
}

impl fmt::Display for LitArg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LitArg::Class(name) => f.write_str(name),
            LitArg::Hole => f.write_str("?"),
        }
    }
}

/// Prints the literal as `.syn` text: `not is_far_away_from(bush, ?)`, `is_on(sidewalk)`,
/// `not is_in_the_way()`.
impl fmt::Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.negated {
            f.write_str("not ")?;
        }
        write!(f, "{}(", self.concept)?;
        for (i, arg) in self.args.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{arg}")?;
        }
        f.write_str(")")
    }
}

/// What a sentence says: the label it argues for and the reasons, as a conjunction of
/// disjunctions of literals.
///
/// Every content word of the sentence ends up in exactly one place: in a literal, in the
/// label, in `unknown` or in `unknown_predicates`. Function words, hedges ("just", "pretty")
/// and the label clause's filler ("it seems", "to me") are the only words dropped.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Parse {
    /// The label the sentence argues for; `None` when it names none (and none was forced).
    pub label: Option<String>,
    /// Conjunction of disjunctions. Concessive facts ("even though it is on a sidewalk")
    /// come first, then the reasons in sentence order.
    pub cnf: Vec<Vec<Literal>>,
    /// How many leading clauses of `cnf` are concessive facts ("even though it is on a
    /// sidewalk"): the context the label holds despite, not reasons for it. The sketch
    /// update needs the difference for negative examples; backends that cannot tell say 0.
    pub context: usize,
    /// Words or phrases the parser could not place, in sentence order, as normalised text
    /// (lowercase, contractions expanded: "nobody" shows as "anybody" after its "no").
    pub unknown: Vec<String>,
    /// Phrases that look like a predicate the library lacks, e.g. "in the shade", "next to
    /// the curb", in sentence order.
    pub unknown_predicates: Vec<String>,
}

impl Parse {
    /// The CNF as `.syn` text, clauses joined by `and`, disjunctions parenthesised:
    /// `is_on(sidewalk) and (is_on(tiles) or is_on(bricks))`.
    pub fn cnf_text(&self) -> String {
        let clauses: Vec<String> = self
            .cnf
            .iter()
            .map(|clause| {
                let lits: Vec<String> = clause.iter().map(Literal::to_string).collect();
                if lits.len() > 1 {
                    format!("({})", lits.join(" or "))
                } else {
                    lits.join("")
                }
            })
            .collect();
        clauses.join(" and ")
    }

    /// The parse as JSON, literals as `.syn` text: `{"label": "unsafe", "cnf":
    /// [["is_on(sidewalk)"], ["not is_far_away_from(bush, ?)"]], "unknown": [],
    /// "unknown_predicates": []}` (the shape `synapse sketch --format json` reports).
    pub fn to_json(&self) -> serde_json::Value {
        let cnf: Vec<Vec<String>> = self
            .cnf
            .iter()
            .map(|clause| clause.iter().map(Literal::to_string).collect())
            .collect();
        serde_json::json!({
            "label": self.label,
            "cnf": cnf,
            "unknown": self.unknown,
            "unknown_predicates": self.unknown_predicates,
        })
    }
}
