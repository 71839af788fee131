//! STUB (being written): OBJ + MTL through tobj.
use std::path::Path;

use super::{MeshError, RawMesh};

pub fn load_obj(_path: &Path) -> Result<RawMesh, MeshError> {
    todo!()
}
