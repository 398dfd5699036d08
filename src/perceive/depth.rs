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
    let raw = sample(model, out, frame)?;
    Ok(to_metres(
        cfg.values,
        &raw,
        cfg.scale.unwrap_or(1.0),
        cfg.shift,
    ))
}

/// The output interpolated at every image pixel, in the model's units.
pub fn sample(model: &str, out: &OutputArray, frame: &Frame) -> Result<Vec<f32>, PerceiveError> {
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
    Ok(sample_bilinear(frame, &out.data, s[1], s[0]))
}

/// Model units to metres; `INFINITY` where the result is not a positive number.
pub fn to_metres(values: DepthValues, raw: &[f32], scale: f32, shift: f32) -> Vec<f32> {
    raw.iter()
        .map(|&v| {
            let d = match values {
                DepthValues::Metric | DepthValues::Relative => scale * v + shift,
                DepthValues::Disparity => 1.0 / (scale * v + shift),
            };
            if d.is_finite() && d > 0.0 {
                d
            } else {
                f32::INFINITY
            }
        })
        .collect()
}

/// Fewest ground pixels a fit accepts: fewer would let a handful of pixels decide.
pub const MIN_FIT_PIXELS: usize = 50;

/// Least-squares `scale` and `shift` mapping `raw` to the expected ground depths
/// (`ground[i]`, metres, `None` where the pixel is not usable ground): depth itself for
/// metric and relative models, inverse depth for disparity.
pub fn fit(
    model: &str,
    values: DepthValues,
    raw: &[f32],
    ground: &[Option<f32>],
) -> Result<(f32, f32), PerceiveError> {
    let pairs: Vec<(f64, f64)> = raw
        .iter()
        .zip(ground)
        .filter_map(|(&x, g)| {
            let d = (*g)?;
            let y = match values {
                DepthValues::Disparity => 1.0 / d,
                DepthValues::Metric | DepthValues::Relative => d,
            };
            (x.is_finite() && y.is_finite()).then_some((x as f64, y as f64))
        })
        .collect();
    let fail = |why: String| {
        PerceiveError::model(
            model,
            format!("cannot fit the depth to the ground ({why}); set `scale` and `shift` instead"),
        )
    };
    if pairs.len() < MIN_FIT_PIXELS {
        return Err(fail(format!(
            "{} ground pixels, at least {MIN_FIT_PIXELS} needed",
            pairs.len()
        )));
    }
    let n = pairs.len() as f64;
    let mx = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pairs.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pairs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= f64::EPSILON * n {
        return Err(fail(
            "the model gives the same value on all of the ground".into(),
        ));
    }
    let scale = sxy / sxx;
    if scale <= 0.0 {
        return Err(fail(
            "the model's values fall where the ground gets farther: check `values`".into(),
        ));
    }
    Ok((scale as f32, (my - scale * mx) as f32))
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
            fit: None,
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
    fn fit_recovers_scale_and_shift() {
        let raw: Vec<f32> = (0..100).map(|i| i as f32).collect();
        let ground: Vec<Option<f32>> = raw.iter().map(|v| Some(2.0 * v + 3.0)).collect();
        let (s, t) = fit("m", DepthValues::Relative, &raw, &ground).unwrap();
        assert!((s - 2.0).abs() < 1e-4 && (t - 3.0).abs() < 1e-3, "{s} {t}");
        // Disparity: 1/d = 0.5 v + 0.1.
        let raw: Vec<f32> = (1..=100).map(|i| i as f32 / 10.0).collect();
        let ground: Vec<Option<f32>> = raw.iter().map(|v| Some(1.0 / (0.5 * v + 0.1))).collect();
        let (s, t) = fit("m", DepthValues::Disparity, &raw, &ground).unwrap();
        assert!((s - 0.5).abs() < 1e-4 && (t - 0.1).abs() < 1e-4, "{s} {t}");
    }

    #[test]
    fn fit_needs_enough_varied_ground() {
        let raw = vec![1.0f32; 100];
        let few: Vec<Option<f32>> = (0..100).map(|i| (i < 10).then_some(5.0)).collect();
        let e = fit("m", DepthValues::Relative, &raw, &few).unwrap_err();
        assert!(e.to_string().contains("10 ground pixels"), "{e}");
        let flat = vec![Some(5.0f32); 100];
        let e = fit("m", DepthValues::Relative, &raw, &flat).unwrap_err();
        assert!(e.to_string().contains("same value"), "{e}");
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
