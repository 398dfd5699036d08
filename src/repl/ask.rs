//! `:ask`: active learning in the REPL.
//!
//! `:ask` learns from the session's demonstrations, asks `learn::query` for the pixel of
//! the current scene whose label they leave most uncertain, and shows it marked on the
//! scene's preview with the program's current guess. The session then waits: the next
//! entry is the answer — one of the preference's labels (added as a demonstration; the
//! program is learned again and what changed is reported) or `skip` (that pixel is never
//! proposed again). Any other entry drops the question and runs as usual.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use super::job;
use super::output::{Output, Reported};
use super::session::{interrupted, preview_png, Session};
use crate::check::types::Type;
use crate::demos::{Demo, DemoKind};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::{evaluate_cancellable, Cancellable, LabelMap};
use crate::ir::lower;
use crate::learn::{query, LearnResult, Proposal, QueryOptions};
use crate::render::{mark, overlay};
use crate::writeback::number;

/// A pixel `:ask` proposed, waiting for its label.
#[derive(Debug, Clone)]
pub struct Question {
    pub scene: PathBuf,
    pub x: u32,
    pub y: u32,
    pub guess: String,
    /// Hole values and the label shares of the scene when it was asked, to report what
    /// the answer changed.
    before: Vec<(String, f64, Type)>,
}

/// What became of an entry typed while a question was open.
pub enum Answer {
    /// It was the answer (or `skip`): these are the outputs.
    Taken(Vec<Output>),
    /// It was something else: the question is dropped (this note says so) and the entry
    /// runs as a command.
    Dropped(Output),
}

impl Session {
    pub(super) fn ask(&mut self, cancel: &AtomicBool) -> Result<Vec<Output>, Reported> {
        let pref = self.pref()?;
        let (dir, scene) = self.scene()?;
        if self.demos.is_empty() {
            return Err(Diagnostic::error(
                codes::DEMOS_INVALID,
                "`:ask` needs at least one demonstration to learn from",
            )
            .with_hint("label a pixel first with `:demo X Y LABEL`")
            .into());
        }
        let nothing_asked = "nothing was asked; the program is unchanged";
        let Some(result) = self.run_learning(cancel)? else {
            return Ok(interrupted(nothing_asked));
        };
        let program = self.compiled.checked.program.clone();
        let fail = |d: Diagnostic| self.reported(vec![d]);
        let lowered = lower(&program, pref).map_err(fail)?;
        let (demos, scenes, scene_dir) = (self.demos.clone(), self.scenes.clone(), dir.clone());
        let options = QueryOptions {
            count: 1,
            exclude: self.skipped.clone(),
            ..QueryOptions::default()
        };
        let learned = result.clone();
        let ir = lowered.clone();
        // Both the query and the preview read the whole scene.
        let Some(asked) = job::run(cancel, move |stop| -> Result<_, Diagnostic> {
            let dirs = std::slice::from_ref(&scene_dir);
            let proposals = query(&program, pref, &demos, &learned, &scenes, dirs, &options)?;
            let Some(p) = proposals.into_iter().next() else {
                return Ok(None);
            };
            // The preview: the scene labelled with the values just learned, the pixel marked.
            let mut values = vec![None; program.holes.len()];
            for h in &learned.holes {
                values[h.id] = Some(h.value);
            }
            let fields = Cancellable::new(scene.clone(), stop.clone());
            let map = evaluate_cancellable(&ir, &fields, &values, stop)?;
            let mut image = overlay(scene.image(), &map, 0.45);
            mark(&mut image, p.x, p.y);
            let png = preview_png(&image, stop)?;
            Ok(Some(Asked {
                proposal: p,
                map,
                png,
            }))
        }) else {
            return Ok(interrupted(nothing_asked));
        };
        let Some(Asked {
            proposal: p,
            map,
            png,
        }) = asked.map_err(fail)?
        else {
            return Ok(vec![Output::Text(format!(
                "nothing to ask about {}: every value the demonstrations leave optimal labels \
                 it alike (`:scene DIR` for another scene)",
                dir.display()
            ))]);
        };
        let path = self.write_preview("ask", &png)?;
        let labels = lowered.labels.join(", ");
        let question = format!(
            "Which label does ({}, {}) have? The program guesses {}; the answer pins down {}.\n\
             Answer with one of {labels}, or `skip`.",
            p.x,
            p.y,
            p.guess,
            p.holes.join(", ")
        );
        self.asked = Some(Question {
            scene: dir.clone(),
            x: p.x,
            y: p.y,
            guess: p.guess.clone(),
            before: hole_values(&result),
        });
        Ok(vec![
            Output::Preview {
                path,
                summary: format!(
                    "`{}` on {}, the pixel to label marked",
                    lowered.name,
                    dir.display()
                ),
                map,
                mark: Some((p.x, p.y)),
            },
            Output::Text(question),
        ])
    }

    /// Reads `input` as the answer to the open question (see the module docs).
    pub(super) fn answer(&mut self, input: &str, cancel: &AtomicBool) -> Answer {
        let Some(q) = self.asked.take() else {
            return Answer::Dropped(Output::Text(String::new()));
        };
        let word = input.trim().trim_start_matches(':');
        if matches!(word, "skip" | "s") {
            self.skipped.push((q.scene.clone(), q.x, q.y));
            return Answer::Taken(vec![Output::Text(format!(
                "skipped ({}, {}); `:ask` proposes another",
                q.x, q.y
            ))]);
        }
        let labels = self.labels().unwrap_or_default();
        let Some(label) = labels.iter().find(|l| l.as_str() == word).cloned() else {
            return Answer::Dropped(Output::Text(format!(
                "(not an answer to ({}, {}): the question is dropped)",
                q.x, q.y
            )));
        };
        Answer::Taken(self.take_answer(&q, &label, cancel))
    }

    fn take_answer(&mut self, q: &Question, label: &str, cancel: &AtomicBool) -> Vec<Output> {
        let id = format!("ask-{}", self.demos.len() + 1);
        self.demos.push(Demo {
            id: id.clone(),
            sentence: None,
            weight: 1.0,
            kind: DemoKind::Pixels {
                scene: q.scene.clone(),
                pixels: vec![(q.x, q.y, label.to_string())],
                mask: None,
            },
        });
        let mut out = vec![Output::Text(format!(
            "demonstration {id}: ({}, {}) is {label}{} ({} in all)",
            q.x,
            q.y,
            if label == q.guess {
                ", as the program guessed"
            } else {
                ""
            },
            self.demos.len()
        ))];
        let result = match self.run_learning(cancel) {
            Ok(Some(r)) => r,
            Ok(None) => {
                out.extend(interrupted(format!(
                    "learning again stopped; {id} is kept, the program is unchanged \
                     (`learn` to try again)"
                )));
                return out;
            }
            Err(r) => {
                out.push(Output::Diagnostics(r));
                return out;
            }
        };
        out.push(Output::Text(changes(&q.before, &result)));
        out.extend(self.learn_warnings(&result));
        match self.adopt(&result, cancel) {
            Ok(more) => out.extend(more),
            Err(r) => out.push(Output::Diagnostics(r)),
        }
        out
    }
}

/// What `:ask` found: the pixel to ask about and its preview.
struct Asked {
    proposal: Proposal,
    map: LabelMap,
    png: Vec<u8>,
}

fn hole_values(result: &LearnResult) -> Vec<(String, f64, Type)> {
    result
        .holes
        .iter()
        .map(|h| (h.name.clone(), h.value, h.ty))
        .collect()
}

/// "learned again: ?d_person 4.2 m → 3.1 m (optimal [2.9 .. 3.8)); ?d_pole unchanged".
fn changes(before: &[(String, f64, Type)], after: &LearnResult) -> String {
    let mut moved = Vec::new();
    let mut same = Vec::new();
    for h in &after.holes {
        let unit = match h.ty {
            Type::Meters => " m",
            Type::Degrees => " deg",
            _ => "",
        };
        let iv = h.interval;
        let interval = crate::writeback::interval_text(&iv, after.proven());
        match before.iter().find(|b| b.0 == h.name) {
            Some((_, old, _)) if *old == h.value => same.push(h.name.clone()),
            Some((_, old, _)) => moved.push(format!(
                "{} {}{unit} → {}{unit} ({interval})",
                h.name,
                number(*old),
                number(h.value)
            )),
            None => moved.push(format!(
                "{} = {}{unit} ({interval})",
                h.name,
                number(h.value)
            )),
        }
    }
    let mut text = format!(
        "learned again: {} of {} demonstrations satisfied",
        after.satisfied_demos(),
        after.demos.len()
    );
    for m in &moved {
        text.push_str(&format!("\n  {m}"));
    }
    if !same.is_empty() {
        text.push_str(&format!("\n  unchanged: {}", same.join(", ")));
    }
    text
}
