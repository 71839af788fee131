//! STUB (being written): generated shapes.
use super::{MeshError, RawMesh};

pub fn sphere(_stacks: u32, _slices: u32) -> Result<RawMesh, MeshError> {
    todo!()
}
pub fn cube() -> RawMesh {
    todo!()
}
pub fn plane() -> RawMesh {
    todo!()
}
