//! Many frames of one scene, as fast as the driver allows: several frames in flight, and per
//! frame only the clusters of triangles that can reach a pixel.
//!
//! - Frames in flight: each `FrameSlot` has its own target (colour and depth), command
//!   buffer and fence, and uses its own copy of the uniform blocks, so the host prepares
//!   frame i+1 (camera, uniforms, recording) while the device still draws frame i, and reads
//!   frame i back while i+1 renders.
//! - No copy where memory is unified (lavapipe): the colour image is a host-readable linear
//!   image (`vk::HostReadTarget`), read straight after the fence; elsewhere a copy into a
//!   readback buffer (`vk::OffscreenTarget`).
//! - Less work per frame (`mesh::cache_order`): the meshes are reordered into clusters of one
//!   draw-module segment each, so that the driver shades each vertex of a cluster once, and a
//!   cluster is not drawn at all when it is wholly back-facing (its normal cone faces away
//!   from the eye with a safety margin, see `facing_margin`) or wholly outside the view
//!   volume. Both tests are conservative: a skipped cluster would have produced no fragment,
//!   so the image is the one the whole mesh gives, bit for bit.

use std::sync::Arc;

use ash::vk;
use glam::{DMat3, DMat4, DVec3, DVec4};

use super::RgbImage;
use super::gpu_scene::SceneGpu;
use super::passes::{FramePasses, PassSplit};
use super::pixels::{TexelOrder, texels_to_rgb_into};
use super::prepare::PreparedScene;
use crate::mesh::cache_order::{Cluster, cluster_mesh};
use crate::vk::{
    ColorFormat, ColorUse, CommandContext, Framebuffer, Gpu, HostReadTarget, OffscreenTarget,
    RenderPass, TimestampQueries, VkError,
};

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

/// Where a slot's frame lands for the host: straight in a host-readable linear image where
/// memory is unified (no copy), else copied into a readback buffer.
enum Target {
    Host(HostReadTarget),
    Copy(OffscreenTarget),
}

impl Target {
    fn new(gpu: &Arc<Gpu>, width: u32, height: u32, host_read: bool) -> Result<Target, VkError> {
        Ok(if host_read && HostReadTarget::supported(gpu) {
            Target::Host(HostReadTarget::new(gpu, width, height)?)
        } else {
            Target::Copy(OffscreenTarget::new(
                gpu,
                width,
                height,
                ColorFormat::Unorm8,
            )?)
        })
    }

    /// How the colour leaves the last render pass of a frame.
    fn color_use(&self) -> ColorUse {
        match self {
            Target::Host(_) => ColorUse::HostRead,
            Target::Copy(_) => ColorUse::Readback,
        }
    }

    fn render_pass(&self) -> &RenderPass {
        match self {
            Target::Host(t) => &t.render_pass,
            Target::Copy(t) => &t.render_pass,
        }
    }

    fn framebuffer(&self) -> &Framebuffer {
        match self {
            Target::Host(t) => &t.framebuffer,
            Target::Copy(t) => &t.framebuffer,
        }
    }

    /// After the render pass: the copy to the readback buffer, if this target needs one.
    fn record_after_pass(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        if let Target::Copy(t) = self {
            t.record_readback(device, cmd);
        }
    }

    /// The last frame as RGB8 into `out` (3 bytes per pixel). After the fence.
    fn read_rgb(&self, out: &mut [u8]) -> Result<(), VkError> {
        match self {
            Target::Copy(t) => texels_to_rgb_into(t.pixels()?, TexelOrder::Rgba, out),
            Target::Host(t) => {
                let row = 3 * t.extent.width as usize;
                for (y, dst) in out.chunks_exact_mut(row).enumerate() {
                    texels_to_rgb_into(t.row(y as u32), TexelOrder::Rgba, dst);
                }
            }
        }
        Ok(())
    }
}

/// One frame in flight. Field order is drop order: the command buffer (its Drop waits for the
/// fence) before the timestamp pool and the target its commands use.
struct FrameSlot {
    commands: CommandContext,
    timestamps: Option<TimestampQueries>,
    target: Target,
    /// The triangles drawn by this slot's last frame.
    drawn_triangles: usize,
    /// The render passes of this slot's last frame.
    render_passes: usize,
}

/// The clusters of one draw (a material group of one object).
struct DrawClusters {
    /// Index of the object in the prepared scene.
    object: usize,
    clusters: Vec<Cluster>,
}

pub struct BatchRenderer {
    scene: SceneGpu,
    /// Vertices and triangles uploaded (border copies and padding included).
    vertices: usize,
    triangles: usize,
    slots: Vec<FrameSlot>,
    /// Per draw of `scene.draws`, its clusters (relative to the draw's first index); empty
    /// when not culling.
    draw_clusters: Vec<DrawClusters>,
    cull_back: bool,
    /// The device's subPixelPrecisionBits: how finely it snaps vertices before deciding
    /// facing, for the culling margin.
    subpixel_bits: u32,
    /// The render passes of a frame (one, or parts: `PassSplit`).
    passes: FramePasses,
    background: [f32; 4],
    width: u32,
    height: u32,
    gpu: Arc<Gpu>,
}

/// Timestamps written per frame: before the render pass and after the readback copy.
const TIMESTAMP_BEGIN: u32 = 0;
const TIMESTAMP_END: u32 = 1;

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
        let count = options.frames_in_flight.max(1);
        let mut object_clusters = Vec::new();
        if options.cull_clusters {
            for object in &mut prepared.objects {
                let (mesh, clusters) = cluster_mesh(&object.mesh);
                object.mesh = mesh;
                object_clusters.push(clusters);
            }
            // The meshes in file order are gone: hand their memory back before the upload
            // adds the device's copy (the peak of a large scene's setup).
            return_freed_memory();
        }
        let mut slots = Vec::with_capacity(count);
        for _ in 0..count {
            let timestamps = if options.timestamps {
                TimestampQueries::new(gpu, 2)?
            } else {
                None
            };
            slots.push(FrameSlot {
                commands: CommandContext::new(gpu)?,
                timestamps,
                target: Target::new(gpu, prepared.width, prepared.height, options.host_read)?,
                drawn_triangles: 0,
                render_passes: 0,
            });
        }
        // Every slot's render pass is compatible with the first's (same formats), so one
        // pipeline serves them all.
        let scene = {
            let (first, _) = slots.split_first_mut().expect("at least one slot");
            SceneGpu::new(
                gpu,
                prepared,
                first.target.render_pass(),
                &mut first.commands,
                count,
            )?
        };
        let mut draw_clusters = Vec::new();
        if options.cull_clusters {
            for (index, (object, clusters)) in
                prepared.objects.iter().zip(object_clusters).enumerate()
            {
                for group in &object.mesh.groups {
                    let range = group.first_index..group.first_index + group.index_count;
                    draw_clusters.push(DrawClusters {
                        object: index,
                        clusters: clusters
                            .iter()
                            .filter(|c| range.contains(&c.first_index))
                            .map(|c| Cluster {
                                first_index: c.first_index - group.first_index,
                                ..c.clone()
                            })
                            .collect(),
                    });
                }
            }
            if draw_clusters.len() != scene.draws.len() {
                return Err(VkError::Internal(
                    "clusters do not match the scene's draws".to_string(),
                ));
            }
        }
        // The device has its copy now: free the host's vertex and index data (the groups stay,
        // for the uniform blocks). Counted first, for reports.
        let vertices = prepared
            .objects
            .iter()
            .map(|o| o.mesh.positions.len())
            .sum();
        let triangles = prepared.triangle_count();
        for object in &mut prepared.objects {
            object.mesh.positions = Vec::new();
            object.mesh.normals = None;
            object.mesh.indices = Vec::new();
        }
        return_freed_memory();
        let passes = FramePasses::new(
            gpu,
            options.pass_split,
            triangles,
            ColorFormat::Unorm8.vk(),
            slots[0].target.color_use(),
        )?;
        let b = prepared.background;
        Ok(BatchRenderer {
            scene,
            vertices,
            triangles,
            slots,
            draw_clusters,
            cull_back: prepared.cull_back,
            subpixel_bits: gpu.info.limits.sub_pixel_precision_bits,
            passes,
            background: [b.x as f32, b.y as f32, b.z as f32, 1.0],
            width: prepared.width,
            height: prepared.height,
            gpu: gpu.clone(),
        })
    }

    /// Vertices uploaded (with cluster order, the border vertices' copies included).
    pub fn uploaded_vertices(&self) -> usize {
        self.vertices
    }

    /// Triangles uploaded (with cluster order, the padding included).
    pub fn uploaded_triangles(&self) -> usize {
        self.triangles
    }

    pub fn slot_count(&self) -> usize {
        self.slots.len()
    }

    pub fn is_pending(&self, slot: usize) -> bool {
        self.slots[slot].commands.is_pending()
    }

    /// The triangles the slot's last frame submitted to the driver (index count / 3, the
    /// clusters' padding included).
    pub fn drawn_triangles(&self, slot: usize) -> usize {
        self.slots[slot].drawn_triangles
    }

    /// The render passes the slot's last frame was cut into (see `PassSplit`).
    pub fn render_passes(&self, slot: usize) -> usize {
        self.slots[slot].render_passes
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Starts a frame of `prepared` (its current camera) in `slot`: waits for the slot's
    /// previous frame if it is still in flight (its pixels are then lost: call `finish`
    /// first to keep them), rewrites the slot's uniform copy, records and submits.
    ///
    /// Synchronisation: the uniform copy is written only after the fence of the last frame
    /// that read it (this slot's) has been waited on; the host writes are visible to the
    /// submission (host-coherent memory, and vkQueueSubmit makes earlier host writes
    /// available). Within the frame: the render pass's incoming dependency orders its clears
    /// after this slot's previous copy out of the colour image and its previous depth writes;
    /// its outgoing dependency makes the colour writes visible to the copy; a buffer barrier
    /// makes the copy visible to the host; the fence orders the host's read after all of it.
    pub fn submit(&mut self, slot: usize, prepared: &PreparedScene) -> Result<(), VkError> {
        self.slots[slot].commands.wait()?;
        self.scene.update_uniforms(slot, prepared)?;
        let runs = self.visible_runs(prepared);
        let device = &self.gpu.device;
        let s = &mut self.slots[slot];
        let cmd = s.commands.begin()?;
        if let Some(t) = &s.timestamps {
            t.record_reset(cmd);
            t.record_write(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, TIMESTAMP_BEGIN);
        }
        (s.drawn_triangles, s.render_passes) = self.passes.record(
            device,
            cmd,
            s.target.render_pass(),
            s.target.framebuffer(),
            self.background,
            &self.scene,
            slot,
            runs,
        );
        s.target.record_after_pass(device, cmd);
        if let Some(t) = &s.timestamps {
            t.record_write(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, TIMESTAMP_END);
        }
        s.commands.submit(&[], &[])
    }

    /// Waits for the slot's frame to finish on the device.
    pub fn wait(&mut self, slot: usize) -> Result<(), VkError> {
        self.slots[slot].commands.wait()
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
        self.wait(slot)?;
        let mut pixels = std::mem::replace(image, RgbImage::new(0, 0)).into_raw();
        pixels.resize(3 * self.width as usize * self.height as usize, 0);
        self.slots[slot].target.read_rgb(&mut pixels)?;
        *image = RgbImage::from_raw(self.width, self.height, pixels).expect("3 bytes per pixel");
        Ok(())
    }

    /// Whether the slots' frames are read straight from linear images (no copy).
    pub fn reads_directly(&self) -> bool {
        matches!(self.slots[0].target, Target::Host(_))
    }

    /// Device time of the slot's last frame, from its timestamps (None without them). Call
    /// after `wait` or `finish`.
    pub fn gpu_time_s(&self, slot: usize) -> Result<Option<f64>, VkError> {
        match &self.slots[slot].timestamps {
            Some(t) => Ok(Some(t.elapsed_s(TIMESTAMP_BEGIN, TIMESTAMP_END)?)),
            None => Ok(None),
        }
    }

    /// Per draw, the runs (first index relative to the draw, index count) of clusters that
    /// may be visible; the whole draw when not culling.
    fn visible_runs(&self, prepared: &PreparedScene) -> Vec<Vec<(u32, u32)>> {
        if self.draw_clusters.is_empty() {
            return self.scene.whole_draws();
        }
        let views: Vec<ObjectView> = prepared
            .objects
            .iter()
            .map(|o| {
                ObjectView::new(
                    &o.model_view,
                    &prepared.projection,
                    (self.width, self.height),
                    self.subpixel_bits,
                )
            })
            .collect();
        self.draw_clusters
            .iter()
            .map(|d| {
                let view = &views[d.object];
                let mut runs: Vec<(u32, u32)> = Vec::new();
                for c in &d.clusters {
                    if !view.may_draw(c, self.cull_back) {
                        continue;
                    }
                    match runs.last_mut() {
                        Some((first, count)) if *first + *count == c.first_index => {
                            *count += c.index_count
                        }
                        _ => runs.push((c.first_index, c.index_count)),
                    }
                }
                runs
            })
            .collect()
    }
}

impl Drop for BatchRenderer {
    fn drop(&mut self) {
        // Every frame in flight finishes before the scene's buffers and pipeline go.
        for s in &mut self.slots {
            if s.commands.wait().is_err() {
                self.gpu.wait_idle();
            }
        }
    }
}

/// Hands the heap memory freed by the upload (the host meshes, the staging copies, the
/// original order of a clustered mesh: tens of MB for a large mesh) back to the system.
/// glibc keeps freed blocks below its mmap threshold for reuse by the same thread's arena,
/// which the driver's threads do not use; without this they would stay resident.
fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        unsafe extern "C" {
            fn malloc_trim(pad: usize) -> std::ffi::c_int;
        }
        // SAFETY: glibc's malloc_trim takes any pad, is thread-safe and only returns free
        // memory to the system.
        unsafe { malloc_trim(0) };
    }
}

/// What one object's clusters are tested against in one frame, in object space.
struct ObjectView {
    /// The eye in object space, homogeneous: (position, 1) for a perspective camera,
    /// (direction towards the viewer, 0) for an orthographic one. A triangle with normal n
    /// (from its counter-clockwise winding) through point p faces the viewer iff
    /// dot(n, eye.xyz - eye.w * p) > 0, in any space an affine map takes to eye space; the
    /// mirror sign is undone by the index swap the upload makes for mirrored objects.
    eye: Option<DVec4>,
    /// The eye point (even for an orthographic camera), for the error bound.
    eye_point: DVec3,
    /// An upper bound of the condition number of the model's linear part: how much a
    /// non-uniform scale can distort angles, for the error bound.
    condition: f64,
    /// Largest stretch of the model-view's linear part, to bound a sphere in eye space.
    max_scale: f64,
    /// Pixels per eye-space unit at depth 1 (perspective) or at any depth (orthographic),
    /// the smaller of the two axes.
    pixels_per_unit: f64,
    orthographic: bool,
    /// The device's vertex snapping step, in pixels.
    snap_px: f64,
    model_view: DMat4,
    /// The six planes of the view volume in eye space, normalised (inside: >= 0).
    planes: [DVec4; 6],
}

impl ObjectView {
    fn new(
        model_view: &DMat4,
        projection: &DMat4,
        (width, height): (u32, u32),
        subpixel_bits: u32,
    ) -> ObjectView {
        let linear = DMat3::from_mat4(*model_view);
        let det = linear.determinant();
        let inverse = model_view.inverse();
        let invertible = det.is_finite()
            && det.abs() > 1e-300
            && inverse.to_cols_array().iter().all(|v| v.is_finite());
        let orthographic = projection.row(3) == DVec4::new(0.0, 0.0, 0.0, 1.0);
        let eye_eye = if orthographic {
            DVec4::new(0.0, 0.0, 1.0, 0.0)
        } else {
            DVec4::new(0.0, 0.0, 0.0, 1.0)
        };
        let (smallest, largest) = singular_values(&linear);
        let condition = if invertible && smallest > 0.0 {
            largest / smallest
        } else {
            f64::INFINITY
        };
        let eye_point = (inverse * DVec4::new(0.0, 0.0, 0.0, 1.0)).truncate();
        // Vulkan clip volume: -w <= x <= w, -w <= y <= w, 0 <= z <= w.
        let (x, y, z, w) = (
            projection.row(0),
            projection.row(1),
            projection.row(2),
            projection.row(3),
        );
        let planes = [w + x, w - x, w + y, w - y, z, w - z].map(|p| {
            let len = p.truncate().length();
            if len > 0.0 && len.is_finite() {
                p / len
            } else {
                // No usable plane: keep everything on its inside.
                DVec4::new(0.0, 0.0, 0.0, 1.0)
            }
        });
        ObjectView {
            eye: invertible.then(|| inverse * eye_eye),
            eye_point,
            condition,
            max_scale: largest,
            pixels_per_unit: (projection.x_axis.x.abs() * width as f64 / 2.0)
                .min(projection.y_axis.y.abs() * height as f64 / 2.0),
            orthographic,
            snap_px: 0.5f64.powi(subpixel_bits.min(16) as i32),
            model_view: *model_view,
            planes,
        }
    }

    /// False only when no triangle of the cluster can produce a fragment.
    fn may_draw(&self, c: &Cluster, cull_back: bool) -> bool {
        !(self.outside_view(c) || (cull_back && self.back_facing(c)))
    }

    /// The cluster's sphere lies wholly outside one plane of the view volume.
    fn outside_view(&self, c: &Cluster) -> bool {
        let center = self.model_view * DVec4::from((c.center, 1.0));
        let radius = c.radius * self.max_scale;
        // Relative and absolute slack for the f32 transform on the device.
        let slack = 1e-5 * (radius + center.truncate().length()) + 1e-9;
        if !(center.is_finite() && radius.is_finite()) {
            return false;
        }
        self.planes
            .iter()
            .any(|p| p.dot(center) < -(radius + slack))
    }

    /// Every triangle of the cluster faces away from the eye by more than `facing_margin`.
    fn back_facing(&self, c: &Cluster) -> bool {
        let (Some(eye), Some(cone)) = (self.eye, c.cone) else {
            return false;
        };
        let distance = (self.eye_point - c.center).length() + c.radius;
        // The thinnest triangle's thickness in pixels, at most: in eye space at least
        // thickness / condition of the distance's share (the scales cancel but for the
        // condition), seen at depth at most that distance.
        let depth = if self.orthographic { 1.0 } else { distance };
        let thickness_px = c.thickness * self.pixels_per_unit / (self.condition * depth);
        let margin = facing_margin(
            distance,
            c.thickness,
            self.condition,
            self.snap_px / thickness_px,
        );
        if !margin.is_finite() {
            return false;
        }
        if eye.w == 0.0 {
            // Orthographic: every triangle sees the viewer along one direction d; all face
            // away when the angle between the cone's axis and d exceeds 90 degrees plus the
            // cone's half-angle.
            let d = eye.truncate();
            let Some(d) = d.try_normalize() else {
                return false;
            };
            let angle = cone.axis.dot(d).clamp(-1.0, 1.0).acos();
            return angle > std::f64::consts::FRAC_PI_2 + cone.half_angle + margin;
        }
        // Perspective: for a triangle with unit normal n (within the cone) through p,
        // dot(n, eye - p) = dot(n, v) + dot(n, centre - p) <= |v| cos(angle(axis, v) -
        // half_angle) + plane_offset, with v = eye - centre; negative when that angle exceeds
        // 90 degrees + asin(plane_offset / |v|).
        let v = eye.truncate() / eye.w - c.center;
        let len = v.length();
        let outside = len > c.plane_offset.max(0.0);
        if !outside || !len.is_finite() {
            return false;
        }
        let angle = (cone.axis.dot(v) / len).clamp(-1.0, 1.0).acos();
        let spread = (c.plane_offset / len).clamp(-1.0, 1.0).asin();
        angle > std::f64::consts::FRAC_PI_2 + cone.half_angle + spread + margin
    }
}

/// The smallest and largest singular values of `m`: the square roots of the extreme
/// eigenvalues of the symmetric m^T m, in closed form (Smith's trigonometric method). The
/// largest is rounded up a little, the smallest down, so that both stay bounds.
fn singular_values(m: &DMat3) -> (f64, f64) {
    let a = m.transpose() * *m;
    let (a11, a22, a33) = (a.x_axis.x, a.y_axis.y, a.z_axis.z);
    let (a12, a13, a23) = (a.y_axis.x, a.z_axis.x, a.z_axis.y);
    let p1 = a12 * a12 + a13 * a13 + a23 * a23;
    let (low, high) = if p1 == 0.0 {
        (a11.min(a22).min(a33), a11.max(a22).max(a33))
    } else {
        let q = (a11 + a22 + a33) / 3.0;
        let p2 = (a11 - q).powi(2) + (a22 - q).powi(2) + (a33 - q).powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let b = (a - DMat3::from_diagonal(DVec3::splat(q))) * (1.0 / p);
        let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        let high = q + 2.0 * p * phi.cos();
        let low = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
        (low, high)
    };
    let slack = 1e-12 * high.abs();
    ((low - slack).max(0.0).sqrt(), (high + slack).sqrt())
}

/// The angle (radians) by which a cluster must face away for its triangles' facing on the
/// device to be certain. Two errors move the device's window coordinates:
/// - f32 rounding, a few units in the last place (relative ~1e-7 of the distance to the
///   eye): a triangle of thickness t (2 * area / perimeter) at distance D seen at angle a
///   from edge-on has a projected area that outweighs it when sin(a) > ~1e-6 * D / t; the
///   margin takes 20 times that, times how much a non-uniform scale may bend angles;
/// - snapping to the device's subpixel grid (lavapipe decides facing before it, most GPUs
///   after), half a step per coordinate: outweighed when sin(a) > step / thickness in
///   pixels (`snap_ratio`); the margin takes 4 times that.
///
/// It is never less than 1e-3 radians.
fn facing_margin(distance: f64, thickness: f64, condition: f64, snap_ratio: f64) -> f64 {
    let proper = thickness > 0.0 && snap_ratio.is_finite();
    if !proper {
        return f64::INFINITY;
    }
    let s = (2e-5 * condition * distance / thickness).max(4.0 * snap_ratio);
    if s >= 1.0 {
        f64::INFINITY
    } else {
        s.asin().max(1e-3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::transform::{gl_to_vulkan_clip, look_at, ortho, perspective};
    use crate::mesh::{NormalOptions, finish_mesh, load_raw};
    use crate::scene::{Geometry, MaterialOverride, NormalSource};

    #[test]
    fn singular_values_of_a_rotated_scale() {
        let r = DMat3::from_rotation_y(0.7) * DMat3::from_rotation_x(-0.3);
        let m = r * DMat3::from_diagonal(DVec3::new(2.0, 0.5, 3.0)) * r.transpose();
        let (lo, hi) = singular_values(&m);
        assert!(
            (lo - 0.5).abs() < 1e-9 && (hi - 3.0).abs() < 1e-9,
            "{lo} {hi}"
        );
        let (lo, hi) = singular_values(&DMat3::from_rotation_z(1.1));
        assert!(
            (lo - 1.0).abs() < 1e-9 && (hi - 1.0).abs() < 1e-9,
            "{lo} {hi}"
        );
        let (lo, _) = singular_values(&DMat3::from_diagonal(DVec3::new(1.0, 0.0, 1.0)));
        assert_eq!(lo, 0.0);
    }

    /// A small deterministic generator (no dependency for a test).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// Every cluster the view skips for facing has, in exact f64 arithmetic on the mesh's own f32
    /// positions, only triangles facing away (perspective and orthographic, mirrored and
    /// non-uniformly scaled models); every cluster skipped as outside the view has all its
    /// vertices outside one plane of the clip volume; and neither test is vacuous.
    #[test]
    fn skipped_clusters_only_hold_back_faces() {
        let raw = load_raw(
            &Geometry::Sphere {
                stacks: 60,
                slices: 90,
            },
            &MaterialOverride::default(),
        )
        .unwrap();
        let mesh = finish_mesh(
            raw,
            Some(NormalOptions {
                source: NormalSource::File,
                crease_angle_deg: 180.0,
            }),
        )
        .unwrap();
        let (mesh, clusters) = cluster_mesh(&mesh);
        let mut rng = Lcg(7);
        let (mut skipped, mut outside) = (0, 0);
        for case in 0..200 {
            let scale = DVec3::new(
                rng.range(0.3, 3.0) * if case % 3 == 0 { -1.0 } else { 1.0 },
                rng.range(0.3, 3.0),
                rng.range(0.3, 3.0),
            );
            let model = DMat4::from_translation(DVec3::new(rng.range(-1.0, 1.0), 0.0, 0.0))
                * DMat4::from_rotation_y(rng.range(0.0, 6.3))
                * DMat4::from_rotation_x(rng.range(0.0, 6.3))
                * DMat4::from_scale(scale);
            let dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize();
            let eye = dir * rng.range(2.0, 12.0);
            let view = look_at(eye, DVec3::ZERO, DVec3::Y);
            let projection = gl_to_vulkan_clip()
                * if case % 2 == 0 {
                    perspective(if case % 4 == 0 { 20.0 } else { 50.0 }, 1.5, 0.1, 100.0)
                } else {
                    ortho(-2.0, 2.0, -1.5, 1.5, 0.1, 100.0)
                };
            let model_view = view * model;
            let object = ObjectView::new(&model_view, &projection, (640, 480), 8);
            // The upload swaps the first two corners of a mirrored object's triangles.
            let mirrored = DMat3::from_mat4(model).determinant() < 0.0;
            let world = |v: u32| {
                let p = DVec3::from_array(mesh.positions[v as usize].map(f64::from));
                (model_view * DVec4::from((p, 1.0))).truncate()
            };
            for c in &clusters {
                let range = c.first_index as usize..(c.first_index + c.index_count) as usize;
                if object.outside_view(c) {
                    outside += 1;
                    // Some plane of the clip volume has every vertex outside.
                    let clip: Vec<DVec4> = mesh.indices[range.clone()]
                        .iter()
                        .map(|&v| projection * DVec4::from((world(v), 1.0)))
                        .collect();
                    let planes: [fn(DVec4) -> f64; 6] = [
                        |p| p.w + p.x,
                        |p| p.w - p.x,
                        |p| p.w + p.y,
                        |p| p.w - p.y,
                        |p| p.z,
                        |p| p.w - p.z,
                    ];
                    assert!(
                        planes.iter().any(|f| clip.iter().all(|&p| f(p) < 0.0)),
                        "case {case}: a skipped cluster is in view"
                    );
                }
                if !object.back_facing(c) {
                    continue;
                }
                skipped += 1;
                for t in mesh.indices[range].chunks_exact(3) {
                    let (a, b, cc) = if mirrored {
                        (world(t[1]), world(t[0]), world(t[2]))
                    } else {
                        (world(t[0]), world(t[1]), world(t[2]))
                    };
                    let n = (b - a).cross(cc - a);
                    // Eye space: the eye at the origin, or looking along -z.
                    let towards = if case % 2 == 0 { -a } else { DVec3::Z };
                    assert!(
                        n.dot(towards) < 0.0,
                        "case {case}: a skipped triangle faces the eye"
                    );
                }
            }
        }
        assert!(skipped > 1000, "only {skipped} clusters skipped for facing");
        assert!(
            outside > 20,
            "only {outside} clusters skipped outside the view"
        );
    }
}
