//! The lecture's lighting, CPU side: the matrices (f64), the plan of what a scene needs, and
//! the uniform blocks the vertex shader reads. The lighting itself runs in `shaders/lit.vert`.

pub mod camera;
pub(crate) mod plan;
pub mod std140;

pub use plan::{ColorUse, Plan, TooManyLights, make_plan};
pub use std140::{EyeLight, EyeLightKind, FrameOptions};
