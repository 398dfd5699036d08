//! The CLI opens scenes through the library's [`SceneDirs`](crate::scene_dirs::SceneDirs).

pub use crate::scene_dirs::SceneDirs;
