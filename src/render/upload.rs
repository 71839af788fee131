//! Filling device-local buffers: directly where their memory is host-visible (lavapipe,
//! unified-memory GPUs), else through staging buffers copied in one submission (discrete
//! GPUs; forced everywhere with `GpuOptions::force_staging`, so that path is tested here).

use std::sync::Arc;

use ash::vk::BufferUsageFlags;
use gpu_allocator::MemoryLocation;

use crate::vk::{Buffer, CommandContext, Gpu, VkError};

/// The buffers of one upload, and the staging copies still to make.
#[derive(Default)]
pub(super) struct Uploads {
    /// (staging source, destination): the destinations are handed to the caller at once, the
    /// sources kept until the copies have finished.
    staging: Vec<(Buffer, usize)>,
    made: Vec<Buffer>,
}

impl Uploads {
    /// A device-local buffer of `usage` holding `data`. Returns its index in `finish`'s list.
    pub(super) fn buffer(
        &mut self,
        gpu: &Arc<Gpu>,
        name: &str,
        data: &[u8],
        usage: BufferUsageFlags,
    ) -> Result<usize, VkError> {
        let mut buffer = Buffer::new(
            gpu,
            name,
            data.len() as u64,
            usage | BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let index = self.made.len();
        if !gpu.force_staging()
            && let Some(mapped) = buffer.mapped_mut()
        {
            mapped[..data.len()].copy_from_slice(data);
            self.made.push(buffer);
            return Ok(index);
        }
        let mut staging = Buffer::new(
            gpu,
            &format!("{name} (staging)"),
            data.len() as u64,
            BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging
            .mapped_mut()
            .ok_or_else(|| VkError::Internal("staging buffer is not host-visible".to_string()))?
            [..data.len()]
            .copy_from_slice(data);
        self.staging.push((staging, index));
        self.made.push(buffer);
        Ok(index)
    }

    /// Makes every staged copy, then makes the copies visible to vertex input (attribute and
    /// index reads) of every later submission, and waits for them: the staging buffers are
    /// freed only after. Returns the buffers in the order they were asked for.
    pub(super) fn finish(self, gpu: &Arc<Gpu>) -> Result<Vec<Buffer>, VkError> {
        if self.staging.is_empty() {
            return Ok(self.made);
        }
        let mut commands = CommandContext::new(gpu)?;
        {
            let mut rec = commands.begin()?;
            for (src, dst) in &self.staging {
                rec.copy_buffer(src, &self.made[*dst], src.size());
            }
            rec.transfers_to_vertex_input();
        }
        commands.submit(&[], &[])?;
        commands.wait()?;
        Ok(self.made)
    }
}
