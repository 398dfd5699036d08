//! `synapse eval PROGRAM --demos FILE [--format json]`: how a complete program does on
//! demonstrations. Accuracy counts demonstrations whose every labelled pixel gets its
//! label; for labelled pixels, IoU per label and their mean (mIOU) pooled over the whole
//! set, unlabelled pixels ignored (the paper's CONTINGENCY metric).

use std::path::PathBuf;

use serde_json::json;

use super::{report, LibraryArgs, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK};
use crate::demos::{self, DemoKind};
use crate::diagnostics::Diagnostic;
use crate::eval::evaluate;
use crate::ir::lower;
use crate::learn::{evaluate_demos, pick_preference};

#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    pub program: PathBuf,
    #[arg(long, value_name = "FILE")]
    pub demos: PathBuf,
    #[arg(long)]
    pub preference: Option<String>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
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
    let pref = match pick_preference(program, args.preference.as_deref()) {
        Ok(p) => p,
        Err(d) => return fail(d),
    };
    if !args.demos.exists() {
        return super::usage_error(&format!(
            "cannot read {}: no such file",
            args.demos.display()
        ));
    }
    let labels = program.preferences[pref].labels.clone();
    let demos = match demos::load(&args.demos, &labels) {
        Ok(d) => d,
        Err(d) => return fail(d),
    };
    let scenes = super::scenes::SceneDirs::new(program);
    let outcomes = match evaluate_demos(program, pref, &demos, &scenes) {
        Ok(o) => o,
        Err(d) => return fail(d),
    };
    // Pooled confusion counts over every labelled pixel of every pixel demonstration.
    let k = labels.len();
    let mut inter = vec![0usize; k];
    let mut union = vec![0usize; k];
    let mut any_pixels = false;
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
    for demo in &demos {
        let DemoKind::Pixels { scene, pixels, .. } = &demo.kind else {
            continue;
        };
        any_pixels = true;
        let scene = match scenes.load(scene) {
            Ok(s) => s,
            Err(d) => return fail(d),
        };
        let map = match evaluate(&lowered, scene.as_ref(), &values) {
            Ok(m) => m,
            Err(d) => return fail(d),
        };
        for (x, y, label) in pixels {
            let truth = labels.iter().position(|l| l == label).unwrap_or(0);
            let predicted = map
                .pixels
                .get(*y as usize * map.width + *x as usize)
                .copied()
                .unwrap_or(255) as usize;
            for (l, (i, u)) in inter.iter_mut().zip(union.iter_mut()).enumerate() {
                let (t, p) = (truth == l, predicted == l);
                *i += (t && p) as usize;
                *u += (t || p) as usize;
            }
        }
    }
    let right = outcomes.iter().filter(|o| o.satisfied()).count();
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
            let v = json!({
                "correct": right,
                "total": outcomes.len(),
                "accuracy": right as f64 / outcomes.len().max(1) as f64,
                "wrong": outcomes.iter().filter(|o| !o.satisfied()).map(|o| &o.id).collect::<Vec<_>>(),
                "iou": if any_pixels { json!(per) } else { serde_json::Value::Null },
                "miou": if any_pixels { json!(miou) } else { serde_json::Value::Null },
            });
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => {
            println!(
                "{right} of {} demonstrations labelled correctly ({:.1}%)",
                outcomes.len(),
                100.0 * right as f64 / outcomes.len().max(1) as f64
            );
            for o in outcomes.iter().filter(|o| !o.satisfied()) {
                println!(
                    "  wrong: {} (labelled {})",
                    o.id,
                    o.label.as_deref().unwrap_or("mixed")
                );
            }
            if any_pixels {
                for (l, v) in labels.iter().zip(&iou) {
                    match v {
                        Some(v) => println!("  IoU {l}: {:.2}%", 100.0 * v),
                        None => println!("  IoU {l}: no pixels"),
                    }
                }
                if let Some(m) = miou {
                    println!("  mIOU: {:.2}%", 100.0 * m);
                }
            }
        }
    }
    EXIT_OK
}
