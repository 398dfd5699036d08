//! `synapse run PROGRAM --scene DIR [-o labels.png] [--overlay overlay.png] [--format json]`

use std::path::PathBuf;
use std::time::Instant;

use serde_json::json;

use super::{report, LibraryArgs, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK};
use crate::diagnostics::{codes, Diagnostic};
use crate::eval::{evaluate, FeatureSource};
use crate::fsutil::write_atomic;
use crate::render::{label_png, overlay, png_bytes};

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// A program whose holes are learned (or given with --holes).
    pub program: PathBuf,
    /// Scene directory (with its scene.toml).
    #[arg(long, value_name = "DIR")]
    pub scene: PathBuf,
    /// Write the label map: 8-bit PNG, k+1 for the k-th label, 0 for no label.
    #[arg(short, long, value_name = "labels.png")]
    pub output: Option<PathBuf>,
    /// Write the camera image with the labels blended over it.
    #[arg(long, value_name = "overlay.png")]
    pub overlay: Option<PathBuf>,
    /// Values for holes, overriding learned ones: `d_person=2.5,max_slope=3`.
    #[arg(long, value_name = "NAME=VALUE,...", value_parser = parse_holes)]
    pub holes: Option<HoleAssignments>,
    #[arg(long)]
    pub preference: Option<String>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

/// `--holes a=1,b=2`, parsed.
#[derive(Debug, Clone, Default)]
pub struct HoleAssignments(pub Vec<(String, f64)>);

/// Values must be finite numbers (a hole's value is a threshold: `nan` would make every
/// comparison false, `inf` every one decided), each hole named once.
fn parse_holes(text: &str) -> Result<HoleAssignments, String> {
    let pairs = text
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|pair| {
            let (name, value) = pair
                .split_once('=')
                .ok_or_else(|| format!("`{pair}` is not NAME=VALUE"))?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| format!("`{value}` is not a number"))?;
            if !v.is_finite() {
                return Err(format!(
                    "`{}` is not a value for a hole: give a finite number",
                    value.trim()
                ));
            }
            Ok((name.trim().trim_start_matches('?').to_string(), v))
        })
        .collect::<Result<Vec<_>, String>>()?;
    for (i, (name, _)) in pairs.iter().enumerate() {
        if pairs[..i].iter().any(|(other, _)| other == name) {
            return Err(format!("?{name} is given twice"));
        }
    }
    Ok(HoleAssignments(pairs))
}

pub fn run(args: RunArgs) -> i32 {
    let started = Instant::now();
    let compiled = match super::checked_program(&args.program, &args.lib, args.format) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let fail = |d: Diagnostic| {
        report(&compiled.sources, &[d], args.format);
        EXIT_INPUT_ERROR
    };
    let program = &compiled.checked.program;
    let overrides = args.holes.as_ref().map(|h| h.0.as_slice()).unwrap_or(&[]);
    let super::Runnable {
        lowered,
        holes: values,
        ..
    } = match super::runnable(program, args.preference.as_deref(), overrides) {
        Ok(r) => r,
        Err(d) => return fail(d),
    };
    if !args.scene.join("scene.toml").exists()
        && !args.scene.join("scene.json").exists()
        && !args.scene.is_dir()
    {
        return super::usage_error(&format!(
            "cannot read scene {}: no such directory",
            args.scene.display()
        ));
    }
    let scenes = super::scenes::SceneDirs::new(program);
    let scene = match scenes.load(&args.scene) {
        Ok(s) => s,
        Err(d) => return fail(d),
    };
    let loaded = started.elapsed();
    // Compute the fields first so that the timings separate perception maps from the program.
    let t_features = Instant::now();
    for f in lowered.features() {
        if let Err(d) = scene.field(f) {
            return fail(d);
        }
    }
    let features_time = t_features.elapsed();
    let t_eval = Instant::now();
    let map = match evaluate(&lowered, scene.as_ref(), &values) {
        Ok(m) => m,
        Err(d) => return fail(d),
    };
    let eval_time = t_eval.elapsed();
    let write = |path: &PathBuf, bytes: Result<Vec<u8>, image::ImageError>| -> Result<(), i32> {
        let bytes = bytes.map_err(|e| {
            fail(Diagnostic::error(
                codes::SCENE_IO,
                format!("cannot encode {}: {e}", path.display()),
            ))
        })?;
        write_atomic(path, &bytes)
            .map(|w| w.report(path))
            .map_err(|e| super::usage_error(&format!("cannot write {}: {e}", path.display())))
    };
    if let Some(path) = &args.output {
        if let Err(code) = write(path, png_bytes(&label_png(&map))) {
            return code;
        }
    }
    if let Some(path) = &args.overlay {
        if let Err(code) = write(path, png_bytes(&overlay(scene.image(), &map, 0.45))) {
            return code;
        }
    }
    let shares = map.shares();
    match args.format {
        OutputFormat::Json => {
            let share: serde_json::Map<String, serde_json::Value> =
                shares.iter().map(|(l, s)| (l.clone(), json!(s))).collect();
            let v = json!({
                "preference": lowered.name,
                "width": map.width,
                "height": map.height,
                "share": share,
                "features": lowered.features().iter().map(|f| f.to_string()).collect::<Vec<_>>(),
                "seconds": {
                    "load": loaded.as_secs_f64(),
                    "features": features_time.as_secs_f64(),
                    "evaluate": eval_time.as_secs_f64(),
                    "total": started.elapsed().as_secs_f64(),
                },
                "labels_png": args.output.as_ref().map(|p| p.display().to_string()),
                "overlay_png": args.overlay.as_ref().map(|p| p.display().to_string()),
            });
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
        OutputFormat::Text => {
            let parts: Vec<String> = shares
                .iter()
                .map(|(l, s)| format!("{l} {:.1}%", 100.0 * s))
                .collect();
            outln!(
                "`{}` on {} ({}×{}): {}",
                lowered.name,
                args.scene.display(),
                map.width,
                map.height,
                parts.join(", ")
            );
            outln!(
                "  features {:.1} ms, program {:.2} ms, total {:.1} ms",
                features_time.as_secs_f64() * 1e3,
                eval_time.as_secs_f64() * 1e3,
                started.elapsed().as_secs_f64() * 1e3
            );
            if let Some(p) = &args.output {
                outln!("  labels:  {}", p.display());
            }
            if let Some(p) = &args.overlay {
                outln!("  overlay: {}", p.display());
            }
        }
    }
    EXIT_OK
}
