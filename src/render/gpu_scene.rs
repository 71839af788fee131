//! A prepared scene on the device: its vertex and index buffers (positions, normals only when
//! lit, indices; one set for all objects, or several where they would exceed the device's
//! largest allocation: `render::packing`), and the one pipeline the plan chose; and the
//! per-frame copy of its uniform blocks (`UniformSet`), which each frame slot of a
//! `FrameRing` owns.

use std::sync::Arc;

use ash::vk::{BufferUsageFlags, DeviceSize};
use gpu_allocator::MemoryLocation;

use super::packing::{self, BlockLimits, BlockTarget, ObjectData, Piece, run_pieces};
use super::pipelines::{SCENE_BINDINGS, scene_pipeline};
use super::prepare::PreparedScene;
use super::upload::Uploads;
use crate::lighting::std140;
use crate::vk::{
    Buffer, DescriptorSet, Gpu, Pipeline, PipelineLayout, Recorder, RenderPass, VkError,
};

/// One draw: a material group of one object, with its own object block; its indices lie in
/// one block of buffers, or (a cut object) in several, in order.
#[derive(Clone, Debug)]
pub struct Draw {
    /// Indices drawn: three per triangle (with a cut object, over every piece).
    pub index_count: u32,
    /// Dynamic offset of the draw's object block.
    pub object_offset: u32,
    pieces: Vec<Piece>,
}

/// One set of vertex and index buffers, each within the device's largest allocation.
struct GpuBlock {
    positions: Buffer,
    normals: Option<Buffer>,
    colors: Option<Buffer>,
    indices: Buffer,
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
    /// Sets of vertex and index buffers (more than one only past the allocation limit).
    pub blocks: usize,
    /// Vertex positions (12 bytes each).
    pub positions: u64,
    /// Vertex normals, only where the plan lights the scene.
    pub normals: Option<u64>,
    /// Vertex colours, only where the plan uses them.
    pub colors: Option<u64>,
    /// The index buffer (4 bytes per index).
    pub indices: u64,
    /// One frame block (projection, lights).
    pub frame_block: u64,
    /// The object blocks, one per draw.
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
/// A prepared scene on the device: its vertex and index buffers, pipeline, draws and
/// uniform layout; frames take one `UniformSet` each.
pub struct SceneGpu {
    pipeline: Pipeline,
    layout: Arc<PipelineLayout>,
    blocks: Vec<GpuBlock>,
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
        let flat_method = plan
            .variant
            .flat
            .then_some(if gpu.provoking_vertex_enabled() {
                FlatMethod::ProvokingVertexExt
            } else {
                FlatMethod::RotatedIndices
            });

        let lit = plan.variant.lit();
        let colors = plan.variant.colors;
        let rotate = flat_method == Some(FlatMethod::RotatedIndices);
        let object_block_size = std140::object_block_size(&plan.variant);
        let object_stride = gpu.uniform_stride(object_block_size);
        let mut objects = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            let mesh = &object.mesh;
            let normals = match (lit, &mesh.normals) {
                (false, _) => None,
                (true, Some(n)) => Some(&n[..]),
                (true, None) => return Err(VkError::internal("a lit scene's mesh has no normals")),
            };
            objects.push(ObjectData {
                positions: &mesh.positions,
                normals,
                colors: mesh.colors.as_deref(),
                indices: &mesh.indices,
                draws: mesh
                    .groups
                    .iter()
                    .map(|g| g.first_index as usize..(g.first_index + g.index_count) as usize)
                    .collect(),
                turn: turn(object.mirrored, rotate),
            });
        }
        let (blocks, layout) = upload_blocks(gpu, &objects, lit, colors)?;
        let mut draws = Vec::new();
        for (object, object_draws) in scene.objects.iter().zip(layout.draws) {
            for (group, pieces) in object.mesh.groups.iter().zip(object_draws) {
                draws.push(Draw {
                    index_count: group.index_count,
                    object_offset: (draws.len() * object_stride) as u32,
                    pieces,
                });
            }
        }

        let layout = Arc::new(PipelineLayout::new(gpu, &SCENE_BINDINGS)?);
        let pipeline = scene_pipeline(
            gpu,
            &layout,
            render_pass,
            &plan.variant,
            scene.cull_back,
            flat_method == Some(FlatMethod::ProvokingVertexExt),
        )?;
        let frame_block_size = frame_block(scene).len();
        Ok(SceneGpu {
            pipeline,
            layout,
            blocks,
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
        let sum =
            |f: fn(&GpuBlock) -> Option<u64>| -> Option<u64> { self.blocks.iter().map(f).sum() };
        SceneSizes {
            blocks: self.blocks.len(),
            positions: sum(|b| Some(b.positions.size())).unwrap_or(0),
            normals: sum(|b| b.normals.as_ref().map(Buffer::size)),
            colors: sum(|b| b.colors.as_ref().map(Buffer::size)),
            indices: sum(|b| Some(b.indices.size())).unwrap_or(0),
            frame_block: self.frame_block_size as u64,
            object_blocks: self.object_blocks_size() as u64,
        }
    }

    /// Bytes of the object blocks: one stride per draw (one at least).
    fn object_blocks_size(&self) -> usize {
        (self.draws.len() * self.object_stride).max(self.object_stride)
    }

    /// A new copy of the uniform blocks (written by `write_uniforms` before each use).
    pub fn new_uniform_set(&self) -> Result<UniformSet, VkError> {
        let frame = host_buffer(&self.gpu, "frame block", self.frame_block_size)?;
        let objects = host_buffer(&self.gpu, "object blocks", self.object_blocks_size())?;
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
            return Err(VkError::internal("uniform blocks of another scene"));
        }
        set.frame.write(&frame_block(scene))?;
        set.objects.write(&object_blocks(scene, self.object_stride))
    }

    /// Per draw, one run of all its indices (none for an empty draw), as `record_runs` takes:
    /// a frame with nothing culled.
    pub fn whole_draws(&self) -> Vec<Vec<(u32, u32)>> {
        self.draws
            .iter()
            .map(|d| {
                (d.index_count > 0)
                    .then_some((0, d.index_count))
                    .into_iter()
                    .collect()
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
        let mut bound = None;
        let mut triangles = 0;
        for (draw, runs) in self.draws.iter().zip(runs) {
            if runs.is_empty() {
                continue;
            }
            rec.bind_descriptor_set(&self.layout, &uniforms.descriptors, &[draw.object_offset]);
            for &(first, count) in runs {
                for (block, first_index, count, vertex_offset) in
                    run_pieces(&draw.pieces, first, count)
                {
                    if bound != Some(block) {
                        let b = &self.blocks[block];
                        let buffers: Vec<&Buffer> = std::iter::once(&b.positions)
                            .chain(&b.normals)
                            .chain(&b.colors)
                            .collect();
                        rec.bind_vertex_buffers(&buffers);
                        rec.bind_index_buffer(&b.indices);
                        bound = Some(block);
                    }
                    rec.draw_indexed(count, first_index, vertex_offset);
                    triangles += count as usize / 3;
                }
            }
        }
        triangles
    }
}

/// The frame block of `scene` as its plan's variant lays it out.
fn frame_block(scene: &PreparedScene) -> Vec<u8> {
    std140::frame_block(
        &scene.plan.variant,
        &scene.projection,
        &scene.lights,
        scene.options,
    )
}

/// Every draw's object block, in draw order, each padded to `stride`.
fn object_blocks(scene: &PreparedScene, stride: usize) -> Vec<u8> {
    let mut data = Vec::new();
    for object in &scene.objects {
        for group in &object.mesh.groups {
            let mut block = std140::object_block(
                &scene.plan.variant,
                &object.model_view,
                object.normal_matrix.as_ref(),
                &group.material,
                scene.ambient,
                object.colors,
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

/// How a triangle's corners are ordered for drawing: a mirror image swaps the first two (its
/// winding flips, and the last vertex, flat shading's, stays last); without the
/// provoking-vertex extension, (a, b, c) becomes (c, a, b), the same winding with OpenGL's
/// last vertex first, where Vulkan takes it.
pub(crate) fn turn(mirrored: bool, rotate: bool) -> fn([u32; 3]) -> [u32; 3] {
    match (mirrored, rotate) {
        (false, false) => |t| t,
        (true, false) => |[a, b, c]| [b, a, c],
        (false, true) => |[a, b, c]| [c, a, b],
        (true, true) => |[a, b, c]| [c, b, a],
    }
}

/// The scene's vertex and index buffers, packed into blocks within the largest allocation
/// (`render::packing`), each buffer made at its final size and written in place; and where
/// each draw's indices went.
fn upload_blocks(
    gpu: &Arc<Gpu>,
    objects: &[ObjectData],
    lit: bool,
    colors: bool,
) -> Result<(Vec<GpuBlock>, packing::Layout), VkError> {
    let vec3 = std::mem::size_of::<[f32; 3]>() as u64;
    let limit = gpu.max_allocation_size();
    let limits = BlockLimits::new(limit, vec3).ok_or_else(|| VkError::TooLarge {
        what: "one triangle's vertices".to_string(),
        bytes: 3 * vec3,
        limit,
    })?;
    let layout = packing::plan(objects, limits);
    let several = layout.blocks.len() > 1;
    let mut uploads = Uploads::default();
    for (i, b) in layout.blocks.iter().enumerate() {
        let name = |what: &str| {
            if several {
                format!("{what} (block {i})")
            } else {
                what.to_string()
            }
        };
        let vertex = BufferUsageFlags::VERTEX_BUFFER;
        uploads.reserve(gpu, &name("positions"), b.vertices as u64 * vec3, vertex)?;
        if lit {
            uploads.reserve(gpu, &name("normals"), b.vertices as u64 * vec3, vertex)?;
        }
        if colors {
            uploads.reserve(gpu, &name("colours"), b.vertices as u64 * vec3, vertex)?;
        }
        let index = BufferUsageFlags::INDEX_BUFFER;
        uploads.reserve(gpu, &name("indices"), b.indices as u64 * 4, index)?;
    }
    {
        let mut bytes = uploads.bytes_mut()?.into_iter();
        let mut targets = Vec::with_capacity(layout.blocks.len());
        for b in &layout.blocks {
            let mut vertices = || cast(bytes.next(), b.vertices);
            targets.push(BlockTarget {
                positions: vertices()?,
                normals: lit.then(&mut vertices).transpose()?,
                colors: colors.then(&mut vertices).transpose()?,
                indices: cast(bytes.next(), b.indices)?,
            });
        }
        let filled = crate::trace::timed("upload: fill", || {
            packing::fill(objects, limits, &mut targets)
        });
        if filled != layout {
            return Err(VkError::internal(
                "the blocks were filled otherwise than planned",
            ));
        }
    }
    let mut made = uploads.finish(gpu)?.into_iter();
    let mut next = || made.next().expect("one buffer per reservation");
    let gpu_blocks = layout.blocks.iter().map(|_| GpuBlock {
        positions: next(),
        normals: lit.then(&mut next),
        colors: colors.then(&mut next),
        indices: next(),
    });
    Ok((gpu_blocks.collect(), layout))
}

/// `count` values of `T` at the start of a buffer's mapped bytes.
fn cast<T: bytemuck::Pod>(bytes: Option<&mut [u8]>, count: usize) -> Result<&mut [T], VkError> {
    let bytes = bytes.ok_or_else(|| VkError::internal("an upload buffer is missing"))?;
    let len = count * std::mem::size_of::<T>();
    bytemuck::try_cast_slice_mut(&mut bytes[..len])
        .map_err(|e| VkError::Internal(format!("upload memory cannot hold the data: {e}")))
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
