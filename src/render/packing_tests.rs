//! Tests of `render::packing`.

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
            let count: u32 = d.iter().map(|p| p.count).sum();
            run_pieces(d, 0, count)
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
    assert_eq!(layout.draws[1][0][0].vertex_offset, 6);
    assert_eq!(layout.draws[0][1][0].first_index, 6);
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
        layout.draws[1][0][0].block, 1,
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

/// `Write` one item at a time: its `vertex` and `index` for each vertex and index.
struct OneByOne<'t, 'a>(Write<'t, 'a>);

impl Sink for OneByOne<'_, '_> {
    fn vertex(&mut self, block: usize, at: usize, object: &ObjectData, v: usize) {
        self.0.vertex(block, at, object, v);
    }
    fn index(&mut self, block: usize, at: usize, value: u32) {
        self.0.index(block, at, value);
    }
    fn vertices(&mut self, block: usize, at: usize, object: &ObjectData) {
        for v in 0..object.positions.len() {
            self.vertex(block, at + v, object, v);
        }
    }
    fn triangles(&mut self, block: usize, at: usize, indices: &[u32], turn: Turn) {
        for (i, tri) in indices.chunks_exact(3).enumerate() {
            for (k, v) in turn([tri[0], tri[1], tri[2]]).into_iter().enumerate() {
                self.index(block, at + 3 * i + k, v);
            }
        }
    }
}

#[test]
fn whole_arrays_are_written_as_one_item_at_a_time() {
    // Past `MIN_PER_PIECE` a piece, so that the copies are split over the cores;
    // two objects in
    // one block (the second at an offset), one with colours and one without.
    let (positions, indices) = strip(4 * crate::mesh::pages::MIN_PER_PIECE + 7);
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
