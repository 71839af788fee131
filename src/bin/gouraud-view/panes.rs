//! What the window shows: one view of the scene, or a split view of two or three panes side by
//! side (`--split`), each the same scene, camera and lights in its own shading mode, or the
//! difference of smooth and per-fragment shading. Here: the modes, where each pane lies, and
//! each pane's prepared scene (CPU side; `gfx` puts them on the device).

use gouraud::render::{self, PreparedScene};
use gouraud::scene::{Camera, Scene, ShadingMode};

use crate::meshes::MeshCache;

/// The difference pane shows |smooth − fragment| of the two 8-bit pictures, times this, per
/// channel, clamped to 255: a difference of one level shows as 16, eight levels as 128.
pub const DIFF_SCALE: u16 = 16;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaneMode {
    Shading(ShadingMode),
    /// |smooth − fragment| × DIFF_SCALE.
    Diff,
}

impl PaneMode {
    pub fn name(self) -> &'static str {
        match self {
            PaneMode::Shading(m) => crate::save::mode_name(m),
            PaneMode::Diff => "diff",
        }
    }
}

const SPLIT_NAMES: &str = "flat, smooth, fragment, diff";

/// The split a user asked for: two or three of the modes, each at most once, comma-separated.
pub fn parse_split(s: &str) -> Result<Vec<PaneMode>, String> {
    let usage = || {
        format!(
            "'{s}': expected two or three of {SPLIT_NAMES}, separated by commas, each at most \
             once (e.g. flat,smooth,fragment)"
        )
    };
    let mut modes = Vec::new();
    for name in s.split(',') {
        let mode = match name.trim() {
            "flat" => PaneMode::Shading(ShadingMode::Flat),
            "smooth" => PaneMode::Shading(ShadingMode::Smooth),
            "fragment" => PaneMode::Shading(ShadingMode::Fragment),
            "diff" => PaneMode::Diff,
            _ => return Err(usage()),
        };
        if modes.contains(&mode) {
            return Err(usage());
        }
        modes.push(mode);
    }
    if !(2..=3).contains(&modes.len()) {
        return Err(usage());
    }
    Ok(modes)
}

/// The split `v` turns on when `--split` gave none.
pub fn default_split() -> Vec<PaneMode> {
    vec![
        PaneMode::Shading(ShadingMode::Flat),
        PaneMode::Shading(ShadingMode::Smooth),
        PaneMode::Shading(ShadingMode::Fragment),
    ]
}

/// Where a pane lies in the frame: columns `x .. x + width`, every row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaneRect {
    pub x: u32,
    pub width: u32,
    pub height: u32,
}

/// `count` panes side by side in a `width` x `height` frame: pane i spans the columns from
/// floor(i·W/n) to floor((i+1)·W/n), so widths differ by at most one (1280 in three: 426,
/// 427, 427) and every column belongs to exactly one pane. A pane is at least one column wide
/// (a window narrower than its panes shows the first ones).
pub fn layout(width: u32, height: u32, count: usize) -> Vec<PaneRect> {
    let n = count.max(1) as u64;
    let w = u64::from(width);
    (0..n)
        .map(|i| {
            let x0 = (i * w / n) as u32;
            let x1 = ((i + 1) * w / n) as u32;
            PaneRect {
                x: x0.min(width.saturating_sub(1)),
                width: (x1 - x0).max(1),
                height,
            }
        })
        .collect()
}

/// One pane's prepared scene: its mode's, or for the difference the smooth and the
/// per-fragment one.
pub struct PreparedPane {
    pub mode: PaneMode,
    pub rect: PaneRect,
    pub scenes: Vec<PreparedScene>,
}

/// Every pane of the window, prepared from one working scene.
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
        let mut panes = Vec::with_capacity(modes.len());
        let rects = layout(scene.output.width, scene.output.height, modes.len());
        for (&mode, rect) in modes.iter().zip(rects) {
            let shadings = match mode {
                PaneMode::Shading(m) => vec![m],
                PaneMode::Diff => vec![ShadingMode::Smooth, ShadingMode::Fragment],
            };
            let mut scenes = Vec::with_capacity(shadings.len());
            for shading in shadings {
                let mut pane_scene = scene.clone();
                pane_scene.shading.mode = shading;
                scenes.push(render::prepare_meshes(
                    &pane_scene,
                    meshes.raws(&pane_scene)?,
                )?);
            }
            panes.push(PreparedPane { mode, rect, scenes });
        }
        Ok(Panes { panes, generation })
    }

    pub fn is_split(&self) -> bool {
        self.panes.len() > 1
    }

    /// Lays the panes out in a `width` x `height` frame and sets every pane's camera for its
    /// own size (the same camera, each pane's aspect).
    pub fn set_camera(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<(), gouraud::Error> {
        let rects = layout(width, height, self.panes.len());
        for (pane, rect) in self.panes.iter_mut().zip(rects) {
            pane.rect = rect;
            for prepared in &mut pane.scenes {
                prepared.set_camera(camera, rect.width, rect.height)?;
            }
        }
        Ok(())
    }

    /// Copies the working scene's lights (positions, spaces) into every pane.
    pub fn sync_lights(&mut self, scene: &Scene) {
        for prepared in self.panes.iter_mut().flat_map(|p| &mut p.scenes) {
            crate::view::copy_lights(scene, prepared);
        }
    }

    /// Triangles drawn per frame (the difference pane's are drawn offscreen).
    pub fn frame_triangles(&self) -> usize {
        self.panes
            .iter()
            .filter(|p| p.mode != PaneMode::Diff)
            .flat_map(|p| &p.scenes)
            .map(PreparedScene::triangle_count)
            .sum()
    }

    /// The variant (shader module) each pane draws with, by pane.
    pub fn variants(&self) -> Vec<(PaneMode, Vec<String>)> {
        self.panes
            .iter()
            .map(|p| {
                (
                    p.mode,
                    p.scenes.iter().map(|s| s.plan.variant_name()).collect(),
                )
            })
            .collect()
    }
}

/// |a − b| × DIFF_SCALE per channel, clamped: the difference pane from the smooth and the
/// per-fragment 8-bit pictures (same size).
pub fn diff_pixels(smooth: &[u8], fragment: &[u8]) -> Vec<u8> {
    smooth
        .iter()
        .zip(fragment)
        .map(|(&a, &b)| (u16::from(a.abs_diff(b)) * DIFF_SCALE).min(255) as u8)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panes_tile_the_frame_with_widths_one_apart() {
        for (w, n, widths) in [
            (1280, 3, vec![426, 427, 427]),
            (641, 2, vec![320, 321]),
            (640, 2, vec![320, 320]),
            (7, 3, vec![2, 2, 3]),
        ] {
            let rects = layout(w, 10, n);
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

    #[test]
    fn diff_scales_one_level_to_sixteen() {
        assert_eq!(
            diff_pixels(&[0, 10, 200, 255], &[0, 11, 190, 0]),
            vec![0, 16, 160, 255]
        );
    }
}
