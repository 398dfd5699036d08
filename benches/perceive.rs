//! Perception per model kind on a 960×540 photo, with the test models of `tests/models/`
//! fed at the input sizes of the models the paper uses (SegFormer 512×512, Grounding-DINO
//! style 800×800, Depth Anything 518×518). The tiny models make inference almost free, so
//! these figures are synapse's own cost per model: resize and encode the input, read the
//! outputs, interpolate them back to the image, threshold / NMS / arg-max.
//!
//! Needs ONNX Runtime (`ORT_DYLIB_PATH`, or the `onnxruntime` wheel found through python3);
//! prints a message and measures nothing without it.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use image::RgbImage;
use synapse::perceive::config::InputConfig;
use synapse::perceive::preprocess::{encode as encode_input, InputPlan};
use synapse::perceive::{CameraConfig, Perceiver, PerceptionConfig};

#[path = "../tests/perceive_support/mod.rs"]
mod perceive_support;
use perceive_support::model;

fn photo() -> RgbImage {
    // Sky, road and grass with a little texture, so resizing does real work.
    RgbImage::from_fn(960, 540, |x, y| {
        let n = ((x * 7 + y * 13) % 17) as u8;
        if y < 270 {
            image::Rgb([20 + n, 20 + n, 220 - n])
        } else if x < 480 {
            image::Rgb([200 - n, 30 + n, 30])
        } else {
            image::Rgb([30, 200 - n, 30 + n])
        }
    })
}

fn configs() -> Vec<(&'static str, String)> {
    vec![
        (
            "segmentation 512x512 (4 classes)",
            format!(
                "[[model]]\nkind = \"segmentation\"\nfile = \"{}\"\ninput = {{ width = 512, height = 512, mean = [0.485, 0.456, 0.406], std = [0.229, 0.224, 0.225] }}\nterrains = {{ 0 = \"road\", 1 = \"grass\" }}\nobjects = {{ 2 = \"wall\" }}\n",
                model("seg.onnx")
            ),
        ),
        (
            "detection 800x800 (4 boxes)",
            format!(
                "[[model]]\nkind = \"detection\"\nfile = \"{}\"\ninput = {{ width = 800, height = 800 }}\n[model.classes.person]\nid = 0\nscore_threshold = 0.25\nnms_threshold = 0.6\n[model.classes.car]\nid = 1\n",
                model("det.onnx")
            ),
        ),
        (
            "depth 518x518",
            format!(
                "[[model]]\nkind = \"depth\"\nfile = \"{}\"\ninput = {{ width = 518, height = 518 }}\n",
                model("depth.onnx")
            ),
        ),
    ]
}

/// The input encoding alone (resize, normalise, lay out), which needs no ONNX Runtime.
fn encode(c: &mut Criterion) {
    let image = photo();
    let mut group = c.benchmark_group("encode 960x540");
    for (w, h) in [(512, 512), (800, 800), (518, 518)] {
        let cfg = InputConfig {
            mean: [0.485, 0.456, 0.406],
            std: [0.229, 0.224, 0.225],
            ..Default::default()
        };
        let plan = InputPlan {
            name: "x".into(),
            width: w,
            height: h,
        };
        group.bench_function(format!("to {w}x{h} f32 NCHW"), |b| {
            b.iter(|| encode_input(&image, &cfg, &plan))
        });
    }
    group.finish();
}

fn perceive(c: &mut Criterion) {
    // Prints why when there is none.
    let Some(lib) = perceive_support::ort_library() else {
        return;
    };
    let image = photo();
    let mut all = String::new();
    let mut group = c.benchmark_group("perceive 960x540");
    for (name, body) in configs() {
        all.push_str(&body);
        let text = format!(
            "[runtime]\nlibrary = {:?}\nthreads = 1\n{body}",
            lib.display().to_string()
        );
        let config = PerceptionConfig::parse(&text, Path::new("perception.toml")).unwrap();
        let mut p = Perceiver::new(config).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| p.perceive(image.clone(), &CameraConfig::default()).unwrap())
        });
    }
    let text = format!(
        "[runtime]\nlibrary = {:?}\nthreads = 1\n{all}",
        lib.display().to_string()
    );
    let config = PerceptionConfig::parse(&text, Path::new("perception.toml")).unwrap();
    let mut p = Perceiver::new(config).unwrap();
    group.bench_function("all three, then validate the scene", |b| {
        b.iter(|| {
            p.perceive(image.clone(), &CameraConfig::default())
                .unwrap()
                .into_scene()
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, encode, perceive);
criterion_main!(benches);
