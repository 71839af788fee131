//! The scene being viewed and its edits: where it comes from (and the files watched for a
//! reload), the working copy the keys and the panel change (`View`), the meshes it is planned
//! from, its panes (one view, the split, or a student's three), the student's pane and the
//! overlays; each change planned again and handed to the device.

use std::time::{Duration, Instant};

use gouraud::render::OverlaySet;
use gouraud::scene::{Camera, Scene};

use crate::gfx::Gfx;
use crate::keys::Action;
use crate::meshes::MeshCache;
use crate::panes::{PaneMode, PaneRect, Panes, STRIP_POINTS, default_split, pixels};
use crate::source::{self, Watch};
use crate::student::StudentPane;
use crate::view::View;
use crate::{Args, Failure};
use gouraud::source::Source;

/// How often the scene's files are checked for changes.
const RELOAD_POLL: Duration = Duration::from_millis(500);

pub struct Stage {
    source: Source,
    watch: Watch,
    pub view: View,
    pub meshes: MeshCache,
    pub panes: Panes,
    /// What the split view shows (`--split`, or flat, smooth, fragment).
    split_modes: Vec<PaneMode>,
    split_on: bool,
    /// `--shader`: the student's pane (the split view is then the lecture's, the student's
    /// and their difference).
    pub student: Option<StudentPane>,
    pub overlays: OverlaySet,
    /// When the files are checked next.
    pub next_poll: Instant,
}

impl Stage {
    pub fn new(
        args: &Args,
        source: Source,
        scene: Scene,
        meshes: MeshCache,
    ) -> Result<Stage, Failure> {
        let mut stage = Stage {
            watch: Watch::new(&source, &scene),
            source,
            view: View::new(scene),
            meshes,
            // Prepared below, for the modes the rest of the stage decides.
            panes: Panes::default(),
            split_modes: args.split.clone().map_or_else(default_split, |s| s.0),
            split_on: args.split.is_some() || args.shader.is_some(),
            student: StudentPane::new(args),
            overlays: args.overlay.unwrap_or_default(),
            next_poll: Instant::now() + RELOAD_POLL,
        };
        let modes = stage.modes(&stage.view.scene);
        stage.panes = Panes::prepare(&stage.view.scene, &modes, &mut stage.meshes, 0)?;
        Ok(stage)
    }

    /// Whether the files are due to be checked now (then the next check is set).
    pub fn poll_due(&mut self) -> bool {
        let now = Instant::now();
        let due = now >= self.next_poll;
        if due {
            self.next_poll = now + RELOAD_POLL;
        }
        due
    }

    /// The panes `scene` is shown in now: the split's (with a student's shader: the lecture's
    /// in the scene's mode, the student's, their difference), or one view in the scene's mode.
    fn modes(&self, scene: &Scene) -> Vec<PaneMode> {
        match (self.split_on, self.student.is_some()) {
            (true, true) => {
                let lecture = PaneMode::Shading(scene.shading.mode);
                vec![lecture, PaneMode::Student, PaneMode::StudentDiff]
            }
            (true, false) => self.split_modes.clone(),
            (false, _) => vec![PaneMode::Shading(scene.shading.mode)],
        }
    }

    /// What a key does to the scene, its panes or its overlays (the viewer's own keys do
    /// nothing here).
    pub fn act(&mut self, action: Action, gfx: Option<&mut Gfx>) -> anyhow::Result<()> {
        let view = &mut self.view;
        match action {
            Action::ResetView => view.camera.reset(),
            Action::NextLight => view.select_next_light(),
            Action::ToggleLightSpace | Action::MoveLight(_) => {
                let light = match action {
                    Action::MoveLight(steps) => view.move_light(steps),
                    _ => view.toggle_light_space(),
                };
                if !light {
                    eprintln!("gouraud-view: the scene has no light");
                }
                self.panes.sync_lights(&view.scene);
            }
            Action::ToggleOverlay(overlay) => {
                let mut overlays = self.overlays;
                overlays.toggle(overlay);
                return self.set_overlays(overlays, gfx);
            }
            _ => return self.replan(action, gfx),
        }
        Ok(())
    }

    /// What a key that takes a new plan does: the mode, normals, terms, materials, the split.
    fn replan(&mut self, action: Action, gfx: Option<&mut Gfx>) -> anyhow::Result<()> {
        let before = self.view.clone();
        match action {
            Action::ToggleMode => self.view.toggle_mode(),
            Action::CycleNormals => self.view.cycle_normals(),
            Action::ToggleTerm(t) => self.view.toggle_term(t),
            Action::CyclePreset => self.view.cycle_preset(),
            Action::ToggleSplit => self.split_on = !self.split_on,
            _ => return Ok(()),
        }
        self.rebuild(before, gfx)
    }

    /// Puts `overlays` over the scene's panes.
    pub fn set_overlays(
        &mut self,
        overlays: OverlaySet,
        gfx: Option<&mut Gfx>,
    ) -> anyhow::Result<()> {
        self.overlays = overlays;
        if let Some(gfx) = gfx {
            gfx.set_overlays(&self.panes, overlays)?;
        }
        Ok(())
    }

    /// Takes the panel's edit of the working scene (`before`: the view before it): where the
    /// lights moved, they are copied into the panes; constants are taken in place where the
    /// plans hold; anything else is planned again. False: nothing was edited.
    pub fn take_edit(&mut self, before: View, gfx: Option<&mut Gfx>) -> anyhow::Result<bool> {
        if self.view.scene == before.scene {
            return Ok(false);
        }
        if self.view.differs_in_light_places_only(&before.scene) {
            self.panes.sync_lights(&self.view.scene);
        } else if !self
            .panes
            .take_constants(&before.scene, &self.view.scene, &self.meshes)
        {
            self.rebuild(before, gfx)?;
        }
        Ok(true)
    }

    /// Prepares the working scene again (a new plan, from the cached meshes) and uploads it.
    /// A change the scene cannot take (e.g. lighting an object with a zero scale) is undone,
    /// with its reason.
    fn rebuild(&mut self, before: View, gfx: Option<&mut Gfx>) -> anyhow::Result<()> {
        let generation = self.panes.generation + 1;
        let modes = self.modes(&self.view.scene);
        match Panes::prepare(&self.view.scene, &modes, &mut self.meshes, generation) {
            Ok(panes) => self.show(panes, gfx)?,
            Err(e) => {
                eprintln!("gouraud-view: cannot show that: {e}");
                self.view = before;
            }
        }
        Ok(())
    }

    fn show(&mut self, panes: Panes, gfx: Option<&mut Gfx>) -> anyhow::Result<()> {
        if let Some(gfx) = gfx {
            gfx.rebuild(&panes, self.overlays)?;
        }
        self.panes = panes;
        Ok(())
    }

    /// Loads the scene again where one of its files changed (a failure keeps the last good
    /// scene, with its reason); true when it did.
    pub fn reload(&mut self, gfx: Option<&mut Gfx>) -> anyhow::Result<bool> {
        if !self.watch.changed() {
            return Ok(false);
        }
        let generation = self.panes.generation + 1;
        let loaded = source::load(&self.source).and_then(|(scene, mut meshes)| {
            let panes = Panes::prepare(&scene, &self.modes(&scene), &mut meshes, generation)?;
            Ok((scene, meshes, panes))
        });
        let (scene, meshes, panes) = match loaded {
            Ok(loaded) => loaded,
            Err(e) => {
                eprintln!("gouraud-view: reload failed, keeping the last good scene: {e}");
                return Ok(false);
            }
        };
        self.show(panes, gfx)?;
        self.meshes = meshes;
        self.view.replace(scene);
        self.watch = Watch::new(&self.source, &self.view.loaded);
        if let Some(student) = self.student.as_mut() {
            student.scene_reloaded();
        }
        eprintln!("gouraud-view: reloaded {}", self.view.loaded.display_name());
        Ok(true)
    }

    /// Lays the panes out in a `width` x `height` view (a split's below its labels' strip at
    /// `pixels_per_point`) and sets their cameras. False when the matrices cannot hold the
    /// view (an extreme zoom): it is reset instead.
    pub fn set_camera(&mut self, camera: &Camera, width: u32, height: u32, ppp: f64) -> bool {
        let top = if self.panes.is_split() {
            pixels(STRIP_POINTS, ppp)
        } else {
            0
        };
        if let Err(e) = self.panes.set_camera(camera, width, height, top) {
            eprintln!("gouraud-view: {e}; the view is reset");
            self.view.camera.reset();
            return false;
        }
        true
    }

    /// The pictures the UI shows: the difference panes' and, with `--shader`, the student's
    /// (drawn with `camera`) and its difference (`Gfx::difference_images`).
    pub fn pictures(
        &mut self,
        gfx: &mut Gfx,
        camera: Camera,
    ) -> anyhow::Result<Vec<(PaneRect, egui::TextureId)>> {
        let panes = &self.panes.panes;
        let rect = panes.iter().find(|p| p.mode == PaneMode::Student);
        let picture = match (self.student.as_mut(), rect.map(|p| p.rect)) {
            (Some(student), Some(r)) => {
                let mut scene = self.view.scene.clone();
                scene.camera = camera;
                student.picture(scene, r.width, r.height)
            }
            _ => None,
        };
        gfx.difference_images(&self.panes, picture)
    }

    /// Writes the working scene, as seen now (`camera`, the window's size), to the next free
    /// `gouraud-view-NNN.toml`, atomically. A failure is reported, not fatal.
    pub fn save_scene(&self, camera: Camera) {
        let mut scene = self.view.scene.clone();
        scene.camera = camera;
        let panes = &self.panes.panes;
        let height = panes.first().map_or(0, |p| p.rect.y + p.rect.height);
        let width: u32 = panes.iter().map(|p| p.rect.width).sum();
        if width > 0 && height > 0 {
            (scene.output.width, scene.output.height) = (width, height);
        }
        let path = super::next_free_path("toml");
        let saved = gouraud::scene::scene_to_toml(&scene, "gouraud-view")
            .map_err(|e| anyhow::anyhow!("cannot write the scene as a scene file: {e}"))
            .and_then(|text| Ok(gouraud::output::write_atomic(&path, text.as_bytes())?));
        match saved {
            Ok(()) => eprintln!("gouraud-view: saved the scene to {}", path.display()),
            Err(e) => eprintln!("gouraud-view: cannot save the scene: {e:#}"),
        }
    }
}
