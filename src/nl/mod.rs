//! Explanation parsing: a person's sentence becomes a label and a CNF formula over the
//! concept library (the paper's Algorithm 1, first step).
//!
//! Input: a sentence ("This is not safe since it is not far from bushes, even though its on
//! a sidewalk.") and a [`Vocabulary`] (concepts with parameter kinds and doc comments, the
//! domain's classes, the preference's labels). Output: a [`Parse`] — the label (`unsafe`),
//! the CNF (`is_on(sidewalk) and not is_far_away_from(bush, ?)`), and what the parser could
//! not place, split into unknown words and phrases that look like predicates the library
//! lacks ("in the shade").
//!
//! Backends implement [`ExplanationParser`]: [`RuleParser`] is the offline default, a
//! semantic parser whose lexicon is derived from the vocabulary on every call. The stages
//! of [`RuleParser`], one file each: `normalize` (tokens) → `measure` ("at least 3 m
//! from" → "far from") → `scan` (phrases, by longest
//! match against the `lexicon`, itself built from `synonyms` and the vocabulary) →
//! `segment` (clauses) → `clause` (literals with polarity) → `rule` (assembly).
//! [`literal_syntax`] reads `.syn` literal text back into [`Literal`]s against a vocabulary.
//! [`LlmParser`] is the optional model-backed backend (`llm`, over the minimal `http`
//! client); it validates the model's answer with [`literal_syntax`] before use.

mod clause;
mod error;
mod http;
mod labels;
mod lexicon;
pub mod literal_syntax;
mod llm;
mod measure;
mod normalize;
mod prelude;
mod quantity;
mod rule;
mod scan;
mod segment;
mod synonyms;
mod types;

pub use error::NlError;
pub use llm::{system_prompt, validate_answer, LlmConfig, LlmParser};
pub use normalize::tokenize;
pub use prelude::{contingency_vocabulary, prelude_concepts};
pub use quantity::{quantities, Quantity, QuantityUnit};
pub use rule::RuleParser;
pub use types::{ConceptInfo, LitArg, Literal, ParamKind, Parse, Vocabulary};

/// A way to read an explanation sentence.
pub trait ExplanationParser {
    /// Parses `sentence` against `vocab`. With `forced_label` the parse's label is that
    /// label (the demonstration's own), whatever the sentence says; it must be one of
    /// `vocab.labels`.
    fn parse(
        &self,
        sentence: &str,
        vocab: &Vocabulary,
        forced_label: Option<&str>,
    ) -> Result<Parse, NlError>;
}

/// The parser a command should use: the [`LlmParser`] when `SYNAPSE_LLM_URL` (and
/// `SYNAPSE_LLM_MODEL`) are set, the offline [`RuleParser`] otherwise. An incomplete LLM
/// configuration is an error rather than a silent fallback.
pub fn parser_from_env() -> Result<Box<dyn ExplanationParser>, NlError> {
    Ok(match LlmConfig::from_env()? {
        Some(config) => Box::new(LlmParser::new(config)),
        None => Box::new(RuleParser),
    })
}
