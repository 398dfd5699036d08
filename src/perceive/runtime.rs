//! Finding and loading the ONNX Runtime shared library, and opening model files.
//!
//! Takes an optional library path (from `perception.toml`) and the `ORT_DYLIB_PATH`
//! environment variable; produces a process-wide ONNX Runtime environment and sessions.
//! `ort`'s `load-dynamic` mode panics when the library is absent, so the file is checked
//! first and the loading itself runs under `catch_unwind`; every failure becomes a
//! [`PerceiveError::Runtime`] whose hint says how to install the library.
//!
//! Invariant: the library is loaded at most once per process (ONNX Runtime keeps global
//! state); a later request for a different file reuses the first one.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use ort::environment::Environment;
use ort::session::Session;

use super::error::ONNXRUNTIME_VERSION;
use super::PerceiveError;

/// The environment variable `ort` reads, and we too.
pub const ORT_DYLIB_ENV: &str = "ORT_DYLIB_PATH";

static ENVIRONMENT: Mutex<Option<Environment>> = Mutex::new(None);

fn install_hint() -> String {
    format!(
        "pip install onnxruntime=={ONNXRUNTIME_VERSION} and set {ORT_DYLIB_ENV}=$(python3 -c 'import onnxruntime,os;print(os.path.dirname(onnxruntime.__file__))')/capi/libonnxruntime.so.{ONNXRUNTIME_VERSION} (or `library = \"...\"` under `[runtime]` in perception.toml)"
    )
}

/// Which library file to load: the configured one, else `ORT_DYLIB_PATH`. The file must
/// exist; nothing is loaded yet.
pub fn resolve_library(
    configured: Option<&Path>,
    env_value: Option<&str>,
) -> Result<PathBuf, PerceiveError> {
    let (path, origin) = match (configured, env_value.filter(|v| !v.is_empty())) {
        (Some(p), _) => (p.to_path_buf(), "`runtime.library` in perception.toml"),
        (None, Some(v)) => (PathBuf::from(v), ORT_DYLIB_ENV),
        (None, None) => {
            return Err(PerceiveError::Runtime {
                message: format!(
                    "ONNX Runtime is not configured: {ORT_DYLIB_ENV} is not set and perception.toml has no `runtime.library`"
                ),
                hint: install_hint(),
            })
        }
    };
    if !path.is_file() {
        return Err(PerceiveError::Runtime {
            message: format!(
                "the ONNX Runtime library `{}` (from {origin}) does not exist",
                path.display()
            ),
            hint: install_hint(),
        });
    }
    // `ort` resolves relative paths against the executable's directory; ours are relative
    // to the working directory or the config file.
    Ok(path.canonicalize().unwrap_or(path))
}

/// The process-wide ONNX Runtime environment, loading the library on first use.
pub fn environment(library: &Path) -> Result<Environment, PerceiveError> {
    let mut slot = ENVIRONMENT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(env) = slot.as_ref() {
        return Ok(env.clone());
    }
    let fail = |detail: String| PerceiveError::Runtime {
        message: format!(
            "cannot load the ONNX Runtime library `{}`: {detail}",
            library.display()
        ),
        hint: install_hint(),
    };
    let lib = library.to_path_buf();
    let built = std::panic::catch_unwind(move || {
        ort::init_from(&lib)
            .map_err(|e| e.to_string())
            .and_then(|b| b.with_name("synapse").build().map_err(|e| e.to_string()))
    });
    let env = match built {
        Ok(Ok(env)) => env,
        Ok(Err(detail)) => return Err(fail(detail)),
        Err(_) => return Err(fail("ONNX Runtime failed while starting".into())),
    };
    *slot = Some(env.clone());
    Ok(env)
}

/// Opens a model file as a session.
pub fn open_session(
    env: &Environment,
    file: &Path,
    threads: Option<usize>,
) -> Result<Session, PerceiveError> {
    if !file.is_file() {
        return Err(PerceiveError::io(
            file,
            "no such model file (export the model to ONNX first, see docs/perception.md)",
        ));
    }
    let not_a_model = |e: String| PerceiveError::NotAModel {
        path: file.to_path_buf(),
        message: e,
    };
    let mut builder = Session::builder(env).map_err(|e| not_a_model(e.to_string()))?;
    if let Some(n) = threads {
        builder = builder
            .with_intra_threads(n)
            .map_err(|e| not_a_model(e.to_string()))?;
    }
    let file = file.to_path_buf();
    let committed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        builder.commit_from_file(&file).map_err(|e| e.to_string())
    }));
    match committed {
        Ok(Ok(session)) => Ok(session),
        Ok(Err(e)) => Err(not_a_model(first_line(&e))),
        Err(_) => Err(not_a_model("ONNX Runtime failed while loading it".into())),
    }
}

/// ONNX Runtime's load errors start with one useful line and go on with internals.
fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or(s).trim().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unconfigured_library_says_how_to_install() {
        let e = resolve_library(None, None).unwrap_err();
        let text = format!("{e}");
        assert!(text.contains(ORT_DYLIB_ENV), "{text}");
        match e {
            PerceiveError::Runtime { hint, .. } => {
                assert!(hint.contains("pip install onnxruntime==1.31.1"), "{hint}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn missing_library_file_names_the_origin() {
        let e = resolve_library(None, Some("/nonexistent/libonnxruntime.so")).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("/nonexistent/libonnxruntime.so"), "{text}");
        assert!(text.contains(ORT_DYLIB_ENV), "{text}");
        let e = resolve_library(Some(Path::new("/nope.so")), Some("/also/nope")).unwrap_err();
        assert!(e.to_string().contains("runtime.library"), "{e}");
        assert!(e.is_io());
    }

    #[test]
    fn empty_env_value_counts_as_unset() {
        let e = resolve_library(None, Some("")).unwrap_err();
        assert!(e.to_string().contains("not set"), "{e}");
    }
}
