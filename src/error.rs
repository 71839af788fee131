//! The library's error: each variant says whether the user's input or the machine is at fault.

use crate::mesh::MeshError;
use crate::scene::SceneError;
use crate::vk::VkError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// Valid input that this renderer cannot draw correctly, refused rather than drawn wrong.
    #[error("{scene}: cannot draw: {message}")]
    Unsupported { scene: String, message: String },
    #[error(transparent)]
    Vulkan(#[from] VkError),
    #[error("{path}: cannot write: {message}")]
    Output { path: String, message: String },
    /// A `GOURAUD_*` setting holds a value gouraud cannot use (`Settings::from_vars`).
    #[error("{name}={value}: {message}")]
    Setting {
        name: &'static str,
        value: String,
        message: String,
    },
    #[error("the validation layer reported {} message(s):\n{}", .0.len(), .0.join("\n"))]
    Validation(Vec<String>),
}

impl Error {
    /// Bad input (exit status 2), as opposed to a failure of the machine (exit status 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Error::Scene(SceneError::Io { .. }) => true,
            Error::Mesh(MeshError::Memory { .. }) => false,
            Error::Scene(_)
            | Error::Mesh(_)
            | Error::Unsupported { .. }
            | Error::Setting { .. } => true,
            Error::Vulkan(v) => v.is_bad_input(),
            Error::Output { .. } | Error::Validation(_) => false,
        }
    }
}

/// Whether the first gouraud error in a chain of errors (an anyhow chain, say) is bad input
/// (exit status 2) rather than a failure of the machine (exit status 1). The binaries call
/// this, so that the rule lives in one place.
pub fn is_bad_input_chain<'a>(
    chain: impl IntoIterator<Item = &'a (dyn std::error::Error + 'static)>,
) -> bool {
    for e in chain {
        if let Some(e) = e.downcast_ref::<Error>() {
            return e.is_bad_input();
        }
        if let Some(e) = e.downcast_ref::<VkError>() {
            return e.is_bad_input();
        }
        if let Some(e) = e.downcast_ref::<MeshError>() {
            return !matches!(e, MeshError::Memory { .. });
        }
        if e.is::<SceneError>() {
            return true;
        }
    }
    false
}
