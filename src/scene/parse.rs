//! STUB (being written): TOML scene parsing and validation.
use std::path::{Path, PathBuf};

use super::Scene;

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{}: cannot read: {message}", file.display())]
    Io { file: PathBuf, message: String },
    #[error("{}: {message}", file.display())]
    Invalid { file: PathBuf, message: String },
}

pub fn parse_scene_str(_text: &str, _file: &Path) -> Result<Scene, SceneError> {
    todo!()
}
