//! [`LlmParser`]: the explanation parser backed by an OpenAI-compatible chat-completions
//! endpoint, for users who have a model.
//!
//! Takes the same input as [`RuleParser`](super::RuleParser) and produces the same
//! [`Parse`]. The vocabulary is described to the model in the prompt and the model is asked
//! for one JSON object `{"label", "cnf", "unknown", "unknown_predicates"}` whose literals are
//! `.syn` text. The answer is untrusted: every literal is read back with
//! [`parse_literal`] (unknown concepts, classes, arities and non-hole numbers are rejected)
//! and the label must be in the label set. A rejected answer gets one retry with the error
//! fed back to the model; a second rejection is an error. Transport failures are not
//! retried.
//!
//! Configuration comes from the environment (`SYNAPSE_LLM_URL`, `SYNAPSE_LLM_MODEL`,
//! optional `SYNAPSE_LLM_KEY` and `SYNAPSE_LLM_TIMEOUT`) or a TOML file with keys `url`,
//! `model`, `key`, `timeout_secs`. Only `http://` URLs are supported (see
//! [`http`](super::http)). The timeout bounds each request to the endpoint as a whole
//! (connect, send, receive; a sentence takes at most two), and an answer may be at most
//! 16 MiB.

use std::time::Duration;

use serde::Deserialize;
use serde_json::{json, Value};

use super::error::NlError;
use super::http::post_json;
use super::literal_syntax::parse_literal;
use super::types::{ParamKind, Parse, Vocabulary};
use super::ExplanationParser;

/// Where and how to reach the model.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub struct LlmConfig {
    /// The chat-completions URL, e.g. `http://127.0.0.1:8000/v1/chat/completions`.
    pub url: String,
    pub model: String,
    /// Sent as `Authorization: Bearer <key>` when present.
    #[serde(default)]
    pub key: Option<String>,
    /// How long one request may take in all, from connecting to the last byte of the
    /// answer (at least 1 s).
    #[serde(default = "default_timeout")]
    pub timeout_secs: u64,
}

fn default_timeout() -> u64 {
    60
}

impl LlmConfig {
    /// Reads `SYNAPSE_LLM_URL`, `SYNAPSE_LLM_MODEL`, `SYNAPSE_LLM_KEY` and
    /// `SYNAPSE_LLM_TIMEOUT` (whole seconds, default 60). `Ok(None)` when no URL is set (the
    /// user has no model); an error when a URL is set without a model, or the timeout is
    /// not a whole number of seconds of at least 1.
    pub fn from_env() -> Result<Option<LlmConfig>, NlError> {
        Self::from_lookup(|name| std::env::var(name).ok())
    }

    /// [`from_env`](Self::from_env) over any variable lookup, so it can be tested without
    /// touching the process environment.
    pub fn from_lookup(
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<LlmConfig>, NlError> {
        let Some(url) = lookup("SYNAPSE_LLM_URL").filter(|u| !u.trim().is_empty()) else {
            return Ok(None);
        };
        let model = lookup("SYNAPSE_LLM_MODEL")
            .filter(|m| !m.trim().is_empty())
            .ok_or_else(|| {
                NlError::Config("SYNAPSE_LLM_URL is set but SYNAPSE_LLM_MODEL is not".into())
            })?;
        let timeout_secs = match lookup("SYNAPSE_LLM_TIMEOUT").filter(|t| !t.trim().is_empty()) {
            None => default_timeout(),
            Some(text) => text
                .trim()
                .parse::<u64>()
                .ok()
                .filter(|&secs| secs >= 1)
                .ok_or_else(|| {
                    NlError::Config(format!(
                        "SYNAPSE_LLM_TIMEOUT is `{text}`; it must be a whole number of \
                         seconds, at least 1"
                    ))
                })?,
        };
        Ok(Some(LlmConfig {
            url,
            model,
            key: lookup("SYNAPSE_LLM_KEY").filter(|k| !k.is_empty()),
            timeout_secs,
        }))
    }

    /// Reads a TOML configuration (`url`, `model`, optional `key` and `timeout_secs`).
    pub fn from_toml(text: &str) -> Result<LlmConfig, NlError> {
        let config: LlmConfig = toml::from_str(text).map_err(|e| NlError::Config(e.to_string()))?;
        if config.timeout_secs == 0 {
            // 0 would make every request time out before it is sent.
            return Err(NlError::Config(
                "`timeout_secs` is 0; it must be a whole number of seconds, at least 1".into(),
            ));
        }
        Ok(config)
    }

    pub fn from_file(path: &std::path::Path) -> Result<LlmConfig, NlError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| NlError::Config(format!("{}: {e}", path.display())))?;
        Self::from_toml(&text)
    }
}

/// The LLM-backed explanation parser.
#[derive(Debug, Clone)]
pub struct LlmParser {
    config: LlmConfig,
}

impl LlmParser {
    pub fn new(config: LlmConfig) -> Self {
        LlmParser { config }
    }

    fn complete(&self, messages: &[Value]) -> Result<String, NlError> {
        let body = json!({
            "model": self.config.model,
            "messages": messages,
            "temperature": 0,
        });
        let mut headers = Vec::new();
        if let Some(key) = &self.config.key {
            headers.push(("Authorization".to_string(), format!("Bearer {key}")));
        }
        let timeout = Duration::from_secs(self.config.timeout_secs.max(1));
        let text = post_json(&self.config.url, &headers, &body.to_string(), timeout)?;
        let reply: Value = serde_json::from_str(&text).map_err(|e| NlError::Malformed {
            text: excerpt(&text),
            reason: format!("the endpoint's reply is not JSON: {e}"),
        })?;
        reply["choices"][0]["message"]["content"]
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| NlError::Malformed {
                text: excerpt(&text),
                reason: "no choices[0].message.content in the reply".into(),
            })
    }
}

impl ExplanationParser for LlmParser {
    fn parse(
        &self,
        sentence: &str,
        vocab: &Vocabulary,
        forced_label: Option<&str>,
    ) -> Result<Parse, NlError> {
        vocab.check_forced_label(forced_label)?;
        let mut messages = vec![
            json!({"role": "system", "content": system_prompt(vocab)}),
            json!({"role": "user", "content": user_prompt(sentence, forced_label)}),
        ];
        let first = self.complete(&messages)?;
        match validate_answer(&first, vocab, forced_label) {
            Ok(parse) => Ok(parse),
            Err(err) => {
                messages.push(json!({"role": "assistant", "content": first}));
                messages.push(json!({
                    "role": "user",
                    "content": format!(
                        "Your answer was rejected: {err}. Use only the concepts, classes and \
                         labels listed. Answer again with only the JSON object."
                    ),
                }));
                let second = self.complete(&messages)?;
                validate_answer(&second, vocab, forced_label)
            }
        }
    }
}

/// Describes the vocabulary and the answer format.
pub fn system_prompt(vocab: &Vocabulary) -> String {
    let mut s = String::from(
        "You turn a person's explanation of a preference into a label and a formula in \
         conjunctive normal form over a concept library.\n\nConcepts:\n",
    );
    for c in &vocab.concepts {
        let params: Vec<&str> = c
            .params
            .iter()
            .map(|p| match p {
                ParamKind::Object => "object",
                ParamKind::Terrain => "terrain",
                ParamKind::Class => "object or terrain",
                ParamKind::Number => "?",
            })
            .collect();
        s.push_str(&format!("- {}({}): {}\n", c.name, params.join(", "), c.doc));
    }
    s.push_str(&format!(
        "\nObjects: {}\nTerrains: {}\nLabels: {}\n\n",
        vocab.objects.join(", "),
        vocab.terrains.join(", "),
        vocab.labels.join(", ")
    ));
    s.push_str(
        "Write each literal as `.syn` text: a concept applied to classes, with `?` for every \
         numeric parameter, optionally preceded by `not`, e.g. `not is_far_away_from(bush, ?)`.\n\
         Facts in concessive clauses (\"even though ...\") are conjuncts too.\n\
         Answer with only a JSON object: {\"label\": one of the labels or null, \"cnf\": a list \
         of clauses, each a list of literal strings (a disjunction), \"unknown\": words you \
         could not place, \"unknown_predicates\": phrases that need a concept the library \
         lacks, e.g. \"in the shade\"}.",
    );
    s
}

fn user_prompt(sentence: &str, forced_label: Option<&str>) -> String {
    match forced_label {
        Some(label) => format!("Explanation (its label is `{label}`): {sentence}"),
        None => format!("Explanation: {sentence}"),
    }
}

#[derive(Deserialize)]
struct Answer {
    label: Option<String>,
    #[serde(default)]
    cnf: Vec<Vec<String>>,
    #[serde(default)]
    unknown: Vec<String>,
    #[serde(default)]
    unknown_predicates: Vec<String>,
}

/// Reads and validates a model's answer (a JSON object, possibly inside a code fence).
pub fn validate_answer(
    content: &str,
    vocab: &Vocabulary,
    forced_label: Option<&str>,
) -> Result<Parse, NlError> {
    let malformed = |reason: String| NlError::Malformed {
        text: excerpt(content),
        reason,
    };
    let start = content.find('{');
    let end = content.rfind('}');
    let json_text = match (start, end) {
        (Some(s), Some(e)) if s < e => &content[s..=e],
        _ => return Err(malformed("the answer holds no JSON object".into())),
    };
    let answer: Answer = serde_json::from_str(json_text)
        .map_err(|e| malformed(format!("not the asked JSON: {e}")))?;
    let label = match (forced_label, answer.label) {
        (Some(forced), _) => Some(forced.to_string()),
        (None, Some(label)) if vocab.labels.contains(&label) => Some(label),
        (None, Some(label)) => {
            return Err(NlError::UnknownLabel {
                label,
                labels: vocab.labels.clone(),
            })
        }
        (None, None) => None,
    };
    let mut cnf = Vec::new();
    for clause in &answer.cnf {
        if clause.is_empty() {
            return Err(malformed("an empty clause".into()));
        }
        let lits = clause
            .iter()
            .map(|l| parse_literal(l, vocab))
            .collect::<Result<Vec<_>, _>>()?;
        cnf.push(lits);
    }
    Ok(Parse {
        label,
        cnf,
        // The answer format does not mark concessive facts.
        context: 0,
        unknown: answer.unknown,
        unknown_predicates: answer.unknown_predicates,
    })
}

fn excerpt(text: &str) -> String {
    text.chars().take(200).collect()
}
