//! A student's own GLSL 330 vertex shader (the lecture's OpenGL 3.3 lab), run on the same
//! device and render path as gouraud's, so that its picture differs from the lecture's only
//! by the shader (`gouraud check`, docs/shaders.md).
//!
//! - `declarations`: the shader's file-scope `in`, `out` and `uniform` declarations;
//! - `interface`: the course's names and what a shader declares of them;
//! - `rewrite`: GLSL 330 to the Vulkan GLSL naga takes, with a map back to the student's file;
//! - `compile`: naga at run time, errors at `FILE:LINE:COL`, the module's reflection;
//! - `uniforms`: a scene's values packed by name into the shader's own block layout;
//! - `needs`: what a scene needs of the shader, refused by name when it is not declared;
//! - `gpu`: the student's pipeline and draws on the device;
//! - `scenes`: the built-in scenes and each scene's term passes (ambient, + diffuse, + specular);
//! - `run`: both sides' pictures of every pass;
//! - `live`: one scene redrawn frame after frame as its camera and lights move (the viewer);
//! - `verdict`: the student's pictures against the lecture's, term by term.

mod compile;
mod declarations;
mod gpu;
pub(crate) mod interface;
mod live;
mod needs;
mod rewrite;
mod run;
pub mod scenes;
mod uniforms;
pub mod verdict;

pub use compile::{BlockLayout, CompiledStage};
pub use gpu::StudentRenderer;
pub use interface::{Interface, Role};
pub use live::LiveScene;
pub use needs::check_scene;
pub use run::{Frame, LecturePicture, frame_count, lecture_pictures, student_pictures};
pub use scenes::{BUILTIN_SCENES, CheckScene, TermPass};
pub use verdict::{
    PassResult, SceneVerdict, TOLERANCE_LEVELS, TOLERANCE_SHARE, TermStatus, Worst, scene_verdict,
    tolerance_text,
};

use crate::vk::VkError;
use naga::ShaderStage;

/// A shader file's text and the name its messages give it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShaderSource {
    /// What messages call it (the file's name as given).
    pub name: String,
    /// The GLSL 330 text, as the student wrote it.
    pub text: String,
}

/// The largest shader file read: a lab shader is a few KiB, and a file past this is a
/// mistake (a model or a device given for the shader), refused before it fills memory.
pub const MAX_SHADER_BYTES: u64 = 1 << 20;

impl ShaderSource {
    /// Reads a shader file (a pipe too, `<(...)`), named in messages as the path was given:
    /// more than `MAX_SHADER_BYTES`, a folder, or text that is not UTF-8 is refused by name.
    pub fn read(path: &std::path::Path) -> Result<ShaderSource, StudentError> {
        let name = path.display().to_string();
        let refused = |why: String| StudentError::Shader(vec![format!("{name}: {why}")]);
        let bytes = crate::input::read_limited(path, MAX_SHADER_BYTES, "a shader")
            .map_err(|e| refused(format!("cannot read: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|_| refused("is not UTF-8 text".into()))?;
        Ok(ShaderSource { name, text })
    }

    /// `NAME:LINE:COL` of byte `offset` (lines and columns from 1, columns in characters).
    pub fn at(&self, offset: usize) -> String {
        let (line, col) = crate::scene::position(&self.text, offset);
        format!("{}:{line}:{col}", self.name)
    }
}

/// Why a student's shader cannot be checked or drawn.
#[derive(Debug, thiserror::Error)]
pub enum StudentError {
    /// The shader is refused as written: each message starts `FILE:LINE:COL:` or `FILE:`.
    #[error("{}", .0.join("\n"))]
    Shader(Vec<String>),
    /// A scene the shader cannot receive, or a check cannot be made of.
    #[error("{scene}: {message}")]
    Scene {
        /// The scene's name.
        scene: String,
        /// What stops it.
        message: String,
    },
    /// Preparing or drawing the lecture's side failed.
    #[error(transparent)]
    Render(#[from] crate::Error),
    /// The device failed.
    #[error(transparent)]
    Vulkan(#[from] VkError),
}

impl StudentError {
    /// Bad input (exit status 2), not a failure of the machine.
    pub fn is_bad_input(&self) -> bool {
        match self {
            StudentError::Shader(_) | StudentError::Scene { .. } => true,
            StudentError::Render(e) => e.is_bad_input(),
            StudentError::Vulkan(v) => v.is_bad_input(),
        }
    }
}

/// A student's shader pair, read and checked: its declarations, its interface, and (once
/// compiled for a flat and a smooth scene) its SPIR-V.
pub struct StudentShader {
    vertex: ShaderSource,
    vertex_scan: declarations::Scan,
    /// The fragment shader and its declarations (None: the course's default).
    fragment: Option<(ShaderSource, declarations::Scan)>,
    interface: Interface,
}

/// Both stages of a shader compiled for one interpolation of `fcolor`, with what the
/// pipeline needs to know of them.
pub struct CompiledShader {
    /// The vertex stage's SPIR-V.
    pub vertex: Vec<u32>,
    /// The fragment stage's SPIR-V (the course's default where none was given).
    pub fragment: Vec<u32>,
    /// The uniform block as naga lays it out (None: no stage reads a uniform).
    pub block: Option<BlockLayout>,
    /// The attribute locations the vertex shader reads.
    pub inputs: Vec<u32>,
    /// Compiled with `fcolor` flat (for a flat scene).
    pub flat: bool,
}

/// The built-ins a vertex shader must write.
const POSITION_OUTPUT: &str = "gl_Position";

impl StudentShader {
    /// Reads the interface of `vertex` (and `fragment`, None: the course's default
    /// `FragColor = vec4(fcolor, 1.0)`) and compiles it once (smooth), so that every
    /// refusal comes here: errors at the student's `FILE:LINE:COL`, a shader that writes no
    /// `gl_Position` or no `fcolor`, names of the course's interface with the wrong type.
    pub fn new(
        vertex: ShaderSource,
        fragment: Option<ShaderSource>,
    ) -> Result<StudentShader, StudentError> {
        let scan_of = |s: &ShaderSource| {
            declarations::scan(&s.text)
                .map_err(|e| StudentError::Shader(vec![format!("{}: {}", s.at(e.at), e.message)]))
        };
        let vertex_scan = scan_of(&vertex)?;
        let fragment = fragment
            .map(|f| scan_of(&f).map(|scan| (f, scan)))
            .transpose()?;
        let interface = interface::read(
            (&vertex, &vertex_scan),
            fragment.as_ref().map(|(f, scan)| (f, scan)),
        )?;
        let shader = StudentShader {
            vertex,
            vertex_scan,
            fragment,
            interface,
        };
        shader.compile(false)?;
        Ok(shader)
    }

    /// What the pair declares, as read.
    pub fn interface(&self) -> &Interface {
        &self.interface
    }

    /// The vertex shader's file name, as messages give it.
    pub fn vertex_name(&self) -> &str {
        &self.vertex.name
    }

    fn compile_fragment(&self, flat: bool) -> Result<CompiledStage, StudentError> {
        let stage = ShaderStage::Fragment;
        match &self.fragment {
            Some((source, scan)) => {
                let rewritten = rewrite::rewrite(source, scan, stage, &self.interface, flat, &[]);
                compile::compile(source, &rewritten, stage)
            }
            None => {
                let location = self
                    .interface
                    .varyings
                    .iter()
                    .find(|v| v.name == interface::COLOR_OUTPUT)
                    .map_or(0, |v| v.location);
                let source = ShaderSource {
                    name: "<the default fragment shader>".to_string(),
                    text: rewrite::default_fragment(flat, location),
                };
                let rewritten = rewrite::identity(&source);
                compile::compile(&source, &rewritten, stage)
            }
        }
    }

    /// Both stages for a flat (`fcolor` flat in both) or a smooth scene: the fragment
    /// shader first, so that the vertex shader's outputs it does not read are left out.
    pub fn compile(&self, flat: bool) -> Result<CompiledShader, StudentError> {
        let fragment = self.compile_fragment(flat)?;
        let consumed = compile::input_locations(&fragment.module);
        let rewritten = rewrite::rewrite(
            &self.vertex,
            &self.vertex_scan,
            ShaderStage::Vertex,
            &self.interface,
            flat,
            &consumed,
        );
        let module = compile::parse(&self.vertex, &rewritten, ShaderStage::Vertex)?;
        // Before naga's validation, which would say only that no position is returned.
        let mut missing = Vec::new();
        for name in [POSITION_OUTPUT, interface::COLOR_OUTPUT] {
            if !compile::writes_global(&module, name) {
                missing.push(format!(
                    "{}: never writes `{name}`: {}",
                    self.vertex.name,
                    if name == POSITION_OUTPUT {
                        "a vertex shader must give each vertex its clip-space position \
                         (gl_Position = proj * view * TG * vec4(vertex, 1.0))"
                    } else {
                        "the course's vertex shader computes the vertex's colour into fcolor"
                    }
                ));
            }
        }
        if !missing.is_empty() {
            return Err(StudentError::Shader(missing));
        }
        let vertex = compile::finish(&self.vertex, &rewritten, module)?;
        let written = compile::output_locations(&vertex.module);
        let unwritten: Vec<String> = self
            .interface
            .varyings
            .iter()
            .filter(|v| consumed.contains(&v.location) && !written.contains(&v.location))
            .map(|v| {
                format!(
                    "{}: the fragment shader reads `{}`, which the vertex shader never writes",
                    self.vertex.name, v.name
                )
            })
            .collect();
        if !unwritten.is_empty() {
            return Err(StudentError::Shader(unwritten));
        }
        Ok(CompiledShader {
            // The same block in both stages; a stage that reads none of it may not have it.
            block: compile::block_layout(&vertex.module)
                .or_else(|| compile::block_layout(&fragment.module)),
            inputs: compile::input_locations(&vertex.module),
            vertex: vertex.spirv,
            fragment: fragment.spirv,
            flat,
        })
    }
}
