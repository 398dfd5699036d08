//! Model outputs of any shape and content give a result or an error, never a panic, and
//! results always have one value per image pixel.

use proptest::prelude::*;
use synapse::perceive::config::{DepthConfig, DetectedClass, DetectionConfig, Layout};
use synapse::perceive::frame::Frame;
use synapse::perceive::outputs::OutputArray;
use synapse::perceive::{depth, detection, segmentation};

fn output(shape: Vec<usize>, fill: f32, integer: bool) -> OutputArray {
    let n = shape.iter().product();
    OutputArray {
        name: "out".into(),
        shape,
        data: (0..n).map(|i| fill * (i % 7) as f32 - 1.0).collect(),
        integer,
    }
}

fn frame() -> impl Strategy<Value = Frame> {
    (1u32..40, 1u32..40, 1u32..40, 1u32..40, any::<bool>()).prop_map(|(iw, ih, tw, th, lb)| {
        if lb {
            Frame::letterbox(iw, ih, tw, th)
        } else {
            Frame::stretch(iw, ih, tw, th)
        }
    })
}

fn shape() -> impl Strategy<Value = Vec<usize>> {
    prop::collection::vec(0usize..6, 0..5)
}

proptest! {
    #[test]
    fn segmentation_never_panics(s in shape(), f in frame(), fill in -3.0f32..3.0, int in any::<bool>(), nhwc in any::<bool>()) {
        let layout = if nhwc { Layout::Nhwc } else { Layout::Nchw };
        if let Ok(map) = segmentation::class_map("m", &output(s, fill, int), layout, &f) {
            prop_assert_eq!(map.classes.len(), (f.image_w * f.image_h) as usize);
        }
    }

    #[test]
    fn depth_never_panics(s in shape(), f in frame(), fill in -3.0f32..3.0) {
        let cfg = DepthConfig {
            name: None,
            file: "d.onnx".into(),
            input: Default::default(),
            output: None,
            values: Default::default(),
            scale: None,
            shift: 0.0,
            fit: None,
        };
        if let Ok(d) = depth::depth_map("m", &cfg, &output(s, fill, false), &f) {
            prop_assert_eq!(d.len(), (f.image_w * f.image_h) as usize);
            prop_assert!(d.iter().all(|v| *v > 0.0));
        }
    }

    #[test]
    fn detection_never_panics(b in shape(), sc in shape(), cl in prop::option::of(shape()), f in frame(), fill in -3.0f32..3.0) {
        let cfg = DetectionConfig {
            name: None,
            file: "d.onnx".into(),
            input: Default::default(),
            outputs: Default::default(),
            box_format: Default::default(),
            box_units: Default::default(),
            score_threshold: 0.0,
            nms_threshold: 0.5,
            classes: [("car".to_string(), DetectedClass { id: 0, score_threshold: None, nms_threshold: None })].into(),
        };
        let classes = cl.map(|s| output(s, 1.0, true));
        if let Ok(dets) = detection::detections("m", &cfg, &output(b, fill, false), &output(sc, fill, false), classes.as_ref(), &f) {
            let masks = detection::masks(&cfg, &dets, f.image_w, f.image_h);
            prop_assert_eq!(masks["car"].len(), (f.image_w * f.image_h) as usize);
        }
    }
}
