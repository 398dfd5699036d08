//! Errors of perception: configuration, the ONNX Runtime library, models, their tensors.
//!
//! Each error says what is wrong and how to fix it, names the file or model it is about,
//! and converts to a [`Diagnostic`] with the `perception-failed` code (scene errors keep
//! their own scene codes). [`PerceiveError::is_io`] tells the CLI which exit code to use.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::diagnostics::{codes, Diagnostic};
use crate::scene::SceneError;

/// The ONNX Runtime release the project is tested with (the PyPI wheel's version).
pub const ONNXRUNTIME_VERSION: &str = "1.31.1";

/// What went wrong while perceiving an image.
#[derive(Debug, Clone, PartialEq)]
pub enum PerceiveError {
    /// A file (configuration, image, model) is missing or unreadable.
    Io { path: PathBuf, message: String },
    /// `perception.toml` is malformed or inconsistent.
    Config { path: PathBuf, message: String },
    /// The ONNX Runtime library cannot be found or loaded.
    Runtime { message: String, hint: String },
    /// A model file is not an ONNX model ONNX Runtime can load.
    NotAModel { path: PathBuf, message: String },
    /// A model's inputs or outputs do not match what the configuration says.
    Model { model: String, message: String },
    /// The image cannot be decoded.
    Image { path: PathBuf, message: String },
    /// The scene built from the model outputs is invalid or cannot be written.
    Scene(SceneError),
}

impl PerceiveError {
    pub fn io(path: &Path, err: impl fmt::Display) -> Self {
        PerceiveError::Io {
            path: path.to_path_buf(),
            message: err.to_string(),
        }
    }

    pub fn config(path: &Path, message: impl Into<String>) -> Self {
        PerceiveError::Config {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub fn model(model: &str, message: impl Into<String>) -> Self {
        PerceiveError::Model {
            model: model.to_string(),
            message: message.into(),
        }
    }

    /// Whether the error is about the environment (a missing file or library) rather than
    /// about the content of an input: the CLI exits with 2 for these and 1 otherwise.
    pub fn is_io(&self) -> bool {
        match self {
            PerceiveError::Io { .. } | PerceiveError::Runtime { .. } => true,
            PerceiveError::Scene(e) => matches!(e, SceneError::Io { .. }),
            _ => false,
        }
    }
}

impl fmt::Display for PerceiveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PerceiveError::Io { path, message } => {
                write!(f, "cannot read `{}`: {message}", path.display())
            }
            PerceiveError::Config { path, message } => {
                write!(
                    f,
                    "invalid perception config `{}`: {message}",
                    path.display()
                )
            }
            PerceiveError::Runtime { message, .. } => f.write_str(message),
            PerceiveError::NotAModel { path, message } => write!(
                f,
                "`{}` is not an ONNX model ONNX Runtime can load: {message}",
                path.display()
            ),
            PerceiveError::Model { model, message } => write!(f, "model `{model}`: {message}"),
            PerceiveError::Image { path, message } => {
                write!(f, "cannot decode the image `{}`: {message}", path.display())
            }
            PerceiveError::Scene(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for PerceiveError {}

impl From<SceneError> for PerceiveError {
    fn from(e: SceneError) -> Self {
        PerceiveError::Scene(e)
    }
}

impl From<PerceiveError> for Diagnostic {
    fn from(err: PerceiveError) -> Diagnostic {
        let message = err.to_string();
        match err {
            PerceiveError::Scene(e) => e.into(),
            PerceiveError::Runtime { hint, .. } => {
                Diagnostic::error(codes::PERCEPTION, message).with_hint(hint)
            }
            PerceiveError::Io { .. } => Diagnostic::error(codes::PERCEPTION, message).with_hint(
                "paths in perception.toml are relative to the directory of perception.toml",
            ),
            PerceiveError::NotAModel { .. } => Diagnostic::error(codes::PERCEPTION, message)
                .with_hint(
                    "export the model to ONNX (see docs/perception.md) and point `file` at the .onnx file",
                ),
            PerceiveError::Config { .. } => Diagnostic::error(codes::PERCEPTION, message)
                .with_note("docs/perception.md describes every key of perception.toml"),
            PerceiveError::Model { .. } => Diagnostic::error(codes::PERCEPTION, message)
                .with_note(
                    "the model's declared inputs and outputs are what ONNX Runtime reports for the file",
                ),
            PerceiveError::Image { .. } => Diagnostic::error(codes::PERCEPTION, message)
                .with_hint("synapse reads PNG and JPEG images"),
        }
    }
}
