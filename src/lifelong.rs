//! Learning from sentences (the paper's Algorithm 1, run over a demonstration sequence):
//! a starting program (a domain and concepts, or nothing) and demonstrations that carry
//! sentences → one sketch update and one parameter synthesis per demonstration.
//!
//! Step i parses demonstration i's sentence against the current program's vocabulary
//! (with the demonstration's own label forced, since the physical demonstration is what
//! the person showed), merges it into the sketch ([`crate::sketch::update_sketch`]), learns
//! the holes from demonstrations 1..=i ([`crate::learn::learn`], which keeps earlier values
//! that stay optimal) and writes them back, then measures the program on *all*
//! demonstrations: the lifelong-learning curve. A demonstration without a sentence still
//! counts for learning. A batch run cannot ask for a missing predicate's definition (the
//! `synapse sketch` dialogue does), so the sketch takes the literals that were understood
//! and the step names the predicates the library lacks.

use crate::demos::Demo;
use crate::diagnostics::Diagnostic;
use crate::learn::{evaluate_demos, learn, pick_preference, LearnOptions, SceneProvider};
use crate::load::Compiled;
use crate::nl::{ExplanationParser, Parse};
use crate::sketch::{labels_of, update_sketch, vocabulary, Change, Signature, SketchRequest};
use crate::writeback::write_back;

/// What one demonstration did to the program.
#[derive(Debug, Clone)]
pub struct Step {
    pub demo: String,
    pub parse: Option<Parse>,
    /// The sketch change, or why there was none.
    pub change: String,
    /// Demonstrations of the whole sequence the program labels right after this step
    /// (`None` while there is no preference to evaluate).
    pub correct: Option<usize>,
    /// How many of the demonstrations seen so far the solver's values satisfy (before
    /// they are written into the program's text).
    pub fit: Option<usize>,
    pub total: usize,
}

/// The whole run.
#[derive(Debug, Clone)]
pub struct Run {
    pub steps: Vec<Step>,
    /// The final program: the last sketch with its learned values.
    pub program: String,
}

/// The fixed inputs of a run.
pub struct Lifelong<'a> {
    /// Compiles a program text with the caller's resolver.
    pub compile: &'a dyn Fn(&str) -> Compiled,
    pub parser: &'a dyn ExplanationParser,
    /// Concepts of the user's library the program may import.
    pub library: &'a [Signature],
    /// Labels (and the name) of the preference to create if the program has none.
    pub labels: &'a [String],
    pub preference: &'a str,
    pub scenes: &'a dyn SceneProvider,
    pub options: &'a LearnOptions,
    /// Where the demonstrations came from, for the `learned from "…"` block.
    pub source: &'a str,
}

impl Lifelong<'_> {
    /// Runs the demonstrations in order from `start`.
    pub fn run(&self, start: &str, demos: &[Demo]) -> Result<Run, Diagnostic> {
        let mut text = start.to_string();
        let mut steps = Vec::with_capacity(demos.len());
        for (i, demo) in demos.iter().enumerate() {
            let compiled = (self.compile)(&text);
            if compiled.has_errors() {
                return Err(compiled
                    .diagnostics
                    .iter()
                    .find(|d| d.is_error())
                    .cloned()
                    .unwrap_or_else(|| {
                        Diagnostic::error(
                            crate::diagnostics::codes::SYNTAX_ERROR,
                            "the program does not check",
                        )
                    }));
            }
            let (parse, change) = self.sketch_step(&compiled, demo, &mut text)?;
            let (fit, correct) = match self.learn_step(&mut text, &demos[..=i], demos)? {
                Some((fit, correct)) => (Some(fit), Some(correct)),
                None => (None, None),
            };
            steps.push(Step {
                demo: demo.id.clone(),
                parse,
                change,
                correct,
                fit,
                total: demos.len(),
            });
        }
        Ok(Run {
            steps,
            program: text,
        })
    }

    fn sketch_step(
        &self,
        compiled: &Compiled,
        demo: &Demo,
        text: &mut String,
    ) -> Result<(Option<Parse>, String), Diagnostic> {
        let Some(sentence) = demo.sentence.as_deref() else {
            return Ok((None, "no sentence".into()));
        };
        let program = &compiled.checked.program;
        let labels = match pick_preference(program, Some(self.preference))
            .or_else(|_| pick_preference(program, None))
        {
            Ok(p) => labels_of(program, p),
            Err(_) => self.labels.to_vec(),
        };
        let vocab = vocabulary(program, self.library, &labels);
        let forced = demo.label().filter(|l| labels.iter().any(|x| x == l));
        let parse = self.parser.parse(sentence, &vocab, forced)?;
        // In a batch run there is no one to ask for a missing predicate's definition: the
        // sketch takes what was understood and the step says what was not.
        let lacking = if parse.unknown_predicates.is_empty() {
            String::new()
        } else {
            format!(
                " (the library lacks: {})",
                parse.unknown_predicates.join(", ")
            )
        };
        let preference = (!program.preferences.is_empty())
            .then_some(self.preference)
            .filter(|p| program.preference(p).is_some());
        let request = SketchRequest {
            parse: &parse,
            preference,
            new_preference: Some((self.preference, self.labels)),
        };
        let change = match update_sketch(compiled, self.library, &request, self.compile) {
            Ok(update) => {
                if !matches!(update.change, Change::Unchanged(_)) {
                    *text = update.text;
                }
                update.change.to_string()
            }
            // A sentence the sketch cannot take is reported in the step, not fatal: the
            // demonstration still counts for learning.
            Err(d) => format!("unchanged: {}", d.message),
        };
        Ok((Some(parse), format!("{change}{lacking}")))
    }

    /// Learns the holes from `seen`, writes them into `text`, and counts how many of
    /// `seen` the solver satisfied and how many of `all` the written program labels right.
    fn learn_step(
        &self,
        text: &mut String,
        seen: &[Demo],
        all: &[Demo],
    ) -> Result<Option<(usize, usize)>, Diagnostic> {
        let compiled = (self.compile)(text);
        let program = &compiled.checked.program;
        let Ok(pref) = pick_preference(program, Some(self.preference))
            .or_else(|_| pick_preference(program, None))
        else {
            return Ok(None);
        };
        let result = learn(program, pref, seen, self.scenes, self.options)?;
        let values = result.new_values();
        let summary = format!(
            "Learned by `synapse learn --from-sentences` from the first {} demonstrations ({} satisfied).",
            seen.len(),
            result.satisfied_demos()
        );
        *text = write_back(&compiled, &values, self.source, &summary)?;
        let learned = (self.compile)(text);
        let outcomes = evaluate_demos(&learned.checked.program, pref, all, self.scenes)?;
        let correct = outcomes.iter().filter(|o| o.satisfied()).count();
        Ok(Some((result.satisfied_demos(), correct)))
    }
}
