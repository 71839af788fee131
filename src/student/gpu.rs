//! The student's shader on the device: its pipeline and a scene's draws, into an offscreen
//! target of the same format, depth, render pass, culling and provoking vertex as gouraud's
//! own renderer, from the same prepared meshes, so that the pictures differ only by the
//! shader.
//!
//! Vertex inputs: positions (binding 0) and normals (binding 1) as gouraud uploads them, each
//! only where the shader reads it; a material declared `in` is one instance-rate binding
//! (VK_VERTEX_INPUT_RATE_INSTANCE), each draw its own instance, so the shader reads one
//! constant per object as the course's per-vertex arrays repeat it. The uniform block is one
//! dynamic uniform buffer region per draw. Everything is host-visible memory written before
//! the submission (vkQueueSubmit makes host writes visible), and each frame is waited for
//! before the next rewrites it.

use std::sync::Arc;

use ash::vk::{BufferUsageFlags, PrimitiveTopology};

use super::interface::{Interface, Role};
use super::uniforms::{self, DrawValues, MATERIAL_FLOATS};
use super::{CompiledShader, StudentError};
use crate::render::offscreen::read_rgb_into;
use crate::render::pipelines::vec3;
use crate::render::{PreparedScene, RgbImage, triangle_turn};
use crate::vk::{
    Buffer, ColorFormat, CommandContext, DepthMode, DescriptorSet, Gpu, OffscreenTarget, Pipeline,
    PipelineDesc, PipelineLayout, ReadPath, RenderPass, UniformBinding, VERTEX_AND_FRAGMENT,
    VertexAttribute, VertexBufferLayout, VkError,
};

/// One object's buffers.
struct ObjectBuffers {
    positions: Buffer,
    normals: Option<Buffer>,
    indices: Buffer,
}

/// One draw: a material group of one object.
struct StudentDraw {
    object: usize,
    first_index: u32,
    index_count: u32,
}

/// Which buffers the pipeline's bindings read, in binding order.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Input {
    Positions,
    Normals,
    Material,
}

// Field order is drop order: the command context (which waits for its frame) first.
/// Draws a scene with a student's compiled shader on gouraud's render path (prepared
/// meshes, triangle order, provoking vertex, render pass, target), offscreen.
pub struct StudentRenderer {
    commands: CommandContext,
    pipeline: Pipeline,
    descriptors: DescriptorSet,
    uniforms: Buffer,
    instances: Buffer,
    objects: Vec<ObjectBuffers>,
    draws: Vec<StudentDraw>,
    inputs: Vec<Input>,
    layout: Arc<PipelineLayout>,
    target: OffscreenTarget,
    render_pass: RenderPass,
    interface: Interface,
    block: super::BlockLayout,
    stride: usize,
    background: [f32; 4],
    gpu: Arc<Gpu>,
}

/// The inputs the vertex shader reads, each from its buffer (in binding order), and their
/// layouts.
fn vertex_inputs(
    shader: &CompiledShader,
    interface: &Interface,
    prepared: &PreparedScene,
) -> Result<(Vec<Input>, Vec<VertexBufferLayout>), StudentError> {
    let reads = |role: Role| {
        interface
            .attribute(role)
            .filter(|a| shader.inputs.contains(&a.location))
            .map(|a| a.location)
    };
    let mut inputs = Vec::new();
    let mut layouts = Vec::new();
    if let Some(location) = reads(Role::Vertex) {
        inputs.push(Input::Positions);
        layouts.push(vec3(location));
    }
    if let Some(location) = reads(Role::Normal) {
        if prepared.objects.iter().any(|o| o.mesh.normals.is_none()) {
            return Err(StudentError::Scene {
                scene: prepared.name.clone(),
                message: "no light reaches any material, so its meshes have no normals \
                          for the shader's `normal`: give the scene a light to check"
                    .to_string(),
            });
        }
        inputs.push(Input::Normals);
        layouts.push(vec3(location));
    }
    let material: Vec<VertexAttribute> = uniforms::MATERIAL_LAYOUT
        .into_iter()
        .filter_map(|(role, offset, format)| {
            Some(VertexAttribute {
                location: reads(role)?,
                format,
                offset,
            })
        })
        .collect();
    if !material.is_empty() {
        inputs.push(Input::Material);
        layouts.push(VertexBufferLayout {
            stride: (4 * MATERIAL_FLOATS) as u32,
            attributes: material,
            per_instance: true,
        });
    }
    Ok((inputs, layouts))
}

/// Each object's buffers (its triangles turned as gouraud's renderer turns them) and its
/// draws, one per material group.
fn upload_objects(
    gpu: &Arc<Gpu>,
    prepared: &PreparedScene,
    rotate: bool,
    upload_normals: bool,
) -> Result<(Vec<ObjectBuffers>, Vec<StudentDraw>), VkError> {
    let mut objects = Vec::with_capacity(prepared.objects.len());
    let mut draws = Vec::new();
    for (i, object) in prepared.objects.iter().enumerate() {
        let mesh = &object.mesh;
        let turn = triangle_turn(object.mirrored, rotate);
        let indices: Vec<u32> = mesh
            .indices
            .chunks_exact(3)
            .flat_map(|t| turn([t[0], t[1], t[2]]))
            .collect();
        let vertex = BufferUsageFlags::VERTEX_BUFFER;
        objects.push(ObjectBuffers {
            positions: Buffer::with_data(
                gpu,
                "student positions",
                bytemuck::cast_slice(&mesh.positions),
                vertex,
            )?,
            normals: (mesh.normals.as_ref().filter(|_| upload_normals))
                .map(|n| Buffer::with_data(gpu, "student normals", bytemuck::cast_slice(n), vertex))
                .transpose()?,
            indices: Buffer::with_data(
                gpu,
                "student indices",
                bytemuck::cast_slice(&indices),
                BufferUsageFlags::INDEX_BUFFER,
            )?,
        });
        for g in &mesh.groups {
            draws.push(StudentDraw {
                object: i,
                first_index: g.first_index,
                index_count: g.index_count,
            });
        }
    }
    Ok((objects, draws))
}

impl StudentRenderer {
    /// The pipeline of `shader` (compiled for the scene's interpolation) and the meshes of
    /// `prepared` (the scene with every term, so that its meshes carry normals wherever a
    /// light reaches a material).
    pub fn new(
        gpu: &Arc<Gpu>,
        shader: &CompiledShader,
        interface: &Interface,
        prepared: &PreparedScene,
    ) -> Result<StudentRenderer, StudentError> {
        let read = ReadPath::Copy;
        let format = ColorFormat::Unorm8;
        let render_pass =
            RenderPass::new(gpu, format.vk(), gpu.info().depth_format, read.color_use())?;
        let target = OffscreenTarget::new(
            gpu,
            &render_pass,
            prepared.width,
            prepared.height,
            format,
            read,
        )?;
        let provoking_last = shader.flat && gpu.provoking_vertex_enabled();
        let rotate = shader.flat && !provoking_last;

        let (inputs, layouts) = vertex_inputs(shader, interface, prepared)?;
        let (objects, draws) =
            upload_objects(gpu, prepared, rotate, inputs.contains(&Input::Normals))?;

        let block = shader.block.clone().unwrap_or_default();
        let block_size = (block.size as usize).max(16);
        let stride = gpu.uniform_stride(block_size);
        let uniforms = Buffer::with_data(
            gpu,
            "student uniforms",
            &vec![0u8; stride * draws.len().max(1)],
            BufferUsageFlags::UNIFORM_BUFFER,
        )?;
        let instances = Buffer::with_data(
            gpu,
            "student materials",
            &vec![0u8; 4 * MATERIAL_FLOATS * draws.len().max(1)],
            BufferUsageFlags::VERTEX_BUFFER,
        )?;
        let layout = Arc::new(PipelineLayout::new(
            gpu,
            &[UniformBinding {
                binding: 0,
                dynamic: true,
                stages: VERTEX_AND_FRAGMENT,
            }],
        )?);
        let descriptors = DescriptorSet::new(gpu, &layout, &[(&uniforms, block_size as u64)])?;
        let pipeline = Pipeline::new(
            gpu,
            &layout,
            &render_pass,
            &PipelineDesc {
                vertex_shader: &shader.vertex,
                fragment_shader: &shader.fragment,
                vertex_buffers: layouts,
                topology: PrimitiveTopology::TRIANGLE_LIST,
                cull_back: prepared.cull_back,
                provoking_last,
                depth: DepthMode::TestWrite,
            },
        )?;
        Ok(StudentRenderer {
            commands: CommandContext::new(gpu)?,
            pipeline,
            descriptors,
            uniforms,
            instances,
            objects,
            draws,
            inputs,
            layout,
            target,
            render_pass,
            interface: interface.clone(),
            block,
            stride,
            background: prepared.background.as_vec3().extend(1.0).to_array(),
            gpu: gpu.clone(),
        })
    }

    /// Draws one picture with `values` (one per draw: per object, per material group, in
    /// order) and waits for it.
    pub fn render(&mut self, values: &[DrawValues]) -> Result<RgbImage, StudentError> {
        if values.len() != self.draws.len() {
            return Err(VkError::Internal(format!(
                "{} draw values for {} draws",
                values.len(),
                self.draws.len()
            ))
            .into());
        }
        // The previous frame has been waited for (below): its buffers are free to rewrite.
        let mut block_bytes = vec![0u8; self.stride * self.draws.len().max(1)];
        let mut material_bytes = Vec::with_capacity(4 * MATERIAL_FLOATS * self.draws.len());
        for (i, v) in values.iter().enumerate() {
            let packed = uniforms::pack(&self.block, &self.interface, v);
            block_bytes[i * self.stride..i * self.stride + packed.len()].copy_from_slice(&packed);
            material_bytes.extend_from_slice(bytemuck::cast_slice(&uniforms::material_attributes(
                &v.material,
            )));
        }
        self.uniforms.write(&block_bytes)?;
        self.instances.write(&material_bytes)?;
        {
            let mut rec = self.commands.begin()?;
            rec.begin_render_pass(
                &self.render_pass,
                self.target.framebuffer(),
                self.background,
            );
            rec.bind_pipeline(&self.pipeline);
            let mut bound = None;
            for (i, draw) in self.draws.iter().enumerate() {
                if draw.index_count == 0 {
                    continue;
                }
                if bound != Some(draw.object) {
                    let o = &self.objects[draw.object];
                    let buffers: Vec<&Buffer> = self
                        .inputs
                        .iter()
                        .filter_map(|input| match input {
                            Input::Positions => Some(&o.positions),
                            Input::Normals => o.normals.as_ref(),
                            Input::Material => Some(&self.instances),
                        })
                        .collect();
                    if !buffers.is_empty() {
                        rec.bind_vertex_buffers(&buffers);
                    }
                    rec.bind_index_buffer(&o.indices);
                    bound = Some(draw.object);
                }
                rec.bind_descriptor_set(
                    &self.layout,
                    &self.descriptors,
                    &[(i * self.stride) as u32],
                );
                rec.draw_indexed_instance(draw.index_count, draw.first_index, 0, i as u32);
            }
            rec.end_render_pass();
            self.target.record_readback(&mut rec);
        }
        self.commands.submit(&[], &[])?;
        self.commands.wait()?;
        let mut image = RgbImage::new(0, 0);
        read_rgb_into(&self.target, &mut image)?;
        Ok(image)
    }

    /// The device it draws on.
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }
}
