//! From an RGB image to a model's input tensor: resize, channel order, layout, dtype and
//! normalisation, all as `perception.toml` says — checked against what the model declares.
//!
//! Takes the image, the model's [`InputConfig`] and the session's declared input; produces
//! an [`InputTensor`] of shape `1×3×h×w` (NCHW) or `1×h×w×3` (NHWC) and the [`Frame`] that
//! maps output pixels back onto the image. A size, dtype or channel count that contradicts
//! the model is an error here, before ONNX Runtime sees the tensor.

use image::imageops::{self, FilterType};
use image::RgbImage;
use ort::session::Session;
use ort::value::{Tensor, TensorElementType, ValueType};

use super::config::{ChannelOrder, DType, InputConfig, Layout, ResizeMode};
use super::frame::Frame;
use super::PerceiveError;

/// A ready input.
pub enum InputTensor {
    F32(Tensor<f32>),
    U8(Tensor<u8>),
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

/// Resizes and encodes the image.
pub fn make_input(
    image: &RgbImage,
    cfg: &InputConfig,
    plan: &InputPlan,
) -> Result<(InputTensor, Frame), PerceiveError> {
    let (iw, ih) = image.dimensions();
    let (tw, th) = (plan.width, plan.height);
    let frame = match cfg.resize {
        ResizeMode::Letterbox => Frame::letterbox(iw, ih, tw, th),
        ResizeMode::Stretch | ResizeMode::None => Frame::stretch(iw, ih, tw, th),
    };
    let [x0, y0, cw, ch] = frame.content_pixels();
    let resized;
    let content: &RgbImage = if (cw, ch) == (iw, ih) {
        image
    } else {
        resized = imageops::resize(image, cw, ch, FilterType::Triangle);
        &resized
    };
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
    let err = |e: ort::Error| PerceiveError::model("input", e.to_string());
    let tensor = match cfg.dtype {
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
            for (x, y, px) in content.enumerate_pixels() {
                for (c, (mul, off)) in enc.iter().enumerate() {
                    data[index(x + x0, y + y0, c)] = px.0[channel(c)] as f32 * mul + off;
                }
            }
            InputTensor::F32(Tensor::from_array((shape(cfg.layout), data)).map_err(err)?)
        }
        DType::U8 => {
            let mut data = vec![0u8; 3 * n];
            for (x, y, px) in content.enumerate_pixels() {
                for c in 0..3 {
                    data[index(x + x0, y + y0, c)] = px.0[channel(c)];
                }
            }
            InputTensor::U8(Tensor::from_array((shape(cfg.layout), data)).map_err(err)?)
        }
    };
    Ok((tensor, frame))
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
