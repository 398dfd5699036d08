//! Monocular depth outputs → depth in metres at every image pixel.
//!
//! Takes the output (`1×1×h×w`, `1×h×w` or `h×w`), what its values mean and the
//! configured scale and shift; produces optical depth in metres, row-major, with
//! `INFINITY` where the model gives no usable depth (non-positive or not finite). The map
//! is interpolated bilinearly in the model's own units, before converting to metres.

use super::config::{DepthConfig, DepthValues};
use super::frame::{sample_bilinear, Frame};
use super::outputs::OutputArray;
use super::PerceiveError;

pub fn depth_map(
    model: &str,
    cfg: &DepthConfig,
    out: &OutputArray,
    frame: &Frame,
) -> Result<Vec<f32>, PerceiveError> {
    let s = out.squeezed(2);
    if s.len() != 2 || s.contains(&0) {
        return Err(PerceiveError::model(
            model,
            format!(
                "output `{}` has shape {:?}; a depth map must be 1×1×h×w (or 1×h×w)",
                out.name, out.shape
            ),
        ));
    }
    let raw = sample_bilinear(frame, &out.data, s[1], s[0]);
    let scale = cfg.scale.unwrap_or(1.0);
    let to_metres = |v: f32| -> f32 {
        let d = match cfg.values {
            DepthValues::Metric | DepthValues::Relative => scale * v + cfg.shift,
            DepthValues::Disparity => 1.0 / (scale * v + cfg.shift),
        };
        if d.is_finite() && d > 0.0 {
            d
        } else {
            f32::INFINITY
        }
    };
    Ok(raw.into_iter().map(to_metres).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(values: DepthValues, scale: Option<f32>, shift: f32) -> DepthConfig {
        DepthConfig {
            name: None,
            file: "d.onnx".into(),
            input: Default::default(),
            output: None,
            values,
            scale,
            shift,
        }
    }

    fn out(data: Vec<f32>) -> OutputArray {
        OutputArray {
            name: "depth".into(),
            shape: vec![1, 1, 1, data.len()],
            data,
            integer: false,
        }
    }

    #[test]
    fn metric_scale_and_shift() {
        let f = Frame::stretch(2, 1, 2, 1);
        let d = depth_map(
            "m",
            &cfg(DepthValues::Metric, Some(2.0), 1.0),
            &out(vec![1.0, 2.0]),
            &f,
        );
        assert_eq!(d.unwrap(), vec![3.0, 5.0]);
    }

    #[test]
    fn disparity_inverts_and_zero_is_no_measurement() {
        let f = Frame::stretch(2, 1, 2, 1);
        let d = depth_map(
            "m",
            &cfg(DepthValues::Disparity, Some(0.5), 0.0),
            &out(vec![0.0, 4.0]),
            &f,
        );
        assert_eq!(d.unwrap(), vec![f32::INFINITY, 0.5]);
    }

    #[test]
    fn logits_shaped_output_is_rejected() {
        let f = Frame::stretch(2, 1, 2, 1);
        let o = OutputArray {
            name: "x".into(),
            shape: vec![1, 3, 1, 2],
            data: vec![0.0; 6],
            integer: false,
        };
        let e = depth_map("m", &cfg(DepthValues::Metric, None, 0.0), &o, &f).unwrap_err();
        assert!(e.to_string().contains("1×1×h×w"), "{e}");
    }
}
