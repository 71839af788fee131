//! Per-frame cluster culling for the batch renderer: a cluster of triangles is not drawn when
//! it is wholly back-facing (its normal cone faces away from the eye with a safety margin,
//! see `facing_margin`) or wholly outside the view volume. Both tests are conservative: a
//! skipped cluster would have produced no fragment, so the image is the one the whole mesh
//! gives, bit for bit.
//!
//! `SceneClusters` is what a renderer keeps of it: the batch renderer (turntables, `gouraud
//! bench`) and the viewer's panes cull with it each frame.

use glam::{DMat3, DMat4, DVec3, DVec4};

use super::gpu_scene::SceneGpu;
use super::prepare::PreparedScene;
use crate::mesh::cache_order::{Cluster, cluster_mesh};
use crate::vk::{Gpu, VkError};

/// The clusters of a scene uploaded in cluster order, and what culling them needs of the
/// device: per frame, `visible_runs` gives the runs of each draw worth drawing.
pub struct SceneClusters {
    draws: Vec<DrawClusters>,
    /// The device's subPixelPrecisionBits (the culling margin, `facing_margin`).
    subpixel_bits: u32,
}

impl SceneClusters {
    /// Reorders every mesh of `prepared` into clusters (`cluster_scene`) for frames on `gpu`.
    pub fn order(prepared: &mut PreparedScene, gpu: &Gpu) -> SceneClusters {
        SceneClusters {
            draws: cluster_scene(prepared),
            subpixel_bits: gpu.info().limits.sub_pixel_precision_bits,
        }
    }

    /// Refuses a `scene` on the device whose draws are not the ones these clusters were
    /// made for (a frame would silently leave draws out).
    pub fn check(&self, scene: &SceneGpu) -> Result<(), VkError> {
        if self.draws.len() == scene.draws().len() {
            return Ok(());
        }
        Err(VkError::Internal(format!(
            "{} draws clustered, {} on the device",
            self.draws.len(),
            scene.draws().len()
        )))
    }

    /// Per draw, the runs (first index relative to the draw, index count) of clusters that
    /// may be visible with `prepared`'s current camera at its size: `prepared` is the scene
    /// the clusters were ordered from, in any mesh order (only its matrices are read).
    pub fn visible_runs(&self, prepared: &PreparedScene) -> Vec<Vec<(u32, u32)>> {
        let cull_back = prepared.cull_back;
        let views: Vec<ObjectView> = prepared
            .objects
            .iter()
            .map(|o| {
                ObjectView::new(
                    &o.model_view,
                    &prepared.projection,
                    (prepared.width, prepared.height),
                    self.subpixel_bits,
                )
            })
            .collect();
        self.draws
            .iter()
            .map(|d| {
                let view = &views[d.object];
                let mut runs: Vec<(u32, u32)> = Vec::new();
                for c in d.clusters.iter().filter(|c| view.may_draw(c, cull_back)) {
                    match runs.last_mut() {
                        Some((first, count)) if *first + *count == c.first_index => {
                            *count += c.index_count
                        }
                        _ => runs.push((c.first_index, c.index_count)),
                    }
                }
                runs
            })
            .collect()
    }
}

/// The clusters of one draw (a material group of one object), relative to the draw's first
/// index.
struct DrawClusters {
    /// Index of the object in the prepared scene.
    pub object: usize,
    pub clusters: Vec<Cluster>,
}

/// Reorders every mesh of `prepared` into clusters (the same triangles, in another order,
/// with border vertices duplicated) and returns, per draw (object, then material group), its
/// clusters.
fn cluster_scene(prepared: &mut PreparedScene) -> Vec<DrawClusters> {
    let mut draws = Vec::new();
    for (index, object) in prepared.objects.iter_mut().enumerate() {
        let (mesh, clusters) = cluster_mesh(std::mem::take(&mut object.mesh));
        object.mesh = mesh;
        for group in &object.mesh.groups {
            let range = group.first_index..group.first_index + group.index_count;
            draws.push(DrawClusters {
                object: index,
                clusters: clusters
                    .iter()
                    .filter(|c| range.contains(&c.first_index))
                    .map(|c| Cluster {
                        first_index: c.first_index - group.first_index,
                        ..c.clone()
                    })
                    .collect(),
            });
        }
    }
    draws
}

/// What one object's clusters are tested against in one frame, in object space.
struct ObjectView {
    /// The eye in object space, homogeneous: (position, 1) for a perspective camera,
    /// (direction towards the viewer, 0) for an orthographic one. A triangle with normal n
    /// (from its counter-clockwise winding) through point p faces the viewer iff
    /// dot(n, eye.xyz - eye.w * p) > 0, in any space an affine map takes to eye space; the
    /// mirror sign is undone by the index swap the upload makes for mirrored objects.
    eye: Option<DVec4>,
    /// The eye point (even for an orthographic camera), for the error bound.
    eye_point: DVec3,
    /// An upper bound of the condition number of the model's linear part: how much a
    /// non-uniform scale can distort angles, for the error bound.
    condition: f64,
    /// Largest stretch of the model-view's linear part, to bound a sphere in eye space.
    max_scale: f64,
    /// Pixels per eye-space unit at depth 1 (perspective) or at any depth (orthographic),
    /// the smaller of the two axes.
    pixels_per_unit: f64,
    orthographic: bool,
    /// The device's vertex snapping step, in pixels.
    snap_px: f64,
    model_view: DMat4,
    /// The six planes of the view volume in eye space, normalised (inside: >= 0).
    planes: [DVec4; 6],
}

impl ObjectView {
    fn new(
        model_view: &DMat4,
        projection: &DMat4,
        (width, height): (u32, u32),
        subpixel_bits: u32,
    ) -> ObjectView {
        let linear = DMat3::from_mat4(*model_view);
        let det = linear.determinant();
        let inverse = model_view.inverse();
        let invertible = det.is_finite()
            && det.abs() > 1e-300
            && inverse.to_cols_array().iter().all(|v| v.is_finite());
        let orthographic = projection.row(3) == DVec4::new(0.0, 0.0, 0.0, 1.0);
        let eye_eye = if orthographic { DVec4::Z } else { DVec4::W };
        let (smallest, largest) = singular_values(&linear);
        let condition = if invertible && smallest > 0.0 {
            largest / smallest
        } else {
            f64::INFINITY
        };
        let eye_point = (inverse * DVec4::new(0.0, 0.0, 0.0, 1.0)).truncate();
        // Vulkan clip volume: -w <= x <= w, -w <= y <= w, 0 <= z <= w.
        let [x, y, z, w] = [0, 1, 2, 3].map(|i| projection.row(i));
        let planes = [w + x, w - x, w + y, w - y, z, w - z].map(|p| {
            let len = p.truncate().length();
            if len > 0.0 && len.is_finite() {
                p / len
            } else {
                // No usable plane: keep everything on its inside.
                DVec4::new(0.0, 0.0, 0.0, 1.0)
            }
        });
        ObjectView {
            eye: invertible.then(|| inverse * eye_eye),
            eye_point,
            condition,
            max_scale: largest,
            pixels_per_unit: (projection.x_axis.x.abs() * width as f64 / 2.0)
                .min(projection.y_axis.y.abs() * height as f64 / 2.0),
            orthographic,
            snap_px: 0.5f64.powi(subpixel_bits.min(16) as i32),
            model_view: *model_view,
            planes,
        }
    }

    /// False only when no triangle of the cluster can produce a fragment.
    fn may_draw(&self, c: &Cluster, cull_back: bool) -> bool {
        !(self.outside_view(c) || (cull_back && self.back_facing(c)))
    }

    /// The cluster's sphere lies wholly outside one plane of the view volume.
    fn outside_view(&self, c: &Cluster) -> bool {
        let center = self.model_view * DVec4::from((c.center, 1.0));
        let radius = c.radius * self.max_scale;
        // Relative and absolute slack for the f32 transform on the device.
        let slack = 1e-5 * (radius + center.truncate().length()) + 1e-9;
        if !(center.is_finite() && radius.is_finite()) {
            return false;
        }
        self.planes
            .iter()
            .any(|p| p.dot(center) < -(radius + slack))
    }

    /// Every triangle of the cluster faces away from the eye by more than `facing_margin`.
    fn back_facing(&self, c: &Cluster) -> bool {
        let (Some(eye), Some(cone)) = (self.eye, c.cone) else {
            return false;
        };
        let distance = (self.eye_point - c.center).length() + c.radius;
        // The thinnest triangle's thickness in pixels, at most: in eye space at least
        // thickness / condition of the distance's share (the scales cancel but for the
        // condition), seen at depth at most that distance.
        let depth = if self.orthographic { 1.0 } else { distance };
        let thickness_px = c.thickness * self.pixels_per_unit / (self.condition * depth);
        let margin = facing_margin(
            distance,
            c.thickness,
            self.condition,
            self.snap_px / thickness_px,
        );
        if !margin.is_finite() {
            return false;
        }
        if eye.w == 0.0 {
            // Orthographic: every triangle sees the viewer along one direction d; all face
            // away when the angle between the cone's axis and d exceeds 90 degrees plus the
            // cone's half-angle.
            let d = eye.truncate();
            let Some(d) = d.try_normalize() else {
                return false;
            };
            let angle = cone.axis.dot(d).clamp(-1.0, 1.0).acos();
            return angle > std::f64::consts::FRAC_PI_2 + cone.half_angle + margin;
        }
        // Perspective: for a triangle with unit normal n (within the cone) through p,
        // dot(n, eye - p) = dot(n, v) + dot(n, centre - p) <= |v| cos(angle(axis, v) -
        // half_angle) + plane_offset, with v = eye - centre; negative when that angle exceeds
        // 90 degrees + asin(plane_offset / |v|).
        let v = eye.truncate() / eye.w - c.center;
        let len = v.length();
        let outside = len > c.plane_offset.max(0.0);
        if !outside || !len.is_finite() {
            return false;
        }
        let angle = (cone.axis.dot(v) / len).clamp(-1.0, 1.0).acos();
        let spread = (c.plane_offset / len).clamp(-1.0, 1.0).asin();
        angle > std::f64::consts::FRAC_PI_2 + cone.half_angle + spread + margin
    }
}

/// The smallest and largest singular values of `m`: the square roots of the extreme
/// eigenvalues of the symmetric m^T m, in closed form (Smith's trigonometric method). The
/// largest is rounded up a little, the smallest down, so that both stay bounds.
fn singular_values(m: &DMat3) -> (f64, f64) {
    let a = m.transpose() * *m;
    let (a11, a22, a33) = (a.x_axis.x, a.y_axis.y, a.z_axis.z);
    let (a12, a13, a23) = (a.y_axis.x, a.z_axis.x, a.z_axis.y);
    let p1 = a12 * a12 + a13 * a13 + a23 * a23;
    let (low, high) = if p1 == 0.0 {
        (a11.min(a22).min(a33), a11.max(a22).max(a33))
    } else {
        let q = (a11 + a22 + a33) / 3.0;
        let p2 = (a11 - q).powi(2) + (a22 - q).powi(2) + (a33 - q).powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let b = (a - DMat3::from_diagonal(DVec3::splat(q))) * (1.0 / p);
        let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        let high = q + 2.0 * p * phi.cos();
        let low = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
        (low, high)
    };
    let slack = 1e-12 * high.abs();
    ((low - slack).max(0.0).sqrt(), (high + slack).sqrt())
}

/// The angle (radians) by which a cluster must face away for its triangles' facing on the
/// device to be certain. Two errors move the device's window coordinates:
/// - f32 rounding, a few units in the last place (relative ~1e-7 of the distance to the
///   eye): a triangle of thickness t (2 * area / perimeter) at distance D seen at angle a
///   from edge-on has a projected area that outweighs it when sin(a) > ~1e-6 * D / t; the
///   margin takes 20 times that, times how much a non-uniform scale may bend angles;
/// - snapping to the device's subpixel grid (lavapipe decides facing before it, most GPUs
///   after), half a step per coordinate: outweighed when sin(a) > step / thickness in
///   pixels (`snap_ratio`); the margin takes 4 times that.
///
/// It is never less than 1e-3 radians.
fn facing_margin(distance: f64, thickness: f64, condition: f64, snap_ratio: f64) -> f64 {
    let proper = thickness > 0.0 && snap_ratio.is_finite();
    if !proper {
        return f64::INFINITY;
    }
    let s = (2e-5 * condition * distance / thickness).max(4.0 * snap_ratio);
    if s >= 1.0 {
        f64::INFINITY
    } else {
        s.asin().max(1e-3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::camera::{gl_to_vulkan_clip, look_at, ortho, perspective};
    use crate::mesh::{NormalOptions, finish_mesh, load_raw};
    use crate::scene::{Geometry, MaterialOverride, NormalSource};

    #[test]
    fn singular_values_of_a_rotated_scale() {
        let r = DMat3::from_rotation_y(0.7) * DMat3::from_rotation_x(-0.3);
        let m = r * DMat3::from_diagonal(DVec3::new(2.0, 0.5, 3.0)) * r.transpose();
        let (lo, hi) = singular_values(&m);
        assert!(
            (lo - 0.5).abs() < 1e-9 && (hi - 3.0).abs() < 1e-9,
            "{lo} {hi}"
        );
        let (lo, hi) = singular_values(&DMat3::from_rotation_z(1.1));
        assert!(
            (lo - 1.0).abs() < 1e-9 && (hi - 1.0).abs() < 1e-9,
            "{lo} {hi}"
        );
        let (lo, _) = singular_values(&DMat3::from_diagonal(DVec3::new(1.0, 0.0, 1.0)));
        assert_eq!(lo, 0.0);
    }

    /// A small deterministic generator (no dependency for a test).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// Every cluster the view skips for facing has, in exact f64 arithmetic on the mesh's own f32
    /// positions, only triangles facing away (perspective and orthographic, mirrored and
    /// non-uniformly scaled models); every cluster skipped as outside the view has all its
    /// vertices outside one plane of the clip volume; and neither test is vacuous.
    #[test]
    fn skipped_clusters_only_hold_back_faces() {
        let raw = load_raw(
            &Geometry::Sphere {
                stacks: 60,
                slices: 90,
            },
            &MaterialOverride::default(),
        )
        .unwrap();
        let mesh = finish_mesh(
            raw,
            Some(NormalOptions {
                source: NormalSource::File,
                crease_angle_deg: 180.0,
            }),
        )
        .unwrap();
        let (mesh, clusters) = cluster_mesh(mesh);
        let mut rng = Lcg(7);
        let (mut skipped, mut outside) = (0, 0);
        for case in 0..200 {
            let scale = DVec3::new(
                rng.range(0.3, 3.0) * if case % 3 == 0 { -1.0 } else { 1.0 },
                rng.range(0.3, 3.0),
                rng.range(0.3, 3.0),
            );
            let model = DMat4::from_translation(DVec3::new(rng.range(-1.0, 1.0), 0.0, 0.0))
                * DMat4::from_rotation_y(rng.range(0.0, 6.3))
                * DMat4::from_rotation_x(rng.range(0.0, 6.3))
                * DMat4::from_scale(scale);
            let dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize();
            let eye = dir * rng.range(2.0, 12.0);
            let view = look_at(eye, DVec3::ZERO, DVec3::Y);
            let projection = gl_to_vulkan_clip()
                * if case % 2 == 0 {
                    perspective(if case % 4 == 0 { 20.0 } else { 50.0 }, 1.5, 0.1, 100.0)
                } else {
                    ortho(-2.0, 2.0, -1.5, 1.5, 0.1, 100.0)
                };
            let model_view = view * model;
            let object = ObjectView::new(&model_view, &projection, (640, 480), 8);
            // The upload swaps the first two corners of a mirrored object's triangles.
            let mirrored = DMat3::from_mat4(model).determinant() < 0.0;
            let world = |v: u32| {
                let p = DVec3::from_array(mesh.positions[v as usize].map(f64::from));
                (model_view * DVec4::from((p, 1.0))).truncate()
            };
            for c in &clusters {
                let range = c.first_index as usize..(c.first_index + c.index_count) as usize;
                if object.outside_view(c) {
                    outside += 1;
                    // Some plane of the clip volume has every vertex outside.
                    let clip: Vec<DVec4> = mesh.indices[range.clone()]
                        .iter()
                        .map(|&v| projection * DVec4::from((world(v), 1.0)))
                        .collect();
                    let planes: [fn(DVec4) -> f64; 6] = [
                        |p| p.w + p.x,
                        |p| p.w - p.x,
                        |p| p.w + p.y,
                        |p| p.w - p.y,
                        |p| p.z,
                        |p| p.w - p.z,
                    ];
                    assert!(
                        planes.iter().any(|f| clip.iter().all(|&p| f(p) < 0.0)),
                        "case {case}: a skipped cluster is in view"
                    );
                }
                if !object.back_facing(c) {
                    continue;
                }
                skipped += 1;
                for t in mesh.indices[range].chunks_exact(3) {
                    let (a, b, cc) = if mirrored {
                        (world(t[1]), world(t[0]), world(t[2]))
                    } else {
                        (world(t[0]), world(t[1]), world(t[2]))
                    };
                    let n = (b - a).cross(cc - a);
                    // Eye space: the eye at the origin, or looking along -z.
                    let towards = if case % 2 == 0 { -a } else { DVec3::Z };
                    assert!(
                        n.dot(towards) < 0.0,
                        "case {case}: a skipped triangle faces the eye"
                    );
                }
            }
        }
        assert!(skipped > 1000, "only {skipped} clusters skipped for facing");
        assert!(
            outside > 20,
            "only {outside} clusters skipped outside the view"
        );
    }
}
