//! The viewer's immediate-mode UI on the device: egui's meshes drawn by egui-ash-renderer
//! inside a frame's last render pass, its textures uploaded, and images of the viewer's own (a
//! split view's difference pane) shown through it pixel for pixel. The bridge lives here
//! because that renderer takes the raw device, render pass, queue and allocator, which never
//! leave `vk`.
//!
//! Synchronisation. egui-ash-renderer keeps one vertex and index buffer per frame in flight and
//! rewrites the next one at each draw: with as many as the frame ring has slots, the buffer
//! rewritten was last read two UI frames ago, which the ring's fence wait for this slot covers.
//! So each of its renderers draws at most once per frame: one for the frame's last render pass
//! (`record`), one for the frame's layer (`record` with `layer`, the panel drawn again only
//! when it changes, `render::Layer`); the draw before last of either was two or more frames ago.
//! Its texture uploads are submissions of their own (waited on with `vkQueueWaitIdle`) that
//! create or destroy images a frame in flight may sample, so every texture change first waits
//! for the device to be idle; a change to part of a texture is applied to a copy kept here and
//! uploaded whole, because the renderer's partial upload moves the image from UNDEFINED, which
//! may discard the rest of it. Texture changes are rare (the font atlas at the start and when
//! new glyphs appear), so the waits cost nothing in steady state.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;
use egui::epaint::{ClippedPrimitive, ImageDelta};
use egui::{Color32, ColorImage, ImageData, TextureId, TexturesDelta};
use egui_ash_renderer::allocator::GpuAllocator;
use egui_ash_renderer::{Options, RenderMode, Renderer, RendererError, vulkan};

use super::commands::{CommandContext, Recorder};
use super::memory::{Buffer, COLOR_LAYERS, Image, image_barrier};
use super::render_pass::RenderPass;
use super::{Gpu, VkError};

/// egui's renderer, the pool its uploads take command buffers from, and the exact images.
// Field order is drop order: the renderer (its pipeline, buffers, textures) and the images
// before the pool and the Gpu.
pub struct UiRenderer {
    renderer: Renderer<GpuAllocator>,
    /// The same for the frame's layer (the same textures, none of the exact images).
    layer_renderer: Renderer<GpuAllocator>,
    images: HashMap<u32, ExactImage>,
    /// egui's own textures as last uploaded, to apply partial changes to.
    texture_copies: HashMap<TextureId, ColorImage>,
    upload_pool: vk::CommandPool,
    /// The image descriptors' layout (the renderer's, made alike) and pool.
    set_layout: vk::DescriptorSetLayout,
    set_pool: vk::DescriptorPool,
    nearest: vk::Sampler,
    /// A failure while recording (a buffer the renderer could not grow), reported after.
    error: Option<VkError>,
    gpu: Arc<Gpu>,
}

/// An image shown texel for texel: RGBA32F holding k/255 for the 8-bit value k wanted, which
/// the renderer's fragment shader (vertex colour, white, times texel) writes back; sampled
/// NEAREST.
struct ExactImage {
    image: Image,
    set: vk::DescriptorSet,
    /// The renderer's id for it.
    id: TextureId,
}

/// Descriptor sets for exact images at once (one per split-view pane at most).
const MAX_EXACT_IMAGES: u32 = 4;

fn renderer_error(what: &'static str, e: RendererError) -> VkError {
    match e {
        RendererError::Vulkan(result) => VkError::call(what, result),
        RendererError::GpuAllocator(source) => VkError::Allocation {
            what: what.to_string(),
            bytes: 0,
            source,
        },
        other => VkError::Internal(format!("{what}: {other}")),
    }
}

impl UiRenderer {
    /// For frames drawn with `render_pass` (and every pass compatible with it), with
    /// `frames_in_flight` frames recorded ahead.
    pub fn new(
        gpu: &Arc<Gpu>,
        render_pass: &RenderPass,
        frames_in_flight: usize,
    ) -> Result<UiRenderer, VkError> {
        let new_renderer = || {
            Renderer::with_gpu_allocator(
                gpu.shared_allocator(),
                gpu.device.clone(),
                RenderMode::RenderPass(render_pass.raw()),
                Options {
                    in_flight_frames: frames_in_flight.max(1),
                    enable_depth_test: false,
                    enable_depth_write: false,
                    // No per-pixel gamma: see `prepare_primitives`.
                    srgb_framebuffer: true,
                },
            )
            .map_err(|e| renderer_error("creating the UI renderer", e))
        };
        let mut ui = UiRenderer {
            renderer: new_renderer()?,
            layer_renderer: new_renderer()?,
            images: HashMap::new(),
            texture_copies: HashMap::new(),
            upload_pool: vk::CommandPool::null(),
            set_layout: vk::DescriptorSetLayout::null(),
            set_pool: vk::DescriptorPool::null(),
            nearest: vk::Sampler::null(),
            error: None,
            gpu: gpu.clone(),
        };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        let device = &gpu.device;
        // SAFETY: valid create infos on a live device; each handle is owned by `ui` as soon as
        // it exists, so an error below still destroys what was made.
        unsafe {
            ui.upload_pool = device
                .create_command_pool(&pool_info, None)
                .map_err(|r| VkError::call("vkCreateCommandPool", r))?;
            ui.nearest = device
                .create_sampler(&sampler_info, None)
                .map_err(|r| VkError::call("vkCreateSampler", r))?;
        }
        ui.set_layout = vulkan::create_vulkan_descriptor_set_layout(&gpu.device)
            .map_err(|e| renderer_error("the UI image layout", e))?;
        ui.set_pool = vulkan::create_vulkan_descriptor_pool(&gpu.device, MAX_EXACT_IMAGES)
            .map_err(|e| renderer_error("the UI image descriptor pool", e))?;
        Ok(ui)
    }

    /// Applies egui's texture changes of one UI frame (before its primitives are drawn).
    /// Waits for the device to be idle first when there are any (module docs).
    pub fn update_textures(&mut self, mut delta: TexturesDelta) -> Result<(), VkError> {
        let applied = self.apply_textures(&delta);
        // Handled either way (egui asks that no change be dropped unseen).
        delta.clear();
        applied
    }

    fn apply_textures(&mut self, delta: &TexturesDelta) -> Result<(), VkError> {
        if delta.is_empty() {
            return Ok(());
        }
        self.gpu.wait_idle();
        for (id, deltas) in &delta.set {
            for d in deltas {
                let whole = self.apply_to_copy(*id, d)?;
                let full = ImageDelta::full(ImageData::Color(Arc::new(whole)), d.options);
                for renderer in [&mut self.renderer, &mut self.layer_renderer] {
                    renderer
                        .set_texture(self.gpu.queue, self.upload_pool, *id, &full)
                        .map_err(|e| renderer_error("uploading a UI texture", e))?;
                }
            }
        }
        for id in &delta.free {
            self.texture_copies.remove(id);
            for renderer in [&mut self.renderer, &mut self.layer_renderer] {
                renderer
                    .free_texture(*id)
                    .map_err(|e| renderer_error("freeing a UI texture", e))?;
            }
        }
        Ok(())
    }

    /// The whole texture `id` after `delta`, kept as its copy.
    fn apply_to_copy(&mut self, id: TextureId, delta: &ImageDelta) -> Result<ColorImage, VkError> {
        let ImageData::Color(patch) = &delta.image;
        let image = match delta.pos {
            None => (**patch).clone(),
            Some([x0, y0]) => {
                let mut whole = self.texture_copies.get(&id).cloned().ok_or_else(|| {
                    VkError::Internal(format!("egui changed part of texture {id:?}, never set"))
                })?;
                let [w, h] = patch.size;
                if x0 + w > whole.size[0] || y0 + h > whole.size[1] {
                    return Err(VkError::Internal(format!(
                        "egui's change to texture {id:?} lies outside it"
                    )));
                }
                for row in 0..h {
                    let dst = (y0 + row) * whole.size[0] + x0;
                    whole.pixels[dst..dst + w].copy_from_slice(&patch.pixels[row * w..][..w]);
                }
                whole
            }
        };
        self.texture_copies.insert(id, image.clone());
        Ok(image)
    }

    /// Sets exact image `slot` (0..4) to `pixels` (8-bit RGB, row 0 at the top, `width` x
    /// `height`), creating or resizing it; returns the texture id egui draws it with. Waits
    /// for the device to be idle (a frame in flight may sample the image).
    pub fn set_exact_image(
        &mut self,
        slot: u32,
        width: u32,
        height: u32,
        pixels: &[u8],
    ) -> Result<TextureId, VkError> {
        if slot >= MAX_EXACT_IMAGES || pixels.len() != (width * height * 3) as usize {
            return Err(VkError::Internal(format!(
                "exact image {slot}: {} bytes for {width}x{height}",
                pixels.len()
            )));
        }
        self.gpu.wait_idle();
        let extent = vk::Extent2D { width, height };
        if self
            .images
            .get(&slot)
            .is_some_and(|i| i.image.extent() != extent)
        {
            self.drop_exact(slot);
        }
        if !self.images.contains_key(&slot) {
            let image = Image::new(
                &self.gpu,
                "UI exact image",
                extent,
                vk::Format::R32G32B32A32_SFLOAT,
                vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
                vk::SampleCountFlags::TYPE_1,
                false,
            )?;
            let set = vulkan::create_vulkan_descriptor_set(
                &self.gpu.device,
                self.set_layout,
                self.set_pool,
                image.view(),
                self.nearest,
            )
            .map_err(|e| renderer_error("the UI image descriptor set", e))?;
            let id = self.renderer.add_user_texture(set);
            self.images.insert(slot, ExactImage { image, set, id });
        }
        // The shader writes texel times the (white: 1.0) vertex colour: k/255 is level k.
        let levels: Vec<f32> = (0..=255u32).map(|k| (k as f32) / 255.0).collect();
        let texels: Vec<f32> = pixels
            .chunks_exact(3)
            .flat_map(|rgb| [rgb[0], rgb[1], rgb[2], 255].map(|c| levels[c as usize]))
            .collect();
        let bytes: &[u8] = bytemuck::cast_slice(&texels);
        let staging = Buffer::with_data(
            &self.gpu,
            "UI exact image staging",
            bytes,
            vk::BufferUsageFlags::TRANSFER_SRC,
        )?;
        let target = &self.images[&slot];
        CommandContext::run_once(&self.gpu, |rec| {
            rec.upload_sampled_image(&staging, &target.image)
        })?;
        Ok(target.id)
    }

    /// Drops exact image `slot`, if any (the device is idle).
    fn drop_exact(&mut self, slot: u32) {
        if let Some(old) = self.images.remove(&slot) {
            self.renderer.remove_user_texture(old.id);
            // SAFETY: the device is idle (the caller waited); the set came from this pool,
            // which allows freeing sets one by one.
            unsafe {
                let _ = self
                    .gpu
                    .device
                    .free_descriptor_sets(self.set_pool, &[old.set]);
            }
        }
    }

    /// Drops every exact image but those in `keep`.
    pub fn retain_exact_images(&mut self, keep: &[u32]) {
        let gone: Vec<u32> = self
            .images
            .keys()
            .copied()
            .filter(|s| !keep.contains(s))
            .collect();
        if gone.is_empty() {
            return;
        }
        self.gpu.wait_idle();
        for slot in gone {
            self.drop_exact(slot);
        }
    }

    /// Makes tessellated `primitives` ready for `record`, once per UI frame. The renderer runs
    /// in its sRGB-framebuffer mode, whose fragment shader is texel times vertex colour with
    /// no per-pixel gamma (on lavapipe the three per-pixel powers of the other mode cost more
    /// than the rest of the panel); its vertex shader still raises the colour to 2.2, so each
    /// vertex colour (egui's, gamma-encoded, what the UNORM target wants) is raised to 1/2.2
    /// here, and the target receives egui's colour (within a level of rounding).
    pub fn prepare_primitives(primitives: &mut [ClippedPrimitive]) {
        let table: Vec<u8> = (0..=255u32)
            .map(|c| ((c as f64 / 255.0).powf(1.0 / 2.2) * 255.0).round() as u8)
            .collect();
        for p in primitives {
            if let egui::epaint::Primitive::Mesh(mesh) = &mut p.primitive {
                for v in &mut mesh.vertices {
                    let [r, g, b, a] = v.color.to_array();
                    v.color = Color32::from_rgba_premultiplied(
                        table[r as usize],
                        table[g as usize],
                        table[b as usize],
                        a,
                    );
                }
            }
        }
    }

    /// Records egui's `primitives` (after `prepare_primitives`) for a `extent` framebuffer at
    /// `pixels_per_point`, inside a render pass compatible with the one the renderer was made
    /// for: in the frame's last render pass, or with `layer` in the frame's layer, drawn with
    /// the other renderer (module docs; its `primitives` use none of the exact images). A
    /// failure is kept for `take_error` (nothing is recorded then).
    pub fn record(
        &mut self,
        rec: &mut Recorder,
        extent: vk::Extent2D,
        pixels_per_point: f32,
        primitives: &[ClippedPrimitive],
        layer: bool,
    ) {
        let (renderer, what) = if layer {
            (&mut self.layer_renderer, "recording the UI's layer")
        } else {
            (&mut self.renderer, "recording the UI")
        };
        if let Err(e) = renderer.cmd_draw(rec.cmd, extent, pixels_per_point, primitives) {
            self.error = Some(renderer_error(what, e));
        }
    }

    /// The failure of the last `record`, if any.
    pub fn take_error(&mut self) -> Option<VkError> {
        self.error.take()
    }
}

impl Drop for UiRenderer {
    fn drop(&mut self) {
        // Frames that drew the UI may still run.
        self.gpu.wait_idle();
        self.images.clear();
        // SAFETY: nothing in flight uses them (waited above); each was made here, or is null.
        unsafe {
            let device = &self.gpu.device;
            device.destroy_descriptor_pool(self.set_pool, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
            device.destroy_sampler(self.nearest, None);
            device.destroy_command_pool(self.upload_pool, None);
        }
    }
}

impl Recorder<'_> {
    /// Copies `src` (tightly packed texels) into the whole of `image` and makes it readable
    /// by fragment shaders: UNDEFINED → TRANSFER_DST (its old contents go), copy,
    /// TRANSFER_DST → SHADER_READ_ONLY, visible to fragment-shader reads after it.
    fn upload_sampled_image(&mut self, src: &Buffer, image: &Image) {
        self.uses(src.in_use());
        self.uses(image.in_use());
        let to_transfer = image_barrier(
            image.raw(),
            vk::ImageAspectFlags::COLOR,
            (
                vk::ImageLayout::UNDEFINED,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            ),
            vk::AccessFlags::empty(),
            vk::AccessFlags::TRANSFER_WRITE,
        );
        let to_shader = to_transfer
            .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .new_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::SHADER_READ);
        let extent = image.extent();
        let region = vk::BufferImageCopy::default()
            .image_subresource(COLOR_LAYERS)
            .image_extent(extent.into());
        // SAFETY: recording outside a render pass; the buffer holds the whole image's texels
        // (the caller sized it) and both are kept past the fence.
        unsafe {
            self.image_barriers(
                vk::PipelineStageFlags::FRAGMENT_SHADER,
                vk::PipelineStageFlags::TRANSFER,
                &[to_transfer],
            );
            self.device.cmd_copy_buffer_to_image(
                self.cmd,
                src.raw(),
                image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            );
            self.image_barriers(
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::FRAGMENT_SHADER,
                &[to_shader],
            );
        }
    }
}

/// A mesh showing an exact image over `rect` (in points), untinted: as a mesh, not an image
/// shape, so that egui does not feather its edges.
pub fn exact_image_mesh(id: TextureId, rect: egui::Rect) -> egui::Mesh {
    let mut mesh = egui::Mesh::with_texture(id);
    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    mesh.add_rect_with_uv(rect, uv, Color32::WHITE);
    mesh
}
