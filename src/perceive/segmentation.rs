//! Semantic segmentation outputs → one model class per image pixel.
//!
//! Takes the model's output — logits `1×C×h×w` (or `1×h×w×C`), or class ids `1×h×w` as
//! integers — and the [`Frame`] of its input; produces the class index at every image
//! pixel, row-major. Logits are interpolated bilinearly before the arg-max (as the usual
//! post-processing of SegFormer-style models does); where the four surrounding output
//! samples agree on the arg-max, it is also the arg-max of their blend, so only pixels on
//! class boundaries pay for interpolating every class. Class ids are sampled nearest.

use super::config::Layout;
use super::frame::Frame;
use super::outputs::OutputArray;
use super::PerceiveError;

/// Class per image pixel plus the model's number of classes (`None` for id outputs).
pub struct ClassMap {
    pub classes: Vec<u32>,
    pub num_classes: Option<usize>,
}

pub fn class_map(
    model: &str,
    out: &OutputArray,
    layout: Layout,
    frame: &Frame,
) -> Result<ClassMap, PerceiveError> {
    if out.integer {
        let s = out.squeezed(2);
        if s.len() != 2 || s.contains(&0) {
            return Err(PerceiveError::model(
                model,
                format!(
                    "output `{}` holds class ids of shape {:?}; expected 1×h×w",
                    out.name, out.shape
                ),
            ));
        }
        let (oh, ow) = (s[0], s[1]);
        let (cols, rows) = frame.taps(ow, oh);
        let mut classes = Vec::with_capacity(cols.len() * rows.len());
        for r in &rows {
            for c in &cols {
                let v = out.data[r.nearest * ow + c.nearest];
                classes.push(if v >= 0.0 { v as u32 } else { u32::MAX });
            }
        }
        return Ok(ClassMap {
            classes,
            num_classes: None,
        });
    }
    let s = out.squeezed(3);
    if s.len() != 3 || s.contains(&0) {
        return Err(PerceiveError::model(
            model,
            format!(
                "output `{}` has shape {:?}; segmentation logits must be 1×C×h×w (or class ids 1×h×w)",
                out.name, out.shape
            ),
        ));
    }
    let (nc, oh, ow) = match layout {
        Layout::Nchw => (s[0], s[1], s[2]),
        Layout::Nhwc => (s[2], s[0], s[1]),
    };
    let plane = oh * ow;
    let logit = |c: usize, p: usize| -> f32 {
        match layout {
            Layout::Nchw => out.data[c * plane + p],
            Layout::Nhwc => out.data[p * nc + c],
        }
    };
    let best: Vec<u32> = (0..plane)
        .map(|p| {
            let mut arg = 0;
            let mut max = f32::NEG_INFINITY;
            for c in 0..nc {
                let v = logit(c, p);
                if v > max {
                    max = v;
                    arg = c;
                }
            }
            arg as u32
        })
        .collect();
    let (cols, rows) = frame.taps(ow, oh);
    let mut classes = Vec::with_capacity(cols.len() * rows.len());
    for r in &rows {
        for c in &cols {
            let corners = [
                (r.i0 * ow + c.i0, (1.0 - r.w) * (1.0 - c.w)),
                (r.i0 * ow + c.i1, (1.0 - r.w) * c.w),
                (r.i1 * ow + c.i0, r.w * (1.0 - c.w)),
                (r.i1 * ow + c.i1, r.w * c.w),
            ];
            let first = best[corners[0].0];
            if corners.iter().all(|(p, _)| best[*p] == first) {
                classes.push(first);
                continue;
            }
            let mut arg = 0;
            let mut max = f32::NEG_INFINITY;
            for k in 0..nc {
                let v: f32 = corners.iter().map(|(p, w)| logit(k, *p) * w).sum();
                if v > max {
                    max = v;
                    arg = k;
                }
            }
            classes.push(arg as u32);
        }
    }
    Ok(ClassMap {
        classes,
        num_classes: Some(nc),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn logits(shape: Vec<usize>, data: Vec<f32>) -> OutputArray {
        OutputArray {
            name: "logits".into(),
            shape,
            data,
            integer: false,
        }
    }

    #[test]
    fn argmax_after_upsampling() {
        // 2 classes on a 2×1 output: left favours 0, right favours 1.
        let out = logits(vec![1, 2, 1, 2], vec![1.0, 0.0, 0.0, 1.0]);
        let f = Frame::stretch(4, 1, 2, 1);
        let m = class_map("m", &out, Layout::Nchw, &f).unwrap();
        assert_eq!(m.classes, vec![0, 0, 1, 1]);
        assert_eq!(m.num_classes, Some(2));
    }

    #[test]
    fn nhwc_logits_read_the_last_axis() {
        let out = logits(vec![1, 1, 2, 2], vec![1.0, 0.0, 0.0, 1.0]);
        let f = Frame::stretch(2, 1, 2, 1);
        let m = class_map("m", &out, Layout::Nhwc, &f).unwrap();
        assert_eq!(m.classes, vec![0, 1]);
    }

    #[test]
    fn integer_ids_are_sampled_nearest() {
        let out = OutputArray {
            name: "ids".into(),
            shape: vec![1, 1, 2],
            data: vec![3.0, 7.0],
            integer: true,
        };
        let f = Frame::stretch(4, 1, 2, 1);
        let m = class_map("m", &out, Layout::Nchw, &f).unwrap();
        assert_eq!(m.classes, vec![3, 3, 7, 7]);
    }

    #[test]
    fn empty_id_map_is_an_error() {
        let out = OutputArray {
            name: "ids".into(),
            shape: vec![1, 0, 4],
            data: vec![],
            integer: true,
        };
        let f = Frame::stretch(2, 1, 2, 1);
        assert!(class_map("m", &out, Layout::Nchw, &f).is_err());
    }

    #[test]
    fn wrong_rank_is_an_error() {
        let out = logits(vec![2, 3], vec![0.0; 6]);
        let f = Frame::stretch(2, 1, 2, 1);
        let e = class_map("m", &out, Layout::Nchw, &f).err().unwrap();
        assert!(e.to_string().contains("1×C×h×w"), "{e}");
    }
}
