//! Compiles every shader in `shaders/` to SPIR-V with naga (glsl-in, validate, spv-out), one
//! module per pipeline variant, and writes a table the library embeds (`src/shaders.rs`).
//!
//! naga's SPIR-V writer cannot emit specialization constants, so the variants are baked here,
//! at build time, through the GLSL preprocessor: each module contains only the terms, the light
//! loop and the interpolation its scenes use. A shader error fails the build with
//! `shaders/FILE:LINE:COL: message`.
//!
//! naga has no `#include`: a line `#include "NAME"` is replaced here by the text of
//! `shaders/NAME` (recursively), and every line of the spliced source remembers the file and
//! line it came from, so that an error in the shared lighting code (`shaders/lighting.glsl`)
//! is reported there, not at a line of the combined text.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Largest light count baked into an unrolled loop; more lights use the MANY_LIGHTS variant.
const MAX_BAKED_LIGHTS: u32 = 8;
/// Lights the MANY_LIGHTS variant holds: its frame block (80 + 32 * n bytes) stays within the
/// 16 KiB maxUniformBufferRange that every Vulkan device guarantees.
const MAX_LIGHTS: u32 = 500;
/// The same for the EXTENDED variant, whose lights take 64 bytes each (96 + 64 * n).
const MAX_LIGHTS_EXTENDED: u32 = 250;

struct Variant {
    ambient: bool,
    diffuse: bool,
    specular: bool,
    /// 0: no light loop; 1..=MAX_BAKED_LIGHTS: baked; MAX_BAKED_LIGHTS+1: MANY_LIGHTS.
    lights: u32,
    flat: bool,
    /// Directional and spot lights, attenuation, Blinn, two-sided (run-time options).
    extended: bool,
    /// The model evaluated per fragment (lit.frag after eye.vert) instead of per vertex.
    per_fragment: bool,
    /// Vertex colours as kd and ka (location 2).
    colors: bool,
}

impl Variant {
    fn lit(&self) -> bool {
        self.lights > 0
    }
    fn many(&self) -> bool {
        self.lights > MAX_BAKED_LIGHTS
    }
    fn file_name(&self) -> String {
        format!(
            "lit_{}{}{}_{}_{}{}{}.{}.spv",
            if self.ambient { "a" } else { "-" },
            if self.diffuse { "d" } else { "-" },
            if self.specular { "s" } else { "-" },
            if self.many() {
                "many".to_string()
            } else {
                self.lights.to_string()
            },
            if self.per_fragment {
                "fragment"
            } else if self.flat {
                "flat"
            } else {
                "smooth"
            },
            if self.extended { "_ext" } else { "" },
            if self.colors { "_col" } else { "" },
            if self.per_fragment { "frag" } else { "vert" },
        )
    }
    /// The table entry's key, as Rust source.
    fn key(&self) -> String {
        let lights = if self.many() {
            "LightLoop::Many".to_string()
        } else {
            format!("LightLoop::Baked({})", self.lights)
        };
        format!(
            "VertexVariant {{ ambient: {}, diffuse: {}, specular: {}, lights: {lights}, flat: {}, extended: {}, per_fragment: {}, colors: {} }}",
            self.ambient,
            self.diffuse,
            self.specular,
            self.flat,
            self.extended,
            self.per_fragment,
            self.colors
        )
    }
    fn defines(&self) -> Vec<(&'static str, String)> {
        let b = |v: bool| if v { "1" } else { "0" }.to_string();
        vec![
            ("TERM_AMBIENT", b(self.ambient)),
            ("TERM_DIFFUSE", b(self.diffuse)),
            ("TERM_SPECULAR", b(self.specular)),
            ("LIT", b(self.lit())),
            ("MANY_LIGHTS", b(self.many())),
            ("LIGHT_COUNT", self.lights.min(MAX_BAKED_LIGHTS).to_string()),
            ("MAX_LIGHTS", MAX_LIGHTS.to_string()),
            ("MAX_LIGHTS_EXTENDED", MAX_LIGHTS_EXTENDED.to_string()),
            ("FLAT", b(self.flat)),
            ("EXTENDED", b(self.extended)),
            ("COLORS", b(self.colors)),
        ]
    }
}

/// Whether a variant with vertex colours is baked: only where a colour can change a pixel (an
/// ambient or diffuse term), and with lights only for one light or the light count read from
/// the frame block (the planner gives a scene of 2 to 8 lights with colours the MANY_LIGHTS
/// loop): 84 modules rather than a colour bit on all 333.
fn colour_variant(ambient: bool, diffuse: bool, lights: u32) -> bool {
    (ambient || diffuse) && (lights <= 1 || lights > MAX_BAKED_LIGHTS)
}

/// Every per-vertex variant a scene can select (lit.vert), then every per-fragment one
/// (lit.frag). A light-dependent term with no light is the ambient-only variant (the planner
/// folds it), so those are not generated; the extended options only exist where there are
/// lights; per-fragment shading without a lit term is smooth shading (folded too). Each is
/// followed by its vertex-colour variant where `colour_variant` bakes one.
fn variants() -> Vec<Variant> {
    let mut out = Vec::new();
    for (flat, per_fragment) in [(false, false), (true, false), (false, true)] {
        for mask in 0u32..8 {
            let (ambient, diffuse, specular) = (mask & 1 != 0, mask & 2 != 0, mask & 4 != 0);
            let light_counts: Vec<u32> = if diffuse || specular {
                (1..=MAX_BAKED_LIGHTS + 1).collect()
            } else {
                vec![0]
            };
            for lights in light_counts {
                for extended in [false, true] {
                    if (extended || per_fragment) && lights == 0 {
                        continue;
                    }
                    for colors in [false, true] {
                        if colors && !colour_variant(ambient, diffuse, lights) {
                            continue;
                        }
                        out.push(Variant {
                            ambient,
                            diffuse,
                            specular,
                            lights,
                            flat,
                            extended,
                            per_fragment,
                            colors,
                        });
                    }
                }
            }
        }
    }
    out
}

/// A shader source with its `#include`s spliced in: each line of `text` knows the file and
/// line it came from.
struct Source {
    text: String,
    origins: Vec<(String, usize)>,
}

impl Source {
    /// `shaders/NAME`, with every `#include "FILE"` line replaced by `shaders/FILE` (spliced
    /// the same way; an include cycle or a missing file is an error naming the include line).
    fn load(dir: &Path, name: &str) -> Result<Source, String> {
        let mut source = Source {
            text: String::new(),
            origins: Vec::new(),
        };
        source.splice(dir, name, &mut Vec::new())?;
        Ok(source)
    }

    fn splice(&mut self, dir: &Path, name: &str, stack: &mut Vec<String>) -> Result<(), String> {
        let shown = format!("shaders/{name}");
        let text = std::fs::read_to_string(dir.join(name))
            .map_err(|e| format!("{shown}: cannot read: {e}"))?;
        stack.push(name.to_string());
        for (i, line) in text.lines().enumerate() {
            let included = line
                .trim()
                .strip_prefix("#include")
                .map(|rest| rest.trim().trim_matches('"').to_string());
            match included {
                Some(file) => {
                    let at = format!("{shown}:{}:1", i + 1);
                    if file.is_empty() || file.contains('/') || file.contains('\\') {
                        return Err(format!(
                            "{at}: #include takes a file name in shaders/, in quotes"
                        ));
                    }
                    if stack.contains(&file) {
                        return Err(format!("{at}: #include \"{file}\" includes itself"));
                    }
                    self.splice(dir, &file, stack)
                        .map_err(|e| format!("{e}\n  (included from {at})"))?;
                }
                None => {
                    self.text.push_str(line);
                    self.text.push('\n');
                    self.origins.push((shown.clone(), i + 1));
                }
            }
        }
        stack.pop();
        Ok(())
    }

    /// `shaders/FILE:LINE:COL` of a location in the spliced text.
    fn locate(&self, loc: Option<naga::SourceLocation>, fallback: &str) -> String {
        match loc {
            Some(l) => match self.origins.get((l.line_number as usize).wrapping_sub(1)) {
                Some((file, line)) => format!("{file}:{line}:{}", l.line_position),
                None => format!("{fallback}:{}:{}", l.line_number, l.line_position),
            },
            None => fallback.to_string(),
        }
    }
}

fn compile(
    name: &str,
    source: &Source,
    stage: naga::ShaderStage,
    defines: &[(&str, String)],
) -> Result<Vec<u32>, String> {
    compile_with(
        name,
        source,
        stage,
        defines,
        naga::valid::Capabilities::empty(),
    )
}

/// As `compile`, validated with `capabilities` (the overlays' push constants: IMMEDIATES).
fn compile_with(
    name: &str,
    source: &Source,
    stage: naga::ShaderStage,
    defines: &[(&str, String)],
    capabilities: naga::valid::Capabilities,
) -> Result<Vec<u32>, String> {
    let shown = format!("shaders/{name}");
    let mut options = naga::front::glsl::Options::from(stage);
    for (k, v) in defines {
        options.defines.insert((*k).to_string(), v.clone());
    }
    let text = &source.text;
    let where_ = |loc: Option<naga::SourceLocation>| source.locate(loc, &shown);
    // The compiled file too: an error in an included file names the shader it broke.
    let variant = std::iter::once(format!("of {name}:"))
        .chain(defines.iter().map(|(k, v)| format!("{k}={v}")))
        .collect::<Vec<_>>()
        .join(" ");
    let module = naga::front::glsl::Frontend::default()
        .parse(&options, text)
        .map_err(|errs| {
            errs.errors
                .iter()
                .map(|e| {
                    format!(
                        "{}: {} (variant {variant})",
                        where_(e.location(text)),
                        e.kind
                    )
                })
                .collect::<Vec<_>>()
                .join("\n")
        })?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .map_err(|e| {
            format!(
                "{}: {} (variant {variant})",
                where_(e.location(text)),
                e.as_inner()
            )
        })?;
    // No ADJUST_COORDINATE_SPACE: the projection matrix maps OpenGL's clip space to Vulkan's
    // explicitly (src/lighting/transform.rs). No DEBUG: release and debug builds embed the same
    // bytes. No forced loop bounding: every loop here is bounded by a constant or a clamp.
    let spv_options = naga::back::spv::Options {
        flags: naga::back::spv::WriterFlags::empty(),
        force_loop_bounding: false,
        // "Missing" from the (empty) binding map: use the set/binding written in the GLSL.
        fake_missing_bindings: true,
        ..Default::default()
    };
    naga::back::spv::write_vec(&module, &info, &spv_options, None)
        .map_err(|e| format!("{shown}: SPIR-V output: {e} (variant {variant})"))
}

fn main() {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let shader_dir = Path::new("shaders");
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=build.rs");

    let mut errors = Vec::new();
    let mut load = |name: &str| match Source::load(shader_dir, name) {
        Ok(s) => Some(s),
        Err(e) => {
            errors.push(e);
            None
        }
    };
    let sources = (
        load("lit.vert"),
        load("color.frag"),
        load("lit.frag"),
        load("eye.vert"),
    );
    let (Some(vert_src), Some(frag_src), Some(lit_frag_src), Some(eye_src)) = sources else {
        fail(errors);
    };

    let mut table = String::new();
    writeln!(
        table,
        "// @generated by build.rs: one entry per baked shader variant."
    )
    .unwrap();
    writeln!(
        table,
        "/// Largest light count baked into an unrolled loop; more use the many-lights variant.\n\
         pub const MAX_BAKED_LIGHTS: u32 = {MAX_BAKED_LIGHTS};"
    )
    .unwrap();
    writeln!(
        table,
        "/// Lights the many-lights variant holds (its frame block within 16 KiB).\n\
         pub const MAX_LIGHTS: u32 = {MAX_LIGHTS};"
    )
    .unwrap();
    writeln!(
        table,
        "/// Lights the extended variant holds (64 bytes each, within 16 KiB).\n\
         pub const MAX_LIGHTS_EXTENDED: u32 = {MAX_LIGHTS_EXTENDED};"
    )
    .unwrap();
    let mut vertex_rows = String::new();
    let mut fragment_rows = String::new();
    for v in variants() {
        let (name, source, stage, rows) = if v.per_fragment {
            (
                "lit.frag",
                &lit_frag_src,
                naga::ShaderStage::Fragment,
                &mut fragment_rows,
            )
        } else {
            (
                "lit.vert",
                &vert_src,
                naga::ShaderStage::Vertex,
                &mut vertex_rows,
            )
        };
        match compile(name, source, stage, &v.defines()) {
            Ok(words) => {
                let file = v.file_name();
                write_words(&out_dir.join(&file), &words);
                writeln!(
                    rows,
                    "    ({}, include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{file}\"))),",
                    v.key()
                )
                .unwrap();
            }
            Err(e) => errors.push(e),
        }
    }
    writeln!(
        table,
        "/// The per-vertex variants' vertex modules (SPIR-V bytes), one per variant baked.\n\
         pub static VERTEX_MODULES: &[(VertexVariant, &[u8])] = &[\n{vertex_rows}];"
    )
    .unwrap();
    writeln!(
        table,
        "/// Per-fragment lighting (lit.frag), keyed by the variant with per_fragment = true."
    )
    .unwrap();
    writeln!(
        table,
        "pub static LIT_FRAGMENT_MODULES: &[(VertexVariant, &[u8])] = &[\n{fragment_rows}];"
    )
    .unwrap();
    writeln!(
        table,
        "/// The vertex shader of every per-fragment variant (eye.vert), without and with vertex\n\
         /// colours.\n\
         pub static EYE_VERTEX_MODULES: &[(bool, &[u8])] = &["
    )
    .unwrap();
    for colors in [false, true] {
        let defines = [("COLORS", if colors { "1" } else { "0" }.to_string())];
        match compile("eye.vert", &eye_src, naga::ShaderStage::Vertex, &defines) {
            Ok(words) => {
                let file = if colors {
                    "eye_col.vert.spv"
                } else {
                    "eye.vert.spv"
                };
                write_words(&out_dir.join(file), &words);
                writeln!(
                    table,
                    "    ({colors}, include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{file}\"))),"
                )
                .unwrap();
            }
            Err(e) => errors.push(e),
        }
    }
    writeln!(table, "];").unwrap();
    writeln!(table, "/// (flat, extended) -> module.").unwrap();
    writeln!(
        table,
        "pub static FRAGMENT_MODULES: &[((bool, bool), &[u8])] = &["
    )
    .unwrap();
    for flat in [false, true] {
        for extended in [false, true] {
            let b = |v: bool| if v { "1" } else { "0" }.to_string();
            let defines = [("FLAT", b(flat)), ("EXTENDED", b(extended))];
            match compile(
                "color.frag",
                &frag_src,
                naga::ShaderStage::Fragment,
                &defines,
            ) {
                Ok(words) => {
                    let name = format!(
                        "color_{}{}.frag.spv",
                        if flat { "flat" } else { "smooth" },
                        if extended { "_ext" } else { "" }
                    );
                    write_words(&out_dir.join(&name), &words);
                    writeln!(
                        table,
                        "    (({flat}, {extended}), include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{name}\"))),"
                    )
                    .unwrap();
                }
                Err(e) => errors.push(e),
            }
        }
    }
    writeln!(table, "];").unwrap();
    overlay_modules(shader_dir, &out_dir, &mut table, &mut errors);

    if !errors.is_empty() {
        fail(errors);
    }
    std::fs::write(out_dir.join("shader_table.rs"), table).expect("write shader_table.rs");
}

/// The overlays' modules (src/render/overlay_gpu.rs), made into pipelines only when a scene
/// asks for its overlay: the dots of `vertices` per smooth per-vertex variant (the scene's
/// own lighting, whatever its mode), the markers of `lights` per light loop and extended
/// layout (they read the scene's frame block), and one module each for the rest.
fn overlay_modules(
    shader_dir: &Path,
    out_dir: &Path,
    table: &mut String,
    errors: &mut Vec<String>,
) {
    let mut load = |name: &str| match Source::load(shader_dir, name) {
        Ok(s) => Some(s),
        Err(e) => {
            errors.push(e);
            None
        }
    };
    let sources = (
        load("overlay_dots.vert"),
        load("overlay_lights.vert"),
        load("overlay_lines.vert"),
        load("overlay_normals.vert"),
        load("overlay_marks.vert"),
        load("overlay_line.frag"),
        load("overlay_disc.frag"),
    );
    let (
        Some(dots),
        Some(light_markers),
        Some(lines),
        Some(normals),
        Some(marks),
        Some(line),
        Some(disc),
    ) = sources
    else {
        return;
    };
    let mut emit = |name: &str, source: &Source, stage, defines: &[(&str, String)], file: &str| {
        let push_constants = naga::valid::Capabilities::IMMEDIATES;
        match compile_with(name, source, stage, defines, push_constants) {
            Ok(words) => {
                write_words(&out_dir.join(file), &words);
                Some(format!(
                    "include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{file}\"))"
                ))
            }
            Err(e) => {
                errors.push(e);
                None
            }
        }
    };
    let vertex = naga::ShaderStage::Vertex;
    let mut rows = String::new();
    for v in variants()
        .into_iter()
        .filter(|v| !v.flat && !v.per_fragment)
    {
        let file = format!("overlay_dots_{}", v.file_name());
        if let Some(bytes) = emit("overlay_dots.vert", &dots, vertex, &v.defines(), &file) {
            writeln!(rows, "    ({}, {bytes}),", v.key()).unwrap();
        }
    }
    writeln!(
        table,
        "/// overlay_dots.vert, keyed by the scene's variant with flat and per_fragment false.\n\
         pub static OVERLAY_DOT_MODULES: &[(VertexVariant, &[u8])] = &[\n{rows}];"
    )
    .unwrap();
    let mut rows = String::new();
    for lights in 1..=MAX_BAKED_LIGHTS + 1 {
        for extended in [false, true] {
            // The frame block's layout is all a marker reads: no term is compiled in.
            let v = Variant {
                ambient: false,
                diffuse: false,
                specular: false,
                lights,
                flat: false,
                extended,
                per_fragment: false,
                colors: false,
            };
            let loop_key = if v.many() {
                "LightLoop::Many".to_string()
            } else {
                format!("LightLoop::Baked({lights})")
            };
            let file = format!(
                "overlay_lights_{}{}.vert.spv",
                if v.many() {
                    "many".to_string()
                } else {
                    lights.to_string()
                },
                if extended { "_ext" } else { "" }
            );
            if let Some(bytes) = emit(
                "overlay_lights.vert",
                &light_markers,
                vertex,
                &v.defines(),
                &file,
            ) {
                writeln!(rows, "    (({loop_key}, {extended}), {bytes}),").unwrap();
            }
        }
    }
    writeln!(
        table,
        "/// overlay_lights.vert, keyed by (light loop, extended).\n\
         pub static OVERLAY_LIGHT_MODULES: &[((LightLoop, bool), &[u8])] = &[\n{rows}];"
    )
    .unwrap();
    let fragment = naga::ShaderStage::Fragment;
    // LIT: the scene's object blocks hold the normal matrix (lines and marks then cull).
    let (unlit, lit) = (Some("0"), Some("1"));
    for (name, source, stage, lit_define, constant) in [
        (
            "overlay_lines.vert",
            &lines,
            vertex,
            unlit,
            "OVERLAY_LINES_VERTEX",
        ),
        (
            "overlay_lines.vert",
            &lines,
            vertex,
            lit,
            "OVERLAY_LINES_LIT_VERTEX",
        ),
        (
            "overlay_normals.vert",
            &normals,
            vertex,
            None,
            "OVERLAY_NORMALS_VERTEX",
        ),
        (
            "overlay_marks.vert",
            &marks,
            vertex,
            unlit,
            "OVERLAY_MARKS_VERTEX",
        ),
        (
            "overlay_marks.vert",
            &marks,
            vertex,
            lit,
            "OVERLAY_MARKS_LIT_VERTEX",
        ),
        (
            "overlay_line.frag",
            &line,
            fragment,
            None,
            "OVERLAY_LINE_FRAGMENT",
        ),
        (
            "overlay_disc.frag",
            &disc,
            fragment,
            None,
            "OVERLAY_DISC_FRAGMENT",
        ),
    ] {
        let defines: Vec<(&str, String)> = lit_define
            .map(|v| ("LIT", v.to_string()))
            .into_iter()
            .collect();
        let file = match lit_define {
            Some("1") => format!("lit_{name}.spv"),
            _ => format!("{name}.spv"),
        };
        if let Some(bytes) = emit(name, source, stage, &defines, &file) {
            writeln!(
                table,
                "/// shaders/{name}.\npub static {constant}: &[u8] = {bytes};"
            )
            .unwrap();
        }
    }
}

/// Prints the first few errors (one mistake repeats in every variant) and fails the build.
fn fail(mut errors: Vec<String>) -> ! {
    errors.dedup_by(|a, b| a.split(" (variant").next() == b.split(" (variant").next());
    for e in errors.iter().take(5) {
        for line in e.lines() {
            println!("cargo:warning={line}");
        }
        eprintln!("{e}");
    }
    std::process::exit(1);
}

fn write_words(path: &Path, words: &[u32]) {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(path, bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}
