//! Object detection outputs → one mask per domain object.
//!
//! Takes the boxes (`1×N×4` or `N×4`), scores (`1×N`, or per-class `1×N×C` when the model
//! has no class output, as open-vocabulary detectors such as OWL-ViT give) and class ids
//! (`1×N`), and the [`Frame`] of the input; produces, for each configured object, the union
//! of its kept boxes as a row-major mask over the image. A box is kept when its score
//! reaches the class's threshold and no higher-scoring kept box of the same class overlaps
//! it with an IoU above the class's NMS threshold (the paper's Grounded-SAM parameters).

use std::collections::BTreeMap;

use super::config::{BoxFormat, BoxUnits, DetectionConfig};
use super::frame::Frame;
use super::outputs::OutputArray;
use super::PerceiveError;

/// A detection in image pixels, `[x0, y0, x1, y1]` (continuous coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    pub bbox: [f32; 4],
    pub score: f32,
    pub class: i64,
}

/// Reads the three outputs into detections in image coordinates.
pub fn detections(
    model: &str,
    cfg: &DetectionConfig,
    boxes: &OutputArray,
    scores: &OutputArray,
    classes: Option<&OutputArray>,
    frame: &Frame,
) -> Result<Vec<Detection>, PerceiveError> {
    let bs = boxes.squeezed(2);
    if bs.len() != 2 || bs[1] != 4 {
        return Err(PerceiveError::model(
            model,
            format!(
                "output `{}` has shape {:?}; boxes must be 1×N×4",
                boxes.name, boxes.shape
            ),
        ));
    }
    let n = bs[0];
    let per_box: Vec<(f32, i64)> = match classes {
        Some(cl) => {
            let ss = scores.squeezed(1);
            let cs = cl.squeezed(1);
            if ss != [n] || cs != [n] {
                return Err(PerceiveError::model(
                    model,
                    format!(
                        "{n} boxes but scores of shape {:?} and classes of shape {:?}; each must be 1×N",
                        scores.shape, cl.shape
                    ),
                ));
            }
            scores
                .data
                .iter()
                .zip(&cl.data)
                .map(|(&s, &c)| (s, c.round() as i64))
                .collect()
        }
        None => {
            let ss = scores.squeezed(2);
            if ss.len() != 2 || ss[0] != n || ss[1] == 0 {
                return Err(PerceiveError::model(
                    model,
                    format!(
                        "{n} boxes and no class output, so scores must be per class (1×N×C), but they have shape {:?}",
                        scores.shape
                    ),
                ));
            }
            scores
                .data
                .chunks(ss[1])
                .map(|row| {
                    let (c, s) =
                        row.iter()
                            .enumerate()
                            .fold(
                                (0, f32::NEG_INFINITY),
                                |b, (i, &v)| if v > b.1 { (i, v) } else { b },
                            );
                    (s, c as i64)
                })
                .collect()
        }
    };
    let (sx, sy) = match cfg.box_units {
        BoxUnits::Normalized => (frame.tensor_w as f32, frame.tensor_h as f32),
        BoxUnits::Pixels => (1.0, 1.0),
    };
    Ok(boxes
        .data
        .chunks(4)
        .zip(per_box)
        .map(|(b, (score, class))| {
            let [x0, y0, x1, y1] = match cfg.box_format {
                BoxFormat::Xyxy => [b[0], b[1], b[2], b[3]],
                BoxFormat::Xywh => [b[0], b[1], b[0] + b[2], b[1] + b[3]],
                BoxFormat::Cxcywh => [
                    b[0] - b[2] / 2.0,
                    b[1] - b[3] / 2.0,
                    b[0] + b[2] / 2.0,
                    b[1] + b[3] / 2.0,
                ],
            };
            let [u0, v0] = frame.tensor_to_image(x0 * sx, y0 * sy);
            let [u1, v1] = frame.tensor_to_image(x1 * sx, y1 * sy);
            Detection {
                bbox: [u0.min(u1), v0.min(v1), u0.max(u1), v0.max(v1)],
                score,
                class,
            }
        })
        .collect())
}

/// Thresholds and NMS per configured object; masks of the kept boxes.
pub fn masks(
    cfg: &DetectionConfig,
    dets: &[Detection],
    width: u32,
    height: u32,
) -> BTreeMap<String, Vec<bool>> {
    let n = width as usize * height as usize;
    let mut out = BTreeMap::new();
    for (object, class) in &cfg.classes {
        let score_min = class.score_threshold.unwrap_or(cfg.score_threshold);
        let iou_max = class.nms_threshold.unwrap_or(cfg.nms_threshold);
        let mut mine: Vec<&Detection> = dets
            .iter()
            .filter(|d| d.class == class.id && d.score >= score_min && d.score.is_finite())
            .collect();
        mine.sort_by(|a, b| b.score.total_cmp(&a.score));
        let mut kept: Vec<&Detection> = Vec::new();
        for d in mine {
            if kept.iter().all(|k| iou(&k.bbox, &d.bbox) <= iou_max) {
                kept.push(d);
            }
        }
        let mut mask = vec![false; n];
        for d in kept {
            fill(&mut mask, width, height, &d.bbox);
        }
        out.insert(object.clone(), mask);
    }
    out
}

/// Intersection over union of two boxes (0 for empty boxes).
pub fn iou(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let iw = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let ih = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = iw * ih;
    let area = |r: &[f32; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union > 0.0 {
        inter / union
    } else {
        0.0
    }
}

/// Marks the pixels whose centres lie in the box.
fn fill(mask: &mut [bool], width: u32, height: u32, b: &[f32; 4]) {
    // Pixel u's centre u + 0.5 is inside [x0, x1) when ceil(x0 - 0.5) <= u < ceil(x1 - 0.5).
    let span = |lo: f32, hi: f32, n: u32| {
        let a = (lo - 0.5).ceil().clamp(0.0, n as f32) as usize;
        let b = (hi - 0.5).ceil().clamp(0.0, n as f32) as usize;
        a..b.max(a)
    };
    let cols = span(b[0], b[2], width);
    for y in span(b[1], b[3], height) {
        mask[y * width as usize..][cols.clone()].fill(true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perceive::config::DetectedClass;

    fn config(classes: &[(&str, i64)]) -> DetectionConfig {
        DetectionConfig {
            name: None,
            file: "d.onnx".into(),
            input: Default::default(),
            outputs: Default::default(),
            box_format: BoxFormat::Xyxy,
            box_units: BoxUnits::Pixels,
            score_threshold: 0.3,
            nms_threshold: 0.4,
            classes: classes
                .iter()
                .map(|(n, id)| {
                    (
                        n.to_string(),
                        DetectedClass {
                            id: *id,
                            score_threshold: None,
                            nms_threshold: None,
                        },
                    )
                })
                .collect(),
        }
    }

    fn arr(shape: Vec<usize>, data: Vec<f32>, integer: bool) -> OutputArray {
        OutputArray {
            name: "x".into(),
            shape,
            data,
            integer,
        }
    }

    #[test]
    fn box_formats_agree() {
        let f = Frame::stretch(10, 10, 10, 10);
        let scores = arr(vec![1], vec![0.9], false);
        let classes = arr(vec![1], vec![0.0], true);
        let mut want = None;
        for (format, b) in [
            (BoxFormat::Xyxy, [2.0, 3.0, 6.0, 9.0]),
            (BoxFormat::Xywh, [2.0, 3.0, 4.0, 6.0]),
            (BoxFormat::Cxcywh, [4.0, 6.0, 4.0, 6.0]),
        ] {
            let mut cfg = config(&[("car", 0)]);
            cfg.box_format = format;
            let boxes = arr(vec![1, 4], b.to_vec(), false);
            let d = detections("m", &cfg, &boxes, &scores, Some(&classes), &f).unwrap();
            assert_eq!(*want.get_or_insert(d[0].bbox), d[0].bbox, "{format:?}");
        }
    }

    #[test]
    fn nms_and_thresholds_per_class() {
        let cfg = {
            let mut c = config(&[("car", 0), ("person", 1)]);
            c.classes.get_mut("person").unwrap().score_threshold = Some(0.2);
            c
        };
        let d = |bbox, score, class| Detection { bbox, score, class };
        let dets = [
            d([0.0, 0.0, 4.0, 4.0], 0.9, 0),
            d([0.0, 0.0, 4.0, 3.0], 0.8, 0), // IoU 0.75 with the first: suppressed
            d([6.0, 6.0, 8.0, 8.0], 0.25, 0), // below the car threshold 0.3
            d([6.0, 6.0, 8.0, 8.0], 0.25, 1), // above the person threshold 0.2
        ];
        let m = masks(&cfg, &dets, 10, 10);
        assert_eq!(m["car"].iter().filter(|&&b| b).count(), 16);
        assert_eq!(m["person"].iter().filter(|&&b| b).count(), 4);
        assert!(m["person"][6 * 10 + 6] && m["person"][7 * 10 + 7] && !m["person"][8 * 10 + 8]);
    }

    #[test]
    fn per_class_scores_without_class_output() {
        let f = Frame::stretch(10, 10, 10, 10);
        let cfg = config(&[("car", 1)]);
        let boxes = arr(
            vec![1, 2, 4],
            vec![0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0],
            false,
        );
        let scores = arr(vec![1, 2, 3], vec![0.1, 0.7, 0.2, 0.5, 0.1, 0.0], false);
        let d = detections("m", &cfg, &boxes, &scores, None, &f).unwrap();
        assert_eq!((d[0].class, d[0].score), (1, 0.7));
        assert_eq!((d[1].class, d[1].score), (0, 0.5));
    }

    #[test]
    fn mismatched_counts_are_errors() {
        let f = Frame::stretch(10, 10, 10, 10);
        let cfg = config(&[("car", 0)]);
        let boxes = arr(vec![1, 2, 4], vec![0.0; 8], false);
        let scores = arr(vec![1, 3], vec![0.0; 3], false);
        let classes = arr(vec![1, 2], vec![0.0; 2], true);
        let e = detections("m", &cfg, &boxes, &scores, Some(&classes), &f).unwrap_err();
        assert!(e.to_string().contains("2 boxes"), "{e}");
        let bad = arr(vec![1, 2, 5], vec![0.0; 10], false);
        let e = detections("m", &cfg, &bad, &scores, Some(&classes), &f).unwrap_err();
        assert!(e.to_string().contains("1×N×4"), "{e}");
    }

    #[test]
    fn iou_of_disjoint_and_equal_boxes() {
        assert_eq!(iou(&[0.0, 0.0, 1.0, 1.0], &[2.0, 2.0, 3.0, 3.0]), 0.0);
        assert_eq!(iou(&[0.0, 0.0, 1.0, 1.0], &[0.0, 0.0, 1.0, 1.0]), 1.0);
    }
}
