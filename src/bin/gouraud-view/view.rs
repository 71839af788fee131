//! What the viewer shows: the scene as loaded (the last good one), the working copy the keys
//! change (mode, normals, terms, materials, lights), and the orbit camera.

use glam::{DVec3, DVec4};
use gouraud::lighting::camera;
use gouraud::scene::{LightSpace, Material, MaterialOverride, NormalSource, Scene, ShadingMode};

use crate::camera::OrbitCamera;

/// The lecture's materials (ka, kd, ks, n), to flip between while watching the highlight:
/// each given whole, over every material of every object.
pub fn presets() -> [(&'static str, MaterialOverride); 4] {
    [
        // Chalk: diffuse only, no highlight (OpenGL's default material).
        ("matte", Material::default().into()),
        // Exercise 48, polished red plastic: red ka and kd, a white highlight (plastic reflects
        // the light's own colour), a high exponent for a small, sharp highlight.
        (
            "red plastic",
            preset([0.3, 0.0, 0.0], [0.8, 0.0, 0.0], [0.8, 0.8, 0.8], 80.0),
        ),
        // Exercise 1, yellow metal: a metal's highlight takes its own colour, so ks is yellow
        // (no blue anywhere).
        (
            "yellow metal",
            preset([0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.7, 0.7, 0.0], 40.0),
        ),
        // Exercise 6, grey metal: grey everywhere, a strong grey highlight.
        (
            "grey metal",
            preset([0.25, 0.25, 0.25], [0.4, 0.4, 0.4], [0.8, 0.8, 0.8], 60.0),
        ),
    ]
}

/// A preset's ka, kd, ks and n (no emission).
fn preset(ka: [f64; 3], kd: [f64; 3], ks: [f64; 3], shininess: f64) -> MaterialOverride {
    Material {
        ka: DVec3::from_array(ka),
        kd: DVec3::from_array(kd),
        ks: DVec3::from_array(ks),
        shininess,
        ke: DVec3::ZERO,
    }
    .into()
}

#[derive(Clone)]
pub struct View {
    /// The scene as the file gives it (the last one that loaded).
    pub loaded: Scene,
    /// `loaded` with the keys' changes.
    pub scene: Scene,
    pub camera: OrbitCamera,
    /// Index into `presets()`; None: the scene's own materials.
    pub preset: Option<usize>,
    /// The light the light keys act on (index into `scene.lights`).
    pub selected_light: usize,
}

impl View {
    pub fn new(scene: Scene) -> View {
        View {
            camera: OrbitCamera::new(scene.camera.clone()),
            loaded: scene.clone(),
            scene,
            preset: None,
            selected_light: 0,
        }
    }

    /// A reloaded file replaces the scene and drops the keys' changes (the file is what the
    /// user is editing); the view is kept unless the file's camera changed.
    pub fn replace(&mut self, scene: Scene) {
        let old = std::mem::replace(self, View::new(scene));
        if old.loaded.camera == self.loaded.camera {
            self.camera = old.camera;
        }
    }

    pub fn toggle_mode(&mut self) {
        let s = &mut self.scene.shading;
        // smooth -> flat -> per-fragment -> smooth: one key walks the lecture's comparison.
        s.mode = match s.mode {
            ShadingMode::Smooth => ShadingMode::Flat,
            ShadingMode::Flat => ShadingMode::Fragment,
            ShadingMode::Fragment => ShadingMode::Smooth,
        };
    }

    pub fn cycle_normals(&mut self) {
        let s = &mut self.scene.shading;
        s.normals = match s.normals {
            NormalSource::Face => NormalSource::Vertex,
            NormalSource::Vertex => NormalSource::File,
            NormalSource::File => NormalSource::Face,
        };
    }

    /// Term 0 ambient, 1 diffuse, 2 specular.
    pub fn toggle_term(&mut self, term: usize) {
        let t = &mut self.scene.shading.terms;
        match term {
            0 => t.ambient = !t.ambient,
            1 => t.diffuse = !t.diffuse,
            _ => t.specular = !t.specular,
        }
    }

    /// The scene's own materials, then each preset in turn on every object.
    pub fn cycle_preset(&mut self) {
        self.preset = match self.preset {
            None => Some(0),
            Some(i) => Some(i + 1).filter(|&next| next < presets().len()),
        };
        for (object, original) in self.scene.objects.iter_mut().zip(&self.loaded.objects) {
            object.material = self.preset.map_or(original.material, |i| presets()[i].1);
        }
    }

    pub fn select_next_light(&mut self) {
        if !self.scene.lights.is_empty() {
            self.selected_light = (self.selected_light + 1) % self.scene.lights.len();
        }
    }

    /// Moves the selected light by (right, up, back) steps of a tenth of the scene's scale,
    /// along the view's axes. False when the scene has no light.
    pub fn move_light(&mut self, steps: DVec3) -> bool {
        let step = 0.1 * self.camera.scene_scale();
        let (right, up, back) = self.camera.view_axes();
        let Some(light) = self.scene.lights.get_mut(self.selected_light) else {
            return false;
        };
        light.position += match light.space {
            // Eye space: the view's axes are the coordinate axes.
            LightSpace::Camera => steps * step,
            LightSpace::World => (right * steps.x + up * steps.y + back * steps.z) * step,
        };
        true
    }

    /// Switches the selected light between world and camera space, keeping it where it is
    /// now (so the switch shows only when the camera moves). False when there is no light.
    pub fn toggle_light_space(&mut self) -> bool {
        let Some(light) = self.scene.lights.get(self.selected_light) else {
            return false;
        };
        let other = match light.space {
            LightSpace::World => LightSpace::Camera,
            LightSpace::Camera => LightSpace::World,
        };
        self.set_light_space(self.selected_light, other);
        true
    }

    /// Puts light `index` in `space`, keeping it where it is now.
    pub fn set_light_space(&mut self, index: usize, space: LightSpace) {
        let view = camera::view_matrix(&self.camera.camera());
        let Some(light) = self.scene.lights.get_mut(index) else {
            return;
        };
        let p = DVec4::from((light.position, 1.0));
        light.position = match (light.space, space) {
            (LightSpace::World, LightSpace::Camera) => (view * p).truncate(),
            (LightSpace::Camera, LightSpace::World) => (view.inverse() * p).truncate(),
            _ => light.position,
        };
        light.space = space;
    }

    /// Whether `other` differs from the working scene only in where its lights are (their
    /// positions and spaces), which needs no new plan.
    pub fn differs_in_light_places_only(&self, other: &Scene) -> bool {
        let mut moved = other.clone();
        for (m, l) in moved.lights.iter_mut().zip(&self.scene.lights) {
            m.position = l.position;
            m.space = l.space;
        }
        // (A light added or removed differs here too.)
        moved == self.scene
    }

    /// The window title: what is shown and how long a frame takes.
    pub fn title(&self, frame_ms: Option<f64>) -> String {
        let s = &self.scene.shading;
        let mode = match s.mode {
            ShadingMode::Flat => "flat",
            ShadingMode::Smooth => "smooth",
            ShadingMode::Fragment => "per-fragment",
        };
        let normals = match s.normals {
            NormalSource::Face => "face normals",
            NormalSource::Vertex => "vertex normals",
            NormalSource::File => "file normals",
        };
        let terms = s.terms.names();
        let terms = if terms.is_empty() {
            "no terms".to_string()
        } else {
            terms.join("+")
        };
        let material = self.preset.map_or("scene materials", |i| presets()[i].0);
        let light = match self.scene.lights.get(self.selected_light) {
            None => "no light".to_string(),
            Some(l) => format!(
                "light {} of {} in {} space",
                self.selected_light,
                self.scene.lights.len(),
                match l.space {
                    LightSpace::World => "world",
                    LightSpace::Camera => "camera",
                }
            ),
        };
        let time = frame_ms.map_or(String::new(), |ms| format!(" | {ms:.1} ms/frame"));
        format!(
            "gouraud-view: {} | {mode}, {normals}, {terms} | {material} | {light}{time}",
            self.scene.display_name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_space_switch_keeps_the_light_in_place() {
        // The built-in scene: eye (0, 0, 3) looking at the origin, up +y, one light at
        // (0, 2, 0) in camera space.
        let mut view = View::new(Scene::builtin_default());
        view.camera.orbit(30.0, 10.0);
        let before = view.scene.lights[0].clone();
        assert_eq!(before.space, LightSpace::Camera);
        assert_eq!(before.position, DVec3::new(0.0, 2.0, 0.0));
        assert!(view.toggle_light_space());
        let l = &view.scene.lights[0];
        assert_eq!(l.space, LightSpace::World);
        // Worked by hand: turned 30 degrees about +y and raised 10, the eye is at
        // 3 (cos 10 sin 30, sin 10, cos 10 cos 30) and the view's up vector is
        // (-sin 10 sin 30, cos 10, -sin 10 cos 30); the light is 2 along that up from the eye.
        let (s30, c30) = 30f64.to_radians().sin_cos();
        let (s10, c10) = 10f64.to_radians().sin_cos();
        let eye = 3.0 * DVec3::new(c10 * s30, s10, c10 * c30);
        let up = DVec3::new(-s10 * s30, c10, -s10 * c30);
        let expected = eye + 2.0 * up;
        assert!((l.position - expected).length() < 1e-9, "{}", l.position);
        assert!(view.toggle_light_space());
        assert!((view.scene.lights[0].position - before.position).length() < 1e-9);
    }

    #[test]
    fn presets_cycle_back_to_the_scene_materials() {
        let mut view = View::new(Scene::builtin_default());
        let own = view.scene.objects[0].material;
        for (i, (_, preset)) in presets().iter().enumerate() {
            view.cycle_preset();
            assert_eq!(view.preset, Some(i));
            assert_eq!(view.scene.objects[0].material.kd, preset.kd);
        }
        view.cycle_preset();
        assert_eq!(view.preset, None);
        assert_eq!(view.scene.objects[0].material, own);
    }
}
