//! Class names: the set a caller allows (the program's domain) and the scene's id tables.

use std::collections::BTreeSet;

use super::error::ClassKind;

/// The object and terrain class names a caller accepts, usually a program's `domain`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ClassSet {
    pub objects: BTreeSet<String>,
    pub terrains: BTreeSet<String>,
}

impl ClassSet {
    pub fn new<O, T>(objects: O, terrains: T) -> Self
    where
        O: IntoIterator,
        O::Item: Into<String>,
        T: IntoIterator,
        T::Item: Into<String>,
    {
        ClassSet {
            objects: objects.into_iter().map(Into::into).collect(),
            terrains: terrains.into_iter().map(Into::into).collect(),
        }
    }

    pub fn contains(&self, kind: ClassKind, name: &str) -> bool {
        match kind {
            ClassKind::Object => self.objects.contains(name),
            ClassKind::Terrain => self.terrains.contains(name),
        }
    }

    /// The closest allowed name of the same kind, for "did you mean" hints.
    pub fn suggest(&self, kind: ClassKind, name: &str) -> Option<String> {
        let pool = match kind {
            ClassKind::Object => &self.objects,
            ClassKind::Terrain => &self.terrains,
        };
        pool.iter()
            .map(|c| (strsim::jaro_winkler(c, name), c))
            .filter(|(score, _)| *score > 0.8)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, c)| c.clone())
    }
}
