//! `synapse eval PROGRAM --demos FILE [--format json]`: how a complete program does on
//! demonstrations.
//!
//! Every labelled location counts: a feature-vector demonstration is one, a point or mask
//! demonstration one per labelled pixel. Reported: pixel accuracy (locations given their
//! label, of all labelled locations), demonstrations whose every location is right, IoU
//! per label and their mean (mIOU) pooled over the whole set, unlabelled pixels ignored
//! (the paper's CONTINGENCY metric), and for each wrong demonstration what was expected
//! and what the program said instead.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde_json::json;

use super::{report, LibraryArgs, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK};
use crate::demos::{Demo, DemoKind, FeatureVector};
use crate::diagnostics::Diagnostic;
use crate::eval::{evaluate, NO_LABEL};
use crate::ir::{lower, Lowered};
use crate::learn::evaluate_demos;
use crate::partial::PartialEvaluator;

#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// A learned program (every hole it uses has a value).
    pub program: PathBuf,
    /// Demonstrations file (TOML, see the README).
    #[arg(long, value_name = "FILE")]
    pub demos: PathBuf,
    /// Which preference, when the program has several.
    #[arg(long)]
    pub preference: Option<String>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

/// One demonstration's locations: how many, how many right, and the wrong ones by
/// (expected, got).
struct Scored {
    id: String,
    total: usize,
    right: usize,
    wrong: BTreeMap<(String, String), usize>,
}

pub fn run(args: EvalArgs) -> i32 {
    let compiled = match super::checked_program(&args.program, &args.lib, args.format) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let program = &compiled.checked.program;
    let fail = |d: Diagnostic| {
        report(&compiled.sources, &[d], args.format);
        EXIT_INPUT_ERROR
    };
    let (pref, demos) = match super::preference_and_demos(
        &compiled,
        args.preference.as_deref(),
        &args.demos,
        args.format,
    ) {
        Ok(found) => found,
        Err(code) => return code,
    };
    let labels = program.preferences[pref].labels.clone();
    let scenes = super::scenes::SceneDirs::new(program);
    // Checks every hole has a value and every demonstration fits its scene.
    if let Err(d) = evaluate_demos(program, pref, &demos, &scenes) {
        return fail(d);
    }
    let lowered = match lower(program, pref) {
        Ok(l) => l,
        Err(d) => return fail(d),
    };
    let values: Vec<Option<f64>> = program
        .holes
        .holes
        .iter()
        .map(|h| h.learned.as_ref().map(|l| l.value))
        .collect();
    let mut scored = Vec::with_capacity(demos.len());
    let k = labels.len();
    let (mut inter, mut union) = (vec![0usize; k], vec![0usize; k]);
    let mut any_pixels = false;
    for demo in &demos {
        let predicted = match predictions(demo, program, &lowered, &scenes, &values) {
            Ok(p) => p,
            Err(d) => return fail(d),
        };
        let mut s = Scored {
            id: demo.id.clone(),
            total: 0,
            right: 0,
            wrong: BTreeMap::new(),
        };
        for (expected, got) in predicted {
            s.total += 1;
            let e = labels.iter().position(|l| *l == expected);
            let g = (got != NO_LABEL).then_some(got as usize);
            if matches!(demo.kind, DemoKind::Pixels { .. }) {
                any_pixels = true;
                for l in 0..k {
                    let (t, p) = (e == Some(l), g == Some(l));
                    inter[l] += (t && p) as usize;
                    union[l] += (t || p) as usize;
                }
            }
            if e == g {
                s.right += 1;
            } else {
                let got = g
                    .and_then(|g| labels.get(g).cloned())
                    .unwrap_or_else(|| "no label".to_string());
                *s.wrong.entry((expected, got)).or_default() += 1;
            }
        }
        scored.push(s);
    }
    let correct = scored.iter().filter(|s| s.right == s.total).count();
    let locations: usize = scored.iter().map(|s| s.total).sum();
    let right: usize = scored.iter().map(|s| s.right).sum();
    let accuracy = right as f64 / locations.max(1) as f64;
    let iou: Vec<Option<f64>> = inter
        .iter()
        .zip(&union)
        .map(|(i, u)| (*u > 0).then(|| *i as f64 / *u as f64))
        .collect();
    let present: Vec<f64> = iou.iter().flatten().copied().collect();
    let miou = (!present.is_empty()).then(|| present.iter().sum::<f64>() / present.len() as f64);
    match args.format {
        OutputFormat::Json => {
            let per: serde_json::Map<String, serde_json::Value> = labels
                .iter()
                .zip(&iou)
                .map(|(l, v)| (l.clone(), json!(v)))
                .collect();
            let wrong: Vec<serde_json::Value> = scored
                .iter()
                .filter(|s| s.right < s.total)
                .map(|s| {
                    json!({
                        "id": s.id,
                        "locations": s.total,
                        "wrong": s.total - s.right,
                        "mistakes": s.wrong.iter().map(|((e, g), n)| json!({"expected": e, "got": g, "count": n})).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let v = json!({
                "correct": correct,
                "total": scored.len(),
                "accuracy": accuracy,
                "locations": {"correct": right, "total": locations},
                "wrong": wrong,
                "iou": if any_pixels { json!(per) } else { serde_json::Value::Null },
                "miou": if any_pixels { json!(miou) } else { serde_json::Value::Null },
            });
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => {
            outln!(
                "accuracy {:.1}%: {right} of {locations} labelled locations get their label; \
                 {correct} of {} demonstrations are right everywhere",
                100.0 * accuracy,
                scored.len()
            );
            for s in scored.iter().filter(|s| s.right < s.total) {
                let mistakes: Vec<String> = s
                    .wrong
                    .iter()
                    .map(|((e, g), n)| {
                        if s.total == 1 {
                            format!("expected {e}, got {g}")
                        } else {
                            format!("expected {e}, got {g} at {n} of {} pixels", s.total)
                        }
                    })
                    .collect();
                outln!("  wrong: {}: {}", s.id, mistakes.join("; "));
            }
            if any_pixels {
                for (l, v) in labels.iter().zip(&iou) {
                    match v {
                        Some(v) => outln!("  IoU {l}: {:.2}%", 100.0 * v),
                        None => outln!("  IoU {l}: no pixels"),
                    }
                }
                if let Some(m) = miou {
                    outln!("  mIOU: {:.2}%", 100.0 * m);
                }
            }
        }
    }
    EXIT_OK
}

/// (expected label, predicted label index or [`NO_LABEL`]) for each labelled location.
fn predictions(
    demo: &Demo,
    program: &crate::check::program::Program,
    lowered: &Lowered,
    scenes: &super::scenes::SceneDirs,
    values: &[Option<f64>],
) -> Result<Vec<(String, u8)>, Diagnostic> {
    match &demo.kind {
        DemoKind::Features { label, features } => {
            // Decided as learning decides it (feature vectors in full precision): the
            // label whose residual formula holds at the learned values.
            let source = FeatureVector {
                id: &demo.id,
                features,
                domain: &program.domain,
            };
            let holes = lowered.holes();
            let at: Vec<f64> = holes
                .iter()
                .map(|h| values.get(*h).copied().flatten().unwrap_or(f64::NAN))
                .collect();
            let evaluator = PartialEvaluator::new(lowered, &holes);
            let fields = evaluator.fields(&source)?;
            let mut got = NO_LABEL;
            for l in 0..lowered.labels.len() {
                if evaluator.residual(&fields, 0, l)?.eval(&at) {
                    got = l as u8;
                    break;
                }
            }
            Ok(vec![(label.clone(), got)])
        }
        DemoKind::Pixels { scene, pixels, .. } => {
            let scene = scenes.load(scene)?;
            let map = evaluate(lowered, scene.as_ref(), values)?;
            Ok(pixels
                .iter()
                .map(|(x, y, label)| {
                    let got = map
                        .pixels
                        .get(*y as usize * map.width + *x as usize)
                        .copied()
                        .unwrap_or(NO_LABEL);
                    (label.clone(), got)
                })
                .collect())
        }
    }
}
