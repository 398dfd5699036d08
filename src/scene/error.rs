//! Errors of scene loading, validation and writing.
//!
//! Every error names the file it is about (or `<in memory>` for scenes built in code), so
//! that a user can fix the scene without reading our source. Each converts to a
//! [`Diagnostic`] with one of the stable scene codes.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::diagnostics::{codes, Diagnostic};

/// Which namespace a class name lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClassKind {
    Object,
    Terrain,
}

impl fmt::Display for ClassKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ClassKind::Object => "object",
            ClassKind::Terrain => "terrain",
        })
    }
}

/// What went wrong with a scene.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneError {
    /// A file is missing or cannot be read or written.
    Io { path: PathBuf, message: String },
    /// A file is readable but its content is wrong (corrupt image, bad manifest, bad value).
    Invalid { path: PathBuf, message: String },
    /// A map's size disagrees with the image's.
    SizeMismatch {
        path: PathBuf,
        expected: (u32, u32),
        found: (u32, u32),
    },
    /// A class name the caller's domain does not declare.
    UnknownClass {
        path: PathBuf,
        kind: ClassKind,
        name: String,
        suggestion: Option<String>,
    },
    /// Loading was asked to stop (the REPL's Ctrl-C) before the scene was complete.
    Interrupted { path: PathBuf },
}

/// The path shown for scenes that were built in memory rather than loaded.
pub const IN_MEMORY: &str = "<in memory>";

impl SceneError {
    pub fn io(path: &Path, err: impl fmt::Display) -> Self {
        SceneError::Io {
            path: path.to_path_buf(),
            message: err.to_string(),
        }
    }

    pub fn invalid(path: &Path, message: impl Into<String>) -> Self {
        SceneError::Invalid {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            SceneError::Io { path, .. }
            | SceneError::Invalid { path, .. }
            | SceneError::SizeMismatch { path, .. }
            | SceneError::UnknownClass { path, .. }
            | SceneError::Interrupted { path } => path,
        }
    }

    /// Replaces the path of an error raised by a helper that did not know it.
    pub fn with_path(mut self, new: &Path) -> Self {
        match &mut self {
            SceneError::Io { path, .. }
            | SceneError::Invalid { path, .. }
            | SceneError::SizeMismatch { path, .. }
            | SceneError::UnknownClass { path, .. }
            | SceneError::Interrupted { path } => *path = new.to_path_buf(),
        }
        self
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Io { path, message } => {
                write!(f, "cannot read or write `{}`: {message}", path.display())
            }
            SceneError::Invalid { path, message } => {
                write!(f, "invalid scene file `{}`: {message}", path.display())
            }
            SceneError::SizeMismatch {
                path,
                expected,
                found,
            } => write!(
                f,
                "`{}` is {}×{} pixels but the scene's image is {}×{}",
                path.display(),
                found.0,
                found.1,
                expected.0,
                expected.1
            ),
            SceneError::UnknownClass {
                path, kind, name, ..
            } => write!(
                f,
                "`{}` names the {kind} class `{name}`, which the program's domain does not declare",
                path.display()
            ),
            SceneError::Interrupted { path } => {
                write!(f, "loading `{}` was interrupted", path.display())
            }
        }
    }
}

impl std::error::Error for SceneError {}

impl From<SceneError> for Diagnostic {
    fn from(err: SceneError) -> Diagnostic {
        let message = err.to_string();
        match err {
            SceneError::Io { .. } => Diagnostic::error(codes::SCENE_IO, message)
                .with_hint("check that the path in scene.toml is relative to the scene directory"),
            SceneError::Invalid { .. } => Diagnostic::error(codes::SCENE_INVALID, message),
            SceneError::SizeMismatch { .. } => {
                Diagnostic::error(codes::SCENE_SIZE_MISMATCH, message).with_note(
                    "every map of a scene must have exactly the image's width and height",
                )
            }
            SceneError::UnknownClass {
                kind, suggestion, ..
            } => {
                let d = Diagnostic::error(codes::SCENE_UNKNOWN_CLASS, message);
                match suggestion {
                    Some(s) => d.with_hint(format!("did you mean the {kind} class `{s}`?")),
                    None => d.with_hint(format!(
                        "add the {kind} class to the program's `domain` block, or rename it in the scene"
                    )),
                }
            }
            SceneError::Interrupted { .. } => Diagnostic::error(codes::INTERRUPTED, message),
        }
    }
}
