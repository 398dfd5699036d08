//! Opening scene directories for a program: validated against its domain, loaded once.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::check::program::Program;
use crate::diagnostics::Diagnostic;
use crate::eval::FeatureSource;
use crate::learn::SceneProvider;
use crate::scene::{ClassSet, Scene};

pub struct SceneDirs {
    classes: ClassSet,
    cache: RefCell<HashMap<PathBuf, Arc<Scene>>>,
}

impl SceneDirs {
    pub fn new(program: &Program) -> Self {
        SceneDirs {
            classes: ClassSet::new(
                program.domain.objects.iter().cloned(),
                program.domain.terrains.iter().cloned(),
            ),
            cache: RefCell::new(HashMap::new()),
        }
    }

    pub fn load(&self, dir: &Path) -> Result<Arc<Scene>, Diagnostic> {
        if let Some(scene) = self.cache.borrow().get(dir) {
            return Ok(scene.clone());
        }
        let scene = Arc::new(Scene::load(dir, Some(&self.classes)).map_err(Diagnostic::from)?);
        self.cache
            .borrow_mut()
            .insert(dir.to_path_buf(), scene.clone());
        Ok(scene)
    }
}

impl SceneProvider for SceneDirs {
    fn open(&self, dir: &Path) -> Result<Box<dyn FeatureSource + '_>, Diagnostic> {
        Ok(Box::new(self.load(dir)?))
    }
}
