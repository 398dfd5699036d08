//! From an RGB image to a model's input tensor: resize, channel order, layout, dtype and
//! normalisation, all as `perception.toml` says — checked against what the model declares.
//!
//! Takes the image, the model's [`InputConfig`] and the session's declared input; produces
//! an [`InputTensor`] of shape `1×3×h×w` (NCHW) or `1×h×w×3` (NHWC) and the [`Frame`] that
//! maps output pixels back onto the image. A size, dtype or channel count that contradicts
//! the model is an error here, before ONNX Runtime sees the tensor.

use image::RgbImage;
use ort::session::Session;
use ort::value::{Tensor, TensorElementType, ValueType};

use super::config::{ChannelOrder, DType, InputConfig, Layout, ResizeMode};
use super::frame::Frame;
use super::resample;
use super::PerceiveError;

/// A ready input.
pub enum InputTensor {
    F32(Tensor<f32>),
    U8(Tensor<u8>),
}

/// The input's values before they become an ONNX Runtime tensor.
#[derive(Debug, Clone, PartialEq)]
pub enum Encoded {
    F32(Vec<f32>),
    U8(Vec<u8>),
}

/// The input's name and the tensor's size after checking the model's declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct InputPlan {
    pub name: String,
    pub width: u32,
    pub height: u32,
}

/// Checks the configured input against the model and decides the tensor size.
pub fn plan_input(
    model: &str,
    session: &Session,
    cfg: &InputConfig,
    image_w: u32,
    image_h: u32,
) -> Result<InputPlan, PerceiveError> {
    let inputs = session.inputs();
    let names = || {
        inputs
            .iter()
            .map(|i| format!("`{}`", i.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let outlet = match &cfg.name {
        Some(n) => inputs.iter().find(|i| i.name() == n).ok_or_else(|| {
            PerceiveError::model(
                model,
                format!("has no input `{n}`; its inputs are {}", names()),
            )
        })?,
        None => inputs
            .first()
            .ok_or_else(|| PerceiveError::model(model, "has no inputs"))?,
    };
    if inputs.len() > 1 && cfg.name.is_none() {
        return Err(PerceiveError::model(
            model,
            format!(
                "has several inputs ({}); say which one takes the image with `input.name`",
                names()
            ),
        ));
    }
    let name = outlet.name().to_string();
    let (ty, shape) = match outlet.dtype() {
        ValueType::Tensor { ty, shape, .. } => (*ty, shape.to_vec()),
        other => {
            return Err(PerceiveError::model(
                model,
                format!("input `{name}` is not a tensor but {other}"),
            ))
        }
    };
    let want = match cfg.dtype {
        DType::F32 => TensorElementType::Float32,
        DType::U8 => TensorElementType::Uint8,
    };
    if ty != want {
        return Err(PerceiveError::model(
            model,
            format!(
                "input `{name}` takes {ty} values but perception.toml says `dtype = \"{}\"`; set `input.dtype` to match the model",
                dtype_name(cfg.dtype)
            ),
        ));
    }
    if shape.len() != 4 {
        return Err(PerceiveError::model(
            model,
            format!(
                "input `{name}` has shape {shape:?}; an image input must have 4 dimensions (1×3×h×w or 1×h×w×3)"
            ),
        ));
    }
    let (c, h, w) = match cfg.layout {
        Layout::Nchw => (shape[1], shape[2], shape[3]),
        Layout::Nhwc => (shape[3], shape[1], shape[2]),
    };
    // The channel axis of the other layout holding exactly 3 while ours does not is the
    // telltale of a layout mix-up (ours may be dynamic, e.g. a symbolic width).
    let other_is_rgb = match cfg.layout {
        Layout::Nchw => shape[3] == 3 && shape[1] != 3,
        Layout::Nhwc => shape[1] == 3 && shape[3] != 3,
    };
    if (c != 3 && c >= 0) || other_is_rgb {
        let hint = if other_is_rgb {
            "; the other layout fits: change `input.layout`"
        } else {
            ""
        };
        return Err(PerceiveError::model(
            model,
            format!(
                "input `{name}` has shape {shape:?}, which in {} layout does not have 3 colour channels{hint}",
                layout_name(cfg.layout)
            ),
        ));
    }
    if shape[0] > 1 {
        return Err(PerceiveError::model(
            model,
            format!(
                "input `{name}` has a fixed batch of {}; synapse feeds one image",
                shape[0]
            ),
        ));
    }
    let declared = |d: i64| (d > 0).then_some(d as u32);
    let (dw, dh) = (declared(w), declared(h));
    let (width, height) = if cfg.resize == ResizeMode::None {
        if cfg.width.is_some() || cfg.height.is_some() {
            return Err(PerceiveError::model(
                model,
                "`resize = \"none\"` feeds the image at its own size: remove `input.width` and `input.height`",
            ));
        }
        (image_w, image_h)
    } else {
        match (cfg.width.or(dw), cfg.height.or(dh)) {
            (Some(w), Some(h)) => (w, h),
            _ => {
                return Err(PerceiveError::model(
                    model,
                    format!(
                        "input `{name}` accepts any size ({shape:?}): set `input.width` and `input.height`, or `resize = \"none\"`"
                    ),
                ))
            }
        }
    };
    for (axis, got, decl) in [("width", width, dw), ("height", height, dh)] {
        if let Some(d) = decl {
            if d != got {
                return Err(PerceiveError::model(
                    model,
                    format!(
                        "input `{name}` has a fixed {axis} of {d} pixels (shape {shape:?}) but would get {got}; set `input.{axis} = {d}` or resize the image"
                    ),
                ));
            }
        }
    }
    Ok(InputPlan {
        name,
        width,
        height,
    })
}

/// Resizes and encodes the image as an ONNX Runtime tensor.
pub fn make_input(
    image: &RgbImage,
    cfg: &InputConfig,
    plan: &InputPlan,
) -> Result<(InputTensor, Frame), PerceiveError> {
    let (encoded, shape, frame) = encode(image, cfg, plan);
    let err = |e: ort::Error| {
        PerceiveError::model(&plan.name, format!("cannot build the input tensor: {e}"))
    };
    let tensor = match encoded {
        Encoded::F32(data) => InputTensor::F32(Tensor::from_array((shape, data)).map_err(err)?),
        Encoded::U8(data) => InputTensor::U8(Tensor::from_array((shape, data)).map_err(err)?),
    };
    Ok((tensor, frame))
}

/// Resizes and encodes the image: the values, the tensor's shape and the frame.
pub fn encode(image: &RgbImage, cfg: &InputConfig, plan: &InputPlan) -> (Encoded, Vec<i64>, Frame) {
    let (iw, ih) = image.dimensions();
    let (tw, th) = (plan.width, plan.height);
    let frame = match cfg.resize {
        ResizeMode::Letterbox => Frame::letterbox(iw, ih, tw, th),
        ResizeMode::Stretch | ResizeMode::None => Frame::stretch(iw, ih, tw, th),
    };
    let [x0, y0, cw, ch] = frame.content_pixels();
    let content = resample::resize_rgb(image, cw, ch);
    let n = tw as usize * th as usize;
    let channel = |c: usize| match cfg.channels {
        ChannelOrder::Rgb => c,
        ChannelOrder::Bgr => 2 - c,
    };
    // Padding (letterbox) stays at pixel value 0, encoded like any black pixel.
    let shape = |layout: Layout| -> Vec<i64> {
        match layout {
            Layout::Nchw => vec![1, 3, th as i64, tw as i64],
            Layout::Nhwc => vec![1, th as i64, tw as i64, 3],
        }
    };
    let index = |x: u32, y: u32, c: usize| -> usize {
        let p = y as usize * tw as usize + x as usize;
        match cfg.layout {
            Layout::Nchw => c * n + p,
            Layout::Nhwc => p * 3 + c,
        }
    };
    let encoded = match cfg.dtype {
        DType::F32 => {
            let mut data = vec![0.0f32; 3 * n];
            let enc: [(f32, f32); 3] =
                std::array::from_fn(|c| (cfg.scale / cfg.std[c], -cfg.mean[c] / cfg.std[c]));
            if (cw, ch) != (tw, th) {
                for y in 0..th {
                    for x in 0..tw {
                        for (c, (_, off)) in enc.iter().enumerate() {
                            data[index(x, y, c)] = *off;
                        }
                    }
                }
            }
            for (i, px) in content.chunks_exact(3).enumerate() {
                let (x, y) = (i as u32 % cw, i as u32 / cw);
                for (c, (mul, off)) in enc.iter().enumerate() {
                    data[index(x + x0, y + y0, c)] = px[channel(c)] * mul + off;
                }
            }
            Encoded::F32(data)
        }
        DType::U8 => {
            let mut data = vec![0u8; 3 * n];
            for (i, px) in content.chunks_exact(3).enumerate() {
                let (x, y) = (i as u32 % cw, i as u32 / cw);
                for c in 0..3 {
                    data[index(x + x0, y + y0, c)] = px[channel(c)].round().clamp(0.0, 255.0) as u8;
                }
            }
            Encoded::U8(data)
        }
    };
    (encoded, shape(cfg.layout), frame)
}

fn dtype_name(d: DType) -> &'static str {
    match d {
        DType::F32 => "f32",
        DType::U8 => "u8",
    }
}

fn layout_name(l: Layout) -> &'static str {
    match l {
        Layout::Nchw => "NCHW",
        Layout::Nhwc => "NHWC",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    fn plan(w: u32, h: u32) -> InputPlan {
        InputPlan {
            name: "x".into(),
            width: w,
            height: h,
        }
    }

    #[test]
    fn f32_nchw_normalised() {
        let img = RgbImage::from_pixel(2, 1, Rgb([255, 0, 51]));
        let cfg = InputConfig {
            mean: [0.5, 0.0, 0.0],
            std: [0.5, 1.0, 0.1],
            ..Default::default()
        };
        let (enc, shape, _) = encode(&img, &cfg, &plan(2, 1));
        assert_eq!(shape, vec![1, 3, 1, 2]);
        let Encoded::F32(v) = enc else { panic!() };
        let want = [1.0, 1.0, 0.0, 0.0, 2.0, 2.0];
        assert!(
            v.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-5),
            "{v:?}"
        );
    }

    #[test]
    fn u8_nhwc_bgr() {
        let img = RgbImage::from_pixel(1, 1, Rgb([1, 2, 3]));
        let cfg = InputConfig {
            dtype: DType::U8,
            layout: Layout::Nhwc,
            channels: ChannelOrder::Bgr,
            ..Default::default()
        };
        let (enc, shape, _) = encode(&img, &cfg, &plan(1, 1));
        assert_eq!(shape, vec![1, 1, 1, 3]);
        assert_eq!(enc, Encoded::U8(vec![3, 2, 1]));
    }

    #[test]
    fn letterbox_pads_with_encoded_black() {
        let img = RgbImage::from_pixel(4, 2, Rgb([255, 255, 255]));
        let cfg = InputConfig {
            resize: ResizeMode::Letterbox,
            mean: [0.5; 3],
            ..Default::default()
        };
        let (enc, _, frame) = encode(&img, &cfg, &plan(4, 4));
        assert_eq!(frame.content, [0.0, 1.0, 4.0, 2.0]);
        let Encoded::F32(v) = enc else { panic!() };
        // Channel 0: row 0 and row 3 are padding (black → −0.5), rows 1–2 white (0.5).
        let rows: Vec<f32> = (0..4).map(|y| v[y * 4]).collect();
        assert_eq!(rows, vec![-0.5, 0.5, 0.5, -0.5]);
    }
}
