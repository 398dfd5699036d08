//! Opening scene directories for a program: validated against its domain, loaded once.
//!
//! Takes a checked program (for its domain's classes) and scene directories; produces
//! shared [`Scene`]s. Clones share one cache, so a worker thread (the REPL's learner) can
//! open the scenes the session already loaded without reading them again.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::cancel::Cancel;
use crate::check::program::Program;
use crate::diagnostics::Diagnostic;
use crate::eval::FeatureSource;
use crate::learn::SceneProvider;
use crate::scene::{ClassSet, Scene};

#[derive(Clone)]
pub struct SceneDirs {
    classes: Arc<ClassSet>,
    cache: Arc<Mutex<HashMap<PathBuf, Arc<Scene>>>>,
}

impl SceneDirs {
    pub fn new(program: &Program) -> Self {
        SceneDirs {
            classes: Arc::new(ClassSet::new(
                program.domain.objects.iter().cloned(),
                program.domain.terrains.iter().cloned(),
            )),
            cache: Arc::new(Mutex::new(HashMap::new())),
        }
    }

    pub fn load(&self, dir: &Path) -> Result<Arc<Scene>, Diagnostic> {
        self.load_cancellable(dir, &Cancel::never())
    }

    /// [`SceneDirs::load`] that stops (an `E0805 interrupted` error, nothing cached) soon
    /// after `cancel` is requested.
    pub fn load_cancellable(&self, dir: &Path, cancel: &Cancel) -> Result<Arc<Scene>, Diagnostic> {
        // A poisoned lock only means another thread panicked while inserting; the map
        // itself is still a valid cache.
        let cached = match self.cache.lock() {
            Ok(cache) => cache.get(dir).cloned(),
            Err(poisoned) => poisoned.into_inner().get(dir).cloned(),
        };
        if let Some(scene) = cached {
            return Ok(scene);
        }
        let scene = Scene::load_cancellable(dir, Some(self.classes.as_ref()), cancel)
            .map_err(Diagnostic::from)?;
        let scene = Arc::new(scene);
        match self.cache.lock() {
            Ok(mut cache) => cache.insert(dir.to_path_buf(), scene.clone()),
            Err(poisoned) => poisoned
                .into_inner()
                .insert(dir.to_path_buf(), scene.clone()),
        };
        Ok(scene)
    }
}

impl SceneProvider for SceneDirs {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
        Ok(Box::new(self.load(dir)?))
    }
}
