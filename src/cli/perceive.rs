//! `synapse perceive IMAGE --models perception.toml -o SCENE_DIR`

use std::path::PathBuf;

use super::{report, OutputFormat, EXIT_INPUT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::{codes, Diagnostic};
use crate::perceive::{read_image, CameraConfig, PerceiveError, Perceiver, PerceptionConfig};
use crate::scene::Scene;
use crate::source::SourceMap;

#[derive(clap::Args, Debug)]
pub struct PerceiveArgs {
    /// The photo (PNG or JPEG).
    #[arg(value_name = "IMAGE")]
    pub image: PathBuf,
    /// The models to run and how (see docs/perception.md).
    #[arg(long, value_name = "perception.toml")]
    pub models: PathBuf,
    /// The scene directory to write (created if needed; a directory that is not empty is
    /// refused unless --force).
    #[arg(short, long, value_name = "SCENE_DIR")]
    pub output: PathBuf,
    /// Replace an existing scene directory whole (only a directory holding a scene).
    #[arg(long)]
    pub force: bool,
    /// Camera height above the ground in metres (overrides `[camera] height`).
    #[arg(long, value_name = "M", value_parser = super::numbers::finite)]
    pub camera_height: Option<f32>,
    /// Camera pitch in degrees, positive looks down (overrides `[camera] pitch_deg`).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = super::numbers::finite)]
    pub pitch: Option<f32>,
    /// Camera roll in degrees (overrides `[camera] roll_deg`).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = super::numbers::finite)]
    pub roll: Option<f32>,
    /// Horizontal field of view in degrees, when the focal length is unknown.
    #[arg(long, value_name = "DEG", value_parser = super::numbers::finite)]
    pub hfov: Option<f32>,
    #[arg(long, value_enum, default_value_t)]
    pub format: OutputFormat,
}

pub fn run(args: PerceiveArgs) -> i32 {
    // Before any model runs: a scene must not land among other files.
    if let Err(d) = check_output(&args.output, args.force) {
        report(&SourceMap::new(), &[d], args.format);
        return EXIT_INPUT_ERROR;
    }
    match perceive(&args) {
        Ok(summary) => {
            match args.format {
                OutputFormat::Text => out!("{summary}"),
                OutputFormat::Json => println!("{}", summary.to_json()),
            }
            EXIT_OK
        }
        Err(e) => {
            let exit = if e.is_io() {
                EXIT_USAGE
            } else {
                EXIT_INPUT_ERROR
            };
            report(&SourceMap::new(), &[Diagnostic::from(e)], args.format);
            exit
        }
    }
}

/// The output directory may be new or empty; with `force` it may also be a scene
/// directory (it holds `scene.toml`), which is then replaced whole. Anything else is
/// refused, `force` or not: replacing a directory removes what is in it.
fn check_output(dir: &std::path::Path, force: bool) -> Result<(), Diagnostic> {
    let refuse = |message: String| Diagnostic::error(codes::OUTPUT_NOT_EMPTY, message);
    let Ok(meta) = std::fs::symlink_metadata(dir) else {
        return Ok(());
    };
    if !meta.is_dir() {
        return Err(refuse(format!(
            "{} exists and is not a directory",
            dir.display()
        )));
    }
    let empty = std::fs::read_dir(dir)
        .map(|mut entries| entries.next().is_none())
        .unwrap_or(false);
    if empty {
        return Ok(());
    }
    let is_scene = dir.join(crate::scene::MANIFEST_FILE).is_file();
    match (force, is_scene) {
        (true, true) => Ok(()),
        (false, true) => Err(refuse(format!(
            "{} already holds a scene; writing into it would mix the new scene with the old one's files",
            dir.display()
        ))
        .with_hint("give --force to replace it whole, or choose a new directory")),
        (_, false) => Err(refuse(format!(
            "{} is not empty and holds no scene (no {}); perceive writes only into a new or empty directory, or replaces a scene directory with --force",
            dir.display(),
            crate::scene::MANIFEST_FILE
        ))
        .with_hint("choose a new directory")),
    }
}

struct Summary {
    dir: PathBuf,
    scene: Scene,
    defaulted: Vec<&'static str>,
    timings: Vec<crate::perceive::ModelTiming>,
}

fn perceive(args: &PerceiveArgs) -> Result<Summary, PerceiveError> {
    let config = PerceptionConfig::load(&args.models)?;
    let image = read_image(&args.image)?;
    let mut perceiver = Perceiver::new(config)?;
    let overrides = CameraConfig {
        height: args.camera_height,
        pitch_deg: args.pitch,
        roll_deg: args.roll,
        hfov_deg: args.hfov,
        ..CameraConfig::default()
    };
    let perception = perceiver.perceive(image, &overrides)?;
    let defaulted = perception.camera.defaulted.clone();
    let timings = perception.timings.clone();
    let scene = perception.into_scene()?;
    // The scene is written whole into a fresh directory that then takes the output's
    // place: no old mask is left behind, and an interrupted write keeps the old scene.
    crate::fsutil::replace_dir(
        &args.output,
        |dir| scene.write(dir).map_err(PerceiveError::from),
        |e| PerceiveError::io(&args.output, e),
    )?;
    // Reading the scene back proves that what `run` and `learn` will load is valid.
    let scene = Scene::load(&args.output, None)?;
    Ok(Summary {
        dir: args.output.clone(),
        scene,
        defaulted,
        timings,
    })
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.scene;
        writeln!(
            f,
            "wrote scene {} ({}×{})",
            self.dir.display(),
            s.width(),
            s.height()
        )?;
        let terrains: Vec<&str> = s.terrain_classes().values().map(String::as_str).collect();
        writeln!(f, "  terrains: {}", list(&terrains))?;
        let (present, absent): (Vec<&str>, Vec<&str>) =
            s.object_classes().partition(|c| s.has_class(c));
        writeln!(f, "  objects:  {}", list(&present))?;
        if !absent.is_empty() {
            writeln!(f, "  absent:   {}", list(&absent))?;
        }
        writeln!(
            f,
            "  depth:    {}",
            if s.depth_map().is_some() {
                "from the depth model"
            } else {
                "none (flat ground)"
            }
        )?;
        for t in &self.timings {
            writeln!(
                f,
                "  {} ({}): {:.1} ms, of which inference {:.1} ms",
                t.model,
                t.kind,
                t.total.as_secs_f64() * 1e3,
                t.inference.as_secs_f64() * 1e3
            )?;
        }
        if !self.defaulted.is_empty() {
            writeln!(
                f,
                "note: default camera values used for: {}; set them under [camera] in perception.toml or with --camera-height/--pitch/--hfov",
                self.defaulted.join(", ")
            )?;
        }
        Ok(())
    }
}

impl Summary {
    fn to_json(&self) -> String {
        let s = &self.scene;
        let timings: Vec<serde_json::Value> = self
            .timings
            .iter()
            .map(|t| {
                serde_json::json!({
                    "model": t.model,
                    "kind": t.kind,
                    "total_ms": t.total.as_secs_f64() * 1e3,
                    "inference_ms": t.inference.as_secs_f64() * 1e3,
                })
            })
            .collect();
        let value = serde_json::json!({
            "scene": self.dir.display().to_string(),
            "width": s.width(),
            "height": s.height(),
            "terrains": s.terrain_classes().values().collect::<Vec<_>>(),
            "objects": s.object_classes().filter(|c| s.has_class(c)).collect::<Vec<_>>(),
            "absent": s.object_classes().filter(|c| !s.has_class(c)).collect::<Vec<_>>(),
            "depth": s.depth_map().is_some(),
            "camera_defaults": self.defaulted,
            "timings": timings,
        });
        serde_json::to_string_pretty(&value).unwrap_or_default()
    }
}

fn list(items: &[&str]) -> String {
    if items.is_empty() {
        "none".into()
    } else {
        items.join(", ")
    }
}
