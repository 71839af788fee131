//! Timestamp queries: a query pool owned by one value, reset and written inside a command
//! buffer, read back after the submission's fence. What `gouraud bench` reports as GPU time.

use std::sync::Arc;

use ash::vk;

use super::{Gpu, VkError};

/// A pool of `count` timestamp queries.
pub struct TimestampQueries {
    pool: vk::QueryPool,
    count: u32,
    /// Nanoseconds per timestamp tick (timestampPeriod).
    period_ns: f64,
    /// Bits of a timestamp that are valid (the rest may hold garbage): results are masked.
    valid_mask: u64,
    gpu: Arc<Gpu>,
}

impl TimestampQueries {
    /// None where the graphics queue cannot write timestamps (timestampValidBits = 0).
    pub fn new(gpu: &Arc<Gpu>, count: u32) -> Result<Option<TimestampQueries>, VkError> {
        // SAFETY: a query on a live physical device.
        let families = unsafe {
            gpu.instance
                .raw
                .get_physical_device_queue_family_properties(gpu.physical)
        };
        let valid_bits = families
            .get(gpu.queue_family as usize)
            .map_or(0, |f| f.timestamp_valid_bits);
        let period_ns = gpu.info.limits.timestamp_period as f64;
        if valid_bits == 0 || period_ns <= 0.0 || count == 0 {
            return Ok(None);
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(count);
        // SAFETY: valid create info on a live device; the pool is owned by the value returned.
        let pool = unsafe { gpu.device.create_query_pool(&info, None) }
            .map_err(|r| VkError::call("vkCreateQueryPool", r))?;
        Ok(Some(TimestampQueries {
            pool,
            count,
            period_ns,
            valid_mask: if valid_bits >= 64 {
                u64::MAX
            } else {
                (1u64 << valid_bits) - 1
            },
            gpu: gpu.clone(),
        }))
    }

    /// Records a reset of every query; must precede the writes in the same command buffer
    /// (outside a render pass), since a query may be written only once after a reset.
    pub fn record_reset(&self, cmd: vk::CommandBuffer) {
        // SAFETY: recording into a command buffer in the recording state, outside a pass.
        unsafe {
            self.gpu
                .device
                .cmd_reset_query_pool(cmd, self.pool, 0, self.count)
        };
    }

    /// Records a timestamp `index` written once every earlier command has reached `stage`.
    pub fn record_write(&self, cmd: vk::CommandBuffer, stage: vk::PipelineStageFlags, index: u32) {
        debug_assert!(index < self.count);
        // SAFETY: as above; the query was reset earlier in this command buffer.
        unsafe {
            self.gpu
                .device
                .cmd_write_timestamp(cmd, stage, self.pool, index)
        };
    }

    /// The seconds between timestamp `from` and timestamp `to`. Call after the submission
    /// that wrote them has been waited on (its fence); waits for the results otherwise.
    pub fn elapsed_s(&self, from: u32, to: u32) -> Result<f64, VkError> {
        let mut ticks = vec![0u64; self.count as usize];
        // SAFETY: the pool is live and every query was written by a finished submission;
        // WAIT makes the call block rather than return NOT_READY.
        unsafe {
            self.gpu.device.get_query_pool_results(
                self.pool,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .map_err(|r| VkError::call("vkGetQueryPoolResults", r))?;
        let (a, b) = (
            ticks[from as usize] & self.valid_mask,
            ticks[to as usize] & self.valid_mask,
        );
        Ok((b.wrapping_sub(a) & self.valid_mask) as f64 * self.period_ns * 1e-9)
    }
}

impl Drop for TimestampQueries {
    fn drop(&mut self) {
        // SAFETY: the owner waits for every submission that uses the pool before dropping it.
        unsafe { self.gpu.device.destroy_query_pool(self.pool, None) };
    }
}
