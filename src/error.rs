//! The library's error: each variant says whether the user's input or the machine is at fault.

use crate::mesh::MeshError;
use crate::scene::SceneError;
use crate::vk::VkError;

/// Any failure of loading, preparing, drawing or writing a scene; `is_bad_input` decides the
/// exit status.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file: unreadable, not TOML, or a value out of range (with its line).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A model file or a built-in shape (with the file and line or byte).
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// Valid input that this renderer cannot draw correctly, refused rather than drawn wrong.
    #[error("{scene}: cannot draw: {message}")]
    Unsupported {
        /// The scene's name (its file).
        scene: String,
        /// What cannot be drawn, and why.
        message: String,
    },
    /// The device or the driver.
    #[error(transparent)]
    Vulkan(#[from] VkError),
    /// Writing a PNG or scene file; what was there before is left as it was.
    #[error("{path}: cannot write: {message}")]
    Output {
        /// The file.
        path: String,
        /// The system's reason.
        message: String,
    },
    /// A `GOURAUD_*` setting holds a value gouraud cannot use (`Settings::from_vars`).
    #[error("{name}={value}: {message}")]
    Setting {
        /// The variable.
        name: &'static str,
        /// Its value as given.
        value: String,
        /// What gouraud accepts there.
        message: String,
    },
    /// The validation layer (with `validate`) reported these messages: the picture is not
    /// trusted.
    #[error("the validation layer reported {} message(s):\n{}", .0.len(), .0.join("\n"))]
    Validation(Vec<String>),
}

impl Error {
    /// Bad input (exit status 2), as opposed to a failure of the machine (exit status 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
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
        if let Some(e) = e.downcast_ref::<crate::student::StudentError>() {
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
