//! A prepared scene on the device: one position buffer, one normal buffer (only when lit), one
//! index buffer for all objects, the uniform blocks, and the one pipeline the plan chose.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::prepare::PreparedScene;
use crate::lighting::blocks;
use crate::vk::{
    Buffer, CommandContext, DescriptorSet, Gpu, Pipeline, PipelineLayout, RasterState, RenderPass,
    VkError,
};

/// One indexed draw: a material group of one object.
#[derive(Clone, Copy, Debug)]
pub struct Draw {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    /// Dynamic offset of the draw's object block.
    pub object_offset: u32,
}

/// How flat shading gets OpenGL's last-vertex colour on this device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlatMethod {
    /// VK_EXT_provoking_vertex, LAST_VERTEX mode.
    ProvokingVertexExt,
    /// Each triangle's indices rotated (a, b, c) -> (c, a, b): same winding, and Vulkan's
    /// first (provoking) vertex is OpenGL's last.
    RotatedIndices,
}

/// One copy of the uniform blocks with the descriptor set that points at it. A renderer with
/// several frames in flight keeps one copy per frame, so that the host rewrites a copy only
/// once the frame that read it has finished (its fence waited on).
pub struct UniformSet {
    pub descriptors: DescriptorSet,
    pub frame: Buffer,
    pub objects: Buffer,
}

// Field order is drop order: the pipeline and sets before their layout, buffers after.
pub struct SceneGpu {
    pub pipeline: Pipeline,
    pub uniforms: Vec<UniformSet>,
    pub layout: PipelineLayout,
    pub positions: Buffer,
    pub normals: Option<Buffer>,
    pub indices: Buffer,
    pub draws: Vec<Draw>,
    pub flat_method: Option<FlatMethod>,
    object_stride: usize,
    gpu: Arc<Gpu>,
}

impl SceneGpu {
    /// Uploads the scene and builds its pipeline for `render_pass`, with `uniform_copies`
    /// (at least 1) copies of the uniform blocks, one per frame in flight.
    pub fn new(
        gpu: &Arc<Gpu>,
        scene: &PreparedScene,
        render_pass: &RenderPass,
        commands: &mut CommandContext,
        uniform_copies: usize,
    ) -> Result<SceneGpu, VkError> {
        let plan = &scene.plan;
        let flat = plan.variant.flat;
        let flat_method = flat.then_some(if gpu.provoking_vertex_enabled {
            FlatMethod::ProvokingVertexExt
        } else {
            FlatMethod::RotatedIndices
        });

        // Concatenate every object into one vertex and one index stream.
        let vertex_total: usize = scene.objects.iter().map(|o| o.mesh.positions.len()).sum();
        let index_total: usize = scene.objects.iter().map(|o| o.mesh.indices.len()).sum();
        let mut positions: Vec<[f32; 3]> = Vec::with_capacity(vertex_total);
        let mut normals: Vec<[f32; 3]> = if plan.variant.lit() {
            Vec::with_capacity(vertex_total)
        } else {
            Vec::new()
        };
        let mut indices: Vec<u32> = Vec::with_capacity(index_total);

        let align = gpu.info.limits.min_uniform_buffer_offset_alignment.max(16) as usize;
        let block_size = blocks::object_block_size(&plan.variant);
        let object_stride = block_size.div_ceil(align) * align;
        let mut draws = Vec::new();
        for object in &scene.objects {
            let mesh = &object.mesh;
            let vertex_offset = i32::try_from(positions.len()).map_err(|_| too_many("vertices"))?;
            positions.extend_from_slice(&mesh.positions);
            if let (true, Some(n)) = (plan.variant.lit(), &mesh.normals) {
                normals.extend_from_slice(n);
            }
            for group in &mesh.groups {
                let first_index = u32::try_from(indices.len()).map_err(|_| too_many("indices"))?;
                let range =
                    group.first_index as usize..(group.first_index + group.index_count) as usize;
                for tri in mesh.indices[range].chunks_exact(3) {
                    let (mut a, mut b, c) = (tri[0], tri[1], tri[2]);
                    if object.mirrored {
                        // A mirror flips the winding: swap the first two, keeping the last
                        // vertex (flat shading's) last.
                        std::mem::swap(&mut a, &mut b);
                    }
                    if flat_method == Some(FlatMethod::RotatedIndices) {
                        indices.extend_from_slice(&[c, a, b]);
                    } else {
                        indices.extend_from_slice(&[a, b, c]);
                    }
                }
                let object_offset = (draws.len() * object_stride) as u32;
                draws.push(Draw {
                    first_index,
                    index_count: group.index_count,
                    vertex_offset,
                    object_offset,
                });
            }
        }
        let mut uploads = Uploads::default();
        let positions_buf = uploads.buffer(
            gpu,
            "positions",
            bytemuck::cast_slice(&positions),
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )?;
        let normals_buf = if plan.variant.lit() {
            Some(uploads.buffer(
                gpu,
                "normals",
                bytemuck::cast_slice(&normals),
                vk::BufferUsageFlags::VERTEX_BUFFER,
            )?)
        } else {
            None
        };
        let indices_buf = uploads.buffer(
            gpu,
            "indices",
            bytemuck::cast_slice(&indices),
            vk::BufferUsageFlags::INDEX_BUFFER,
        )?;
        uploads.submit(gpu, commands)?;

        let frame_data = blocks::frame_block(
            &plan.variant,
            &scene.projection,
            &scene.lights,
            scene.options,
        );
        let object_data = object_blocks(scene, object_stride);
        let layout = PipelineLayout::new(gpu)?;
        let mut uniforms = Vec::with_capacity(uniform_copies.max(1));
        for _ in 0..uniform_copies.max(1) {
            let frame = host_buffer(gpu, "frame block", &frame_data)?;
            let objects = host_buffer(gpu, "object blocks", &object_data)?;
            let descriptors = DescriptorSet::new(
                gpu,
                &layout,
                (frame.raw, frame_data.len() as u64),
                (objects.raw, block_size as u64),
            )?;
            uniforms.push(UniformSet {
                descriptors,
                frame,
                objects,
            });
        }
        let pipeline = Pipeline::new(
            gpu,
            &layout,
            render_pass,
            &plan.variant,
            RasterState {
                cull_back: scene.cull_back,
                provoking_last: flat_method == Some(FlatMethod::ProvokingVertexExt),
            },
        )?;
        Ok(SceneGpu {
            pipeline,
            uniforms,
            layout,
            positions: positions_buf,
            normals: normals_buf,
            indices: indices_buf,
            draws,
            flat_method,
            object_stride,
            gpu: gpu.clone(),
        })
    }

    /// Rewrites uniform copy `copy` from the scene's camera-dependent state (after
    /// `PreparedScene::set_camera`). The caller guarantees no frame reading that copy is in
    /// flight. The scene must be the one this was built from.
    pub fn update_uniforms(&mut self, copy: usize, scene: &PreparedScene) -> Result<(), VkError> {
        let frame = blocks::frame_block(
            &scene.plan.variant,
            &scene.projection,
            &scene.lights,
            scene.options,
        );
        let objects = object_blocks(scene, self.object_stride);
        let set = self
            .uniforms
            .get_mut(copy)
            .ok_or_else(|| VkError::Internal(format!("no uniform copy {copy}")))?;
        write_host(&mut set.frame, &frame)?;
        write_host(&mut set.objects, &objects)
    }

    /// Per draw, one run of all its indices (none for an empty draw), as `record_runs` takes:
    /// a frame with nothing culled.
    pub fn whole_draws(&self) -> Vec<Vec<(u32, u32)>> {
        self.draws
            .iter()
            .map(|d| {
                if d.index_count > 0 {
                    vec![(0, d.index_count)]
                } else {
                    vec![]
                }
            })
            .collect()
    }

    /// Records, per draw, one indexed draw per run (first index relative to the draw, index
    /// count) with uniform copy `copy`. Returns the triangles submitted.
    pub fn record_runs(
        &self,
        cmd: vk::CommandBuffer,
        copy: usize,
        runs: &[Vec<(u32, u32)>],
    ) -> usize {
        let device = &self.gpu.device;
        let set = self.uniforms[copy.min(self.uniforms.len() - 1)]
            .descriptors
            .raw;
        let mut vertex_buffers = vec![self.positions.raw];
        if let Some(n) = &self.normals {
            vertex_buffers.push(n.raw);
        }
        let offsets = vec![0u64; vertex_buffers.len()];
        let mut triangles = 0;
        // SAFETY: recording inside a render pass compatible with the pipeline's; every bound
        // object outlives the command buffer's execution (the owner waits before dropping).
        unsafe {
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            device.cmd_bind_vertex_buffers(cmd, 0, &vertex_buffers, &offsets);
            device.cmd_bind_index_buffer(cmd, self.indices.raw, 0, vk::IndexType::UINT32);
            for (draw, runs) in self.draws.iter().zip(runs) {
                if runs.is_empty() {
                    continue;
                }
                device.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.layout.raw,
                    0,
                    &[set],
                    &[draw.object_offset],
                );
                for &(first, count) in runs {
                    device.cmd_draw_indexed(
                        cmd,
                        count,
                        1,
                        draw.first_index + first,
                        draw.vertex_offset,
                        0,
                    );
                    triangles += count as usize / 3;
                }
            }
        }
        triangles
    }
}

/// Every draw's object block, in draw order, each padded to `stride`.
fn object_blocks(scene: &PreparedScene, stride: usize) -> Vec<u8> {
    let mut data = Vec::new();
    for object in &scene.objects {
        for group in &object.mesh.groups {
            let mut block = blocks::object_block(
                &scene.plan.variant,
                &object.model_view,
                object.normal_matrix.as_ref(),
                &group.material,
                scene.ambient,
            );
            block.resize(stride, 0);
            data.extend_from_slice(&block);
        }
    }
    if data.is_empty() {
        data.resize(stride, 0);
    }
    data
}

fn too_many(what: &str) -> VkError {
    VkError::Internal(format!(
        "the scene has more {what} than a 32-bit index can address"
    ))
}

/// A host-visible buffer holding `data` (uniform blocks, rewritten by the host between frames).
fn host_buffer(gpu: &Arc<Gpu>, name: &str, data: &[u8]) -> Result<Buffer, VkError> {
    let mut buffer = Buffer::new(
        gpu,
        name,
        data.len() as u64,
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    write_host(&mut buffer, data)?;
    Ok(buffer)
}

fn write_host(buffer: &mut Buffer, data: &[u8]) -> Result<(), VkError> {
    let mapped = buffer
        .mapped_mut()
        .ok_or_else(|| VkError::Internal("uniform buffer is not host-visible".to_string()))?;
    if data.len() > mapped.len() {
        return Err(VkError::Internal(
            "uniform data larger than its buffer".to_string(),
        ));
    }
    mapped[..data.len()].copy_from_slice(data);
    Ok(())
}

/// Device-local buffers filled either directly (where the memory is host-visible, as on
/// lavapipe and unified-memory GPUs) or through staging buffers copied in one submission.
#[derive(Default)]
struct Uploads {
    staging: Vec<(Buffer, vk::Buffer, u64)>,
}

impl Uploads {
    fn buffer(
        &mut self,
        gpu: &Arc<Gpu>,
        name: &str,
        data: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer, VkError> {
        let size = data.len() as u64;
        let mut buffer = Buffer::new(
            gpu,
            name,
            size,
            usage | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        if let Some(mapped) = buffer.mapped_mut() {
            mapped[..data.len()].copy_from_slice(data);
            return Ok(buffer);
        }
        let mut staging = Buffer::new(
            gpu,
            &format!("{name} (staging)"),
            size,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging
            .mapped_mut()
            .ok_or_else(|| VkError::Internal("staging buffer is not host-visible".to_string()))?
            [..data.len()]
            .copy_from_slice(data);
        self.staging.push((staging, buffer.raw, size));
        Ok(buffer)
    }

    /// Copies every staged buffer, then makes the copies visible to vertex input (attribute
    /// and index reads) of every later submission, and waits.
    fn submit(self, gpu: &Arc<Gpu>, commands: &mut CommandContext) -> Result<(), VkError> {
        if self.staging.is_empty() {
            return Ok(());
        }
        let cmd = commands.begin()?;
        // SAFETY: recording into a fresh command buffer; the buffers outlive the wait below.
        unsafe {
            for (src, dst, size) in &self.staging {
                if *size > 0 {
                    let region = vk::BufferCopy {
                        src_offset: 0,
                        dst_offset: 0,
                        size: *size,
                    };
                    gpu.device.cmd_copy_buffer(cmd, src.raw, *dst, &[region]);
                }
            }
            let barrier = vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(
                    vk::AccessFlags::VERTEX_ATTRIBUTE_READ | vk::AccessFlags::INDEX_READ,
                );
            gpu.device.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::VERTEX_INPUT,
                vk::DependencyFlags::empty(),
                &[barrier],
                &[],
                &[],
            );
        }
        commands.submit(&[], &[])?;
        commands.wait()
    }
}
