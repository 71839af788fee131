//! Packing a scene's meshes into vertex and index buffers no larger than the device allows in
//! one allocation (maxMemoryAllocationSize: 2 GiB on lavapipe, as little as 256 MiB on some
//! GPUs; `GOURAUD_MAX_ALLOCATION` lowers it). Objects are packed whole, in order, one block
//! after another; an object too large for any block is cut, between triangles, into pieces of
//! its own blocks, each with the vertices its triangles use (shared ones copied into both).
//! The triangles keep their order and every vertex its exact attributes, so the picture is
//! the one a single buffer gives, bit for bit. A scene that fits one block is laid out exactly
//! as one concatenated buffer: one block, one piece per draw.
//!
//! Two passes over the meshes with the same rules: `plan` counts (so that the buffers are
//! allocated at their final size), `fill` writes straight into them (mapped device memory or
//! staging buffers), so no copy of the whole scene is ever made on the host.

use std::ops::Range;

use rayon::prelude::*;

use crate::mesh::pages::MIN_PER_PIECE;

/// A run of one draw's indices (a material group of an object) held by one block: a draw's
/// pieces, in order, hold all of its indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Piece {
    /// The run's first index, relative to the draw, and its length.
    pub start: u32,
    pub count: u32,
    /// The block and where the run starts in its index buffer.
    pub block: usize,
    pub first_index: u32,
    /// Added to each index (the object's first vertex in the block).
    pub vertex_offset: i32,
}

/// One object as the packer sees it: its vertices, its indices, the index range of each of
/// its draws, and how each triangle is turned before it is drawn (a mirror's swap, the
/// rotation of flat shading without the provoking-vertex extension).
pub struct ObjectData<'a> {
    pub positions: &'a [[f32; 3]],
    pub normals: Option<&'a [[f32; 3]]>,
    /// Vertex colours; an object without them in a scene with them gets zeros (its draws
    /// read none).
    pub colors: Option<&'a [[f32; 3]]>,
    pub indices: &'a [u32],
    pub draws: Vec<Range<usize>>,
    pub turn: fn([u32; 3]) -> [u32; 3],
}

/// How many vertices and indices one block may hold.
#[derive(Clone, Copy, Debug)]
pub struct BlockLimits {
    pub vertices: usize,
    pub indices: usize,
}

impl BlockLimits {
    /// From the largest allocation, for vertex buffers of `vertex_bytes` per vertex (each
    /// attribute in a buffer of its own: the largest of them) and 4-byte indices. None when
    /// not even one triangle fits.
    pub fn new(max_allocation: u64, vertex_bytes: u64) -> Option<BlockLimits> {
        let vertices = usize::try_from(max_allocation / vertex_bytes.max(1))
            .unwrap_or(usize::MAX)
            .min(i32::MAX as usize);
        let indices = usize::try_from(max_allocation / 4)
            .unwrap_or(usize::MAX)
            .min(u32::MAX as usize);
        let indices = indices - indices % 3;
        (vertices >= 3 && indices >= 3).then_some(BlockLimits { vertices, indices })
    }
}

/// The size of one block.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BlockSize {
    pub vertices: usize,
    pub indices: usize,
}

/// Where everything goes: the blocks' sizes, and per object, per draw, its pieces.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    pub blocks: Vec<BlockSize>,
    pub draws: Vec<Vec<Vec<Piece>>>,
}

/// The memory of one block, to fill: one [f32; 3] per vertex (normals only when lit, colours
/// only when the scene has vertex colours) and the indices.
pub struct BlockTarget<'a> {
    pub positions: &'a mut [[f32; 3]],
    pub normals: Option<&'a mut [[f32; 3]]>,
    pub colors: Option<&'a mut [[f32; 3]]>,
    pub indices: &'a mut [u32],
}

/// What the two passes do with each vertex and index: count, or write.
trait Sink {
    fn vertex(&mut self, block: usize, at: usize, object: &ObjectData, v: usize);
    fn index(&mut self, block: usize, at: usize, value: u32);

    /// Every vertex of `object`, from `at` on: as `vertex` for each.
    fn vertices(&mut self, block: usize, at: usize, object: &ObjectData);

    /// The triangles `indices`, each turned by `turn`, from `at` on: as `index` for each.
    fn triangles(&mut self, block: usize, at: usize, indices: &[u32], turn: Turn);
}

/// How a triangle's corners are reordered for the draw (`ObjectData::turn`).
type Turn = fn([u32; 3]) -> [u32; 3];

struct Count;

impl Sink for Count {
    fn vertex(&mut self, _: usize, _: usize, _: &ObjectData, _: usize) {}
    fn index(&mut self, _: usize, _: usize, _: u32) {}
    fn vertices(&mut self, _: usize, _: usize, _: &ObjectData) {}
    fn triangles(&mut self, _: usize, _: usize, _: &[u32], _: Turn) {}
}

struct Write<'t, 'a> {
    targets: &'t mut [BlockTarget<'a>],
}

impl Sink for Write<'_, '_> {
    fn vertex(&mut self, block: usize, at: usize, object: &ObjectData, v: usize) {
        let t = &mut self.targets[block];
        t.positions[at] = object.positions[v];
        if let (Some(dst), Some(src)) = (t.normals.as_deref_mut(), object.normals) {
            dst[at] = src[v];
        }
        if let Some(dst) = t.colors.as_deref_mut() {
            dst[at] = object.colors.map_or([0.0; 3], |src| src[v]);
        }
    }
    fn index(&mut self, block: usize, at: usize, value: u32) {
        self.targets[block].indices[at] = value;
    }

    // Whole arrays at once, on every core: the copies and the first touch of the mapped
    // memory (its page faults) are most of a large scene's upload.
    fn vertices(&mut self, block: usize, at: usize, object: &ObjectData) {
        let t = &mut self.targets[block];
        let n = object.positions.len();
        copy_parallel(&mut t.positions[at..at + n], object.positions);
        if let (Some(dst), Some(src)) = (t.normals.as_deref_mut(), object.normals) {
            copy_parallel(&mut dst[at..at + n], src);
        }
        if let Some(dst) = t.colors.as_deref_mut() {
            match object.colors {
                Some(src) => copy_parallel(&mut dst[at..at + n], src),
                None => dst[at..at + n].fill([0.0; 3]),
            }
        }
    }

    fn triangles(&mut self, block: usize, at: usize, indices: &[u32], turn: Turn) {
        let dst = &mut self.targets[block].indices[at..at + indices.len()];
        dst.par_chunks_mut(3 * MIN_PER_PIECE)
            .zip(indices.par_chunks(3 * MIN_PER_PIECE))
            .for_each(|(part, src)| {
                for (d, s) in part.chunks_exact_mut(3).zip(src.chunks_exact(3)) {
                    d.copy_from_slice(&turn([s[0], s[1], s[2]]));
                }
            });
    }
}

/// `dst.copy_from_slice(src)` split over the cores.
fn copy_parallel<T: Copy + Send + Sync>(dst: &mut [T], src: &[T]) {
    dst.par_chunks_mut(MIN_PER_PIECE)
        .zip(src.par_chunks(MIN_PER_PIECE))
        .for_each(|(part, src)| part.copy_from_slice(src));
}

/// Counts where every object goes.
pub fn plan(objects: &[ObjectData], limits: BlockLimits) -> Layout {
    walk(objects, limits, &mut Count)
}

/// Writes every object into the blocks `layout` (from `plan` with the same objects and
/// limits) sized: `targets[i]` holds block i.
pub fn fill(objects: &[ObjectData], limits: BlockLimits, targets: &mut [BlockTarget]) -> Layout {
    walk(objects, limits, &mut Write { targets })
}

fn walk(objects: &[ObjectData], limits: BlockLimits, sink: &mut impl Sink) -> Layout {
    let mut blocks = vec![BlockSize::default()];
    let mut draws = Vec::with_capacity(objects.len());
    for object in objects {
        let indices: usize = object.draws.iter().map(|r| r.len()).sum();
        let vertices = object.positions.len();
        if vertices <= limits.vertices && indices <= limits.indices {
            let last = blocks.last().expect("one block at least");
            if last.vertices + vertices > limits.vertices || last.indices + indices > limits.indices
            {
                blocks.push(BlockSize::default());
            }
            draws.push(place_whole(object, &mut blocks, sink));
        } else {
            draws.push(place_cut(object, limits, &mut blocks, sink));
        }
    }
    Layout { blocks, draws }
}

/// The object appended whole to the last block: its vertices as they are, one piece per draw.
fn place_whole(
    object: &ObjectData,
    blocks: &mut [BlockSize],
    sink: &mut impl Sink,
) -> Vec<Vec<Piece>> {
    let b = blocks.len() - 1;
    let block = &mut blocks[b];
    let vertex_offset = block.vertices;
    sink.vertices(b, vertex_offset, object);
    block.vertices += object.positions.len();
    object
        .draws
        .iter()
        .map(|range| {
            let first_index = block.indices;
            // Whole triangles only.
            let corners = 3 * (range.len() / 3);
            let tris = &object.indices[range.start..range.start + corners];
            sink.triangles(b, first_index, tris, object.turn);
            block.indices += corners;
            if range.is_empty() {
                Vec::new()
            } else {
                vec![Piece {
                    start: 0,
                    count: range.len() as u32,
                    block: b,
                    first_index: first_index as u32,
                    vertex_offset: vertex_offset as i32,
                }]
            }
        })
        .collect()
}

/// The object cut between triangles into blocks of its own: each block takes triangles in
/// order while their vertices (renumbered in first-use order) and indices fit.
fn place_cut(
    object: &ObjectData,
    limits: BlockLimits,
    blocks: &mut Vec<BlockSize>,
    sink: &mut impl Sink,
) -> Vec<Vec<Piece>> {
    // A vertex's number in the current block, valid where stamped with that block.
    let mut local = vec![0u32; object.positions.len()];
    let mut stamp = vec![usize::MAX; object.positions.len()];
    let mut current = blocks.len() - 1;
    if blocks[current] != BlockSize::default() {
        blocks.push(BlockSize::default());
        current += 1;
    }
    let mut layout = Vec::with_capacity(object.draws.len());
    for range in &object.draws {
        let mut pieces: Vec<Piece> = Vec::new();
        for (t, tri) in object.indices[range.clone()].chunks_exact(3).enumerate() {
            let tri = (object.turn)([tri[0], tri[1], tri[2]]);
            let new = tri
                .iter()
                .filter(|&&v| stamp[v as usize] != current)
                .count();
            if blocks[current].vertices + new > limits.vertices
                || blocks[current].indices + 3 > limits.indices
            {
                blocks.push(BlockSize::default());
                current += 1;
            }
            let block = &mut blocks[current];
            let first_index = block.indices;
            for v in tri {
                let v = v as usize;
                if stamp[v] != current {
                    stamp[v] = current;
                    local[v] = block.vertices as u32;
                    sink.vertex(current, block.vertices, object, v);
                    block.vertices += 1;
                }
                sink.index(current, block.indices, local[v]);
                block.indices += 1;
            }
            match pieces.last_mut() {
                Some(p) if p.block == current => p.count += 3,
                _ => pieces.push(Piece {
                    start: 3 * t as u32,
                    count: 3,
                    block: current,
                    first_index: first_index as u32,
                    vertex_offset: 0,
                }),
            }
        }
        layout.push(pieces);
    }
    layout
}

/// The pieces of `pieces` that cover the draw-relative run `first..first + count`, each cut
/// to the run: (block, first index in the block, index count, vertex offset).
pub fn run_pieces(
    pieces: &[Piece],
    first: u32,
    count: u32,
) -> impl Iterator<Item = (usize, u32, u32, i32)> + '_ {
    let end = first + count;
    pieces.iter().filter_map(move |p| {
        let lo = first.max(p.start);
        let hi = end.min(p.start + p.count);
        (lo < hi).then(|| {
            (
                p.block,
                p.first_index + (lo - p.start),
                hi - lo,
                p.vertex_offset,
            )
        })
    })
}

#[cfg(test)]
// A draw list of one range is what these tests mean, not the range's values.
#[allow(clippy::single_range_in_vec_init)]
#[path = "packing_tests.rs"]
mod tests;
