//! Filling device-local buffers: in place where their memory is host-visible (lavapipe,
//! unified-memory GPUs), else through staging buffers copied in one submission (discrete
//! GPUs; forced everywhere with `GpuOptions::force_staging`, so that path is tested here).
//! The buffers are made at their final size first and written in place, so the data is never
//! gathered into a host copy of its own.

use std::sync::Arc;

use ash::vk::BufferUsageFlags;
use gpu_allocator::MemoryLocation;

use crate::vk::{Buffer, CommandContext, Gpu, VkError};

/// A buffer of an upload, and the staging buffer its bytes are written into where the
/// device's memory is not host-visible.
struct Pending {
    buffer: Buffer,
    staging: Option<Buffer>,
}

impl Pending {
    /// Where its data is written: the buffer's own mapped memory, or its staging buffer's.
    fn bytes(&mut self) -> Result<&mut [u8], VkError> {
        self.staging
            .as_mut()
            .unwrap_or(&mut self.buffer)
            .mapped_mut()
            .ok_or_else(|| VkError::internal("upload memory is not host-visible"))
    }
}

/// The buffers of one upload.
#[derive(Default)]
pub(super) struct Uploads {
    pending: Vec<Pending>,
}

impl Uploads {
    /// A device-local buffer of `size` bytes and `usage`, to be written through `bytes_mut`.
    pub(super) fn reserve(
        &mut self,
        gpu: &Arc<Gpu>,
        name: &str,
        size: u64,
        usage: BufferUsageFlags,
    ) -> Result<(), VkError> {
        let mut buffer = Buffer::new(
            gpu,
            name,
            size,
            usage | BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let staging = if !gpu.force_staging() && buffer.mapped_mut().is_some() {
            None
        } else {
            Some(Buffer::new(
                gpu,
                &format!("{name} (staging)"),
                size,
                BufferUsageFlags::TRANSFER_SRC,
                MemoryLocation::CpuToGpu,
            )?)
        };
        self.pending.push(Pending { buffer, staging });
        Ok(())
    }

    /// A device-local buffer of `usage` holding `data` (reserved and written at once).
    pub(super) fn buffer(
        &mut self,
        gpu: &Arc<Gpu>,
        name: &str,
        data: &[u8],
        usage: BufferUsageFlags,
    ) -> Result<(), VkError> {
        self.reserve(gpu, name, data.len() as u64, usage)?;
        self.pending.last_mut().expect("just reserved").bytes()?[..data.len()]
            .copy_from_slice(data);
        Ok(())
    }

    /// The bytes of every reserved buffer, in the order reserved: the buffer's own mapped
    /// memory, or its staging buffer's.
    pub(super) fn bytes_mut(&mut self) -> Result<Vec<&mut [u8]>, VkError> {
        self.pending.iter_mut().map(Pending::bytes).collect()
    }

    /// Makes every staged copy, makes the copies visible to vertex input (attribute and index
    /// reads) of every later submission, and waits for them; the staging buffers are freed
    /// only after. Returns the buffers in the order they were reserved.
    pub(super) fn finish(self, gpu: &Arc<Gpu>) -> Result<Vec<Buffer>, VkError> {
        if self.pending.iter().any(|p| p.staging.is_some()) {
            CommandContext::run_once(gpu, |rec| {
                for p in &self.pending {
                    if let Some(s) = &p.staging {
                        rec.copy_buffer(s, &p.buffer, s.size());
                    }
                }
                rec.transfers_to_vertex_input();
            })?;
        }
        Ok(self.pending.into_iter().map(|p| p.buffer).collect())
    }
}
