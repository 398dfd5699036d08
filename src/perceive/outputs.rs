//! Reading a model's outputs as plain `f32` arrays, whatever numeric type the model uses.
//!
//! Takes a session's outputs and a configured (or default) output name; produces the
//! shape and the values, row-major. A missing output or a non-numeric tensor is an error
//! that lists what the model does give.

use ort::session::SessionOutputs;
use ort::value::{DynValue, TensorElementType};

use super::PerceiveError;

/// One output tensor, converted to `f32`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputArray {
    pub name: String,
    pub shape: Vec<usize>,
    pub data: Vec<f32>,
    /// Whether the model gave integers (class ids rather than scores).
    pub integer: bool,
}

/// The output called `name`, or the model's output number `position` when `name` is absent.
pub fn output(
    model: &str,
    outputs: &SessionOutputs<'_>,
    name: Option<&str>,
    position: usize,
) -> Result<OutputArray, PerceiveError> {
    let names: Vec<String> = outputs.keys().map(|k| format!("`{k}`")).collect();
    let key = match name {
        Some(n) => n.to_string(),
        None => outputs
            .keys()
            .nth(position)
            .map(str::to_string)
            .ok_or_else(|| {
                PerceiveError::model(
                    model,
                    format!(
                        "has {} output(s) ({}) but output number {} is needed; name the outputs in perception.toml",
                        names.len(),
                        names.join(", "),
                        position + 1
                    ),
                )
            })?,
    };
    let value = outputs.get(&key).ok_or_else(|| {
        PerceiveError::model(
            model,
            format!(
                "has no output `{key}`; its outputs are {}",
                names.join(", ")
            ),
        )
    })?;
    convert(model, &key, value)
}

fn convert(model: &str, name: &str, value: &DynValue) -> Result<OutputArray, PerceiveError> {
    let err =
        |e: ort::Error| PerceiveError::model(model, format!("cannot read output `{name}`: {e}"));
    let ty = value.dtype().tensor_type();
    let (shape, data, integer): (&[i64], Vec<f32>, bool) = match ty {
        Some(TensorElementType::Float32) => {
            let (s, d) = value.try_extract_tensor::<f32>().map_err(err)?;
            (s, d.to_vec(), false)
        }
        Some(TensorElementType::Float64) => {
            let (s, d) = value.try_extract_tensor::<f64>().map_err(err)?;
            (s, d.iter().map(|&v| v as f32).collect(), false)
        }
        Some(TensorElementType::Int64) => {
            let (s, d) = value.try_extract_tensor::<i64>().map_err(err)?;
            (s, d.iter().map(|&v| v as f32).collect(), true)
        }
        Some(TensorElementType::Int32) => {
            let (s, d) = value.try_extract_tensor::<i32>().map_err(err)?;
            (s, d.iter().map(|&v| v as f32).collect(), true)
        }
        Some(TensorElementType::Uint8) => {
            let (s, d) = value.try_extract_tensor::<u8>().map_err(err)?;
            (s, d.iter().map(|&v| v as f32).collect(), true)
        }
        other => {
            let what = other.map_or_else(|| "not a tensor".to_string(), |t| format!("{t}"));
            return Err(PerceiveError::model(
                model,
                format!(
                    "output `{name}` is {what}; synapse reads f32, f64, i64, i32 and u8 tensors"
                ),
            ));
        }
    };
    Ok(OutputArray {
        name: name.to_string(),
        shape: shape.iter().map(|&d| d.max(0) as usize).collect(),
        data,
        integer,
    })
}

impl OutputArray {
    /// The shape without leading dimensions of size 1 (batch and singleton channels),
    /// keeping at least `min_rank` dimensions.
    pub fn squeezed(&self, min_rank: usize) -> Vec<usize> {
        let mut s = self.shape.clone();
        while s.len() > min_rank && s[0] == 1 {
            s.remove(0);
        }
        s
    }
}
