//! What the window shows: one view of the scene, or a split view of two or three panes side by
//! side (`--split`), each the same scene, camera and lights in its own shading mode, or the
//! difference of smooth and per-fragment shading. Here: the modes, where each pane lies, and
//! each pane's prepared scene (CPU side; `gfx` puts them on the device).

use glam::DVec3;
use gouraud::figure::split;
use gouraud::lighting::make_plan;
use gouraud::render::{self, PreparedScene};
use gouraud::scene::{Camera, MaterialOverride, Scene, ShadingMode};

use crate::meshes::MeshCache;

/// The difference panes show |a − b| of the two 8-bit pictures times this (the headless
/// `render --split`'s, one difference for both: `gouraud::figure::split::difference`).
pub use gouraud::figure::split::DIFF_SCALE;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaneMode {
    Shading(ShadingMode),
    /// |smooth − fragment| × DIFF_SCALE.
    Diff,
    /// The student's shader (`--shader`), drawn by its worker (`student/`); its scene is
    /// the lecture's, for a probe and for the difference.
    Student,
    /// |lecture − student| × DIFF_SCALE.
    StudentDiff,
}

impl PaneMode {
    pub fn name(self) -> &'static str {
        match self {
            PaneMode::Shading(m) => gouraud::scene::mode_name(m),
            PaneMode::Diff => "diff",
            PaneMode::Student => "student",
            PaneMode::StudentDiff => "student diff",
        }
    }

    /// Whether the pane is drawn in the frame (the others are pictures the UI shows).
    pub fn is_drawn(self) -> bool {
        matches!(self, PaneMode::Shading(_))
    }

    /// The shading modes its scenes are prepared in, for a scene in mode `scene`: its own,
    /// or for the difference the smooth and the per-fragment one.
    fn shadings(self, scene: ShadingMode) -> Vec<ShadingMode> {
        match self {
            PaneMode::Shading(m) => vec![m],
            PaneMode::Diff => vec![ShadingMode::Smooth, ShadingMode::Fragment],
            PaneMode::Student | PaneMode::StudentDiff => vec![scene],
        }
    }
}

/// What the panel calls the student's shader among the variants.
const STUDENT_VARIANT: &str = "the student's shader";

/// The split a user asked for: the headless `render --split`'s list (the same names and
/// rules: `gouraud::figure::split::parse_split`), of two or three panes here.
pub fn parse_split(s: &str) -> Result<Vec<PaneMode>, String> {
    let panes = split::parse_split(s)?;
    if !(2..=3).contains(&panes.len()) {
        return Err(format!(
            "'{s}': the viewer splits into two or three of flat, smooth, fragment, diff (e.g. \
             flat,smooth,fragment)"
        ));
    }
    Ok(panes
        .into_iter()
        .map(|pane| match pane {
            split::Pane::Shading(m) => PaneMode::Shading(m),
            split::Pane::Diff => PaneMode::Diff,
        })
        .collect())
}

/// The split `v` turns on when `--split` gave none.
pub fn default_split() -> Vec<PaneMode> {
    vec![
        PaneMode::Shading(ShadingMode::Flat),
        PaneMode::Shading(ShadingMode::Smooth),
        PaneMode::Shading(ShadingMode::Fragment),
    ]
}

/// Where a pane lies in the frame: columns `x .. x + width`, rows `y .. y + height` (a split's
/// panes start below the labels' strip).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaneRect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl PaneRect {
    /// Whether the window position (x, y), in pixels, is in the pane.
    pub fn contains(self, x: f64, y: f64) -> bool {
        (f64::from(self.x)..f64::from(self.x + self.width)).contains(&x)
            && (f64::from(self.y)..f64::from(self.y + self.height)).contains(&y)
    }
}

/// The height of a split's labels strip, above the panes, in points.
pub const STRIP_POINTS: f32 = 20.0;

/// The whole pixels that `points` (the strip's height, the panel's width) take at
/// `pixels_per_point`.
pub fn pixels(points: f32, pixels_per_point: f64) -> u32 {
    (f64::from(points) * pixels_per_point).ceil() as u32
}

/// The message (src/lang/*.ftl) naming a pane in its strip: the headless `render --split
/// --labels`'s (a student's panes are named by `student/labels.rs`).
pub fn label_id(mode: PaneMode) -> Option<&'static str> {
    match mode {
        PaneMode::Shading(m) => Some(split::Pane::Shading(m).label_id()),
        PaneMode::Diff => Some(split::Pane::Diff.label_id()),
        _ => None,
    }
}

/// `count` panes side by side in a `width` x `height` frame, from row `top` down: pane i spans
/// the columns from floor(i·W/n) to floor((i+1)·W/n), so widths differ by at most one (1280
/// in three: 426, 427, 427) and every column belongs to exactly one pane. A pane is at least
/// one column wide and one row high (a window narrower than its panes shows the first ones).
pub fn layout(width: u32, height: u32, count: usize, top: u32) -> Vec<PaneRect> {
    let top = top.min(height.saturating_sub(1));
    let n = count.max(1) as u64;
    let w = u64::from(width);
    (0..n)
        .map(|i| {
            let x0 = (i * w / n) as u32;
            let x1 = ((i + 1) * w / n) as u32;
            PaneRect {
                x: x0.min(width.saturating_sub(1)),
                y: top,
                width: (x1 - x0).max(1),
                height: (height - top).max(1),
            }
        })
        .collect()
}

/// One pane's prepared scenes, one per shading of its mode (`PaneMode::shadings`).
pub struct PreparedPane {
    pub mode: PaneMode,
    pub rect: PaneRect,
    pub scenes: Vec<PreparedScene>,
}

/// Every pane of the window, prepared from one working scene.
#[derive(Default)]
pub struct Panes {
    pub panes: Vec<PreparedPane>,
    /// Counts preparations, so that the device side knows when its copies are stale.
    pub generation: u64,
}

impl Panes {
    /// `modes` of `scene`, from the meshes in `meshes` (loaded there once).
    pub fn prepare(
        scene: &Scene,
        modes: &[PaneMode],
        meshes: &mut MeshCache,
        generation: u64,
    ) -> Result<Panes, gouraud::Error> {
        let rects = layout(scene.output.width, scene.output.height, modes.len(), 0);
        let mut panes = Vec::with_capacity(modes.len());
        for (&mode, rect) in modes.iter().zip(rects) {
            let mut scenes = Vec::new();
            for shading in mode.shadings(scene.shading.mode) {
                let mut pane_scene = scene.clone();
                pane_scene.shading.mode = shading;
                let raws = meshes.raws(&pane_scene)?;
                scenes.push(render::prepare_meshes(&pane_scene, raws)?);
            }
            panes.push(PreparedPane { mode, rect, scenes });
        }
        Ok(Panes { panes, generation })
    }

    pub fn is_split(&self) -> bool {
        self.panes.len() > 1
    }

    /// Lays the panes out in a `width` x `height` frame from row `top` (below a split's
    /// strip) and sets every pane's camera for its own size (the same camera, each pane's
    /// aspect).
    pub fn set_camera(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        top: u32,
    ) -> Result<(), gouraud::Error> {
        let rects = layout(width, height, self.panes.len(), top);
        for (pane, rect) in self.panes.iter_mut().zip(rects) {
            pane.rect = rect;
            for prepared in &mut pane.scenes {
                prepared.set_camera(camera, rect.width, rect.height)?;
            }
        }
        Ok(())
    }

    /// Copies the working scene's lights (positions, spaces) into every pane, which holds
    /// those its plan uses: positions and spaces only change the camera-dependent state
    /// (`set_camera`), not the plan.
    pub fn sync_lights(&mut self, scene: &Scene) {
        for prepared in self.panes.iter_mut().flat_map(|p| &mut p.scenes) {
            for (slot, &i) in prepared.scene_lights.iter_mut().zip(&prepared.plan.lights) {
                *slot = scene.lights[i].clone();
            }
        }
    }

    /// Takes an edit of constants only (Ia, light colours, material keys) without preparing
    /// or uploading anything, where it leaves every pane's plan as it is: those constants live
    /// in the uniform blocks each frame rewrites. False (nothing changed) where the edit needs
    /// a new plan: another term, light or variant, any other key, or a material key no longer
    /// overridden (its mesh value is not kept here).
    pub fn take_constants(&mut self, old: &Scene, new: &Scene, meshes: &MeshCache) -> bool {
        let mut same_otherwise = new.clone();
        same_otherwise.ambient = old.ambient;
        for (l, o) in same_otherwise.lights.iter_mut().zip(&old.lights) {
            l.color = o.color;
        }
        for (object, o) in same_otherwise.objects.iter_mut().zip(&old.objects) {
            if !keys_kept(&o.material, &object.material) {
                return false;
            }
            object.material = o.material;
        }
        // (A light or object added or removed differs here too.)
        if same_otherwise != *old {
            return false;
        }
        let mut materials = Vec::new();
        for object in &new.objects {
            let Some(base) = meshes.base_materials(&object.geometry) else {
                return false;
            };
            materials.extend(base.iter().map(|m| object.material.apply(*m)));
        }
        for pane in &self.panes {
            let shadings = pane.mode.shadings(new.shading.mode);
            for (prepared, shading) in pane.scenes.iter().zip(shadings) {
                let mut scene = new.clone();
                scene.shading.mode = shading;
                // Without vertex colours: a scene whose colours count (or are left out) plans
                // otherwise, and is prepared again.
                let no_colors = gouraud::lighting::ColorUse::default();
                if !make_plan(&scene, &materials, no_colors).is_ok_and(|plan| plan == prepared.plan)
                {
                    return false;
                }
            }
        }
        for prepared in self.panes.iter_mut().flat_map(|p| &mut p.scenes) {
            prepared.ambient = if prepared.plan.used.ambient {
                new.ambient
            } else {
                DVec3::ZERO
            };
            for (slot, &i) in prepared.scene_lights.iter_mut().zip(&prepared.plan.lights) {
                slot.color = new.lights[i].color;
            }
            for (object, scene_object) in prepared.objects.iter_mut().zip(&new.objects) {
                // Every key the new override leaves alone was left alone before (checked
                // above), so the group's value of it is the mesh's own.
                for group in &mut object.mesh.groups {
                    group.material = scene_object.material.apply(group.material);
                }
            }
        }
        true
    }

    /// The triangles of each scene drawn in the frame (the difference panes' are drawn
    /// offscreen).
    fn drawn_triangles(&self) -> impl Iterator<Item = usize> + '_ {
        self.panes
            .iter()
            .filter(|p| p.mode.is_drawn())
            .flat_map(|p| &p.scenes)
            .map(PreparedScene::triangle_count)
    }

    /// The most triangles one pane draws (a split view's panes are drawn one by one).
    pub fn largest_pane_triangles(&self) -> usize {
        self.drawn_triangles().max().unwrap_or(0)
    }

    /// Triangles drawn per frame.
    pub fn frame_triangles(&self) -> usize {
        self.drawn_triangles().sum()
    }

    /// The variant (shader module) each pane draws with, by pane.
    /// (The student's panes: the student's shader, and the lecture's variant minus it.)
    pub fn variants(&self) -> Vec<(PaneMode, Vec<String>)> {
        self.panes
            .iter()
            .map(|p| {
                let mut names: Vec<String> =
                    p.scenes.iter().map(|s| s.plan.variant_name()).collect();
                match p.mode {
                    PaneMode::Student => names = vec![STUDENT_VARIANT.to_string()],
                    PaneMode::StudentDiff => names.push(STUDENT_VARIANT.to_string()),
                    _ => {}
                }
                (p.mode, names)
            })
            .collect()
    }
}

/// Whether every key `new` leaves to the mesh, `old` left to it too.
fn keys_kept(old: &MaterialOverride, new: &MaterialOverride) -> bool {
    (new.ka.is_some() || old.ka.is_none())
        && (new.kd.is_some() || old.kd.is_none())
        && (new.ks.is_some() || old.ks.is_none())
        && (new.shininess.is_some() || old.shininess.is_none())
        && (new.ke.is_some() || old.ke.is_none())
}

#[cfg(test)]
mod tests {
    use super::*;
    use gouraud::scene::Scene;

    #[test]
    fn panes_tile_the_frame_with_widths_one_apart() {
        for (w, n, widths) in [
            (1280, 3, vec![426, 427, 427]),
            (641, 2, vec![320, 321]),
            (640, 2, vec![320, 320]),
            (7, 3, vec![2, 2, 3]),
        ] {
            let rects = layout(w, 10, n, 0);
            assert_eq!(rects.iter().map(|r| r.width).collect::<Vec<_>>(), widths);
            let mut x = 0;
            for r in &rects {
                assert_eq!(r.x, x);
                x += r.width;
            }
            assert_eq!(x, w);
        }
    }

    #[test]
    fn split_lists_are_checked() {
        assert_eq!(
            parse_split("flat,smooth,fragment").unwrap(),
            default_split()
        );
        assert_eq!(
            parse_split("smooth, diff").unwrap(),
            vec![PaneMode::Shading(ShadingMode::Smooth), PaneMode::Diff]
        );
        for bad in [
            "flat",
            "flat,smooth,fragment,diff",
            "flat,flat",
            "flat,gouraud",
            "",
        ] {
            let e = parse_split(bad).unwrap_err();
            assert!(e.contains("flat, smooth, fragment, diff"), "{bad}: {e}");
        }
    }

    /// Every pane's constants as a fresh preparation of `scene` has them.
    fn assert_as_prepared(panes: &Panes, scene: &Scene) {
        let mut meshes = MeshCache::default();
        let modes: Vec<PaneMode> = panes.panes.iter().map(|p| p.mode).collect();
        let fresh = Panes::prepare(scene, &modes, &mut meshes, 0).unwrap();
        for (a, b) in panes.panes.iter().zip(&fresh.panes) {
            for (a, b) in a.scenes.iter().zip(&b.scenes) {
                assert_eq!(a.plan, b.plan);
                assert_eq!(a.ambient, b.ambient);
                assert_eq!(a.scene_lights, b.scene_lights);
                for (a, b) in a.objects.iter().zip(&b.objects) {
                    assert_eq!(a.mesh.groups, b.mesh.groups);
                }
            }
        }
    }

    #[test]
    fn constants_are_taken_in_place_while_the_plan_holds() {
        let old = Scene::builtin_default();
        let mut meshes = MeshCache::default();
        let modes = [PaneMode::Shading(ShadingMode::Flat), PaneMode::Diff];
        let mut panes = Panes::prepare(&old, &modes, &mut meshes, 0).unwrap();
        let mut new = old.clone();
        new.ambient = DVec3::new(0.1, 0.2, 0.3);
        new.lights[0].color = DVec3::new(0.5, 0.5, 0.5);
        new.objects[0].material.ks = Some(DVec3::new(0.2, 0.1, 0.0));
        new.objects[0].material.shininess = Some(7.0);
        assert!(panes.take_constants(&old, &new, &meshes));
        assert_as_prepared(&panes, &new);
        // Specular to zero: the term leaves the plan, which takes a new preparation.
        let mut unlit = new.clone();
        unlit.objects[0].material.ks = Some(DVec3::ZERO);
        assert!(!panes.take_constants(&new, &unlit, &meshes));
        // As does a key given back to the mesh, or anything but constants.
        let mut given_back = new.clone();
        given_back.objects[0].material.ks = None;
        assert!(!panes.take_constants(&new, &given_back, &meshes));
        let mut normals = new.clone();
        normals.shading.crease_angle_deg = 30.0;
        assert!(!panes.take_constants(&new, &normals, &meshes));
        assert_as_prepared(&panes, &new);
    }
}
