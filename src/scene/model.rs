//! The scene a bare model file is drawn in (`gouraud render MODEL`, `probe`, `bench`, `report`
//! and `gouraud-view MODEL`: one function for all): the camera looks at the centre of the
//! model's bounding box from the front (+z) and a little above, far enough for the bounding
//! sphere to fill 90% of a 45° view; one white point light above and to the right of the
//! camera, moving with it (camera space); the file's materials (or the scene format's
//! defaults); smooth shading with the file's normals (generated where it has none); 800x600
//! on black. `render::model_scene` loads the file and frames it.
//!
//! `Framing` changes the camera of that scene (`gouraud render MODEL --up z --azimuth 30
//! --fit box`): the up axis, the direction it looks from, how it fits the model (the
//! bounding sphere, the default, which frames the model from every direction a turntable
//! or the viewer's orbit takes; or the bounding box as seen from the camera, as f3d does,
//! which fills the picture), the margin it leaves and a zoom.

use std::path::Path;

use glam::DVec3;

use super::{
    Camera, Cull, Geometry, Light, LightSpace, MaterialOverride, NormalSource, Object, Output,
    Projection, Scene, Shading, ShadingMode, SpecularModel, Terms,
};

const FOVY_DEG: f64 = 45.0;

/// The model's axis that points up in the picture, and with it the side it is seen from
/// (azimuth 0): +z with y up (the OpenGL convention), -y with z up (Blender's front view),
/// and so on, always with the third axis pointing right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    /// +x up.
    X,
    /// +y up (OpenGL's).
    Y,
    /// +z up (Blender's).
    Z,
    /// -x up.
    NegX,
    /// -y up.
    NegY,
    /// -z up.
    NegZ,
}

impl UpAxis {
    /// (up, front): the camera looks from `front` towards the centre at azimuth 0 and no
    /// elevation; `up x front`, the remaining axis, points to the picture's right.
    pub fn axes(self) -> (DVec3, DVec3) {
        match self {
            UpAxis::Y => (DVec3::Y, DVec3::Z),
            UpAxis::Z => (DVec3::Z, DVec3::NEG_Y),
            UpAxis::X => (DVec3::X, DVec3::Y),
            UpAxis::NegY => (DVec3::NEG_Y, DVec3::NEG_Z),
            UpAxis::NegZ => (DVec3::NEG_Z, DVec3::Y),
            UpAxis::NegX => (DVec3::NEG_X, DVec3::NEG_Y),
        }
    }
}

/// How the model is fitted to the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fit {
    /// The bounding sphere fills `1 - 2 margin` of the view's height: the same size from
    /// every direction (a turntable's frames, the viewer's orbit keep the model in view).
    Sphere,
    /// The bounding box's eight corners, as the camera sees them, fill `1 - 2 margin` of the
    /// view's width or height, whichever is reached first (f3d's framing: the picture
    /// filled).
    Box,
}

/// The camera of a bare model's scene. `Framing::default()` is the scene `scene_around`
/// makes, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// Which of the model's axes points up in the picture.
    pub up: UpAxis,
    /// Degrees about the up axis from the front, positive towards the right.
    pub azimuth_deg: f64,
    /// Degrees above the plane normal to the up axis, in (-90, 90); None: the default,
    /// atan(1/4) (about 14°: "a little above").
    pub elevation_deg: Option<f64>,
    /// By its bounding sphere or its bounding box.
    pub fit: Fit,
    /// The fraction of the view's height (and width, with `Fit::Box`) left free on each
    /// side, in [0, 0.5).
    pub margin: f64,
    /// The camera's distance divided by this (> 0): 2 is twice as close.
    pub zoom: f64,
}

impl Default for Framing {
    fn default() -> Framing {
        Framing {
            up: UpAxis::Y,
            azimuth_deg: 0.0,
            elevation_deg: None,
            fit: Fit::Sphere,
            margin: DEFAULT_MARGIN,
            zoom: 1.0,
        }
    }
}

/// The bounding sphere fills 90 % of the view's height.
pub const DEFAULT_MARGIN: f64 = 0.05;

impl Framing {
    /// The unit vector from the model's centre towards the camera.
    fn direction(&self) -> DVec3 {
        let (up, front) = self.up.axes();
        let right = up.cross(front);
        // Exactly the vector the default scene always had when nothing is changed.
        if self.elevation_deg.is_none() && self.azimuth_deg == 0.0 {
            return (front * 1.0 + up * 0.25).normalize();
        }
        let elevation = self
            .elevation_deg
            .map_or_else(|| 0.25f64.atan(), f64::to_radians);
        let azimuth = self.azimuth_deg.to_radians();
        let level = front * azimuth.cos() + right * azimuth.sin();
        (level * elevation.cos() + up * elevation.sin()).normalize()
    }

    /// The camera's distance from the centre for the box `lo..hi` seen along `direction` in
    /// a view of `aspect` (width / height), before the zoom.
    fn fit_distance(&self, lo: DVec3, hi: DVec3, direction: DVec3, aspect: f64) -> f64 {
        let half_fovy = FOVY_DEG.to_radians() / 2.0;
        let fill = 1.0 - 2.0 * self.margin;
        let radius = ((hi - lo).length() / 2.0).max(1e-6);
        match self.fit {
            Fit::Sphere => radius / (fill * half_fovy.sin()),
            Fit::Box => {
                let (up, _) = self.up.axes();
                let right = up.cross(direction).normalize();
                let view_up = direction.cross(right);
                let tan_y = fill * half_fovy.tan();
                let tan_x = tan_y * aspect;
                let centre = (lo + hi) / 2.0;
                let mut distance: f64 = 0.0;
                for i in 0..8 {
                    let corner = DVec3::new(
                        if i & 1 == 0 { lo.x } else { hi.x },
                        if i & 2 == 0 { lo.y } else { hi.y },
                        if i & 4 == 0 { lo.z } else { hi.z },
                    ) - centre;
                    // The corner at depth (distance - towards) in front of the camera
                    // projects inside the view when |x| / depth <= tan_x and likewise y.
                    let towards = corner.dot(direction);
                    distance = distance
                        .max(towards + corner.dot(right).abs() / tan_x)
                        .max(towards + corner.dot(view_up).abs() / tan_y);
                }
                // A flat box seen edge on has no extent: as far as the sphere fit would be.
                if distance > 0.0 {
                    distance
                } else {
                    radius / (fill * half_fovy.sin())
                }
            }
        }
    }
}

/// The default scene of the model at `path` whose drawn positions lie in the box `lo..hi`
/// (finite, `lo <= hi`); its one object's model matrix is the identity.
pub fn scene_around(path: &Path, lo: DVec3, hi: DVec3) -> Scene {
    let mut scene = Scene {
        source: Some(path.to_path_buf()),
        ambient: DVec3::splat(0.2),
        output: Output {
            width: 800,
            height: 600,
            background: DVec3::ZERO,
        },
        // Set by `frame`.
        camera: Camera {
            eye: DVec3::Z,
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg: FOVY_DEG },
            near: 0.5,
            far: 2.0,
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
        // Set by `frame`.
        lights: Vec::new(),
        objects: vec![Object {
            geometry: Geometry::Mesh(path.to_path_buf()),
            translate: DVec3::ZERO,
            rotate_deg: DVec3::ZERO,
            scale: DVec3::ONE,
            material: MaterialOverride::default(),
        }],
        strict: false,
        allow_outside: false,
    };
    frame(&mut scene, lo, hi, &Framing::default());
    scene
}

/// Points the camera of a bare model's `scene` (as `scene_around` made it, its output size
/// as it will be drawn) at the box `lo..hi` as `framing` says, and puts its light above and
/// to the right of the camera at the camera's distance (camera space: it moves with the
/// camera and scales with the model).
pub fn frame(scene: &mut Scene, lo: DVec3, hi: DVec3, framing: &Framing) {
    let centre = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-6);
    let direction = framing.direction();
    let aspect = scene.output.width as f64 / scene.output.height.max(1) as f64;
    let distance = framing.fit_distance(lo, hi, direction, aspect) / framing.zoom;
    scene.camera = Camera {
        eye: centre + direction * distance,
        target: centre,
        up: framing.up.axes().0,
        projection: Projection::Perspective { fovy_deg: FOVY_DEG },
        near: (distance - 2.0 * radius).max(distance * 1e-3),
        far: distance + 2.0 * radius,
    };
    scene.lights = vec![Light::point(
        DVec3::new(distance, distance, 0.0),
        LightSpace::Camera,
        DVec3::ONE,
    )];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_framing_is_the_bounding_sphere_one_bit_for_bit() {
        let (lo, hi) = (DVec3::new(-1.0, -2.0, 0.5), DVec3::new(3.0, 1.0, 2.0));
        let scene = scene_around(Path::new("m.obj"), lo, hi);
        let radius = (hi - lo).length() / 2.0;
        let distance = radius / (0.9 * (45f64.to_radians() / 2.0).sin());
        let eye = (lo + hi) / 2.0 + DVec3::new(0.0, 0.25, 1.0).normalize() * distance;
        assert_eq!(scene.camera.eye, eye);
        assert_eq!(
            scene.camera.near,
            (distance - 2.0 * radius).max(distance * 1e-3)
        );
        assert_eq!(scene.camera.far, distance + 2.0 * radius);
        assert_eq!(
            scene.lights[0].position,
            DVec3::new(distance, distance, 0.0)
        );
    }

    #[test]
    fn a_cube_seen_from_the_front_fills_the_fraction_the_margin_leaves() {
        // A cube of half side h, seen straight from the front: its near face, at depth
        // d - h, spans +-h, so h / (d - h) = fill * tan(fovy / 2).
        let h = 2.0;
        let (lo, hi) = (DVec3::splat(-h), DVec3::splat(h));
        let mut scene = scene_around(Path::new("m.obj"), lo, hi);
        let framing = Framing {
            fit: Fit::Box,
            elevation_deg: Some(0.0),
            margin: 0.1,
            ..Framing::default()
        };
        frame(&mut scene, lo, hi, &framing);
        let d = h + h / (0.8 * (22.5f64).to_radians().tan());
        assert!((scene.camera.eye - DVec3::new(0.0, 0.0, d)).length() < 1e-12);
        // z up: seen from -y.
        frame(
            &mut scene,
            lo,
            hi,
            &Framing {
                up: UpAxis::Z,
                ..framing
            },
        );
        assert!((scene.camera.eye - DVec3::new(0.0, -d, 0.0)).length() < 1e-12);
        assert_eq!(scene.camera.up, DVec3::Z);
        // Azimuth 90: from the right (+x).
        frame(
            &mut scene,
            lo,
            hi,
            &Framing {
                azimuth_deg: 90.0,
                ..framing
            },
        );
        assert!((scene.camera.eye - DVec3::new(d, 0.0, 0.0)).length() < 1e-12);
    }
}
