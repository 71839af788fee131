//! Cutting a frame into several render passes where the driver holds every triangle of a
//! pass at once (`PassSplit`), and recording a frame's passes for the renderers and the
//! viewer.

use std::sync::Arc;

use ash::vk;

use super::frame_ring::PaneJob;
use super::gpu_scene::UniformSet;
use crate::mesh::cache_order::{CLUSTER_TRIANGLES, SEGMENT_INDICES};
use crate::vk::{ColorUse, Framebuffer, Gpu, PassPart, Recorder, RenderPass, VkError};
use ash::vk::Rect2D;

/// Cutting a frame into render passes of at most so many triangles each. A CPU device
/// (lavapipe) bins every triangle of a render pass before it rasterises the pass, holding
/// about 140 bytes per submitted triangle: the 400,000 triangles the benchmark sphere
/// submits in one pass keep ~55 MB of that at once. Passes of `CPU_PASS_TRIANGLES` bound it, for the cost of loading
/// the attachments once more per pass (in place, on a CPU device). A GPU pipelines its
/// triangles and would only pay the loads, so it is never cut there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassSplit {
    /// `CPU_PASS_TRIANGLES` on a CPU device, one pass elsewhere; `Gpu::pass_triangles`
    /// (GOURAUD_PASS_TRIANGLES) overrides both (for measurements; 0: one pass).
    Auto,
    /// Always one pass.
    Never,
    /// At most this many triangles per pass (at least one cluster's worth).
    Triangles(usize),
}

/// Triangles per render pass on a CPU device with `PassSplit::Auto`.
pub const CPU_PASS_TRIANGLES: usize = 100_000;

/// The render passes a renderer (the batch and plain renderers, the viewer) records its
/// frames with: the target's own for a frame in one pass, and the parts (`PassPart`) where
/// frames are cut, each compatible with the target's framebuffer and pipeline. Only made
/// where some frame can need them.
pub struct FramePasses {
    parts: Option<Parts>,
}

struct Parts {
    opening: RenderPass,
    middle: RenderPass,
    closing: RenderPass,
    /// At most this many indices per pass, a whole number of clusters.
    pass_indices: u32,
}

impl FramePasses {
    /// For frames of at most `triangles` triangles into a target of `color_format` whose
    /// colour goes to `color_use`.
    pub fn new(
        gpu: &Arc<Gpu>,
        split: PassSplit,
        triangles: usize,
        color_format: vk::Format,
        color_use: ColorUse,
    ) -> Result<FramePasses, VkError> {
        Self::new_multisampled(
            gpu,
            split,
            triangles,
            color_format,
            color_use,
            vk::SampleCountFlags::TYPE_1,
        )
    }

    /// As `new`, for a target of `samples` samples per pixel.
    pub fn new_multisampled(
        gpu: &Arc<Gpu>,
        split: PassSplit,
        triangles: usize,
        color_format: vk::Format,
        color_use: ColorUse,
        samples: vk::SampleCountFlags,
    ) -> Result<FramePasses, VkError> {
        let per_pass = match split {
            PassSplit::Never => None,
            PassSplit::Triangles(n) => Some(n),
            PassSplit::Auto => match gpu.pass_triangles() {
                Some(n) => (n > 0).then_some(n),
                None => {
                    (gpu.info().kind == vk::PhysicalDeviceType::CPU).then_some(CPU_PASS_TRIANGLES)
                }
            },
        };
        let parts = match per_pass {
            Some(n) if triangles > n => {
                let depth = gpu.info().depth_format;
                let part = |p| {
                    RenderPass::new_multisampled(gpu, color_format, depth, color_use, p, samples)
                };
                let clusters = (n / CLUSTER_TRIANGLES).max(1);
                Some(Parts {
                    opening: part(PassPart::Opening)?,
                    middle: part(PassPart::Middle)?,
                    closing: part(PassPart::Closing)?,
                    pass_indices: u32::try_from(clusters * CLUSTER_TRIANGLES * 3)
                        .unwrap_or(u32::MAX),
                })
            }
            _ => None,
        };
        Ok(FramePasses { parts })
    }

    /// Records a frame of `panes` on `target`: in the target's own pass, or cut into parts,
    /// the first clearing, the last handing the colour to its use, each part's incoming
    /// dependency ordering it after the last's writes. The panes' runs are taken in order
    /// (pane by pane, draw by draw) and cut only between clusters. The panes' overlays are
    /// drawn in the last pass, after every pane's triangles (they read the finished depth),
    /// then `last_pass` (the viewer's UI). Returns the triangles drawn and the passes.
    pub fn record(
        &self,
        rec: &mut Recorder,
        target: PassTarget,
        panes: &[PaneDraw],
        mut last_pass: Option<&mut dyn FnMut(&mut Recorder)>,
    ) -> (usize, usize) {
        // Every pane's draws in one list, so that one cut serves them all.
        let all: Vec<Vec<(u32, u32)>> = panes
            .iter()
            .flat_map(|p| p.job.runs.iter().cloned())
            .collect();
        let passes = match &self.parts {
            Some(parts) => split_runs(&all, parts.pass_indices, SEGMENT_INDICES as u32),
            None => vec![all],
        };
        let count = passes.len();
        let mut triangles = 0;
        for (i, pass) in passes.iter().enumerate() {
            let render_pass = match &self.parts {
                Some(parts) if count > 1 && i == 0 => &parts.opening,
                Some(parts) if count > 1 && i + 1 == count => &parts.closing,
                Some(parts) if count > 1 => &parts.middle,
                _ => target.whole,
            };
            rec.begin_render_pass(render_pass, target.framebuffer, target.background);
            // Each pane's draws, in the order they were listed.
            let mut rest = &pass[..];
            for PaneDraw { job, uniforms } in panes {
                let (runs, after) = rest.split_at(job.runs.len());
                rest = after;
                if runs.iter().all(|r| r.is_empty()) {
                    continue;
                }
                if let Some(area) = job.viewport {
                    rec.set_viewport(area);
                }
                if let Some(area) = job.scissor {
                    rec.set_scissor(area);
                }
                triangles += job.scene.record_runs(rec, uniforms, runs);
            }
            if i + 1 == count {
                record_overlays(rec, target.framebuffer, panes);
                if let Some(record) = last_pass.as_mut() {
                    record(rec);
                }
            }
            rec.end_render_pass();
        }
        (triangles, count)
    }
}

/// Each pane's overlays, in its viewport (the whole framebuffer where it has none).
fn record_overlays(rec: &mut Recorder, framebuffer: &Framebuffer, panes: &[PaneDraw]) {
    for PaneDraw { job, uniforms } in panes {
        let Some(overlays) = job.overlays else {
            continue;
        };
        let area = job.viewport.unwrap_or(Rect2D {
            offset: vk::Offset2D::default(),
            extent: framebuffer.extent(),
        });
        rec.set_viewport(area);
        overlays.record(rec, job.scene, uniforms, area.extent);
    }
}

/// One scene drawn in a frame: its pane of the frame (its runs of indices per draw as
/// `SceneGpu::whole_draws` gives them, or fewer after culling; where in the framebuffer, None:
/// all of it; its overlays, made for its scene, if any) and the uniform copy it reads.
pub struct PaneDraw<'a> {
    /// The scene, its runs, where it is drawn and its overlays.
    pub job: PaneJob<'a>,
    /// The frame slot's copy of its uniform blocks.
    pub uniforms: &'a UniformSet,
}

/// Where a frame is drawn: the render pass of a whole frame (the parts are compatible with
/// it), the framebuffer, and the colour the first pass clears to.
#[derive(Clone, Copy)]
pub struct PassTarget<'a> {
    /// The render pass of a whole frame.
    pub whole: &'a RenderPass,
    /// What the frame draws into.
    pub framebuffer: &'a Framebuffer,
    /// The clear colour (RGBA, linear).
    pub background: [f32; 4],
}

/// Cuts a frame's runs (per draw: first index relative to the draw, index count) into passes of at most
/// `max_indices` indices each, in the same order: the runs of one pass, per draw. A run is cut
/// only `step` indices (one cluster, one draw-module segment) at a time from its start, so
/// that its pieces keep the segments, and the vertex-cache order, of the whole run.
pub(super) fn split_runs(
    runs: &[Vec<(u32, u32)>],
    max_indices: u32,
    step: u32,
) -> Vec<Vec<Vec<(u32, u32)>>> {
    let step = step.max(3);
    let max_indices = max_indices.max(step);
    let empty = || vec![Vec::new(); runs.len()];
    let mut passes = vec![empty()];
    let mut room = max_indices;
    for (draw, draw_runs) in runs.iter().enumerate() {
        for &(mut first, mut count) in draw_runs {
            while count > 0 {
                let take = if count <= room {
                    count
                } else {
                    room / step * step
                };
                if take == 0 {
                    passes.push(empty());
                    room = max_indices;
                    continue;
                }
                passes.last_mut().expect("one pass at least")[draw].push((first, take));
                first += take;
                count -= take;
                room -= take;
            }
        }
    }
    passes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_runs_keeps_every_index_in_order_within_the_pass_size() {
        // Whole clusters of 1023 indices, and draws ending in a partial one (300, 600).
        let runs = vec![
            vec![(0, 3069), (4092, 1023 + 300)],
            vec![],
            vec![(1023, 2046 + 600)],
        ];
        let max = 2046;
        let passes = split_runs(&runs, max, 1023);
        for pass in &passes {
            assert_eq!(pass.len(), runs.len());
            let n: u32 = pass.iter().flatten().map(|r| r.1).sum();
            assert!(n > 0 && n <= max, "{n}");
        }
        // Every piece of a run starts a whole number of clusters into the run.
        for (draw, draw_runs) in runs.iter().enumerate() {
            for &(first, count) in draw_runs {
                for pass in &passes {
                    for &(f, _) in &pass[draw] {
                        if (first..first + count).contains(&f) {
                            assert_eq!((f - first) % 1023, 0, "cut inside a cluster");
                        }
                    }
                }
            }
        }
        // Concatenated per draw, the passes give back every run's indices, in order.
        for (draw, draw_runs) in runs.iter().enumerate() {
            let want: Vec<u32> = draw_runs.iter().flat_map(|&(f, c)| f..f + c).collect();
            let got: Vec<u32> = passes
                .iter()
                .flat_map(|p| p[draw].iter().flat_map(|&(f, c)| f..f + c))
                .collect();
            assert_eq!(got, want, "draw {draw}");
        }
        assert_eq!(
            split_runs(&[vec![]], 3, 3),
            vec![vec![vec![]]],
            "nothing: one empty pass"
        );
        assert_eq!(
            split_runs(&[vec![(0, 6)]], 6, 3).len(),
            1,
            "exactly full: no empty pass"
        );
        assert_eq!(split_runs(&[vec![(0, 7)]], 6, 3).len(), 2);
    }
}
