//! The scene a bare model file is drawn in (`gouraud render MODEL`, `probe`, `bench`, `report`
//! and `gouraud-view MODEL`: one function for all): the camera looks at the centre of the
//! model's bounding box from the front (+z) and a little above, far enough for the bounding
//! sphere to fill 90% of a 45° view; one white point light above and to the right of the
//! camera, moving with it (camera space); the file's materials (or the scene format's
//! defaults); smooth shading with the file's normals (generated where it has none); 800x600
//! on black. `render::model_scene` loads the file and frames it.

use std::path::Path;

use glam::DVec3;

use super::{
    Camera, Cull, Geometry, Light, LightSpace, MaterialOverride, NormalSource, Object, Output,
    Projection, Scene, Shading, ShadingMode, SpecularModel, Terms,
};

const FOVY_DEG: f64 = 45.0;

/// The default scene of the model at `path` whose drawn positions lie in the box `lo..hi`
/// (finite, `lo <= hi`); its one object's model matrix is the identity.
pub fn model_scene(path: &Path, lo: DVec3, hi: DVec3) -> Scene {
    let centre = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-6);
    let distance = radius / (0.9 * (FOVY_DEG.to_radians() / 2.0).sin());
    Scene {
        source: Some(path.to_path_buf()),
        ambient: DVec3::splat(0.2),
        output: Output {
            width: 800,
            height: 600,
            background: DVec3::ZERO,
        },
        camera: Camera {
            eye: centre + DVec3::new(0.0, 0.25, 1.0).normalize() * distance,
            target: centre,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg: FOVY_DEG },
            near: (distance - 2.0 * radius).max(distance * 1e-3),
            far: distance + 2.0 * radius,
        },
        shading: Shading {
            mode: ShadingMode::Smooth,
            normals: NormalSource::File,
            crease_angle_deg: 180.0,
            cull: Cull::Back,
            terms: Terms::ALL,
            specular: SpecularModel::Phong,
            two_sided: false,
        },
        // Relative to the camera, so it scales with the model too.
        lights: vec![Light::point(
            DVec3::new(distance, distance, 0.0),
            LightSpace::Camera,
            DVec3::ONE,
        )],
        objects: vec![Object {
            geometry: Geometry::Mesh(path.to_path_buf()),
            translate: DVec3::ZERO,
            rotate_deg: DVec3::ZERO,
            scale: DVec3::ONE,
            material: MaterialOverride::default(),
        }],
        strict: false,
    }
}
