//! Many frames of one scene, as fast as the driver allows: several frames in flight (the
//! frame ring with `frames_in_flight` slots, each with its own target), and per frame only the
//! clusters of triangles that can reach a pixel.
//!
//! - Frames in flight: the host prepares frame i+1 (camera, uniforms, recording) while the
//!   device still draws frame i, and reads frame i back while i+1 renders.
//! - No copy where memory is unified (lavapipe): the colour image is a host-readable linear
//!   image (`vk::ReadPath::HostRead`), read straight after the fence; elsewhere a copy into a
//!   readback buffer.
//! - Less work per frame (`mesh::cache_order`, `render::culling`): the meshes are reordered
//!   into clusters of one draw-module segment each, so that the driver shades each vertex of
//!   a cluster once, and a cluster is not drawn when it cannot produce a fragment.

use crate::mesh::pages::return_freed_memory;
use std::sync::Arc;

use super::RgbImage;
use super::culling::SceneClusters;
use super::frame_ring::{FrameJob, FrameRing, FrameSink};
use super::gpu_scene::{SceneGpu, SceneSizes};
use super::offscreen::{OffscreenSink, read_rgb_into};
use super::passes::{FramePasses, PassSplit};
use super::prepare::PreparedScene;
use crate::vk::{ColorFormat, Gpu, ReadPath, VkError};

/// Choices for a batch renderer.
#[derive(Clone, Copy, Debug)]
pub struct BatchOptions {
    /// Frames in flight (at least 1).
    pub frames_in_flight: usize,
    /// Reorder into clusters and skip the invisible ones.
    pub cull_clusters: bool,
    /// Write timestamps around each frame (`gpu_time_s`).
    pub timestamps: bool,
    /// Where memory is unified, render into host-readable linear images and read them
    /// without a copy.
    pub host_read: bool,
    /// When to cut a frame into several render passes (see `PassSplit`).
    pub pass_split: PassSplit,
}

impl Default for BatchOptions {
    fn default() -> Self {
        BatchOptions {
            frames_in_flight: 2,
            cull_clusters: true,
            timestamps: false,
            host_read: true,
            pass_split: PassSplit::Auto,
        }
    }
}

// Field order is drop order: the ring (each slot waiting for its frame) before the scene and
// passes the frames used.
/// Many frames of one scene with several in flight (module docs): the turntable's and
/// `gouraud bench`'s renderer.
pub struct BatchRenderer {
    ring: FrameRing<OffscreenSink>,
    scene: SceneGpu,
    /// The render passes of a frame (one, or parts: `PassSplit`).
    passes: FramePasses,
    /// Vertices uploaded (border copies included).
    vertices: usize,
    /// The scene's clusters, when culling.
    clusters: Option<SceneClusters>,
}

impl BatchRenderer {
    /// Uploads `prepared` and makes `options.frames_in_flight` slots. With `cull_clusters`,
    /// the prepared meshes are first reordered into clusters (the same triangles, in another
    /// order, with border vertices duplicated). Once uploaded, the prepared meshes' vertex
    /// and index data are freed (only their material groups stay): the batch renderer needs
    /// only the camera-dependent state of `prepared` from then on.
    pub fn new(
        gpu: &Arc<Gpu>,
        prepared: &mut PreparedScene,
        options: BatchOptions,
    ) -> Result<BatchRenderer, VkError> {
        let clusters = options.cull_clusters.then(|| {
            let clusters = crate::trace::timed("cluster order (every object)", || {
                SceneClusters::order(prepared, gpu)
            });
            // The meshes in file order are gone: hand their memory back before the upload
            // adds the device's copy (the peak of a large scene's setup).
            return_freed_memory();
            clusters
        });
        let sink = OffscreenSink::new(
            gpu,
            prepared.width,
            prepared.height,
            ColorFormat::Unorm8,
            options.host_read,
        )?;
        let ring = FrameRing::new(gpu, sink, options.frames_in_flight, options.timestamps)?;
        let scene = crate::trace::timed("upload and pipeline", || {
            SceneGpu::new(gpu, prepared, ring.sink().render_pass())
        })?;
        if let Some(clusters) = &clusters {
            clusters.check(&scene)?;
        }
        // The device has its copy now: free the host's vertex and index data (the groups stay,
        // for the uniform blocks). Counted first, for reports.
        let vertices = prepared.vertex_count();
        let triangles = prepared.triangle_count();
        for object in &mut prepared.objects {
            object.mesh.positions = Vec::new();
            object.mesh.normals = None;
            object.mesh.colors = None;
            object.mesh.indices = Vec::new();
        }
        return_freed_memory();
        let passes = FramePasses::new(
            gpu,
            options.pass_split,
            triangles,
            ColorFormat::Unorm8.vk(),
            ring.sink().color_use(),
        )?;
        Ok(BatchRenderer {
            ring,
            scene,
            passes,
            vertices,
            clusters,
        })
    }

    /// Vertices uploaded (with cluster order, the border vertices' copies included).
    pub fn uploaded_vertices(&self) -> usize {
        self.vertices
    }

    /// What the scene holds on the device.
    pub fn scene_sizes(&self) -> SceneSizes {
        self.scene.sizes()
    }

    /// How many frames can be in flight.
    pub fn slot_count(&self) -> usize {
        self.ring.slot_count()
    }

    /// The triangles the slot's last frame submitted to the driver (index count / 3, the
    /// clusters' padding included).
    pub fn drawn_triangles(&self, slot: usize) -> usize {
        self.ring.stats(slot).drawn_triangles
    }

    /// The render passes the slot's last frame was cut into (see `PassSplit`).
    pub fn render_passes(&self, slot: usize) -> usize {
        self.ring.stats(slot).render_passes
    }

    /// Starts a frame of `prepared` (its current camera) in the ring's next slot, which must
    /// be `slot` (frames go round the slots in order): waits for the slot's previous frame if
    /// it is still in flight (its pixels are then lost: call `finish` first to keep them),
    /// culls, records and submits (the frame ring's steps, `render::frame_ring`).
    pub fn submit(&mut self, slot: usize, prepared: &PreparedScene) -> Result<(), VkError> {
        if slot != self.ring.next_slot() {
            return Err(VkError::Internal(format!(
                "frame submitted to slot {slot}, but slot {} is next",
                self.ring.next_slot()
            )));
        }
        let runs = match &self.clusters {
            Some(clusters) => clusters.visible_runs(prepared),
            None => self.scene.whole_draws(),
        };
        self.ring
            .submit(FrameJob::single(&self.scene, prepared, &self.passes, runs))?;
        Ok(())
    }

    /// Waits for the slot's frame and returns it as 8-bit RGB, row 0 at the top (a copy: the
    /// slot may start its next frame at once).
    pub fn finish(&mut self, slot: usize) -> Result<RgbImage, VkError> {
        let mut image = RgbImage::new(0, 0);
        self.finish_into(slot, &mut image)?;
        Ok(image)
    }

    /// As `finish`, into `image` (its buffer reused: no allocation, no page faults, which at
    /// small sizes cost as much as the conversion).
    pub fn finish_into(&mut self, slot: usize, image: &mut RgbImage) -> Result<(), VkError> {
        read_rgb_into(self.ring.finish(slot)?, image)
    }

    /// Whether the slots' frames are read straight from linear images (no copy).
    pub fn reads_directly(&self) -> bool {
        self.ring.sink().read_path() == ReadPath::HostRead
    }

    /// Device time of the slot's last frame's render passes, from its timestamps (None
    /// without them). Call after `finish`.
    pub fn gpu_time_s(&self, slot: usize) -> Result<Option<f64>, VkError> {
        self.ring.gpu_time_s(slot)
    }
}
