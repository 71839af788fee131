//! The orbit camera: the scene's camera turned about its target's vertical axis (yaw) and
//! about its own horizontal axis (pitch), moved nearer or further (zoom), and slid in the
//! view plane (pan). All in f64; with no change applied it is exactly the scene's camera.

use glam::{DQuat, DVec3};
use gouraud::scene::{Camera, Projection};

/// The eye never comes closer than this to the vertical axis through the target (degrees),
/// where look-at with the scene's up vector would be undefined.
const POLE_MARGIN_DEG: f64 = 2.0;

#[derive(Clone, Debug)]
pub struct OrbitCamera {
    /// The scene's camera: the state "reset view" returns to.
    pub base: Camera,
    /// Degrees about `base.up` through the target, right-handed (positive turns the eye from
    /// +z towards +x when up is +y).
    pub yaw_deg: f64,
    /// Degrees about the base view's right axis; positive raises the eye.
    pub pitch_deg: f64,
    /// Distance to the target (perspective) or view height (orthographic), relative.
    pub zoom: f64,
    /// World-space offset of both eye and target.
    pub pan: DVec3,
}

impl OrbitCamera {
    pub fn new(base: Camera) -> OrbitCamera {
        OrbitCamera {
            base,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            zoom: 1.0,
            pan: DVec3::ZERO,
        }
    }

    pub fn reset(&mut self) {
        *self = OrbitCamera::new(self.base.clone());
    }

    fn up(&self) -> DVec3 {
        self.base.up.normalize()
    }

    /// The camera as turned by `extra_yaw_deg` more than `yaw_deg` (the scripted orbit).
    pub fn camera_with_yaw(&self, extra_yaw_deg: f64) -> Camera {
        let base = &self.base;
        let up = self.up();
        let offset = base.eye - base.target;
        let right = (-offset).cross(up).normalize_or_zero();
        // Raising the eye is a rotation about `right` by minus the pitch.
        let pitch = DQuat::from_axis_angle(right, -self.pitch_deg.to_radians());
        let yaw = DQuat::from_axis_angle(up, (self.yaw_deg + extra_yaw_deg).to_radians());
        let mut camera = base.clone();
        let target = base.target + self.pan;
        match base.projection {
            Projection::Perspective { .. } => {
                camera.eye = target + yaw * (pitch * offset) * self.zoom;
            }
            Projection::Orthographic { height } => {
                camera.eye = target + yaw * (pitch * offset);
                camera.projection = Projection::Orthographic {
                    height: height * self.zoom,
                };
            }
        }
        camera.target = target;
        camera
    }

    pub fn camera(&self) -> Camera {
        self.camera_with_yaw(0.0)
    }

    /// Turns by mouse-drag amounts (degrees), keeping the eye off the vertical axis.
    pub fn orbit(&mut self, yaw_deg: f64, pitch_deg: f64) {
        self.yaw_deg = (self.yaw_deg + yaw_deg) % 360.0;
        let offset = self.base.eye - self.base.target;
        // Elevation of the base eye above the horizontal plane, in degrees.
        let elevation = 90.0 - offset.angle_between(self.up()).to_degrees();
        let max = 90.0 - POLE_MARGIN_DEG - elevation;
        let min = -90.0 + POLE_MARGIN_DEG - elevation;
        self.pitch_deg = (self.pitch_deg + pitch_deg).clamp(min, max);
    }

    /// Multiplies the distance (or view height) by `factor`, within 1/1000..1000 of the
    /// scene's.
    pub fn zoom_by(&mut self, factor: f64) {
        self.zoom = (self.zoom * factor).clamp(1e-3, 1e3);
    }

    /// Slides eye and target by a drag of (dx, dy) pixels in a view `height` pixels high, so
    /// that the point under the cursor at the target's depth follows it.
    pub fn pan_pixels(&mut self, dx: f64, dy: f64, height: u32) {
        let camera = self.camera();
        let forward = camera.target - camera.eye;
        let distance = forward.length();
        let right = forward.cross(self.up()).normalize_or_zero();
        let view_up = right.cross(forward).normalize_or_zero();
        let view_height = match camera.projection {
            Projection::Perspective { fovy_deg } => {
                2.0 * distance * (fovy_deg.to_radians() / 2.0).tan()
            }
            Projection::Orthographic { height } => height,
        };
        let per_pixel = view_height / height.max(1) as f64;
        self.pan += (-dx * right + dy * view_up) * per_pixel;
    }

    /// The view's right, up and backward unit vectors in world space (the light keys move
    /// along them).
    pub fn view_axes(&self) -> (DVec3, DVec3, DVec3) {
        let camera = self.camera();
        let back = (camera.eye - camera.target).normalize_or_zero();
        let right = self.up().cross(back).normalize_or_zero();
        let up = back.cross(right);
        (right, up, back)
    }

    /// The scale of the scene: the base distance from eye to target.
    pub fn scene_scale(&self) -> f64 {
        (self.base.eye - self.base.target).length().max(1e-6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera {
            eye: DVec3::new(0.0, 0.0, 3.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg: 50.0 },
            near: 0.1,
            far: 100.0,
        }
    }

    #[test]
    fn unchanged_orbit_is_exactly_the_scene_camera() {
        let mut c = camera();
        c.eye = DVec3::new(0.3, 1.7, 2.9);
        assert_eq!(OrbitCamera::new(c.clone()).camera(), c);
    }

    #[test]
    fn yaw_turns_about_up_right_handed() {
        let mut orbit = OrbitCamera::new(camera());
        orbit.orbit(90.0, 0.0);
        let eye = orbit.camera().eye;
        // About +y by +90 degrees: +z goes to +x.
        assert!((eye - DVec3::new(3.0, 0.0, 0.0)).length() < 1e-12, "{eye}");
    }

    #[test]
    fn pitch_raises_the_eye_and_stops_short_of_the_pole() {
        let mut orbit = OrbitCamera::new(camera());
        orbit.orbit(0.0, 30.0);
        let eye = orbit.camera().eye;
        let expected = DVec3::new(0.0, 3.0 * 0.5, 3.0 * 3f64.sqrt() / 2.0);
        assert!((eye - expected).length() < 1e-12, "{eye}");
        orbit.orbit(0.0, 500.0);
        let eye = orbit.camera().eye;
        let angle = eye.angle_between(DVec3::Y).to_degrees();
        assert!((angle - POLE_MARGIN_DEG).abs() < 1e-9, "{angle}");
    }

    #[test]
    fn pan_moves_eye_and_target_together_in_the_view_plane() {
        let mut orbit = OrbitCamera::new(camera());
        // 100 px of a 200 px view: half the view height at the target's distance.
        orbit.pan_pixels(100.0, 0.0, 200);
        let c = orbit.camera();
        let half = 3.0 * (25f64).to_radians().tan();
        assert!((c.target - DVec3::new(-half, 0.0, 0.0)).length() < 1e-12);
        assert!((c.eye - DVec3::new(-half, 0.0, 3.0)).length() < 1e-12);
    }
}
