//! `synapse learn PROGRAM --demos FILE [-o OUT | --write] [--format json]`

use std::path::PathBuf;
use std::time::Duration;

use serde_json::json;

use super::{report, LibraryArgs, OutputFormat};
use super::{EXIT_INPUT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::Diagnostic;
use crate::fsutil::write_atomic;
use crate::learn::{learn, LearnOptions, LearnResult};
use crate::solve::{Backend, Interval, Limits};
use crate::writeback::{number, write_back};

#[derive(clap::Args, Debug)]
pub struct LearnArgs {
    /// The sketch (or a learned program, to learn again). With --from-sentences: the
    /// program to start from (its domain and concepts), optional.
    pub program: Option<PathBuf>,
    /// Demonstrations file (TOML, see the README).
    #[arg(long, value_name = "FILE")]
    pub demos: PathBuf,
    /// Write the learned program here.
    #[arg(short, long, value_name = "OUT", conflicts_with = "write")]
    pub output: Option<PathBuf>,
    /// Write the learned program back into PROGRAM.
    #[arg(long)]
    pub write: bool,
    /// Which preference to learn, when the program has several.
    #[arg(long)]
    pub preference: Option<String>,
    /// Solver: auto (exact when the shape allows, else z3), exact or z3.
    #[arg(long, value_enum, default_value = "auto")]
    pub solver: SolverChoice,
    /// Time limit for the solver, in seconds; the best program found so far is kept.
    #[arg(long, default_value_t = 30.0, value_parser = super::numbers::seconds)]
    pub time_limit: f64,
    /// Memory limit for z3, in MB (64 to 1048576).
    #[arg(long, default_value_t = 4096, value_parser = super::numbers::memory_mb)]
    pub memory_limit: u64,
    /// Weight newer demonstrations more: the weight halves every N demonstrations back.
    #[arg(long, value_name = "N", value_parser = super::numbers::positive)]
    pub recency_half_life: Option<f64>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    /// Build the sketch from the demonstrations' sentences, one demonstration at a time,
    /// learning after each and reporting the accuracy on all of them.
    #[arg(long)]
    pub from_sentences: bool,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SolverChoice {
    Auto,
    Exact,
    Z3,
}

pub fn run(args: LearnArgs) -> i32 {
    // The time limit bounds the whole command, reading and compiling included.
    let started = std::time::Instant::now();
    if args.from_sentences {
        return super::sketch::learn_from_sentences(&args);
    }
    let Some(program_path) = args.program.clone() else {
        return super::usage_error("learn needs a PROGRAM (or --from-sentences)");
    };
    let compiled = match super::checked_program(&program_path, &args.lib, args.format) {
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
    let options = LearnOptions {
        backend: match args.solver {
            SolverChoice::Auto => Backend::Auto,
            SolverChoice::Exact => Backend::Exact,
            SolverChoice::Z3 => Backend::Z3,
        },
        limits: Limits {
            time: Duration::from_secs_f64(args.time_limit.max(0.001)),
            memory_mb: args.memory_limit,
        },
        recency_half_life: args.recency_half_life,
        deadline: started.checked_add(Duration::from_secs_f64(args.time_limit)),
        ..LearnOptions::default()
    };
    let scenes = super::scenes::SceneDirs::new(program);
    let result = match learn(program, pref, &demos, &scenes, &options) {
        Ok(r) => r,
        Err(d) => return fail(d),
    };
    let warnings = crate::learn::warnings(&result, args.time_limit);
    let values = result.new_values();
    let summary = format!(
        "Learned by `synapse learn` from {} demonstrations ({} satisfied, {} of {} labelled pixels).{}",
        result.demos.len(),
        result.satisfied_demos(),
        result.satisfied_pixels(),
        result.labelled_pixels,
        result.limit_note()
    );
    let target = if args.write {
        Some(program_path.clone())
    } else {
        args.output.clone()
    };
    // `learned from` names the demonstrations relative to the program it is written into,
    // so the pair can move together (to the working directory when printed).
    let home = target
        .as_deref()
        .and_then(|t| t.parent())
        .unwrap_or(std::path::Path::new("."));
    let source = crate::fsutil::relative_to(home, &args.demos)
        .display()
        .to_string();
    let text = match write_back(&compiled, &values, &source, &summary) {
        Ok(t) => t,
        Err(d) => return fail(d),
    };
    if let Some(path) = &target {
        match write_atomic(path, text.as_bytes()) {
            Ok(w) => w.report(path),
            Err(e) => return super::usage_error(&format!("cannot write {}: {e}", path.display())),
        }
    }
    match args.format {
        OutputFormat::Json => {
            let mut v = to_json(&result, target.is_none().then_some(&text));
            v["warnings"] = json!(warnings
                .iter()
                .map(|d| d.to_json(&compiled.sources))
                .collect::<Vec<_>>());
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => {
            print_text(&result);
            if target.is_none() {
                outln!("\n{text}");
            }
        }
    }
    if !warnings.is_empty() && args.format == OutputFormat::Text {
        report(&compiled.sources, &warnings, OutputFormat::Text);
    }
    let _ = EXIT_USAGE;
    EXIT_OK
}

fn interval_json(i: &Interval) -> serde_json::Value {
    let end = |v: f64| {
        if v.is_finite() {
            json!(v)
        } else {
            serde_json::Value::Null
        }
    };
    json!([end(i.lo), end(i.hi)])
}

fn to_json(r: &LearnResult, program: Option<&String>) -> serde_json::Value {
    let holes: serde_json::Map<String, serde_json::Value> = r
        .holes
        .iter()
        .map(|h| {
            (
                h.name.trim_start_matches('?').to_string(),
                json!({
                    "value": h.value,
                    "interval": interval_json(&h.interval),
                    "interval_closed": [h.interval.lo_closed, h.interval.hi_closed],
                    "type": h.ty.to_string(),
                }),
            )
        })
        .collect();
    let mut v = json!({
        "preference": r.preference,
        "satisfied": r.satisfied_demos(),
        "total": r.demos.len(),
        "pixels": {"satisfied": r.satisfied_pixels(), "total": r.labelled_pixels},
        "holes": holes,
        "unsatisfied": r.demos.iter().filter(|d| !d.satisfied()).map(|d| json!({"id": d.id, "label": d.label, "pixels": d.pixels, "satisfied_pixels": d.satisfied_pixels})).collect::<Vec<_>>(),
        "stated": r.stated.iter().map(|s| json!({
            "hole": r.holes.iter().find(|h| h.id == s.hole).map(|h| h.name.trim_start_matches('?').to_string()),
            "value": s.value,
            "demo": s.demo,
            "text": s.text,
            "used": s.used,
            "inside": s.inside,
        })).collect::<Vec<_>>(),
        "optimal": r.solution.optimal,
        "intervals_maximal": r.solution.intervals_maximal,
        "solver": format!("{:?}", r.solution.backend).to_lowercase(),
        "constraints": r.constraints,
        "seconds": r.solution.stats.elapsed.as_secs_f64(),
    });
    if let Some(p) = program {
        v["program"] = json!(p);
    }
    v
}

fn print_text(r: &LearnResult) {
    outln!(
        "learned `{}`: {} of {} demonstrations satisfied ({} of {} labelled pixels), {} solver{}",
        r.preference,
        r.satisfied_demos(),
        r.demos.len(),
        r.satisfied_pixels(),
        r.labelled_pixels,
        format!("{:?}", r.solution.backend).to_lowercase(),
        if r.proven() {
            ", optimal"
        } else if r.solution.optimal && r.solution.backend == Backend::Z3 {
            ", optimal (atoms over several holes: each interval is its value alone)"
        } else if r.solution.optimal {
            ", optimal objective (the time limit stopped widening the intervals)"
        } else {
            ", time limit reached: the best found, not proven optimal"
        }
    );
    let width = r.holes.iter().map(|h| h.name.len()).max().unwrap_or(0);
    for h in &r.holes {
        let unit = match h.ty {
            crate::check::types::Type::Meters => " m",
            crate::check::types::Type::Degrees => " deg",
            _ => "",
        };
        outln!(
            "  {:width$} = {}{unit}   {}",
            h.name,
            number(h.value),
            crate::writeback::interval_text(&h.interval, r.proven()),
        );
    }
    for d in r.demos.iter().filter(|d| !d.satisfied()) {
        outln!(
            "  not satisfied: demonstration {} ({}{})",
            d.id,
            d.label.as_deref().unwrap_or("mixed labels"),
            if d.pixels > 1 {
                format!(", {} of {} pixels right", d.satisfied_pixels, d.pixels)
            } else {
                String::new()
            }
        );
    }
}
