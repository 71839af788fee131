//! The SPIR-V modules build.rs baked from `shaders/`, one per pipeline variant: per-vertex
//! lighting (`lit.vert` + `color.frag`) or per-fragment lighting (`eye.vert` + `lit.frag`),
//! both from the model in `lighting.glsl`.

/// How the vertex shader loops over the lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightLoop {
    /// No light-dependent term (or no light): no loop, no normals.
    Baked(u32),
    /// More than MAX_BAKED_LIGHTS lights: the count is read from the frame block.
    Many,
}

/// Selects one pipeline's shaders: the terms evaluated, the light loop, the interpolation,
/// and whether the model runs per vertex or per fragment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VertexVariant {
    /// Evaluates I_a * ka (with ke).
    pub ambient: bool,
    /// Evaluates the Lambert term.
    pub diffuse: bool,
    /// Evaluates the specular term.
    pub specular: bool,
    /// How many lights the loop runs over (baked counts, or the frame block's).
    pub lights: LightLoop,
    /// Writes a flat `v_color` (the provoking vertex's) instead of a smooth one.
    pub flat: bool,
    /// The run-time options beyond the lecture: directional and spot lights, attenuation,
    /// Blinn, two-sided lighting. Only where there are lights.
    pub extended: bool,
    /// The model evaluated per fragment (Phong shading: eye-space position and normal
    /// interpolated, the normal renormalised). Only where there are lights, never with `flat`.
    pub per_fragment: bool,
    /// Vertex colours (location 2) as kd and ka where the object block says so. Baked only
    /// with an ambient or diffuse term and a light loop of 0, 1 or many lights.
    pub colors: bool,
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
    if variant.per_fragment {
        // One module for every per-fragment variant; only lit ones exist.
        return EYE_VERTEX_MODULES
            .iter()
            .find(|(colors, _)| variant.lit() && !variant.flat && *colors == variant.colors)
            .map(|(_, bytes)| words(bytes));
    }
    baked(VERTEX_MODULES, variant)
}

/// The fragment module for a variant: the per-fragment lighting of its terms and lights, or
/// the colour pass-through (flat or smooth input).
pub fn fragment_module_for(variant: &VertexVariant) -> Option<Vec<u32>> {
    if variant.per_fragment {
        return baked(LIT_FRAGMENT_MODULES, variant);
    }
    Some(fragment_module(variant.flat, variant.extended))
}

/// The fragment module (flat or smooth input; with the back colour when extended).
pub fn fragment_module(flat: bool, extended: bool) -> Vec<u32> {
    baked(FRAGMENT_MODULES, &(flat, extended)).expect("build.rs bakes every fragment variant")
}

/// The overlay `vertices` module for a scene of `variant` (`src/render/overlay_gpu.rs`): the
/// scene's own per-vertex lighting, whatever its mode.
pub fn overlay_dot_module(variant: &VertexVariant) -> Option<Vec<u32>> {
    let key = VertexVariant {
        flat: false,
        per_fragment: false,
        ..*variant
    };
    baked(OVERLAY_DOT_MODULES, &key)
}

/// The overlay `lights` module for a frame block of this light loop and layout.
pub fn overlay_light_module(lights: LightLoop, extended: bool) -> Option<Vec<u32>> {
    baked(OVERLAY_LIGHT_MODULES, &(lights, extended))
}

/// The overlay modules with one variant each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OverlayModule {
    /// The wireframe (every edge once, as a line list), for unlit scenes: no normal matrix,
    /// so every edge is drawn.
    LinesVertex,
    /// The wireframe for lit scenes: where the scene culls back faces, only the edges of
    /// faces towards the eye.
    LitLinesVertex,
    /// The normals: a segment from a point of the surface along its unit normal.
    NormalsVertex,
    /// The provoking marks (a dot inside each triangle, near its last corner), for unlit
    /// scenes.
    MarksVertex,
    /// The provoking marks for lit scenes: where the scene culls back faces, only on faces
    /// towards the eye.
    LitMarksVertex,
    /// The lines' fragment stage (wireframe, normals): one colour from the push constants.
    LineFragment,
    /// The dots' fragment stage: a round point inside an outline ring.
    DiscFragment,
}

/// The SPIR-V words of `module`.
pub fn overlay_module(module: OverlayModule) -> Vec<u32> {
    words(match module {
        OverlayModule::LinesVertex => OVERLAY_LINES_VERTEX,
        OverlayModule::LitLinesVertex => OVERLAY_LINES_LIT_VERTEX,
        OverlayModule::NormalsVertex => OVERLAY_NORMALS_VERTEX,
        OverlayModule::MarksVertex => OVERLAY_MARKS_VERTEX,
        OverlayModule::LitMarksVertex => OVERLAY_MARKS_LIT_VERTEX,
        OverlayModule::LineFragment => OVERLAY_LINE_FRAGMENT,
        OverlayModule::DiscFragment => OVERLAY_DISC_FRAGMENT,
    })
}

/// Every embedded module with a name, for validation by spirv-val in the tests.
pub fn all_modules() -> Vec<(String, Vec<u32>)> {
    fn named<K: std::fmt::Debug>(prefix: &str, table: &[(K, &[u8])]) -> Vec<(String, Vec<u32>)> {
        table
            .iter()
            .map(|(k, b)| (format!("{prefix}{k:?}"), words(b)))
            .collect()
    }
    let mut out = named("", VERTEX_MODULES);
    out.extend(named("", LIT_FRAGMENT_MODULES));
    out.extend(named("eye.vert colors=", EYE_VERTEX_MODULES));
    out.extend(named("fragment (flat, extended)=", FRAGMENT_MODULES));
    out.extend(named("overlay_dots ", OVERLAY_DOT_MODULES));
    out.extend(named("overlay_lights ", OVERLAY_LIGHT_MODULES));
    for (name, bytes) in [
        ("overlay_lines.vert", OVERLAY_LINES_VERTEX),
        ("overlay_lines.vert LIT", OVERLAY_LINES_LIT_VERTEX),
        ("overlay_normals.vert", OVERLAY_NORMALS_VERTEX),
        ("overlay_marks.vert", OVERLAY_MARKS_VERTEX),
        ("overlay_marks.vert LIT", OVERLAY_MARKS_LIT_VERTEX),
        ("overlay_line.frag", OVERLAY_LINE_FRAGMENT),
        ("overlay_disc.frag", OVERLAY_DISC_FRAGMENT),
    ] {
        out.push((name.to_string(), words(bytes)));
    }
    out
}

/// The module `table` holds for `key`, if build.rs baked one.
fn baked<K: PartialEq>(table: &[(K, &[u8])], key: &K) -> Option<Vec<u32>> {
    table
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, bytes)| words(bytes))
}

/// include_bytes! gives no alignment guarantee, so copy into u32 words.
fn words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}
