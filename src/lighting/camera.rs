//! The matrices of the spec, in f64 (column-vector convention, p' = M p), as OpenGL's
//! gluLookAt, gluPerspective and glOrtho build them, and the map from OpenGL's clip space to
//! Vulkan's. Composed in f64 and rounded to f32 once, so that geometry far from the origin
//! with the camera beside it keeps its precision. The renderer builds the projection mapped
//! to Vulkan's clip space directly (`vulkan_projection`); the OpenGL matrices and the map,
//! which it equals the product of, are built for the tests only.

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::scene::{Camera, Object, Projection};

/// gluLookAt(eye, target, up). The parser guarantees eye != target and up not parallel.
pub fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> DMat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    // Rows s, u, -f; translation -R*eye.
    DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// gluPerspective(fovy, aspect, near, far): OpenGL clip space, z in [-w, w].
#[cfg(test)]
pub fn perspective(fovy_deg: f64, aspect: f64, near: f64, far: f64) -> DMat4 {
    let half = fovy_deg.to_radians() / 2.0;
    let cot = half.cos() / half.sin();
    DMat4::from_cols(
        DVec4::new(cot / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, cot, 0.0, 0.0),
        DVec4::new(0.0, 0.0, -(far + near) / (far - near), -1.0),
        DVec4::new(0.0, 0.0, -2.0 * far * near / (far - near), 0.0),
    )
}

/// glOrtho(left, right, bottom, top, near, far).
#[cfg(test)]
pub fn ortho(left: f64, right: f64, bottom: f64, top: f64, near: f64, far: f64) -> DMat4 {
    DMat4::from_cols(
        DVec4::new(2.0 / (right - left), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 / (top - bottom), 0.0, 0.0),
        DVec4::new(0.0, 0.0, -2.0 / (far - near), 0.0),
        DVec4::new(
            -(right + left) / (right - left),
            -(top + bottom) / (top - bottom),
            -(far + near) / (far - near),
            1.0,
        ),
    )
}

/// OpenGL clip space to Vulkan's: y negated (Vulkan's framebuffer y points down; this keeps
/// PNG row 0 the top of the view) and z from [-w, w] to reverse-Z [w, 0]: the near plane at
/// depth 1, the far plane at 0 (see `vk::DEPTH_CLEAR` and `vk::DEPTH_COMPARE`, which go with
/// it). Clipping against Vulkan's 0 <= z <= w is then exactly OpenGL's -w <= z <= w, so near
/// and far clip as in OpenGL. `vulkan_projection` builds the same product directly.
#[cfg(test)]
pub fn gl_to_vulkan_clip() -> DMat4 {
    DMat4::from_cols(
        DVec4::new(1.0, 0.0, 0.0, 0.0),
        DVec4::new(0.0, -1.0, 0.0, 0.0),
        DVec4::new(0.0, 0.0, -0.5, 0.0),
        DVec4::new(0.0, 0.0, 0.5, 1.0),
    )
}

/// `gl_to_vulkan_clip() * gl_projection(camera, aspect)`, written out so that the depth
/// row has no cancellation: for a perspective camera z_clip = n (z + f) / (f - n) and
/// w = -z, so depth = z_clip / w is n / |z| to within n / f, carried with full relative
/// precision by w (f32 keeps it, where standard depth, 1 - n / |z|, rounds to 1 beyond
/// |z| = 2^25 n).
pub fn vulkan_projection(camera: &Camera, aspect: f64) -> DMat4 {
    let (n, f) = (camera.near, camera.far);
    match camera.projection {
        Projection::Perspective { fovy_deg } => {
            let half = fovy_deg.to_radians() / 2.0;
            let cot = half.cos() / half.sin();
            DMat4::from_cols(
                DVec4::new(cot / aspect, 0.0, 0.0, 0.0),
                DVec4::new(0.0, -cot, 0.0, 0.0),
                DVec4::new(0.0, 0.0, n / (f - n), -1.0),
                DVec4::new(0.0, 0.0, f * n / (f - n), 0.0),
            )
        }
        Projection::Orthographic { height } => {
            let (h, w) = (height / 2.0, height * aspect / 2.0);
            DMat4::from_cols(
                DVec4::new(1.0 / w, 0.0, 0.0, 0.0),
                DVec4::new(0.0, -1.0 / h, 0.0, 0.0),
                DVec4::new(0.0, 0.0, 1.0 / (f - n), 0.0),
                DVec4::new(0.0, 0.0, f / (f - n), 1.0),
            )
        }
    }
}

/// V: gluLookAt(eye, target, up), world to eye space.
pub fn view_matrix(camera: &Camera) -> DMat4 {
    look_at(camera.eye, camera.target, camera.up)
}

/// The OpenGL projection of the camera (aspect = width / height), before the Vulkan map.
#[cfg(test)]
pub fn gl_projection(camera: &Camera, aspect: f64) -> DMat4 {
    match camera.projection {
        Projection::Perspective { fovy_deg } => {
            perspective(fovy_deg, aspect, camera.near, camera.far)
        }
        Projection::Orthographic { height } => {
            let (h, w) = (height / 2.0, height * aspect / 2.0);
            ortho(-w, w, -h, h, camera.near, camera.far)
        }
    }
}

/// M = T * Rz * Ry * Rx * S.
pub fn model_matrix(object: &Object) -> DMat4 {
    let r = object.rotate_deg;
    DMat4::from_translation(object.translate)
        * DMat4::from_rotation_z(r.z.to_radians())
        * DMat4::from_rotation_y(r.y.to_radians())
        * DMat4::from_rotation_x(r.x.to_radians())
        * DMat4::from_scale(object.scale)
}

/// The normal matrix: the inverse transpose of the upper 3x3 of `model_view`, scaled so its
/// largest entry is 1 (the shader normalises, so only the direction matters, and the scale
/// keeps 1e-4 or 1e4 scales far from f32 overflow). None when the 3x3 is singular (a zero
/// scale): the surface then has no defined normal.
pub fn normal_matrix(model_view: &DMat4) -> Option<DMat3> {
    let m = DMat3::from_mat4(*model_view);
    // Scale-invariant singularity test: det relative to the product of column lengths.
    let lengths = m.x_axis.length() * m.y_axis.length() * m.z_axis.length();
    let det = m.determinant();
    if lengths.is_nan() || lengths <= 0.0 || !det.is_finite() || det.abs() <= lengths * 1e-12 {
        return None;
    }
    let n = m.inverse().transpose();
    let largest = n
        .to_cols_array()
        .iter()
        .fold(0.0f64, |acc, v| acc.max(v.abs()));
    if !largest.is_finite() || largest <= 0.0 {
        return None;
    }
    Some(n * (1.0 / largest))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: DMat4, b: DMat4) -> bool {
        a.abs_diff_eq(b, 1e-12)
    }

    #[test]
    fn look_at_maps_eye_to_origin_and_target_down_minus_z() {
        let v = look_at(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::Y,
        );
        let e = v * DVec4::new(1.0, 2.0, 3.0, 1.0);
        assert!(e.truncate().length() < 1e-12);
        let t = v * DVec4::new(1.0, 2.0, 0.0, 1.0);
        assert!((t.truncate() - DVec3::new(0.0, 0.0, -3.0)).length() < 1e-12);
    }

    #[test]
    fn perspective_maps_near_and_far_to_reverse_depth_1_and_0() {
        let p = gl_to_vulkan_clip() * perspective(90.0, 1.0, 0.5, 10.0);
        let near = p * DVec4::new(0.0, 0.0, -0.5, 1.0);
        let far = p * DVec4::new(0.0, 0.0, -10.0, 1.0);
        assert!((near.z / near.w - 1.0).abs() < 1e-12);
        assert!((far.z / far.w).abs() < 1e-12);
        // A point up in view is up in the image: negative Vulkan y.
        let up = p * DVec4::new(0.0, 0.25, -1.0, 1.0);
        assert!(up.y / up.w < 0.0);
    }

    #[test]
    fn vulkan_projection_is_the_mapped_gl_projection() {
        let mut camera = Camera {
            eye: DVec3::ZERO,
            target: DVec3::NEG_Z,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg: 50.0 },
            near: 0.1,
            far: 100.0,
        };
        for projection in [
            Projection::Perspective { fovy_deg: 50.0 },
            Projection::Orthographic { height: 3.0 },
        ] {
            camera.projection = projection;
            let direct = vulkan_projection(&camera, 1.5);
            let composed = gl_to_vulkan_clip() * gl_projection(&camera, 1.5);
            assert!(approx(direct, composed), "{direct:?} vs {composed:?}");
        }
    }

    #[test]
    fn reverse_z_keeps_depth_precision_with_near_1e_5_and_far_1e5() {
        // Two points 0.1% apart at distance 1000 get different f32 depths (in f32 arithmetic,
        // as the GPU computes them); with standard depth both would round to 1.0.
        let camera = Camera {
            eye: DVec3::ZERO,
            target: DVec3::NEG_Z,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg: 60.0 },
            near: 1e-5,
            far: 1e5,
        };
        let p = vulkan_projection(&camera, 1.0).as_mat4();
        let depth = |z: f32| {
            let c = p * glam::Vec4::new(0.0, 0.0, z, 1.0);
            c.z / c.w
        };
        let (a, b) = (depth(-1000.0), depth(-1001.0));
        assert!(a > b && b > 0.0, "{a} {b}");
        // n (f + z) / ((f - n) |z|) = 9.9e-9.
        assert!((a as f64 / 9.9e-9 - 1.0).abs() < 1e-5, "{a}");
    }

    #[test]
    fn normal_matrix_of_zero_scale_is_none_and_of_mirror_is_finite() {
        let mut m = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
        assert!(normal_matrix(&m).is_none());
        m = DMat4::from_scale(DVec3::new(-1.0, 1e-4, 1e4));
        let n = normal_matrix(&m).unwrap();
        // Inverse transpose of diag(-1, 1e-4, 1e4), scaled by 1e-4: diag(-1e-4, 1, 1e-8).
        let expect = DMat3::from_diagonal(DVec3::new(-1e-4, 1.0, 1e-8));
        assert!(n.abs_diff_eq(expect, 1e-15));
    }

    #[test]
    fn ortho_matches_gl_formula() {
        let o = ortho(-2.0, 2.0, -1.0, 1.0, 1.0, 3.0);
        let expect = DMat4::from_cols_array(&[
            0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -2.0, 1.0,
        ]);
        assert!(approx(o, expect));
    }
}
