//! A tree of nested cones over the unit normals at one crowded position, for the crease-angle
//! sums of `smooth`.

use glam::DVec3;

use super::smooth::Sum;

/// The unit normals of the faces at one crowded position, with their weights, in a tree of
/// nested cones, so that "the weighted sum of the normals within the crease angle of o"
/// visits whole subtrees instead of every face: O(log n) cones for a fan, not n faces.
///
/// The faces it sums are exactly those the one-by-one test `o.dot(n) >= min_dot` takes: a
/// cone is taken or left whole only when its bounds clear `min_dot` by `SLACK`, far more than
/// the rounding in the bounds; nearer than that, its faces are tested one by one. Only the
/// order of the additions differs.
pub(super) struct CapTree {
    /// The faces, reordered so that each node's are contiguous.
    items: Vec<(DVec3, f64)>,
    /// nodes[0] is the root.
    nodes: Vec<CapNode>,
}

struct CapNode {
    /// items[start..end].
    start: usize,
    end: usize,
    /// The indices of the two halves; None for a leaf.
    children: Option<(usize, usize)>,
    /// The cone's axis (unit) and the cosine and sine of its half-angle: every normal below
    /// is within that angle of the axis.
    axis: DVec3,
    cos_radius: f64,
    sin_radius: f64,
    sum: Sum,
}

impl CapTree {
    /// Positions shared by at most this many faces are summed one by one (every ordinary
    /// mesh: even a UV sphere's poles of 64 slices): the tree pays only where many faces
    /// meet.
    pub(super) const MIN_FACES: usize = 64;
    const LEAF: usize = 8;
    /// In dot-product units; the bounds' rounding is below 1e-14.
    const SLACK: f64 = 1e-9;

    pub(super) fn new(items: Vec<(DVec3, f64)>) -> Self {
        let mut tree = CapTree {
            items,
            nodes: Vec::new(),
        };
        let n = tree.items.len();
        tree.build(0, n);
        tree
    }

    /// Builds the node for items[start..end] (and below); returns its index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let items = &mut self.items[start..end];
        let mut sum = Sum::default();
        let mut mean = DVec3::ZERO;
        let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
        for &(n, w) in items.iter() {
            sum.add(n, w);
            mean += n;
            lo = lo.min(n);
            hi = hi.max(n);
        }
        let axis = mean.try_normalize().unwrap_or(items[0].0);
        // The angle from atan2, accurate even when tiny (a cosine near 1 is not); padded
        // for the rounding of the unit vectors.
        let radius = items
            .iter()
            .map(|&(n, _)| angle_between(axis, n))
            .fold(0.0, f64::max);
        let radius = (radius + 1e-12).min(std::f64::consts::PI);
        let index = self.nodes.len();
        self.nodes.push(CapNode {
            start,
            end,
            children: None,
            axis,
            cos_radius: radius.cos(),
            sin_radius: radius.sin(),
            sum,
        });
        if end - start > Self::LEAF {
            // Split at the median along the widest coordinate (the first of equal ones).
            let k = (hi - lo).max_position();
            let mid = items.len() / 2;
            items.select_nth_unstable_by(mid, |a, b| a.0[k].total_cmp(&b.0[k]));
            let left = self.build(start, start + mid);
            let right = self.build(start + mid, end);
            self.nodes[index].children = Some((left, right));
        }
        index
    }

    /// The weighted sum of the normals n with `o.dot(n) >= min_dot`.
    pub(super) fn within(&self, o: DVec3, min_dot: f64) -> Sum {
        let mut sum = Sum::default();
        let mut stack = vec![0];
        while let Some(i) = stack.pop() {
            let node = &self.nodes[i];
            // With alpha the angle from o to the axis and r the cone's half-angle, the dots
            // below lie in [cos(min(alpha + r, pi)), cos(max(alpha - r, 0))].
            let (cos_a, sin_a) = (o.dot(node.axis), o.cross(node.axis).length());
            let (cos_r, sin_r) = (node.cos_radius, node.sin_radius);
            let lowest = if cos_a <= -cos_r {
                -1.0 // alpha + r >= pi
            } else {
                cos_a * cos_r - sin_a * sin_r
            };
            let highest = if cos_a >= cos_r {
                1.0 // alpha <= r
            } else {
                cos_a * cos_r + sin_a * sin_r
            };
            if lowest >= min_dot + Self::SLACK {
                sum.vector += node.sum.vector;
                sum.weight += node.sum.weight;
            } else if highest < min_dot - Self::SLACK {
                // No normal here is within the angle.
            } else if let Some((left, right)) = node.children {
                stack.push(right);
                stack.push(left);
            } else {
                for &(n, w) in &self.items[node.start..node.end] {
                    if o.dot(n) >= min_dot {
                        sum.add(n, w);
                    }
                }
            }
        }
        sum
    }
}

/// The angle between two unit vectors, accurate near 0 and 180 degrees (unlike acos).
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::normals::CREASE_TOLERANCE;

    /// A deterministic generator for the tree tests (SplitMix64).
    fn unit_random(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The sum `CapTree::within` stands for, one face at a time.
    fn brute_within(items: &[(DVec3, f64)], o: DVec3, min_dot: f64) -> Sum {
        let mut sum = Sum::default();
        for &(n, w) in items {
            if o.dot(n) >= min_dot {
                sum.add(n, w);
            }
        }
        sum
    }

    #[test]
    fn the_cap_tree_sums_the_same_faces_as_one_by_one() {
        let mut state = 7;
        let mut rnd = || unit_random(&mut state);
        // Normals spread over the sphere, clustered in a cone, repeated exactly, opposite,
        // and on a circle (a fan), each with a distinct weight, so that a face taken or left
        // wrongly changes the summed weight by at least 0.1.
        let mut sets: Vec<Vec<DVec3>> = Vec::new();
        let sphere = |r: &mut dyn FnMut() -> f64| {
            let z = 2.0 * r() - 1.0;
            let a = std::f64::consts::TAU * r();
            let s = (1.0 - z * z).sqrt();
            DVec3::new(s * a.cos(), s * a.sin(), z)
        };
        sets.push((0..500).map(|_| sphere(&mut rnd)).collect());
        sets.push(
            (0..300)
                .map(|_| (DVec3::Z + 0.05 * sphere(&mut rnd)).normalize())
                .collect(),
        );
        sets.push(vec![DVec3::X; 200]);
        sets.push(
            (0..200)
                .map(|i| if i % 2 == 0 { DVec3::Y } else { -DVec3::Y })
                .collect(),
        );
        sets.push(
            (0..400)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 400.0;
                    DVec3::new(a.cos(), a.sin(), 1.0).normalize()
                })
                .collect(),
        );
        for normals in sets {
            let items: Vec<(DVec3, f64)> = normals.iter().map(|&n| (n, 0.1 + rnd())).collect();
            let tree = CapTree::new(items.clone());
            for crease in [0.0, 1e-6, 0.5, 10.0, 30.0, 60.0, 89.0, 90.0, 135.0, 179.9] {
                let min_dot = f64::cos(crease * std::f64::consts::PI / 180.0) - CREASE_TOLERANCE;
                // Queries from the faces' own normals (as the smoother asks) and elsewhere.
                let queries = normals
                    .iter()
                    .copied()
                    .step_by(7)
                    .chain([DVec3::Z, -DVec3::X]);
                for o in queries {
                    let (got, want) = (tree.within(o, min_dot), brute_within(&items, o, min_dot));
                    assert!(
                        (got.weight - want.weight).abs() < 1e-9,
                        "crease {crease}: weight {} vs {}",
                        got.weight,
                        want.weight
                    );
                    assert!((got.vector - want.vector).length() < 1e-9 * (1.0 + want.weight));
                }
            }
        }
    }
}
