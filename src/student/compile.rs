//! A rewritten stage through naga at run time (glsl-in, validate, spv-out: the front end
//! build.rs uses for gouraud's own shaders), its errors at the student's file, line and
//! column; and what the module tells about itself: whether it writes an output, which input
//! locations it reads, and the offsets of its uniform block's members (std140, as naga lays
//! them out and writes them into the SPIR-V).

use naga::{AddressSpace, Binding, Expression, Handle, Module, ShaderStage, Statement, TypeInner};

use super::rewrite::{BLOCK_BINDING, Rewritten};
use super::{ShaderSource, StudentError};

/// A compiled stage.
pub struct CompiledStage {
    /// Its SPIR-V words.
    pub spirv: Vec<u32>,
    /// naga's module, to reflect the uniform block's layout from.
    pub module: Module,
}

/// The `FILE:LINE:COL` in the student's file of a location in the rewritten text.
fn locate(
    source: &ShaderSource,
    rewritten: &Rewritten,
    loc: Option<naga::SourceLocation>,
) -> String {
    match loc {
        Some(l) => source.at(rewritten.origin(l.offset as usize)),
        None => source.name.clone(),
    }
}

/// Parses `rewritten` (made from `source`); errors are `FILE:LINE:COL: message`.
pub fn parse(
    source: &ShaderSource,
    rewritten: &Rewritten,
    stage: ShaderStage,
) -> Result<Module, StudentError> {
    let text = &rewritten.text;
    let options = naga::front::glsl::Options::from(stage);
    naga::front::glsl::Frontend::default()
        .parse(&options, text)
        .map_err(|errs| {
            StudentError::Shader(
                errs.errors
                    .iter()
                    .map(|e| {
                        format!(
                            "{}: {}",
                            locate(source, rewritten, e.location(text)),
                            e.kind
                        )
                    })
                    .collect(),
            )
        })
}

/// Validates a parsed module and writes its SPIR-V.
pub fn finish(
    source: &ShaderSource,
    rewritten: &Rewritten,
    module: Module,
) -> Result<CompiledStage, StudentError> {
    let text = &rewritten.text;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| {
        // The innermost cause says most; the chain says where.
        let chain =
            std::iter::successors(Some(e.as_inner() as &dyn std::error::Error), |c| c.source());
        let message = chain.map(|c| c.to_string()).collect::<Vec<_>>().join(": ");
        StudentError::Shader(vec![format!(
            "{}: {message}",
            locate(source, rewritten, e.location(text))
        )])
    })?;
    // As build.rs: no ADJUST_COORDINATE_SPACE (the projection given as `proj` maps to
    // Vulkan's clip space), no debug info. An endless loop is caught by the check's timeout
    // (the worker process is killed).
    let spv_options = naga::back::spv::Options {
        flags: naga::back::spv::WriterFlags::empty(),
        fake_missing_bindings: true,
        ..Default::default()
    };
    let spirv = naga::back::spv::write_vec(&module, &info, &spv_options, None)
        .map_err(|e| StudentError::Shader(vec![format!("{}: SPIR-V output: {e}", source.name)]))?;
    Ok(CompiledStage { spirv, module })
}

/// `parse` then `finish`.
pub fn compile(
    source: &ShaderSource,
    rewritten: &Rewritten,
    stage: ShaderStage,
) -> Result<CompiledStage, StudentError> {
    let module = parse(source, rewritten, stage)?;
    finish(source, rewritten, module)
}

/// Whether some function of `module` stores to the global `name` (through any member or
/// element of it), or passes it to an `out` parameter.
pub fn writes_global(module: &Module, name: &str) -> bool {
    let global = module
        .global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some(name));
    global.is_some_and(|(global, _)| {
        module
            .functions
            .iter()
            .any(|(_, f)| block_writes(&f.body, f, global))
    })
}

fn roots_at(
    f: &naga::Function,
    mut e: Handle<Expression>,
    global: Handle<naga::GlobalVariable>,
) -> bool {
    loop {
        match f.expressions[e] {
            Expression::GlobalVariable(g) => return g == global,
            Expression::AccessIndex { base, .. } | Expression::Access { base, .. } => e = base,
            _ => return false,
        }
    }
}

fn block_writes(
    block: &naga::Block,
    f: &naga::Function,
    global: Handle<naga::GlobalVariable>,
) -> bool {
    block.iter().any(|s| match s {
        Statement::Store { pointer, .. } => roots_at(f, *pointer, global),
        Statement::Call { arguments, .. } => arguments.iter().any(|&a| roots_at(f, a, global)),
        Statement::Block(b) => block_writes(b, f, global),
        Statement::If { accept, reject, .. } => {
            block_writes(accept, f, global) || block_writes(reject, f, global)
        }
        Statement::Switch { cases, .. } => cases.iter().any(|c| block_writes(&c.body, f, global)),
        Statement::Loop {
            body, continuing, ..
        } => block_writes(body, f, global) || block_writes(continuing, f, global),
        _ => false,
    })
}

/// The locations the entry point reads (its inputs that survived naga: a declared input the
/// shader never uses is not among them).
pub fn input_locations(module: &Module) -> Vec<u32> {
    let mut out = Vec::new();
    for ep in &module.entry_points {
        for arg in &ep.function.arguments {
            collect_locations(module, arg.binding.as_ref(), arg.ty, &mut out);
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The locations the entry point writes.
pub fn output_locations(module: &Module) -> Vec<u32> {
    let mut out = Vec::new();
    for ep in &module.entry_points {
        if let Some(r) = &ep.function.result {
            collect_locations(module, r.binding.as_ref(), r.ty, &mut out);
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

fn collect_locations(
    module: &Module,
    binding: Option<&Binding>,
    ty: Handle<naga::Type>,
    out: &mut Vec<u32>,
) {
    match binding {
        Some(Binding::Location { location, .. }) => out.push(*location),
        Some(Binding::BuiltIn(_)) => {}
        None => {
            if let TypeInner::Struct { members, .. } = &module.types[ty].inner {
                for m in members {
                    collect_locations(module, m.binding.as_ref(), m.ty, out);
                }
            }
        }
    }
}

/// How a uniform member is stored (std140).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MemberLayout {
    /// A float matrix of `columns`, each `rows` floats at a stride of 16 bytes.
    Matrix { columns: u32, rows: u32 },
    /// A float vector or scalar of `size` components.
    Floats { size: u32 },
    /// Anything else (left at zero).
    Other,
}

/// One member of the uniform block: its name, byte offset, layout, and for an array its
/// length and stride.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BlockMember {
    pub name: String,
    pub offset: u32,
    pub layout: MemberLayout,
    pub array: Option<(u32, u32)>,
}

/// The uniform block's size and members as naga laid them out.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BlockLayout {
    /// The block's size in bytes.
    pub size: u32,
    /// Its members at their offsets.
    pub members: Vec<BlockMember>,
}

/// The layout of the block at set 0, binding `BLOCK_BINDING` (None: the stage declares no
/// uniform).
pub fn block_layout(module: &Module) -> Option<BlockLayout> {
    let (_, global) = module.global_variables.iter().find(|(_, g)| {
        g.space == AddressSpace::Uniform
            && g.binding
                .as_ref()
                .is_some_and(|b| b.group == 0 && b.binding == BLOCK_BINDING)
    })?;
    let TypeInner::Struct { members, span } = &module.types[global.ty].inner else {
        return None;
    };
    let layout_of = |ty: Handle<naga::Type>| match module.types[ty].inner {
        TypeInner::Matrix { columns, rows, .. } => MemberLayout::Matrix {
            columns: columns as u32,
            rows: rows as u32,
        },
        TypeInner::Vector { size, scalar } if scalar.kind == naga::ScalarKind::Float => {
            MemberLayout::Floats { size: size as u32 }
        }
        TypeInner::Scalar(s) if s.kind == naga::ScalarKind::Float => {
            MemberLayout::Floats { size: 1 }
        }
        _ => MemberLayout::Other,
    };
    let members = members
        .iter()
        .map(|m| {
            let (layout, array) = match module.types[m.ty].inner {
                TypeInner::Array {
                    base,
                    size: naga::ArraySize::Constant(n),
                    stride,
                } => (layout_of(base), Some((n.get(), stride))),
                _ => (layout_of(m.ty), None),
            };
            BlockMember {
                name: m.name.clone().unwrap_or_default(),
                offset: m.offset,
                layout,
                array,
            }
        })
        .collect();
    Some(BlockLayout {
        size: *span,
        members,
    })
}
