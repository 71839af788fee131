//! The lecture's lighting, CPU side: the matrices (f64), the plan of what a scene needs, and
//! the uniform blocks the vertex shader reads. The lighting itself runs in `shaders/lit.vert`.

pub mod blocks;
pub mod plan;
pub mod transform;

pub use blocks::{EyeLight, EyeLightKind, FrameOptions};
pub use plan::{ColorUse, Plan, TooManyLights, make_plan};
