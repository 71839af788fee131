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

/// Where one draw's indices (a material group of an object) lie: pieces in order, each in
/// one block.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DrawPieces {
    pub pieces: Vec<Piece>,
}

/// A run of one draw's indices held by one block.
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
    pub draws: Vec<Vec<DrawPieces>>,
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

    /// Every vertex of `object`, from `at` on: `vertex` for each.
    fn vertices(&mut self, block: usize, at: usize, object: &ObjectData) {
        for v in 0..object.positions.len() {
            self.vertex(block, at + v, object, v);
        }
    }

    /// The triangles `indices`, each turned by `turn`, from `at` on: `index` for each.
    fn triangles(&mut self, block: usize, at: usize, indices: &[u32], turn: Turn) {
        for (i, tri) in indices.chunks_exact(3).enumerate() {
            for (k, v) in turn([tri[0], tri[1], tri[2]]).into_iter().enumerate() {
                self.index(block, at + 3 * i + k, v);
            }
        }
    }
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
        for_parallel(dst, indices, 3, |dst, src| {
            for (d, s) in dst.chunks_exact_mut(3).zip(src.chunks_exact(3)) {
                d.copy_from_slice(&turn([s[0], s[1], s[2]]));
            }
        });
    }
}

/// `dst.copy_from_slice(src)` split over the cores.
fn copy_parallel<T: Copy + Send + Sync>(dst: &mut [T], src: &[T]) {
    for_parallel(dst, src, 1, |d, s| d.copy_from_slice(s));
}

/// Below this many items, one thread.
const PARALLEL_ITEMS: usize = 1 << 20;

/// `f(dst part, src part)` over equal-length parts of `dst` and `src` (a multiple of `unit`
/// items each), one per core for large arrays.
fn for_parallel<T: Send + Sync>(
    dst: &mut [T],
    src: &[T],
    unit: usize,
    f: impl Fn(&mut [T], &[T]) + Sync,
) {
    debug_assert_eq!(dst.len(), src.len());
    let cores = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(8);
    let threads = cores.min(dst.len() / PARALLEL_ITEMS).max(1);
    if threads == 1 {
        f(dst, src);
        return;
    }
    let per = (dst.len() / unit).div_ceil(threads) * unit;
    std::thread::scope(|s| {
        let f = &f;
        for (to, from) in dst.chunks_mut(per).zip(src.chunks(per)) {
            s.spawn(move || f(to, from));
        }
    });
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
) -> Vec<DrawPieces> {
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
            DrawPieces {
                pieces: if range.is_empty() {
                    Vec::new()
                } else {
                    vec![Piece {
                        start: 0,
                        count: range.len() as u32,
                        block: b,
                        first_index: first_index as u32,
                        vertex_offset: vertex_offset as i32,
                    }]
                },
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
) -> Vec<DrawPieces> {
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
        layout.push(DrawPieces { pieces });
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
mod tests {
    use super::*;

    /// A strip of `n` triangles over `n + 2` vertices (each vertex numbered by its x).
    fn strip(n: usize) -> (Vec<[f32; 3]>, Vec<u32>) {
        let positions = (0..n + 2)
            .map(|i| [i as f32, (i % 2) as f32, 0.0])
            .collect();
        let indices = (0..n as u32).flat_map(|i| [i, i + 1, i + 2]).collect();
        (positions, indices)
    }

    fn same(t: [u32; 3]) -> [u32; 3] {
        t
    }

    fn rotated(t: [u32; 3]) -> [u32; 3] {
        [t[2], t[0], t[1]]
    }

    /// One block's positions, normals and indices.
    type Data = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>);

    /// Packs and fills; returns the blocks' data and the layout (checking `fill` agrees with
    /// `plan`).
    fn pack(objects: &[ObjectData], limits: BlockLimits, lit: bool) -> (Vec<Data>, Layout) {
        let layout = plan(objects, limits);
        let mut data: Vec<Data> = layout
            .blocks
            .iter()
            .map(|b| {
                (
                    vec![[f32::NAN; 3]; b.vertices],
                    vec![[f32::NAN; 3]; if lit { b.vertices } else { 0 }],
                    vec![u32::MAX; b.indices],
                )
            })
            .collect();
        let mut targets: Vec<BlockTarget> = data
            .iter_mut()
            .map(|(p, n, i)| BlockTarget {
                positions: p,
                normals: lit.then_some(&mut n[..]),
                colors: None,
                indices: i,
            })
            .collect();
        let filled = fill(objects, limits, &mut targets);
        assert_eq!(filled, layout, "fill lays out what plan counted");
        (data, layout)
    }

    /// The triangles of every draw as vertex positions, through the blocks.
    fn resolved(data: &[Data], layout: &Layout) -> Vec<Vec<[f32; 3]>> {
        layout
            .draws
            .iter()
            .flatten()
            .map(|d| {
                let count: u32 = d.pieces.iter().map(|p| p.count).sum();
                run_pieces(&d.pieces, 0, count)
                    .flat_map(|(b, first, n, offset)| {
                        data[b].2[first as usize..(first + n) as usize]
                            .iter()
                            .map(move |&i| data[b].0[(i as i32 + offset) as usize])
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn objects_that_fit_are_packed_whole_and_in_order() {
        let (p1, i1) = strip(4);
        let (p2, i2) = strip(2);
        let objects = [
            ObjectData {
                positions: &p1,
                normals: None,
                colors: None,
                indices: &i1,
                draws: vec![0..6, 6..12],
                turn: same,
            },
            ObjectData {
                positions: &p2,
                normals: None,
                colors: None,
                indices: &i2,
                draws: vec![0..6],
                turn: rotated,
            },
        ];
        let limits = BlockLimits {
            vertices: 100,
            indices: 300,
        };
        let (data, layout) = pack(&objects, limits, false);
        assert_eq!(layout.blocks.len(), 1);
        assert_eq!(layout.blocks[0].vertices, 6 + 4);
        // The second object's draw starts after the first's vertices.
        assert_eq!(layout.draws[1][0].pieces[0].vertex_offset, 6);
        assert_eq!(layout.draws[0][1].pieces[0].first_index, 6);
        let turn = |i: &[u32]| -> Vec<u32> {
            i.chunks(3)
                .flat_map(|t| rotated([t[0], t[1], t[2]]))
                .collect()
        };
        let expected: Vec<Vec<[f32; 3]>> = vec![
            i1[..6].iter().map(|&i| p1[i as usize]).collect(),
            i1[6..].iter().map(|&i| p1[i as usize]).collect(),
            turn(&i2).iter().map(|&i| p2[i as usize]).collect(),
        ];
        assert_eq!(resolved(&data, &layout), expected);
    }

    #[test]
    fn an_object_larger_than_a_block_is_cut_between_triangles_keeping_every_triangle() {
        let (positions, indices) = strip(50);
        let normals: Vec<[f32; 3]> = positions.iter().map(|p| [p[0], 1.0, 0.0]).collect();
        let (small_p, small_i) = strip(1);
        let objects = [
            ObjectData {
                positions: &small_p,
                normals: Some(&small_p),
                colors: None,
                indices: &small_i,
                draws: vec![0..3],
                turn: same,
            },
            ObjectData {
                positions: &positions,
                normals: Some(&normals),
                colors: None,
                indices: &indices,
                draws: vec![0..60, 60..150],
                turn: same,
            },
        ];
        let limits = BlockLimits {
            vertices: 7,
            indices: 12,
        };
        let (data, layout) = pack(&objects, limits, true);
        assert!(layout.blocks.len() > 10, "{} blocks", layout.blocks.len());
        assert_eq!(
            layout.draws[1][0].pieces[0].block, 1,
            "the cut object starts a block"
        );
        for (p, n, i) in &data {
            assert!(p.len() <= 7 && i.len() <= 12);
            // Every slot written, and each block's normals travel with its positions.
            assert!(i.iter().all(|&v| (v as usize) < p.len()));
            for (p, n) in p.iter().zip(n) {
                assert_eq!(p[0], n[0]);
            }
        }
        let expected: Vec<Vec<[f32; 3]>> = vec![
            small_i.iter().map(|&i| small_p[i as usize]).collect(),
            indices[..60]
                .iter()
                .map(|&i| positions[i as usize])
                .collect(),
            indices[60..]
                .iter()
                .map(|&i| positions[i as usize])
                .collect(),
        ];
        assert_eq!(resolved(&data, &layout), expected);
    }

    #[test]
    fn runs_are_cut_at_the_pieces() {
        let pieces = [
            Piece {
                start: 0,
                count: 6,
                block: 0,
                first_index: 10,
                vertex_offset: 0,
            },
            Piece {
                start: 6,
                count: 9,
                block: 1,
                first_index: 0,
                vertex_offset: 2,
            },
        ];
        let got: Vec<_> = run_pieces(&pieces, 3, 9).collect();
        assert_eq!(got, [(0, 13, 3, 0), (1, 0, 6, 2)]);
        assert_eq!(run_pieces(&pieces, 15, 3).count(), 0);
    }

    #[test]
    fn limits_from_the_allocation_size() {
        let l = BlockLimits::new(1200, 12).unwrap();
        assert_eq!((l.vertices, l.indices), (100, 300));
        assert!(
            BlockLimits::new(24, 12).is_none(),
            "two vertices: no triangle fits"
        );
    }

    /// `Write` through the one-item-at-a-time defaults of `Sink`.
    struct OneByOne<'t, 'a>(Write<'t, 'a>);

    impl Sink for OneByOne<'_, '_> {
        fn vertex(&mut self, block: usize, at: usize, object: &ObjectData, v: usize) {
            self.0.vertex(block, at, object, v);
        }
        fn index(&mut self, block: usize, at: usize, value: u32) {
            self.0.index(block, at, value);
        }
    }

    #[test]
    fn whole_arrays_are_written_as_one_item_at_a_time() {
        // Past `PARALLEL_ITEMS`, so that the copies are split over the cores; two objects in
        // one block (the second at an offset), one with colours and one without.
        let (positions, indices) = strip(PARALLEL_ITEMS + 7);
        let normals: Vec<[f32; 3]> = positions.iter().map(|p| [p[1], p[0], 1.0]).collect();
        let colors: Vec<[f32; 3]> = positions.iter().map(|p| [0.5, p[0], p[1]]).collect();
        let object = |colors: Option<&'static [[f32; 3]]>, turn: Turn| ObjectData {
            positions: Box::leak(positions.clone().into_boxed_slice()),
            normals: Some(Box::leak(normals.clone().into_boxed_slice())),
            colors,
            indices: Box::leak(indices.clone().into_boxed_slice()),
            draws: vec![0..indices.len() - 3, indices.len() - 3..indices.len()],
            turn,
        };
        let colors: &'static [[f32; 3]] = Box::leak(colors.into_boxed_slice());
        let objects = [object(Some(colors), same), object(None, rotated)];
        let limits = BlockLimits {
            vertices: 1 << 30,
            indices: 1 << 30,
        };
        let layout = plan(&objects, limits);
        assert_eq!(layout.blocks.len(), 1);
        let b = layout.blocks[0];
        let write = |one_by_one: bool| {
            let mut data = (
                vec![[f32::NAN; 3]; b.vertices],
                vec![[f32::NAN; 3]; b.vertices],
                vec![[f32::NAN; 3]; b.vertices],
                vec![u32::MAX; b.indices],
            );
            let mut targets = [BlockTarget {
                positions: &mut data.0,
                normals: Some(&mut data.1),
                colors: Some(&mut data.2),
                indices: &mut data.3,
            }];
            let mut sink = Write {
                targets: &mut targets,
            };
            let filled = if one_by_one {
                walk(&objects, limits, &mut OneByOne(sink))
            } else {
                walk(&objects, limits, &mut sink)
            };
            assert_eq!(filled, layout);
            let bits = |v: &[[f32; 3]]| v.iter().map(|x| x.map(f32::to_bits)).collect::<Vec<_>>();
            (bits(&data.0), bits(&data.1), bits(&data.2), data.3)
        };
        let whole = write(false);
        assert_eq!(whole, write(true));
        // Every slot written: the second object's colours are zeros, its triangles rotated
        // (its indices its own: the draw adds its vertex offset).
        assert!(!whole.3.contains(&u32::MAX));
        assert_eq!(whole.2[b.vertices - 1], [0; 3]);
        let second = indices.len();
        assert_eq!(whole.3[second..second + 3], [2, 0, 1]);
    }
}
