//! `synapse query PROGRAM --demos FILE [--scene DIR]... [-n N] [--format json]`: the pixels
//! whose label the demonstrations leave most uncertain, to label next.
//!
//! Learns the program's holes from the demonstrations (as `learn` does, without writing
//! anything), then asks `learn::query` for the N most informative pixels of the given
//! scenes (by default, the scenes the demonstrations label).

use std::path::PathBuf;
use std::time::Duration;

use serde_json::json;

use super::{report, LibraryArgs, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK};
use crate::diagnostics::Diagnostic;
use crate::learn::{
    demonstrated_scenes, learn, query, LearnOptions, LearnResult, Proposal, QueryOptions,
};
use crate::solve::Limits;
use crate::writeback::number;

#[derive(clap::Args, Debug)]
pub struct QueryArgs {
    /// The sketch (or a learned program) whose holes the demonstrations constrain.
    pub program: PathBuf,
    /// Demonstrations file (TOML, see the README).
    #[arg(long, value_name = "FILE")]
    pub demos: PathBuf,
    /// A scene to ask about (repeatable); by default the scenes the demonstrations label.
    #[arg(long = "scene", value_name = "DIR")]
    pub scenes: Vec<PathBuf>,
    /// How many pixels to propose.
    #[arg(short = 'n', long = "count", default_value_t = 5)]
    pub count: usize,
    /// Which preference, when the program has several.
    #[arg(long)]
    pub preference: Option<String>,
    /// Time limit for learning, in seconds.
    #[arg(long, default_value_t = 30.0, value_parser = super::numbers::seconds)]
    pub time_limit: f64,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

pub fn run(args: QueryArgs) -> i32 {
    let compiled = match super::checked_program(&args.program, &args.lib, args.format) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let fail = |d: Diagnostic| {
        report(&compiled.sources, &[d], args.format);
        EXIT_INPUT_ERROR
    };
    let program = &compiled.checked.program;
    let (pref, demos) = match super::preference_and_demos(
        &compiled,
        args.preference.as_deref(),
        &args.demos,
        args.format,
    ) {
        Ok(found) => found,
        Err(code) => return code,
    };
    if let Some(missing) = args.scenes.iter().find(|s| !s.is_dir()) {
        return super::usage_error(&format!(
            "cannot read the scene {}: no such directory",
            missing.display()
        ));
    }
    let options = LearnOptions {
        limits: Limits {
            time: Duration::from_secs_f64(args.time_limit.max(0.001)),
            ..Limits::default()
        },
        ..LearnOptions::default()
    };
    let provider = super::scenes::SceneDirs::new(program);
    let result = match learn(program, pref, &demos, &provider, &options) {
        Ok(r) => r,
        Err(d) => return fail(d),
    };
    let scenes = if args.scenes.is_empty() {
        demonstrated_scenes(&demos)
    } else {
        args.scenes.clone()
    };
    let proposals = match query(
        program,
        pref,
        &demos,
        &result,
        &provider,
        &scenes,
        &QueryOptions {
            count: args.count,
            ..QueryOptions::default()
        },
    ) {
        Ok(p) => p,
        Err(d) => return fail(d),
    };
    match args.format {
        OutputFormat::Json => {
            let items: Vec<serde_json::Value> = proposals
                .iter()
                .map(|p| {
                    json!({
                        "scene": p.scene.display().to_string(),
                        "x": p.x,
                        "y": p.y,
                        "holes": p.holes,
                        "guess": p.guess,
                        "score": p.score,
                    })
                })
                .collect();
            let holes: serde_json::Map<String, serde_json::Value> = result
                .holes
                .iter()
                .map(|h| {
                    let end = |v: f64| if v.is_finite() { json!(v) } else { json!(null) };
                    (
                        h.name.trim_start_matches('?').to_string(),
                        json!({
                            "value": h.value,
                            "interval": [end(h.interval.lo), end(h.interval.hi)],
                            "interval_closed": [h.interval.lo_closed, h.interval.hi_closed],
                        }),
                    )
                })
                .collect();
            let v = json!({
                "preference": result.preference,
                "demonstrations": result.demos.len(),
                "holes": holes,
                "queries": items,
            });
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => print_text(&result, &proposals),
    }
    EXIT_OK
}

fn print_text(result: &LearnResult, proposals: &[Proposal]) {
    let (preference, demos) = (&result.preference, result.demos.len());
    if proposals.is_empty() {
        outln!(
            "learned `{preference}` from {demos} demonstrations: no pixel of these scenes is left uncertain \
             (every optimal value of every hole labels them alike)"
        );
        return;
    }
    outln!(
        "learned `{preference}` from {demos} demonstrations; {} pixel{} to label next, most informative first:",
        proposals.len(),
        if proposals.len() == 1 { "" } else { "s" }
    );
    for (i, p) in proposals.iter().enumerate() {
        let pins: Vec<String> = p
            .holes
            .iter()
            .map(|name| match result.holes.iter().find(|h| h.name == *name) {
                Some(h) => {
                    let (v, iv) = (h.value, h.interval);
                    let unit = match h.ty {
                        crate::check::types::Type::Meters => " m",
                        crate::check::types::Type::Degrees => " deg",
                        _ => "",
                    };
                    format!(
                        "{name} (now {}{unit}, {})",
                        number(v),
                        crate::writeback::interval_text(&iv, result.proven())
                    )
                }
                None => name.clone(),
            })
            .collect();
        outln!(
            "  {:>2}. {}  at {},{}  guess: {}  pins down {}",
            i + 1,
            p.scene.display(),
            p.x,
            p.y,
            p.guess,
            pins.join(", ")
        );
    }
}
