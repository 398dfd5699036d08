//! Errors of the explanation parsers and their conversion to the project's [`Diagnostic`].
//!
//! The offline parser only fails on a bad request (a forced label outside the label set);
//! everything it cannot understand in the sentence is reported in the [`Parse`](super::Parse)
//! instead. The LLM backend can also fail to reach its endpoint or get an answer that does
//! not validate against the vocabulary.

use std::fmt;

use crate::diagnostics::{codes, Diagnostic};

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NlError {
    /// A forced label that is not one of the vocabulary's labels.
    UnknownLabel { label: String, labels: Vec<String> },
    /// A literal names a concept the vocabulary lacks.
    UnknownConcept { name: String },
    /// A literal names a class the domain lacks, or one of the wrong kind.
    UnknownClass { name: String, concept: String },
    /// A literal has the wrong number of arguments.
    WrongArity {
        concept: String,
        expected: usize,
        found: usize,
    },
    /// Text that should be a literal (or an answer that should hold literals) is malformed.
    Malformed { text: String, reason: String },
    /// The LLM backend's configuration is missing or invalid.
    Config(String),
    /// The LLM endpoint could not be reached or answered with an error.
    Transport(String),
}

impl fmt::Display for NlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NlError::UnknownLabel { label, labels } => write!(
                f,
                "label `{label}` is not one of the preference's labels ({})",
                labels.join(", ")
            ),
            NlError::UnknownConcept { name } => write!(f, "no concept named `{name}`"),
            NlError::UnknownClass { name, concept } => {
                write!(f, "`{name}` is not a class `{concept}` accepts")
            }
            NlError::WrongArity {
                concept,
                expected,
                found,
            } => write!(
                f,
                "`{concept}` takes {expected} argument(s) but {found} were given"
            ),
            NlError::Malformed { text, reason } => write!(f, "cannot read `{text}`: {reason}"),
            NlError::Config(msg) => write!(f, "LLM backend configuration: {msg}"),
            NlError::Transport(msg) => write!(f, "LLM backend: {msg}"),
        }
    }
}

impl std::error::Error for NlError {}

impl From<NlError> for Diagnostic {
    fn from(err: NlError) -> Diagnostic {
        let message = err.to_string();
        match err {
            NlError::UnknownLabel { labels, .. } => {
                Diagnostic::error(codes::LABEL_NOT_IN_SET, message)
                    .with_hint(format!("use one of: {}", labels.join(", ")))
            }
            NlError::UnknownConcept { .. } => Diagnostic::error(codes::UNKNOWN_NAME, message)
                .with_note("the concept library does not define it"),
            NlError::UnknownClass { .. } => Diagnostic::error(codes::UNKNOWN_CLASS, message),
            NlError::WrongArity { .. } => Diagnostic::error(codes::WRONG_ARITY, message),
            NlError::Malformed { .. } => Diagnostic::error(codes::SYNTAX_ERROR, message)
                .with_hint("a literal looks like `not is_far_away_from(bush, ?)`"),
            // No code is reserved for explanation backends yet; these are failures of an
            // external model, like perception failures.
            NlError::Config(_) => Diagnostic::error(codes::PERCEPTION, message)
                .with_hint("set SYNAPSE_LLM_URL and SYNAPSE_LLM_MODEL, or use the offline parser"),
            NlError::Transport(_) => Diagnostic::error(codes::PERCEPTION, message),
        }
    }
}
