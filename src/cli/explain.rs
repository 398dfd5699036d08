//! `synapse explain PROGRAM --scene DIR --at X,Y [--map OUT.png]` and
//! `synapse explain PROGRAM --demos FILE`.

use std::path::{Path, PathBuf};

use image::{Rgb, RgbImage};

use super::{report, LibraryArgs, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK};
use crate::diagnostics::{codes, Diagnostic};
use crate::explain::{decision_maps, explain_demos, explain_pixel};
use crate::fsutil::write_atomic;
use crate::render::png_bytes;

#[derive(clap::Args, Debug)]
pub struct ExplainArgs {
    pub program: PathBuf,
    /// Scene to explain a pixel of (with --at) or to draw the maps of (with --map).
    #[arg(long, value_name = "DIR")]
    pub scene: Option<PathBuf>,
    /// The pixel to explain: `X,Y`.
    #[arg(long, value_name = "X,Y", value_parser = parse_at)]
    pub at: Option<(u32, u32)>,
    /// Write a picture of which rule decided each pixel to OUT.png, and of how close each
    /// pixel is to flipping to OUT.margin.png.
    #[arg(long, value_name = "OUT.png")]
    pub map: Option<PathBuf>,
    /// Explain the demonstrations the program gets wrong.
    #[arg(long, value_name = "FILE")]
    pub demos: Option<PathBuf>,
    /// Time limit for the search for conflicting demonstrations (with --demos), in
    /// seconds, as for `learn`; what is not analysed by then is reported as such.
    #[arg(long, default_value_t = 30.0, value_parser = super::numbers::seconds)]
    pub time_limit: f64,
    /// Memory limit for z3 (with --demos, when z3 is needed), in MB.
    #[arg(long, default_value_t = 4096, value_parser = super::numbers::memory_mb)]
    pub memory_limit: u64,
    #[arg(long)]
    pub preference: Option<String>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
    #[command(flatten)]
    pub lib: LibraryArgs,
}

fn parse_at(text: &str) -> Result<(u32, u32), String> {
    let (x, y) = text.split_once(',').ok_or("write the pixel as X,Y")?;
    let x = x
        .trim()
        .parse()
        .map_err(|_| format!("`{x}` is not a pixel column"))?;
    let y = y
        .trim()
        .parse()
        .map_err(|_| format!("`{y}` is not a pixel row"))?;
    Ok((x, y))
}

pub fn run(args: ExplainArgs) -> i32 {
    let compiled = match super::checked_program(&args.program, &args.lib, args.format) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let fail = |d: Diagnostic| {
        report(&compiled.sources, &[d], args.format);
        EXIT_INPUT_ERROR
    };
    if args.scene.is_none() && args.demos.is_none() {
        return super::usage_error(
            "give --scene DIR with --at X,Y or --map OUT.png, or --demos FILE",
        );
    }
    if args.scene.is_some() && args.at.is_none() && args.map.is_none() {
        return super::usage_error("with --scene, give --at X,Y and/or --map OUT.png");
    }
    let program = &compiled.checked.program;
    let super::Runnable {
        preference: pref,
        holes,
        ..
    } = match super::runnable(program, args.preference.as_deref(), &[]) {
        Ok(r) => r,
        Err(d) => return fail(d),
    };
    let scenes = super::scenes::SceneDirs::new(program);
    let mut json = serde_json::Map::new();
    if let Some(dir) = &args.scene {
        if !dir.exists() {
            return super::usage_error(&format!(
                "cannot read scene {}: no such directory",
                dir.display()
            ));
        }
        let scene = match scenes.load(dir) {
            Ok(s) => s,
            Err(d) => return fail(d),
        };
        if let Some((x, y)) = args.at {
            let e = match explain_pixel(
                program,
                &compiled.sources,
                pref,
                scene.as_ref(),
                &holes,
                x,
                y,
            ) {
                Ok(e) => e,
                Err(d) => return fail(d),
            };
            match args.format {
                OutputFormat::Text => outln!("{}", e.prose()),
                OutputFormat::Json => {
                    json.insert("pixel".into(), e.to_json());
                }
            }
        }
        if let Some(out) = &args.map {
            let (rules, margins) =
                match decision_maps(program, &compiled.sources, pref, scene.as_ref(), &holes) {
                    Ok(m) => m,
                    Err(d) => return fail(d),
                };
            let margin_path = margin_path(out);
            let rule_img = blend(scene.image(), |i| rule_colour(rules[i]));
            let margin_img = blend(scene.image(), |i| margin_colour(margins[i]));
            for (path, img) in [(out, &rule_img), (&margin_path, &margin_img)] {
                let bytes = match png_bytes(img) {
                    Ok(b) => b,
                    Err(e) => {
                        return fail(Diagnostic::error(
                            codes::SCENE_IO,
                            format!("cannot encode {}: {e}", path.display()),
                        ))
                    }
                };
                match write_atomic(path, &bytes) {
                    Ok(w) => w.report(path),
                    Err(e) => {
                        return super::usage_error(&format!("cannot write {}: {e}", path.display()))
                    }
                }
            }
            let rules_text: Vec<String> = program.preferences[pref]
                .rules
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let c = rule_colour((i + 1) as u8);
                    let text = compiled
                        .sources
                        .text(r.origin.file)
                        .get(r.origin.span.clone())
                        .unwrap_or("");
                    let short: String = text
                        .split_whitespace()
                        .collect::<Vec<_>>()
                        .join(" ")
                        .chars()
                        .take(70)
                        .collect();
                    format!(
                        "  rule {} = rgb({}, {}, {}): {short}",
                        i + 1,
                        c[0],
                        c[1],
                        c[2]
                    )
                })
                .collect();
            match args.format {
                OutputFormat::Text => {
                    outln!("rules map:  {} (grey: no rule applies)", out.display());
                    outln!("{}", rules_text.join("\n"));
                    outln!("margin map: {} (bright: within 0.25 of a deciding threshold; dark: 3 or more away)", margin_path.display());
                }
                OutputFormat::Json => {
                    json.insert(
                        "rules_map".into(),
                        serde_json::json!(out.display().to_string()),
                    );
                    json.insert(
                        "margin_map".into(),
                        serde_json::json!(margin_path.display().to_string()),
                    );
                }
            }
        }
    }
    if let Some(path) = &args.demos {
        if !path.exists() {
            return super::usage_error(&format!("cannot read {}: no such file", path.display()));
        }
        let demos = match crate::demos::load_for(
            path,
            &program.preferences[pref].labels,
            Some(&program.domain),
        ) {
            Ok(d) => d,
            Err(d) => return fail(d),
        };
        let limits = crate::solve::Limits {
            time: std::time::Duration::from_secs_f64(args.time_limit),
            memory_mb: args.memory_limit,
        };
        let e = match explain_demos(
            program,
            &compiled.sources,
            pref,
            &demos,
            &scenes,
            &holes,
            &limits,
        ) {
            Ok(e) => e,
            Err(d) => return fail(d),
        };
        match args.format {
            OutputFormat::Text => outln!("{}", e.prose()),
            OutputFormat::Json => {
                json.insert("demos".into(), e.to_json());
            }
        }
    }
    if args.format == OutputFormat::Json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::Value::Object(json)).unwrap_or_default()
        );
    }
    EXIT_OK
}

fn margin_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "map".into());
    out.with_file_name(format!("{stem}.margin.png"))
}

/// Distinct colours for rules 1, 2, 3…; grey for pixels no rule labels.
fn rule_colour(rule: u8) -> [u8; 3] {
    const PALETTE: [[u8; 3]; 8] = [
        [31, 119, 180],
        [255, 127, 14],
        [148, 103, 189],
        [214, 39, 40],
        [227, 119, 194],
        [23, 190, 207],
        [140, 86, 75],
        [188, 189, 34],
    ];
    if rule == 0 {
        [128, 128, 128]
    } else {
        PALETTE[(rule as usize - 1) % PALETTE.len()]
    }
}

/// Bright yellow at the threshold, through red, to dark blue three units away.
fn margin_colour(m: f32) -> [u8; 3] {
    let t = if m.is_finite() {
        (m / 3.0).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let stops = [
        [255.0, 240.0, 60.0],
        [230.0, 60.0, 40.0],
        [20.0, 30.0, 120.0],
    ];
    let (a, b, u) = if t < 0.5 {
        (stops[0], stops[1], t * 2.0)
    } else {
        (stops[1], stops[2], (t - 0.5) * 2.0)
    };
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * u) as u8)
}

fn blend(image: &RgbImage, colour: impl Fn(usize) -> [u8; 3]) -> RgbImage {
    let w = image.width() as usize;
    let mut out = image.clone();
    for (x, y, px) in out.enumerate_pixels_mut() {
        let c = colour(y as usize * w + x as usize);
        let Rgb(p) = *px;
        *px = Rgb([0, 1, 2].map(|k| (p[k] as f32 * 0.35 + c[k] as f32 * 0.65) as u8));
    }
    out
}
