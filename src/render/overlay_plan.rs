//! What each overlay will draw and make, worked out from the prepared scene and the scene on
//! the device before anything is made (`plan`): its pipeline, the buffers of its own (put
//! in one upload), its draws and push constants, and a note for `--explain`; or, where the
//! scene has nothing for it, only the note saying why.

use std::sync::Arc;

use ash::vk::BufferUsageFlags;

use super::gpu_scene::SceneGpu;
use super::overlay::{Overlay, OverlaySet, style};
use super::overlay_geometry as geometry;
use super::pipelines::OverlayPipeline;
use super::prepare::{PreparedObject, PreparedScene};
use super::upload::Uploads;
use crate::scene::NormalSource;
use crate::vk::{Gpu, VkError};

/// One draw of an overlay, of one object (or material group; the lights: of every light):
/// its range of vertices (a point or half a line each), or of indices with the vertex
/// offset where the overlay has an index buffer; its object block, (normals) its segments'
/// length in eye units, and whether to draw only what belongs to triangles facing the eye
/// (1) or everything (0).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct RangeDraw {
    pub(super) first: u32,
    pub(super) count: u32,
    pub(super) vertex_offset: i32,
    pub(super) object_offset: u32,
    pub(super) length: f32,
    pub(super) cull: f32,
}

/// What one overlay will be made of, before its buffers exist.
pub(super) struct Wanted {
    pub(super) overlay: Overlay,
    pub(super) pipeline: OverlayPipeline,
    /// Vertex buffers of its own to take from the upload, in binding order (none: the
    /// lights), then its index buffer.
    pub(super) own_buffers: usize,
    /// An index buffer after them, which its draws index.
    pub(super) index_buffer: bool,
    pub(super) ranges: Vec<RangeDraw>,
    pub(super) push: [f32; 12],
}

impl Wanted {
    fn new(overlay: Overlay, pipeline: OverlayPipeline, push: [f32; 12]) -> Wanted {
        Wanted {
            overlay,
            pipeline,
            own_buffers: 0,
            index_buffer: false,
            ranges: Vec::new(),
            push,
        }
    }
}

/// The push constants of `shaders/overlay.glsl`: colour, outline + fill fraction, sizes
/// (dot size, depth bias, segment length, viewport height: the last two set per draw).
fn push(color: [f32; 3], outline: [f32; 3], fill: f32, dot: f32, bias: f32) -> [f32; 12] {
    [
        color[0], color[1], color[2], 0.0, outline[0], outline[1], outline[2], fill, dot, bias,
        0.0, 0.0,
    ]
}

/// Plans the overlays of `requested` for `prepared` on the device as `scene`, one by one:
/// the notes, the upload of their buffers (in the order `Wanted::own_buffers` and
/// `index_buffer` take them) and the plans.
pub(super) fn plan(
    gpu: &Arc<Gpu>,
    prepared: &PreparedScene,
    scene: &SceneGpu,
    requested: OverlaySet,
) -> Result<(Vec<String>, Uploads, Vec<Wanted>), VkError> {
    let mut b = Builder {
        gpu,
        prepared,
        scene,
        largest_dot: if gpu.large_points_enabled() {
            gpu.info().limits.point_size_range[1].max(1.0)
        } else {
            1.0
        },
        notes: Vec::new(),
        uploads: Uploads::default(),
        wanted: Vec::new(),
    };
    for overlay in requested.iter() {
        match overlay {
            Overlay::Wireframe => b.wireframe(),
            Overlay::Normals => b.normals(),
            Overlay::Vertices => b.vertices(),
            Overlay::Provoking => b.provoking(),
            Overlay::Lights => b.lights(),
        }?;
    }
    Ok((b.notes, b.uploads, b.wanted))
}

/// What `plan` works with, and what it has planned so far.
struct Builder<'a> {
    gpu: &'a Arc<Gpu>,
    prepared: &'a PreparedScene,
    scene: &'a SceneGpu,
    /// The largest point the device draws: 1 pixel without largePoints.
    largest_dot: f32,
    notes: Vec<String>,
    uploads: Uploads,
    wanted: Vec<Wanted>,
}

impl Builder<'_> {
    /// A dot of `size` pixels as the device can draw it.
    fn dot(&self, size: f32) -> f32 {
        size.min(self.largest_dot)
    }

    fn upload(&mut self, name: &str, data: &[u8], usage: BufferUsageFlags) -> Result<(), VkError> {
        self.uploads.buffer(self.gpu, name, data, usage)
    }

    fn skip(&mut self, overlay: Overlay, why: &str) {
        self.notes.push(format!(
            "{overlay}: not drawn: {why} (no pipeline or buffer made)"
        ));
    }

    /// 1 where the scene culls back faces and is lit (its object blocks hold the normal
    /// matrix the test needs): draw only what belongs to triangles facing the eye; 0 else.
    fn cull(&self) -> f32 {
        if self.prepared.cull_back && self.prepared.plan.variant.lit() {
            1.0
        } else {
            0.0
        }
    }

    /// Per object with at least one draw, the vertices `each` adds for it (returning the
    /// range's `length`), one object after another, and a range draw of them with `cull`
    /// reading the object's first draw's object block (whose model-view every draw of the
    /// object shares).
    fn ranges<T>(
        &self,
        cull: f32,
        mut each: impl FnMut(&PreparedObject, &mut Vec<T>) -> f32,
    ) -> Result<(Vec<T>, Vec<RangeDraw>), VkError> {
        let mut vertices = Vec::new();
        let mut ranges = Vec::new();
        let mut draw = 0;
        for object in &self.prepared.objects {
            let first_draw = draw;
            draw += object.mesh.groups.len();
            if draw == first_draw {
                continue;
            }
            let first = count_u32(vertices.len())?;
            let length = each(object, &mut vertices);
            ranges.push(RangeDraw {
                first,
                count: count_u32(vertices.len())? - first,
                vertex_offset: 0,
                object_offset: self.scene.draws()[first_draw].object_offset,
                length,
                cull,
            });
        }
        Ok((vertices, ranges))
    }

    /// The push constants of dots `dot` pixels across (as the device can draw them), their
    /// fill `fill` pixels across in `color`, ringed by `style::DOT_OUTLINE`.
    fn dots(&self, color: [f32; 3], dot: f32, fill: f32) -> [f32; 12] {
        let size = self.dot(dot);
        let bias = size / 2.0 + style::DOT_BIAS;
        push(color, style::DOT_OUTLINE, fill / dot, size, bias)
    }

    /// Plans `w` as the non-indexed draws `ranges` from one vertex buffer of its own,
    /// `vertices` (named `name`), and notes it (`note`, then the buffer's size and ")");
    /// where no range draws anything, only the note that there is `nothing`.
    fn ranged<T: bytemuck::Pod>(
        &mut self,
        mut w: Wanted,
        mut ranges: Vec<RangeDraw>,
        nothing: &str,
        name: &str,
        vertices: &[T],
        note: String,
    ) -> Result<(), VkError> {
        ranges.retain(|r| r.count > 0);
        if ranges.is_empty() {
            self.skip(w.overlay, nothing);
            return Ok(());
        }
        let bytes = bytemuck::cast_slice(vertices);
        self.upload(name, bytes, BufferUsageFlags::VERTEX_BUFFER)?;
        self.notes.push(format!("{note} {} B)", bytes.len()));
        w.own_buffers = 1;
        w.ranges = ranges;
        self.wanted.push(w);
        Ok(())
    }

    fn wireframe(&mut self) -> Result<(), VkError> {
        // A line list, two vertices per edge (lavapipe draws instances one by one, far
        // slower).
        let (vertices, ranges) = self.ranges(self.cull(), |object, vertices| {
            let edges = geometry::edges(&object.mesh);
            vertices.extend(edges.iter().flat_map(|e| e.vertices()));
            0.0
        })?;
        let lit = self.prepared.plan.variant.lit();
        let w = Wanted::new(
            Overlay::Wireframe,
            OverlayPipeline::Wireframe { lit },
            push(style::WIREFRAME, [0.0; 3], 0.0, 0.0, style::LINE_BIAS),
        );
        let culled = when(self.cull() != 0.0, ", those of triangles facing the eye");
        let note = format!(
            "wireframe: {} edges as lines{culled} (ends and the normals of the faces beside them",
            vertices.len() / 2,
        );
        self.ranged(w, ranges, "no triangle", "wireframe edges", &vertices, note)
    }

    fn normals(&mut self) -> Result<(), VkError> {
        let Some(options) = self.prepared.plan.normals else {
            self.skip(Overlay::Normals, "no lit term, so the scene has no normals");
            return Ok(());
        };
        let face = options.source == NormalSource::Face;
        // Two vertices per segment, each with its base and normal (the shader takes the
        // base or the tip by the vertex's parity): a line list, which lavapipe draws far
        // faster than instances. An object without normals adds an empty range.
        let (segments, ranges) = self.ranges(0.0, |object, segments: &mut Vec<[f32; 6]>| {
            let Some(normals) = &object.mesh.normals else {
                return 0.0;
            };
            let length = geometry::normal_length(object, &geometry::edges(&object.mesh)) as f32;
            let (bases, directions) = if face {
                geometry::face_centres(&object.mesh, normals)
            } else {
                (object.mesh.positions.clone(), normals.clone())
            };
            for (p, n) in bases.iter().zip(&directions) {
                let vertex = [p[0], p[1], p[2], n[0], n[1], n[2]];
                segments.extend([vertex, vertex]);
            }
            length
        })?;
        let w = Wanted::new(
            Overlay::Normals,
            OverlayPipeline::Normals,
            push(style::NORMALS, [0.0; 3], 0.0, 0.0, style::LINE_BIAS),
        );
        let note = format!(
            "normals: {} {} as segments (bases and normals",
            segments.len() / 2,
            if face {
                "face normals from the faces' centres"
            } else {
                "vertex normals"
            },
        );
        self.ranged(w, ranges, "no vertex", "normal segments", &segments, note)
    }

    /// The dots draw from their own copies of every object's positions, normals, cones and
    /// colours (as the scene uses them), and their indices, one indexed draw per material
    /// group.
    fn vertices(&mut self) -> Result<(), VkError> {
        let variant = self.prepared.plan.variant;
        let mut indices: Vec<u32> = Vec::new();
        let mut indexed = Vec::new();
        // Where back faces are culled and the scene is lit, each vertex's cone
        // (`vertex_cones`) lets the shader drop the dots of vertices no drawn triangle uses.
        // A lit scene's dots always read a cone (the shader's input); it never culls where
        // the scene draws both sides or an object changes angles.
        let lit = variant.lit();
        let culling = lit && self.prepared.cull_back;
        let mut cones: Vec<f32> = Vec::new();
        let mut culled_objects = 0;
        let mut draws = self.scene.draws().iter();
        // The dots' own copy of the positions and normals, object after object: the scene's
        // are packed into blocks (`render::packing`) that the dots need not follow.
        let mut positions: Vec<[f32; 3]> = Vec::new();
        let mut normals: Vec<[f32; 3]> = Vec::new();
        // And of the vertex colours, where the scene uses them (zeros for an object without).
        let mut colors: Vec<[f32; 3]> = Vec::new();
        for object in &self.prepared.objects {
            let vertex_offset = i32::try_from(positions.len())
                .map_err(|_| VkError::internal("too many vertices for the dots"))?;
            positions.extend_from_slice(&object.mesh.positions);
            if variant.colors {
                match &object.mesh.colors {
                    Some(c) => colors.extend_from_slice(c),
                    None => colors.resize(positions.len(), [0.0; 3]),
                }
            }
            let cull = culling && geometry::keeps_angles(&object.model);
            if lit {
                let Some(n) = &object.mesh.normals else {
                    return Err(VkError::internal("a lit mesh without normals"));
                };
                normals.extend_from_slice(n);
                if cull {
                    cones.extend(geometry::vertex_cones(&object.mesh, n));
                    culled_objects += 1;
                } else {
                    let len = cones.len() + object.mesh.positions.len();
                    cones.resize(len, geometry::NEVER_CULLED);
                }
            }
            for (group, draw) in object.mesh.groups.iter().zip(&mut draws) {
                let vertices = geometry::group_vertices(&object.mesh, group);
                indexed.push(RangeDraw {
                    first: count_u32(indices.len())?,
                    count: count_u32(vertices.len())?,
                    vertex_offset,
                    object_offset: draw.object_offset,
                    length: 0.0,
                    cull: if cull { 1.0 } else { 0.0 },
                });
                indices.extend(vertices);
            }
        }
        indexed.retain(|d| d.count > 0);
        if indexed.is_empty() {
            self.skip(Overlay::Vertices, "no vertex");
            return Ok(());
        }
        let mut w = Wanted::new(
            Overlay::Vertices,
            OverlayPipeline::Vertices(variant),
            self.dots([0.0; 3], style::VERTEX_DOT, style::VERTEX_FILL),
        );
        let vertex = BufferUsageFlags::VERTEX_BUFFER;
        self.upload("vertex positions", bytemuck::cast_slice(&positions), vertex)?;
        w.own_buffers = 1;
        if lit {
            // Bindings 1 and 2, after the positions.
            self.upload("vertex normals", bytemuck::cast_slice(&normals), vertex)?;
            self.upload("vertex cones", bytemuck::cast_slice(&cones), vertex)?;
            w.own_buffers = 3;
        }
        if variant.colors {
            // The last binding (location 3).
            self.upload("vertex colours", bytemuck::cast_slice(&colors), vertex)?;
            w.own_buffers += 1;
        }
        let bytes = bytemuck::cast_slice(&indices);
        self.upload("vertex dots", bytes, BufferUsageFlags::INDEX_BUFFER)?;
        let size = self.dot(style::VERTEX_DOT);
        self.notes.push(format!(
            "vertices: {} vertices as {size}-pixel dots lit per vertex by the scene's model{} \
             (indices per material {} B{}; positions and normals{} copied, {} B)",
            indices.len(),
            when(culled_objects > 0, ", those of triangles facing the eye"),
            bytes.len(),
            if lit {
                format!(", cones {} B", 4 * cones.len())
            } else {
                String::new()
            },
            when(!colors.is_empty(), " and colours"),
            12 * (positions.len() + normals.len() + colors.len())
        ));
        w.index_buffer = true;
        w.ranges = indexed;
        self.wanted.push(w);
        Ok(())
    }

    fn provoking(&mut self) -> Result<(), VkError> {
        if !self.prepared.plan.variant.flat {
            self.skip(
                Overlay::Provoking,
                "the shading mode is not flat, so no vertex gives a triangle its colour",
            );
            return Ok(());
        }
        let (corners, ranges) = self.ranges(self.cull(), |object, corners| {
            corners.extend(geometry::triangle_corners(&object.mesh));
            0.0
        })?;
        let mut marks = self.dots(
            style::PROVOKING,
            style::PROVOKING_DOT,
            style::PROVOKING_FILL,
        );
        marks[10] = style::PROVOKING_TOWARDS_CENTRE;
        let lit = self.prepared.plan.variant.lit();
        let w = Wanted::new(
            Overlay::Provoking,
            OverlayPipeline::Provoking { lit },
            marks,
        );
        let culled = when(self.cull() != 0.0, ", those facing the eye");
        let note = format!(
            "provoking: {} marks, one inside each triangle next to its last vertex{culled} (the \
             triangles' corners",
            corners.len(),
        );
        self.ranged(w, ranges, "no triangle", "provoking marks", &corners, note)
    }

    fn lights(&mut self) -> Result<(), VkError> {
        let variant = self.prepared.plan.variant;
        let count = self.prepared.lights.len();
        if !variant.lit() || count == 0 {
            self.skip(
                Overlay::Lights,
                "no light is in the light loop (no lit term, or no light adds anything)",
            );
            return Ok(());
        }
        let directional = self
            .prepared
            .lights
            .iter()
            .filter(|l| l.kind == crate::lighting::EyeLightKind::Directional)
            .count();
        let size = self.dot(style::LIGHT_DOT);
        self.notes.push(format!(
            "lights: {} as {size}-pixel markers in their colours, read from the frame block \
             (no buffer made){}",
            count - directional,
            if directional > 0 {
                format!("; {directional} directional, which have no position, not drawn")
            } else {
                String::new()
            }
        ));
        let mut w = Wanted::new(
            Overlay::Lights,
            OverlayPipeline::Lights(variant.lights, variant.extended),
            push(
                [0.0; 3],
                style::LIGHT_OUTLINE,
                style::LIGHT_FILL / style::LIGHT_DOT,
                size,
                0.0,
            ),
        );
        // One draw of a point per light, from no vertex buffer: the markers read only the
        // frame block (any object block does).
        w.ranges = vec![RangeDraw {
            count: count as u32,
            ..RangeDraw::default()
        }];
        self.wanted.push(w);
        Ok(())
    }
}

/// `text` where `on`, else nothing.
fn when(on: bool, text: &'static str) -> &'static str {
    if on { text } else { "" }
}

fn count_u32(n: usize) -> Result<u32, VkError> {
    u32::try_from(n)
        .map_err(|_| VkError::internal("an overlay larger than 32-bit indices can address"))
}
