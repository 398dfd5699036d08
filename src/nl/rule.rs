//! [`RuleParser`], the offline explanation parser.
//!
//! Pipeline: [`tokenize`] → [`rewrite_measures`] → [`scan`] against a [`Lexicon`] derived from the vocabulary →
//! [`segments`] → one [`build`] per clause → assembly. Assembly picks the label (a forced
//! label wins; otherwise the first label mention, negation resolved by the [`LabelSet`]),
//! puts concessive clauses' facts first ("even though it is on a sidewalk" is a fact the
//! label holds *despite*, so it belongs to the rule's context and enters the CNF as a
//! conjunct), then the reasons in sentence order, and drops repeated clauses.

use super::clause::{build, Ellipsis};
use super::error::NlError;
use super::lexicon::Lexicon;
use super::measure::rewrite_measures;
use super::normalize::tokenize;
use super::scan::scan;
use super::segment::segments;
use super::types::{Parse, Vocabulary};
use super::ExplanationParser;

/// The offline, rule-based explanation parser. It needs no model and no network; all its
/// knowledge of a library comes from the [`Vocabulary`] passed to each parse.
#[derive(Debug, Clone, Copy, Default)]
pub struct RuleParser;

impl ExplanationParser for RuleParser {
    fn parse(
        &self,
        sentence: &str,
        vocab: &Vocabulary,
        forced_label: Option<&str>,
    ) -> Result<Parse, NlError> {
        vocab.check_forced_label(forced_label)?;
        let lexicon = Lexicon::new(vocab);
        let items = scan(&rewrite_measures(tokenize(sentence)), &lexicon);
        let mut parse = Parse::default();
        let mut concessive = Vec::new();
        let mut reasons = Vec::new();
        let mut mentioned = None;
        let mut ellipsis: Option<Ellipsis> = None;
        for segment in segments(&items) {
            let part = build(&segment, vocab, &lexicon, &mut ellipsis);
            if segment.concessive {
                concessive.extend(part.clauses);
            } else {
                reasons.extend(part.clauses);
            }
            parse.unknown.extend(part.unknown);
            parse.unknown_predicates.extend(part.unknown_predicates);
            if mentioned.is_none() {
                mentioned = part.label;
            }
        }
        parse.label = match forced_label {
            Some(label) => Some(label.to_string()),
            None => match mentioned {
                Some((word, negated, text)) => match lexicon.labels.resolve(word, negated) {
                    Some(i) => vocab.labels.get(i).cloned(),
                    None => {
                        let shown = if negated { format!("not {text}") } else { text };
                        parse.unknown.push(shown);
                        None
                    }
                },
                None => None,
            },
        };
        for clause in concessive {
            if !parse.cnf.contains(&clause) {
                parse.cnf.push(clause);
            }
        }
        parse.context = parse.cnf.len();
        for clause in reasons {
            if !parse.cnf.contains(&clause) {
                parse.cnf.push(clause);
            }
        }
        Ok(parse)
    }
}
