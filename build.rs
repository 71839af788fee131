//! Compiles every shader in `shaders/` to SPIR-V with naga (glsl-in, validate, spv-out), one
//! module per pipeline variant, and writes a table the library embeds (`src/shaders.rs`).
//!
//! naga's SPIR-V writer cannot emit specialization constants, so the variants are baked here,
//! at build time, through the GLSL preprocessor: each module contains only the terms, the light
//! loop and the interpolation its scenes use. A shader error fails the build with
//! `shaders/FILE:LINE:COL: message`.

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
            "lit_{}{}{}_{}_{}{}.vert.spv",
            if self.ambient { "a" } else { "-" },
            if self.diffuse { "d" } else { "-" },
            if self.specular { "s" } else { "-" },
            if self.many() {
                "many".to_string()
            } else {
                self.lights.to_string()
            },
            if self.flat { "flat" } else { "smooth" },
            if self.extended { "_ext" } else { "" },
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
        ]
    }
}

/// Every vertex-shader variant a scene can select. A light-dependent term with no light is
/// the ambient-only variant (the planner folds it), so those are not generated; the
/// extended options only exist where there are lights.
fn vertex_variants() -> Vec<Variant> {
    let mut out = Vec::new();
    for flat in [false, true] {
        for mask in 0u32..8 {
            let (ambient, diffuse, specular) = (mask & 1 != 0, mask & 2 != 0, mask & 4 != 0);
            let light_counts: Vec<u32> = if diffuse || specular {
                (1..=MAX_BAKED_LIGHTS + 1).collect()
            } else {
                vec![0]
            };
            for lights in light_counts {
                for extended in [false, true] {
                    if extended && lights == 0 {
                        continue;
                    }
                    out.push(Variant {
                        ambient,
                        diffuse,
                        specular,
                        lights,
                        flat,
                        extended,
                    });
                }
            }
        }
    }
    out
}

fn compile(
    source_path: &Path,
    source: &str,
    stage: naga::ShaderStage,
    defines: &[(&str, String)],
) -> Result<Vec<u32>, String> {
    let shown = format!(
        "shaders/{}",
        source_path.file_name().unwrap().to_string_lossy()
    );
    let mut options = naga::front::glsl::Options::from(stage);
    for (k, v) in defines {
        options.defines.insert((*k).to_string(), v.clone());
    }
    let where_ = |loc: Option<naga::SourceLocation>| match loc {
        Some(l) => format!("{shown}:{}:{}", l.line_number, l.line_position),
        None => shown.clone(),
    };
    let variant = defines
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(" ");
    let module = naga::front::glsl::Frontend::default()
        .parse(&options, source)
        .map_err(|errs| {
            errs.errors
                .iter()
                .map(|e| {
                    format!(
                        "{}: {} (variant {variant})",
                        where_(e.location(source)),
                        e.kind
                    )
                })
                .collect::<Vec<_>>()
                .join("\n")
        })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| {
        format!(
            "{}: {} (variant {variant})",
            where_(e.location(source)),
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

    let read = |name: &str| -> (PathBuf, String) {
        let path = shader_dir.join(name);
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("shaders/{name}: cannot read: {e}"));
        (path, text)
    };
    let (vert_path, vert_src) = read("lit.vert");
    let (frag_path, frag_src) = read("color.frag");

    let mut errors = Vec::new();
    let mut table = String::new();
    writeln!(
        table,
        "// @generated by build.rs: one entry per baked shader variant."
    )
    .unwrap();
    writeln!(
        table,
        "pub const MAX_BAKED_LIGHTS: u32 = {MAX_BAKED_LIGHTS};"
    )
    .unwrap();
    writeln!(table, "pub const MAX_LIGHTS: u32 = {MAX_LIGHTS};").unwrap();
    writeln!(
        table,
        "pub const MAX_LIGHTS_EXTENDED: u32 = {MAX_LIGHTS_EXTENDED};"
    )
    .unwrap();
    writeln!(
        table,
        "pub static VERTEX_MODULES: &[(VertexVariant, &[u8])] = &["
    )
    .unwrap();
    for v in vertex_variants() {
        match compile(
            &vert_path,
            &vert_src,
            naga::ShaderStage::Vertex,
            &v.defines(),
        ) {
            Ok(words) => {
                let name = v.file_name();
                write_words(&out_dir.join(&name), &words);
                let lights = if v.many() {
                    "LightLoop::Many".to_string()
                } else {
                    format!("LightLoop::Baked({})", v.lights)
                };
                writeln!(
                    table,
                    "    (VertexVariant {{ ambient: {}, diffuse: {}, specular: {}, lights: {lights}, flat: {}, extended: {} }}, include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{name}\"))),",
                    v.ambient, v.diffuse, v.specular, v.flat, v.extended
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
            match compile(&frag_path, &frag_src, naga::ShaderStage::Fragment, &defines) {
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

    if !errors.is_empty() {
        // Only the first few: one mistake repeats in every variant.
        errors.dedup_by(|a, b| a.split(" (variant").next() == b.split(" (variant").next());
        for e in errors.iter().take(5) {
            println!("cargo:warning={e}");
            eprintln!("{e}");
        }
        std::process::exit(1);
    }
    std::fs::write(out_dir.join("shader_table.rs"), table).expect("write shader_table.rs");
}

fn write_words(path: &Path, words: &[u32]) {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(path, bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}
