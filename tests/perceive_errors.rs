//! Wrong shapes, wrong dtypes, files that are not models, bad configs: clear errors, no
//! panics.

mod perceive_support;

use std::path::Path;

use synapse::diagnostics::{codes, Diagnostic};
use synapse::perceive::{CameraConfig, PerceiveError, Perceiver, PerceptionConfig};
use tempfile::TempDir;

use perceive_support::*;

fn parse(body: &str) -> Result<PerceptionConfig, PerceiveError> {
    PerceptionConfig::parse(body, Path::new("/cfg/perception.toml"))
}

/// Loads and runs `body` on the test image; the error, which must exist.
fn run_err(body: &str) -> Option<PerceiveError> {
    let lib = ort_library()?;
    let config = PerceptionConfig::parse(&config_text(&lib, body), Path::new("perception.toml"))
        .expect("the config itself is valid");
    let result =
        Perceiver::new(config).and_then(|mut p| p.perceive(test_image(), &CameraConfig::default()));
    Some(result.expect_err("an error"))
}

fn seg(file: &str, input: &str, extra: &str) -> String {
    format!(
        "[[model]]\nkind = \"segmentation\"\nfile = \"{file}\"\ninput = {{ {input} }}\nterrains = {{ 0 = \"road\" }}\n{extra}"
    )
}

fn assert_mentions(e: &PerceiveError, parts: &[&str]) {
    let text = e.to_string();
    for p in parts {
        assert!(text.contains(p), "`{p}` not in: {text}");
    }
    let d = Diagnostic::from(e.clone());
    assert_eq!(d.code, codes::PERCEPTION, "{text}");
}

#[test]
fn wrong_input_dtype() {
    let body = seg(
        &model("seg_u8_nhwc.onnx"),
        "layout = \"nhwc\", resize = \"none\"",
        "",
    );
    let Some(e) = run_err(&body) else { return };
    assert_mentions(&e, &["takes u8 values", "dtype = \"f32\"", "input.dtype"]);
    assert!(!e.is_io());
}

#[test]
fn wrong_input_layout() {
    let body = seg(
        &model("seg.onnx"),
        "layout = \"nhwc\", width = 32, height = 32",
        "",
    );
    let Some(e) = run_err(&body) else { return };
    assert_mentions(&e, &["NHWC", "input.layout"]);
}

#[test]
fn wrong_fixed_input_size() {
    let body = seg(&model("fixed64.onnx"), "width = 32, height = 64", "");
    let Some(e) = run_err(&body) else { return };
    assert_mentions(&e, &["fixed width of 64", "input.width = 64"]);
}

#[test]
fn fixed_input_size_is_taken_from_the_model() {
    let Some(lib) = ort_library() else { return };
    let body = seg(&model("fixed64.onnx"), "", "");
    let config =
        PerceptionConfig::parse(&config_text(&lib, &body), Path::new("perception.toml")).unwrap();
    let mut p = Perceiver::new(config).unwrap();
    let out = p.perceive(test_image(), &CameraConfig::default()).unwrap();
    assert!(out.into_scene().unwrap().has_class("road"));
}

#[test]
fn dynamic_input_without_a_size() {
    let body = seg(&model("seg.onnx"), "", "");
    let Some(e) = run_err(&body) else { return };
    assert_mentions(&e, &["accepts any size", "input.width"]);
}

#[test]
fn unknown_input_name() {
    let body = seg(
        &model("seg.onnx"),
        "name = \"pixel_values\", resize = \"none\"",
        "",
    );
    let Some(e) = run_err(&body) else { return };
    assert_mentions(&e, &["no input `pixel_values`", "`image`"]);
}

#[test]
fn class_index_beyond_the_model() {
    let body = format!(
        "[[model]]\nkind = \"segmentation\"\nfile = \"{}\"\ninput = {{ resize = \"none\" }}\nterrains = {{ 7 = \"road\" }}\n",
        model("seg.onnx")
    );
    let Some(e) = run_err(&body) else { return };
    assert_mentions(&e, &["class index 7", "4 classes"]);
}

#[test]
fn wrong_output_shapes() {
    // A segmentation model read as depth, and as a detector.
    let depth = format!(
        "[[model]]\nkind = \"depth\"\nfile = \"{}\"\ninput = {{ resize = \"none\" }}\n",
        model("seg.onnx")
    );
    let Some(e) = run_err(&depth) else { return };
    assert_mentions(&e, &["1×1×h×w", "[1, 4, 32, 48]"]);
    let det = format!(
        "[[model]]\nkind = \"detection\"\nfile = \"{}\"\ninput = {{ resize = \"none\" }}\n[model.classes.car]\nid = 0\n",
        model("seg.onnx")
    );
    let Some(e) = run_err(&det) else { return };
    assert_mentions(&e, &["a detector gives boxes"]);
    let named = format!(
        "[[model]]\nkind = \"depth\"\nfile = \"{}\"\noutput = \"predicted_depth\"\ninput = {{ resize = \"none\" }}\n",
        model("depth.onnx")
    );
    let Some(e) = run_err(&named) else { return };
    assert_mentions(&e, &["no output `predicted_depth`", "`depth`"]);
}

#[test]
fn files_that_are_not_models() {
    let dir = TempDir::new().unwrap();
    let text = dir.path().join("model.onnx");
    std::fs::write(&text, "this is not protobuf at all\n").unwrap();
    let png = dir.path().join("picture.onnx");
    test_image()
        .save_with_format(&png, image::ImageFormat::Png)
        .unwrap();
    let empty = dir.path().join("empty.onnx");
    std::fs::write(&empty, b"").unwrap();
    for f in [&text, &png, &empty] {
        let body = seg(&f.display().to_string(), "resize = \"none\"", "");
        let Some(e) = run_err(&body) else { return };
        assert!(matches!(e, PerceiveError::NotAModel { .. }), "{e:?}");
        assert_mentions(&e, &["is not an ONNX model", &f.display().to_string()]);
    }
}

#[test]
fn missing_model_file() {
    let body = seg("/nonexistent/terrain.onnx", "resize = \"none\"", "");
    let Some(e) = run_err(&body) else { return };
    assert!(e.is_io());
    assert_mentions(
        &e,
        &["/nonexistent/terrain.onnx", "export the model to ONNX"],
    );
}

#[test]
fn config_errors_name_the_problem() {
    let cases: &[(&str, &str)] = &[
        ("", "no models"),
        ("[[model]]\nkind = \"classifier\"\nfile = \"a.onnx\"\n", "classifier"),
        ("[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\ncolour = 1\n", "colour"),
        (
            "[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\nvalues = \"relative\"\n",
            "set `scale`",
        ),
        (
            "[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\nfit = \"ground\"\nscale = 2.0\n",
            "remove them",
        ),
        (
            "[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\n[[model]]\nkind = \"depth\"\nfile = \"b.onnx\"\n",
            "more than one depth model",
        ),
        (
            "[[model]]\nkind = \"segmentation\"\nfile = \"a.onnx\"\nterrains = { road = \"road\" }\n",
            "class indices",
        ),
        (
            "[[model]]\nkind = \"segmentation\"\nfile = \"a.onnx\"\nterrains = { 0 = \"side walk\" }\n",
            "not a valid class name",
        ),
        (
            "[[model]]\nkind = \"segmentation\"\nfile = \"a.onnx\"\nterrains = { 0 = \"wall\" }\nobjects = { 1 = \"wall\" }\n",
            "both as a terrain and as an object",
        ),
        ("[[model]]\nkind = \"segmentation\"\nfile = \"a.onnx\"\n", "maps no class"),
        (
            "[[model]]\nkind = \"detection\"\nfile = \"a.onnx\"\n[model.classes.car]\nid = 0\nscore_threshold = 1.5\n",
            "between 0 and 1",
        ),
        (
            "[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\ninput = { dtype = \"u8\", mean = [0.5, 0.5, 0.5] }\n",
            "apply to f32 inputs",
        ),
        (
            "[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\ninput = { std = [0.0, 1.0, 1.0] }\n",
            "non-zero",
        ),
        (
            "[[model]]\nkind = \"depth\"\nfile = \"a.onnx\"\ninput = { dtype = \"f16\" }\n",
            "f16",
        ),
    ];
    for (text, want) in cases {
        let e = parse(text)
            .err()
            .unwrap_or_else(|| panic!("accepted: {text}"));
        assert!(matches!(e, PerceiveError::Config { .. }), "{e:?}");
        assert_mentions(&e, &[want, "/cfg/perception.toml"]);
    }
}

#[test]
fn relative_paths_resolve_against_the_config() {
    let c = parse(
        "[runtime]\nlibrary = \"lib/libonnxruntime.so\"\n[[model]]\nkind = \"depth\"\nfile = \"models/d.onnx\"\n",
    )
    .unwrap();
    assert_eq!(c.models[0].file(), Path::new("/cfg/models/d.onnx"));
    assert_eq!(
        c.runtime.library.as_deref(),
        Some(Path::new("/cfg/lib/libonnxruntime.so"))
    );
}
