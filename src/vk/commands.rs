//! Command pool, command buffer and fence (`CommandContext`: record, submit, wait), and the
//! commands the renderers record (`Recorder`), each taking the owners of what it uses so that
//! no raw handle leaves the backend. Every command keeps what it names alive until the
//! submission's fence has signalled (module `in_use`), so any owner may drop an object right
//! after recording or submitting a command that uses it.

use std::sync::Arc;

use ash::vk;

use super::in_use::InUse;
use super::memory::Buffer;
use super::pipeline::{DescriptorSet, Pipeline, PipelineLayout};
use super::render_pass::{DEPTH_CLEAR, Framebuffer, RenderPass};
use super::swapchain::Semaphore;
use super::timestamps::TimestampQueries;
use super::{Gpu, VkError};

/// One primary command buffer from its own pool, with the fence its submissions signal.
/// Single-threaded use: recording and submission happen on the thread that owns it.
pub struct CommandContext {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    /// A submission is in flight and has not been waited on.
    pending: bool,
    /// What the commands recorded since the last wait use, kept until their fence (dropped
    /// after `Drop` has waited).
    in_use: Vec<InUse>,
    gpu: Arc<Gpu>,
}

impl CommandContext {
    /// A command pool with one primary command buffer and an unsignalled fence.
    pub fn new(gpu: &Arc<Gpu>) -> Result<CommandContext, VkError> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create infos on a live device; each handle is owned by `ctx` as soon
        // as it exists, so an error below still destroys what was made.
        let pool = unsafe { gpu.device.create_command_pool(&pool_info, None) }
            .map_err(|r| VkError::call("vkCreateCommandPool", r))?;
        let mut ctx = CommandContext {
            pool,
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            pending: false,
            in_use: Vec::new(),
            gpu: gpu.clone(),
        };
        let alloc_info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is live and owned by `ctx`; the buffer is freed with it.
        ctx.cmd = unsafe { gpu.device.allocate_command_buffers(&alloc_info) }
            .map_err(|r| VkError::call("vkAllocateCommandBuffers", r))?[0];
        // SAFETY: valid create info on a live device; owned by `ctx` from here.
        ctx.fence = unsafe {
            gpu.device
                .create_fence(&vk::FenceCreateInfo::default(), None)
        }
        .map_err(|r| VkError::call("vkCreateFence", r))?;
        Ok(ctx)
    }

    /// Waits for any earlier submission, then begins recording a one-time submission. The
    /// recording ends with `submit` (or is reset by the next `begin`).
    pub fn begin(&mut self) -> Result<Recorder<'_>, VkError> {
        self.wait()?;
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let device = &self.gpu.device;
        // SAFETY: the buffer is not in use (waited above) and its pool allows resets.
        unsafe {
            device
                .reset_command_buffer(self.cmd, vk::CommandBufferResetFlags::empty())
                .map_err(|r| VkError::call("vkResetCommandBuffer", r))?;
            device
                .begin_command_buffer(self.cmd, &info)
                .map_err(|r| VkError::call("vkBeginCommandBuffer", r))?;
        }
        Ok(Recorder {
            device: &self.gpu.device,
            cmd: self.cmd,
            in_use: &mut self.in_use,
        })
    }

    /// Ends recording and submits, signalling the fence; the submission waits on `wait`
    /// (each at its stage) and signals `signal` (for presentation).
    pub fn submit(
        &mut self,
        wait: &[(&Semaphore, vk::PipelineStageFlags)],
        signal: &[&Semaphore],
    ) -> Result<(), VkError> {
        self.in_use.extend(wait.iter().map(|w| w.0.in_use()));
        self.in_use.extend(signal.iter().map(|s| s.in_use()));
        let wait_semaphores: Vec<vk::Semaphore> = wait.iter().map(|w| w.0.raw()).collect();
        let wait_stages: Vec<vk::PipelineStageFlags> = wait.iter().map(|w| w.1).collect();
        let signal_semaphores: Vec<vk::Semaphore> = signal.iter().map(|s| s.raw()).collect();
        let cmds = [self.cmd];
        let submit = vk::SubmitInfo::default()
            .command_buffers(&cmds)
            .wait_semaphores(&wait_semaphores)
            .wait_dst_stage_mask(&wait_stages)
            .signal_semaphores(&signal_semaphores);
        let device = &self.gpu.device;
        // SAFETY: the command buffer is in the recording state (begun by `begin`, which
        // hands out the only recorder); the fence is unsignalled (reset after each wait).
        unsafe {
            device
                .end_command_buffer(self.cmd)
                .map_err(|r| VkError::call("vkEndCommandBuffer", r))?;
            device
                .queue_submit(self.gpu.queue, &[submit], self.fence)
                .map_err(|r| VkError::call("vkQueueSubmit", r))?;
        }
        self.pending = true;
        Ok(())
    }

    /// Blocks until the last submission has finished on the device, then lets go of what
    /// its commands used. Its fence signal makes every device write of that submission, and
    /// of every earlier submission to the queue, available; host reads after this see them
    /// (the memory is HOST_COHERENT and readbacks end with a HOST_READ barrier).
    pub fn wait(&mut self) -> Result<(), VkError> {
        if self.pending {
            let device = &self.gpu.device;
            // SAFETY: the fence belongs to this device and was submitted.
            unsafe {
                device
                    .wait_for_fences(&[self.fence], true, u64::MAX)
                    .map_err(|r| VkError::call("vkWaitForFences", r))?;
                device
                    .reset_fences(&[self.fence])
                    .map_err(|r| VkError::call("vkResetFences", r))?;
            }
            self.pending = false;
        }
        // Done, or nothing in flight: a recording never submitted (or refused) used nothing.
        self.in_use.clear();
        Ok(())
    }

    /// Records `record` into a command buffer of its own, submits it and waits for it (an
    /// upload).
    pub fn run_once(gpu: &Arc<Gpu>, record: impl FnOnce(&mut Recorder)) -> Result<(), VkError> {
        let mut commands = CommandContext::new(gpu)?;
        record(&mut commands.begin()?);
        commands.submit(&[], &[])?;
        commands.wait()
    }

    /// A submission is in flight and `wait` has not been called since.
    pub fn is_pending(&self) -> bool {
        self.pending
    }
}

impl Drop for CommandContext {
    fn drop(&mut self) {
        // Never destroy a command buffer the device may still execute.
        if self.pending {
            let _ = self.wait();
            if self.pending {
                self.gpu.wait_idle();
            }
        }
        // SAFETY: nothing is in flight any more; the buffer is freed with its pool. The
        // fence is null where its creation failed, which vkDestroyFence accepts.
        unsafe {
            self.gpu.device.destroy_fence(self.fence, None);
            self.gpu.device.destroy_command_pool(self.pool, None);
        }
    }
}

/// A command buffer in the recording state. Every command takes the owners of the objects it
/// uses and keeps each alive (a reference count) until the submission's fence has signalled.
pub struct Recorder<'a> {
    pub(super) device: &'a ash::Device,
    pub(super) cmd: vk::CommandBuffer,
    in_use: &'a mut Vec<InUse>,
}

impl Recorder<'_> {
    /// Keeps `object` until the fence of the submission this recording becomes.
    pub(super) fn uses(&mut self, object: InUse) {
        self.in_use.push(object);
    }

    /// Begins `pass` on `framebuffer` (made for a compatible pass): colour cleared to
    /// `background` (where the pass clears), depth to the far plane (`DEPTH_CLEAR`), the
    /// viewport and scissor on the whole framebuffer (they are dynamic state of every
    /// pipeline).
    pub fn begin_render_pass(
        &mut self,
        pass: &RenderPass,
        framebuffer: &Framebuffer,
        background: [f32; 4],
    ) {
        self.uses(pass.in_use());
        self.uses(framebuffer.in_use());
        let clear = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: background,
                },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: DEPTH_CLEAR,
                    stencil: 0,
                },
            },
        ];
        let area = vk::Rect2D::from(framebuffer.extent());
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(pass.raw())
            .framebuffer(framebuffer.raw())
            .render_area(area)
            .clear_values(&clear);
        // SAFETY: recording, outside any render pass (passes are begun and ended in pairs by
        // the one recorder); the framebuffer was made for a compatible pass.
        unsafe {
            self.device
                .cmd_begin_render_pass(self.cmd, &begin, vk::SubpassContents::INLINE)
        };
        self.set_viewport(area);
    }

    /// Draws what follows into `area` of the framebuffer only: the viewport and the scissor
    /// (a split view's pane).
    pub fn set_viewport(&mut self, area: vk::Rect2D) {
        let viewport = vk::Viewport::default()
            .x(area.offset.x as f32)
            .y(area.offset.y as f32)
            .width(area.extent.width as f32)
            .height(area.extent.height as f32)
            .max_depth(1.0);
        // SAFETY: recording; viewport and scissor are dynamic state of every pipeline.
        unsafe {
            self.device.cmd_set_viewport(self.cmd, 0, &[viewport]);
            self.device.cmd_set_scissor(self.cmd, 0, &[area]);
        }
    }

    /// Draws what follows only inside `area` (the viewport stays).
    pub fn set_scissor(&mut self, area: vk::Rect2D) {
        // SAFETY: recording; the scissor is dynamic state of every pipeline.
        unsafe { self.device.cmd_set_scissor(self.cmd, 0, &[area]) };
    }

    /// Ends the render pass begun last.
    pub fn end_render_pass(&mut self) {
        // SAFETY: recording, inside the pass `begin_render_pass` began.
        unsafe { self.device.cmd_end_render_pass(self.cmd) };
    }

    /// Binds a graphics pipeline for the draws that follow.
    pub fn bind_pipeline(&mut self, pipeline: &Pipeline) {
        self.uses(pipeline.in_use());
        // SAFETY: recording; the pipeline is live and kept past the fence.
        unsafe {
            self.device
                .cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw())
        };
    }

    /// Binds `buffers` to the bindings from 0 on, each from its start.
    pub fn bind_vertex_buffers(&mut self, buffers: &[&Buffer]) {
        self.in_use.extend(buffers.iter().map(|b| b.in_use()));
        let raw: Vec<vk::Buffer> = buffers.iter().map(|b| b.raw()).collect();
        let offsets = vec![0u64; raw.len()];
        // SAFETY: recording; the buffers are live and kept past the fence.
        unsafe {
            self.device
                .cmd_bind_vertex_buffers(self.cmd, 0, &raw, &offsets)
        };
    }

    /// Binds a buffer of 32-bit indices from its start.
    pub fn bind_index_buffer(&mut self, buffer: &Buffer) {
        self.uses(buffer.in_use());
        // SAFETY: recording; the buffer is live and kept past the fence.
        unsafe {
            self.device
                .cmd_bind_index_buffer(self.cmd, buffer.raw(), 0, vk::IndexType::UINT32)
        };
    }

    /// Binds `set` as set 0 of `layout`, with one offset per dynamic binding.
    pub fn bind_descriptor_set(
        &mut self,
        layout: &PipelineLayout,
        set: &DescriptorSet,
        dynamic_offsets: &[u32],
    ) {
        self.uses(layout.in_use());
        self.uses(set.in_use());
        // SAFETY: recording; the set was allocated for a layout compatible with `layout`, and
        // both (with the buffers the set names) are kept past the fence.
        unsafe {
            self.device.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw(),
                0,
                &[set.raw()],
                dynamic_offsets,
            )
        };
    }

    /// One instance of `index_count` indices from `first_index`, `vertex_offset` added to each.
    pub fn draw_indexed(&mut self, index_count: u32, first_index: u32, vertex_offset: i32) {
        self.draw_indexed_instance(index_count, first_index, vertex_offset, 0);
    }

    /// As `draw_indexed`, as instance number `instance` (what a per-instance vertex buffer
    /// is read at: one constant per draw).
    pub fn draw_indexed_instance(
        &mut self,
        index_count: u32,
        first_index: u32,
        vertex_offset: i32,
        instance: u32,
    ) {
        // SAFETY: recording inside a render pass with a pipeline and the buffers it reads
        // bound; the ranges lie in the bound buffers (the caller built them together), and a
        // per-instance buffer bound holds entry `instance`.
        unsafe {
            self.device.cmd_draw_indexed(
                self.cmd,
                index_count,
                1,
                first_index,
                vertex_offset,
                instance,
            )
        };
    }

    /// One instance of `vertex_count` vertices from `first_vertex` (non-indexed).
    pub fn draw(&mut self, vertex_count: u32, first_vertex: u32) {
        // SAFETY: as `draw_indexed`, without an index buffer.
        unsafe {
            self.device
                .cmd_draw(self.cmd, vertex_count, 1, first_vertex, 0)
        };
    }

    /// Writes `bytes` into the push constants of `layout` from offset 0, for every stage of
    /// its range. Pushed values are recorded into the command buffer: each draw sees the
    /// last values pushed before it, and nothing outlives the recording.
    pub fn push_constants(&mut self, layout: &PipelineLayout, bytes: &[u8]) {
        let Some(range) = layout.push_constants() else {
            debug_assert!(false, "push constants for a layout without a range");
            return;
        };
        debug_assert!(bytes.len() as u32 <= range.size && bytes.len().is_multiple_of(4));
        self.uses(layout.in_use());
        // SAFETY: recording; the layout is live and its range covers [0, bytes.len()) for
        // `range.stages` (checked above in debug builds, by construction in the callers).
        unsafe {
            self.device
                .cmd_push_constants(self.cmd, layout.raw(), range.stages, 0, bytes)
        };
    }

    /// Copies the first `size` bytes of `src` into `dst`.
    pub fn copy_buffer(&mut self, src: &Buffer, dst: &Buffer, size: u64) {
        if size == 0 {
            return;
        }
        self.uses(src.in_use());
        self.uses(dst.in_use());
        let region = vk::BufferCopy::default().size(size);
        // SAFETY: recording outside a render pass; both buffers hold `size` bytes (checked
        // by the caller's construction) and are kept past the fence.
        unsafe {
            self.device
                .cmd_copy_buffer(self.cmd, src.raw(), dst.raw(), &[region])
        };
    }

    /// Records a pipeline barrier from the `src` to the `dst` stages holding `images`'
    /// layout transitions.
    ///
    /// # Safety
    ///
    /// Outside a render pass; every image the barriers name is live until the submission's
    /// fence has signalled.
    pub(super) unsafe fn image_barriers(
        &mut self,
        src: vk::PipelineStageFlags,
        dst: vk::PipelineStageFlags,
        images: &[vk::ImageMemoryBarrier],
    ) {
        // SAFETY: the caller's contract.
        unsafe {
            self.device.cmd_pipeline_barrier(
                self.cmd,
                src,
                dst,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                images,
            )
        };
    }

    /// Makes every earlier transfer write visible to vertex input (attribute and index
    /// reads) of every later command: after staging copies into vertex and index buffers.
    pub fn transfers_to_vertex_input(&mut self) {
        let barrier = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::VERTEX_ATTRIBUTE_READ | vk::AccessFlags::INDEX_READ);
        // SAFETY: recording outside a render pass.
        unsafe {
            self.device.cmd_pipeline_barrier(
                self.cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::VERTEX_INPUT,
                vk::DependencyFlags::empty(),
                &[barrier],
                &[],
                &[],
            )
        };
    }

    /// Resets every query of `queries` (outside a render pass, before the writes).
    pub fn reset_timestamps(&mut self, queries: &TimestampQueries) {
        self.uses(queries.in_use());
        // SAFETY: recording outside a render pass; the pool is kept past the fence.
        unsafe {
            self.device
                .cmd_reset_query_pool(self.cmd, queries.raw(), 0, queries.count())
        };
    }

    /// Writes timestamp `index` once every earlier command has reached `stage`.
    pub fn write_timestamp(
        &mut self,
        queries: &TimestampQueries,
        stage: vk::PipelineStageFlags,
        index: u32,
    ) {
        debug_assert!(index < queries.count());
        self.uses(queries.in_use());
        // SAFETY: recording; the query was reset earlier in the same command buffer.
        unsafe {
            self.device
                .cmd_write_timestamp(self.cmd, stage, queries.raw(), index)
        };
    }
}
