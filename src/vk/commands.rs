//! Command pool, command buffer and fence: record, submit, wait.

use std::sync::Arc;

use ash::vk;

use super::{Gpu, VkError};

/// One primary command buffer from its own pool, with the fence its submissions signal.
/// Single-threaded use: recording and submission happen on the thread that owns it.
pub struct CommandContext {
    pool: vk::CommandPool,
    pub cmd: vk::CommandBuffer,
    fence: vk::Fence,
    /// A submission is in flight and has not been waited on.
    pending: bool,
    gpu: Arc<Gpu>,
}

impl CommandContext {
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
            gpu: gpu.clone(),
        };
        let alloc_info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        ctx.cmd = unsafe { gpu.device.allocate_command_buffers(&alloc_info) }
            .map_err(|r| VkError::call("vkAllocateCommandBuffers", r))?[0];
        ctx.fence = unsafe {
            gpu.device
                .create_fence(&vk::FenceCreateInfo::default(), None)
        }
        .map_err(|r| VkError::call("vkCreateFence", r))?;
        Ok(ctx)
    }

    /// Waits for any earlier submission, then begins recording a one-time submission.
    pub fn begin(&mut self) -> Result<vk::CommandBuffer, VkError> {
        self.wait()?;
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the buffer is not in use (waited above) and its pool allows resets.
        unsafe {
            self.gpu
                .device
                .reset_command_buffer(self.cmd, vk::CommandBufferResetFlags::empty())
                .map_err(|r| VkError::call("vkResetCommandBuffer", r))?;
            self.gpu
                .device
                .begin_command_buffer(self.cmd, &info)
                .map_err(|r| VkError::call("vkBeginCommandBuffer", r))?;
        }
        Ok(self.cmd)
    }

    /// Ends recording and submits, signalling the fence. Optional semaphores for presentation.
    pub fn submit(
        &mut self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags)],
        signal: &[vk::Semaphore],
    ) -> Result<(), VkError> {
        let wait_semaphores: Vec<vk::Semaphore> = wait.iter().map(|w| w.0).collect();
        let wait_stages: Vec<vk::PipelineStageFlags> = wait.iter().map(|w| w.1).collect();
        let cmds = [self.cmd];
        let submit = vk::SubmitInfo::default()
            .command_buffers(&cmds)
            .wait_semaphores(&wait_semaphores)
            .wait_dst_stage_mask(&wait_stages)
            .signal_semaphores(signal);
        // SAFETY: the command buffer is fully recorded; the fence is unsignalled (reset after
        // each wait).
        unsafe {
            self.gpu
                .device
                .end_command_buffer(self.cmd)
                .map_err(|r| VkError::call("vkEndCommandBuffer", r))?;
            self.gpu
                .device
                .queue_submit(self.gpu.queue, &[submit], self.fence)
                .map_err(|r| VkError::call("vkQueueSubmit", r))?;
        }
        self.pending = true;
        Ok(())
    }

    /// Blocks until the last submission has finished on the device. Its fence signal makes
    /// every device write of that submission available; host reads after this see them
    /// (the memory is HOST_COHERENT and the command buffer ends with a HOST_READ barrier).
    pub fn wait(&mut self) -> Result<(), VkError> {
        if !self.pending {
            return Ok(());
        }
        // SAFETY: the fence belongs to this device and was submitted.
        unsafe {
            self.gpu
                .device
                .wait_for_fences(&[self.fence], true, u64::MAX)
                .map_err(|r| VkError::call("vkWaitForFences", r))?;
            self.gpu
                .device
                .reset_fences(&[self.fence])
                .map_err(|r| VkError::call("vkResetFences", r))?;
        }
        self.pending = false;
        Ok(())
    }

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
        // SAFETY: nothing is in flight any more; the buffer is freed with its pool.
        unsafe {
            if self.fence != vk::Fence::null() {
                self.gpu.device.destroy_fence(self.fence, None);
            }
            self.gpu.device.destroy_command_pool(self.pool, None);
        }
    }
}
