//! A prepared scene on the device: one position buffer, one normal buffer (only when lit), one
//! index buffer for all objects, and the one pipeline the plan chose; and the per-frame copy
//! of its uniform blocks (`UniformSet`), which each frame slot of a `FrameRing` owns.

use std::sync::Arc;

use ash::vk::{BufferUsageFlags, DeviceSize};
use gpu_allocator::MemoryLocation;

use super::pipelines::{SCENE_BINDINGS, scene_pipeline};
use super::prepare::PreparedScene;
use super::upload::Uploads;
use crate::lighting::blocks;
use crate::vk::{
    Buffer, DescriptorSet, Gpu, Pipeline, PipelineLayout, Recorder, RenderPass, VkError,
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

/// Bytes a scene holds on the device: its vertex and index buffers (normals only when lit),
/// and one copy of its uniform blocks (each frame slot has its own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneSizes {
    pub positions: u64,
    pub normals: Option<u64>,
    pub indices: u64,
    pub frame_block: u64,
    pub object_blocks: u64,
}

/// One copy of a scene's uniform blocks with the descriptor set that points at it. A frame
/// slot owns one, so that the host rewrites a copy only once the frame that read it has
/// finished (its fence waited on). Field order is drop order: the set before its buffers.
pub struct UniformSet {
    descriptors: DescriptorSet,
    frame: Buffer,
    objects: Buffer,
    /// The layout of the scene it was made for (a rebuilt scene has another).
    layout: Arc<PipelineLayout>,
}

impl UniformSet {
    /// The descriptor set pointing at this copy (the overlays bind it too).
    pub(super) fn descriptors(&self) -> &DescriptorSet {
        &self.descriptors
    }
}

// Field order is drop order: the pipeline before its layout, buffers after.
pub struct SceneGpu {
    pipeline: Pipeline,
    layout: Arc<PipelineLayout>,
    positions: Buffer,
    normals: Option<Buffer>,
    indices: Buffer,
    draws: Vec<Draw>,
    flat_method: Option<FlatMethod>,
    object_stride: usize,
    /// Bytes of one object block and of the frame block, as the plan's variant lays them out.
    object_block_size: usize,
    frame_block_size: usize,
    gpu: Arc<Gpu>,
}

impl SceneGpu {
    /// Uploads the scene and builds its pipeline for frames of `render_pass` (and every pass
    /// compatible with it).
    pub fn new(
        gpu: &Arc<Gpu>,
        scene: &PreparedScene,
        render_pass: &RenderPass,
    ) -> Result<SceneGpu, VkError> {
        let plan = &scene.plan;
        let flat = plan.variant.flat;
        let flat_method = flat.then_some(if gpu.provoking_vertex_enabled() {
            FlatMethod::ProvokingVertexExt
        } else {
            FlatMethod::RotatedIndices
        });

        // Concatenate every object into one vertex and one index stream.
        let vertex_total: usize = scene.objects.iter().map(|o| o.mesh.positions.len()).sum();
        let index_total: usize = scene.objects.iter().map(|o| o.mesh.indices.len()).sum();
        let lit = plan.variant.lit();
        let mut positions: Vec<[f32; 3]> = Vec::with_capacity(vertex_total);
        let mut normals: Vec<[f32; 3]> = Vec::with_capacity(if lit { vertex_total } else { 0 });
        let mut indices: Vec<u32> = Vec::with_capacity(index_total);

        let align = gpu
            .info()
            .limits
            .min_uniform_buffer_offset_alignment
            .max(16) as usize;
        let object_block_size = blocks::object_block_size(&plan.variant);
        let object_stride = object_block_size.div_ceil(align) * align;
        let mut draws = Vec::new();
        for object in &scene.objects {
            let mesh = &object.mesh;
            // prepare() refuses scenes beyond these limits with a message naming the object.
            let vertex_offset = i32::try_from(positions.len()).map_err(|_| too_many("vertices"))?;
            positions.extend_from_slice(&mesh.positions);
            if let (true, Some(n)) = (lit, &mesh.normals) {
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
        let vertex = BufferUsageFlags::VERTEX_BUFFER;
        uploads.buffer(gpu, "positions", bytemuck::cast_slice(&positions), vertex)?;
        if lit {
            uploads.buffer(gpu, "normals", bytemuck::cast_slice(&normals), vertex)?;
        }
        let index = BufferUsageFlags::INDEX_BUFFER;
        uploads.buffer(gpu, "indices", bytemuck::cast_slice(&indices), index)?;
        let mut made = uploads.finish(gpu)?.into_iter();
        let mut next = || made.next().expect("one buffer per upload");
        let positions_buf = next();
        let normals_buf = lit.then(&mut next);
        let indices_buf = next();

        let layout = Arc::new(PipelineLayout::new(gpu, &SCENE_BINDINGS)?);
        let pipeline = scene_pipeline(
            gpu,
            &layout,
            render_pass,
            &plan.variant,
            scene.cull_back,
            flat_method == Some(FlatMethod::ProvokingVertexExt),
        )?;
        let frame_block_size = blocks::frame_block(
            &plan.variant,
            &scene.projection,
            &scene.lights,
            scene.options,
        )
        .len();
        Ok(SceneGpu {
            pipeline,
            layout,
            positions: positions_buf,
            normals: normals_buf,
            indices: indices_buf,
            draws,
            flat_method,
            object_stride,
            object_block_size,
            frame_block_size,
            gpu: gpu.clone(),
        })
    }

    /// The draws, in object and material-group order.
    pub fn draws(&self) -> &[Draw] {
        &self.draws
    }

    /// How flat shading takes the last vertex here (None when the scene is smooth).
    pub fn flat_method(&self) -> Option<FlatMethod> {
        self.flat_method
    }

    /// What the scene allocated on the device, in bytes (for `--explain`).
    pub fn sizes(&self) -> SceneSizes {
        SceneSizes {
            positions: self.positions.size(),
            normals: self.normals.as_ref().map(Buffer::size),
            indices: self.indices.size(),
            frame_block: self.frame_block_size as u64,
            object_blocks: (self.draws.len() * self.object_stride).max(self.object_stride) as u64,
        }
    }

    /// A new copy of the uniform blocks (written by `write_uniforms` before each use).
    pub fn new_uniform_set(&self) -> Result<UniformSet, VkError> {
        let frame = host_buffer(&self.gpu, "frame block", self.frame_block_size)?;
        let objects = host_buffer(
            &self.gpu,
            "object blocks",
            (self.draws.len() * self.object_stride).max(self.object_stride),
        )?;
        let descriptors = DescriptorSet::new(
            &self.gpu,
            &self.layout,
            &[
                (&frame, self.frame_block_size as DeviceSize),
                (&objects, self.object_block_size as DeviceSize),
            ],
        )?;
        Ok(UniformSet {
            descriptors,
            frame,
            objects,
            layout: self.layout.clone(),
        })
    }

    /// The position buffer (all objects, one [f32; 3] per vertex): the overlays read it.
    pub(super) fn positions_buffer(&self) -> &Buffer {
        &self.positions
    }

    /// The normal buffer, where the scene is lit.
    pub(super) fn normals_buffer(&self) -> Option<&Buffer> {
        self.normals.as_ref()
    }

    /// The layout of the scene's uniform blocks (its identity for `owns` and the overlays).
    pub(super) fn layout(&self) -> &Arc<PipelineLayout> {
        &self.layout
    }

    /// Whether `set` was made by this scene (and so fits its pipeline and draws).
    pub fn owns(&self, set: &UniformSet) -> bool {
        Arc::ptr_eq(&self.layout, &set.layout)
    }

    /// Rewrites `set` from the scene's camera-dependent state (after
    /// `PreparedScene::set_camera`). The caller guarantees no frame reading `set` is in
    /// flight; `scene` is the one this was built from.
    pub fn write_uniforms(
        &self,
        set: &mut UniformSet,
        scene: &PreparedScene,
    ) -> Result<(), VkError> {
        if !self.owns(set) {
            return Err(VkError::Internal(
                "uniform blocks of another scene".to_string(),
            ));
        }
        let frame = blocks::frame_block(
            &scene.plan.variant,
            &scene.projection,
            &scene.lights,
            scene.options,
        );
        write_host(&mut set.frame, &frame)?;
        write_host(&mut set.objects, &object_blocks(scene, self.object_stride))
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

    /// Records, inside a render pass compatible with the pipeline's, per draw one indexed
    /// draw per run (first index relative to the draw, index count), reading `uniforms`.
    /// Returns the triangles submitted.
    pub fn record_runs(
        &self,
        rec: &mut Recorder,
        uniforms: &UniformSet,
        runs: &[Vec<(u32, u32)>],
    ) -> usize {
        rec.bind_pipeline(&self.pipeline);
        match &self.normals {
            Some(n) => rec.bind_vertex_buffers(&[&self.positions, n]),
            None => rec.bind_vertex_buffers(&[&self.positions]),
        }
        rec.bind_index_buffer(&self.indices);
        let mut triangles = 0;
        for (draw, runs) in self.draws.iter().zip(runs) {
            if runs.is_empty() {
                continue;
            }
            rec.bind_descriptor_set(&self.layout, &uniforms.descriptors, &[draw.object_offset]);
            for &(first, count) in runs {
                rec.draw_indexed(count, draw.first_index + first, draw.vertex_offset);
                triangles += count as usize / 3;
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
        "the scene has more {what} than one draw can address (prepare should have refused it)"
    ))
}

/// A host-visible uniform buffer of `size` bytes, rewritten by the host between frames.
fn host_buffer(gpu: &Arc<Gpu>, name: &str, size: usize) -> Result<Buffer, VkError> {
    Buffer::new(
        gpu,
        name,
        size as u64,
        BufferUsageFlags::UNIFORM_BUFFER,
        MemoryLocation::CpuToGpu,
    )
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
