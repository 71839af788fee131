//! GLSL 330 as a lab writes it, rewritten into the Vulkan GLSL naga's front end takes, with a
//! map from every byte of the result back to the student's file (so that an error naga finds
//! is reported at the student's line and column):
//!
//! - `#version 330 [core]` becomes `#version 450` (naga takes 440 and up);
//! - each `in` and `out` gets `layout(location = N)`: attributes in declaration order, the
//!   vertex shader's outputs in declaration order, the fragment shader's inputs at the
//!   location of the output of the same name (GLSL 330 links them by name);
//! - `fcolor` becomes `flat` in both stages for a flat scene (as `glShadeModel(GL_FLAT)`),
//!   `smooth` otherwise; a vertex output the fragment shader does not read becomes a plain
//!   global (Vulkan reports an output nobody consumes);
//! - the loose uniforms of both stages are one std140 block at set 0, binding 0, in place of
//!   the first uniform declaration, with the same members in both stages (so that one buffer
//!   serves both); their names stay global, so the shader's body is unchanged.
//!
//! Everything else is copied byte for byte.

use super::ShaderSource;
use super::declarations::{Scan, Storage};
use super::interface::{COLOR_OUTPUT, Interface};
use naga::ShaderStage;

/// Rewritten text and, per byte of it, the byte of the original it came from (generated
/// text maps to the start of what it replaced).
#[derive(Clone, Debug)]
pub struct Rewritten {
    pub text: String,
    origin: Vec<u32>,
}

impl Rewritten {
    /// The original byte offset of byte `offset` of the rewritten text.
    pub fn origin(&self, offset: usize) -> usize {
        let o = self.origin.get(offset).or(self.origin.last());
        o.map_or(0, |&o| o as usize)
    }
}

struct Builder<'a> {
    source: &'a str,
    text: String,
    origin: Vec<u32>,
    /// How far the source has been copied.
    copied: usize,
}

impl Builder<'_> {
    fn copy_to(&mut self, end: usize) {
        if end > self.copied {
            self.text.push_str(&self.source[self.copied..end]);
            self.origin.extend(self.copied as u32..end as u32);
            self.copied = end;
        }
    }

    /// Replaces `start..end` of the source by `with`.
    fn replace(&mut self, start: usize, end: usize, with: &str) {
        self.copy_to(start);
        self.text.push_str(with);
        self.origin
            .extend(std::iter::repeat_n(start as u32, with.len()));
        self.copied = self.copied.max(end);
    }
}

/// The uniform block both stages declare: every loose uniform, by name.
pub fn uniform_block(interface: &Interface) -> String {
    let members: String = interface
        .uniforms
        .iter()
        .map(|u| {
            let array = u.array.map(|n| format!("[{n}]")).unwrap_or_default();
            format!(" {} {}{array};", u.type_name, u.name)
        })
        .collect();
    format!("layout(std140, set = 0, binding = 0) uniform StudentUniforms {{{members} }};")
}

/// The block's name in the rewritten source (naga's reflection finds it by binding).
pub const BLOCK_BINDING: u32 = 0;

/// Rewrites `source` (scanned as `scan`) for `stage`, with the locations and block of
/// `interface`; `flat`: the scene is flat-shaded; `consumed`: the locations the fragment
/// shader reads (a vertex output at another location becomes a plain global).
pub fn rewrite(
    source: &ShaderSource,
    scan: &Scan,
    stage: ShaderStage,
    interface: &Interface,
    flat: bool,
    consumed: &[u32],
) -> Rewritten {
    let text = &source.text;
    let mut b = Builder {
        source: text,
        text: String::with_capacity(text.len() + 512),
        origin: Vec::with_capacity(text.len() + 512),
        copied: 0,
    };
    match &scan.version {
        Some(v) => b.replace(v.start, v.end, "#version 450"),
        None => b.replace(0, 0, "#version 450\n"),
    }
    let block = uniform_block(interface);
    let mut block_placed = false;
    let color_qualifier = if flat { "flat" } else { "smooth" };
    for d in &scan.declarations {
        let mut out = String::new();
        match (d.storage, stage) {
            (Storage::Uniform, _) => {
                if !block_placed {
                    out.push_str(&block);
                    block_placed = true;
                }
            }
            (Storage::In, ShaderStage::Vertex) => {
                for n in &d.names {
                    let location = interface
                        .attributes
                        .iter()
                        .find(|a| a.name == n.name)
                        .map_or(0, |a| a.location);
                    out.push_str(&format!(
                        "layout(location = {location}) in {} {}; ",
                        d.type_name, n.name
                    ));
                }
            }
            // The vertex shader's outputs and the fragment shader's inputs (`stage` is one of
            // the two).
            (Storage::Out, ShaderStage::Vertex) | (Storage::In, _) => {
                let keyword = d.storage.keyword();
                for n in &d.names {
                    let location = interface
                        .varyings
                        .iter()
                        .find(|v| v.name == n.name)
                        .map_or(0, |v| v.location);
                    let qualifiers = if n.name == COLOR_OUTPUT {
                        let mut q: Vec<&str> = d
                            .qualifiers
                            .iter()
                            .map(String::as_str)
                            .filter(|q| !matches!(*q, "flat" | "smooth" | "noperspective"))
                            .collect();
                        q.insert(0, color_qualifier);
                        q.join(" ")
                    } else {
                        d.qualifiers.join(" ")
                    };
                    let array = n.array.map(|a| format!("[{a}]")).unwrap_or_default();
                    if stage == ShaderStage::Vertex && !consumed.contains(&location) {
                        // The fragment shader does not read it: a plain global, so that the
                        // shader's writes still compile and no output goes unconsumed.
                        out.push_str(&format!("{} {}{array}; ", d.type_name, n.name));
                        continue;
                    }
                    out.push_str(&format!(
                        "layout(location = {location}) {qualifiers} {keyword} {} {}{array}; ",
                        d.type_name, n.name
                    ));
                }
            }
            // The fragment shader's outputs.
            (Storage::Out, _) => {
                for n in &d.names {
                    out.push_str(&format!(
                        "layout(location = 0) out {} {}; ",
                        d.type_name, n.name
                    ));
                }
            }
        }
        b.replace(d.span.start, d.span.end, out.trim_end());
    }
    b.copy_to(text.len());
    Rewritten {
        text: b.text,
        origin: b.origin,
    }
}

/// Text that is already Vulkan GLSL, mapped to itself.
pub fn identity(source: &ShaderSource) -> Rewritten {
    Rewritten {
        text: source.text.clone(),
        origin: (0..source.text.len() as u32).collect(),
    }
}

/// The fragment shader used without `--frag`: the course's, `FragColor = vec4(fcolor, 1.0)`,
/// reading `fcolor` at `location`.
pub fn default_fragment(flat: bool, location: u32) -> String {
    format!(
        "#version 450\nlayout(location = {location}) {} in vec3 {COLOR_OUTPUT};\n\
         layout(location = 0) out vec4 FragColor;\n\
         void main() {{ FragColor = vec4({COLOR_OUTPUT}, 1.0); }}\n",
        if flat { "flat" } else { "smooth" }
    )
}
