//! The SPIR-V modules build.rs baked from `shaders/`, one per pipeline variant.

/// How the vertex shader loops over the lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightLoop {
    /// No light-dependent term (or no light): no loop, no normals.
    Baked(u32),
    /// More than MAX_BAKED_LIGHTS lights: the count is read from the frame block.
    Many,
}

/// Selects one vertex-shader module: the terms it evaluates, its light loop, its output
/// interpolation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VertexVariant {
    pub ambient: bool,
    pub diffuse: bool,
    pub specular: bool,
    pub lights: LightLoop,
    pub flat: bool,
    /// The run-time options beyond the lecture: directional and spot lights, attenuation,
    /// Blinn, two-sided lighting. Only where there are lights.
    pub extended: bool,
}

impl VertexVariant {
    /// Whether the variant reads normals and lights.
    pub fn lit(&self) -> bool {
        self.lights != LightLoop::Baked(0)
    }
}

include!(concat!(env!("OUT_DIR"), "/shader_table.rs"));

/// The vertex module for a variant, as SPIR-V words.
pub fn vertex_module(variant: &VertexVariant) -> Option<Vec<u32>> {
    VERTEX_MODULES
        .iter()
        .find(|(v, _)| v == variant)
        .map(|(_, bytes)| words(bytes))
}

/// The fragment module (flat or smooth input; with the back colour when extended).
pub fn fragment_module(flat: bool, extended: bool) -> Vec<u32> {
    let (_, bytes) = FRAGMENT_MODULES
        .iter()
        .find(|(k, _)| *k == (flat, extended))
        .expect("build.rs bakes every fragment variant");
    words(bytes)
}

/// Every embedded module with a name, for validation by spirv-val in the tests.
pub fn all_modules() -> Vec<(String, Vec<u32>)> {
    let mut out: Vec<(String, Vec<u32>)> = VERTEX_MODULES
        .iter()
        .map(|(v, b)| (format!("{v:?}"), words(b)))
        .collect();
    out.extend(
        FRAGMENT_MODULES
            .iter()
            .map(|(k, b)| (format!("fragment (flat, extended)={k:?}"), words(b))),
    );
    out
}

/// include_bytes! gives no alignment guarantee, so copy into u32 words.
fn words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}
