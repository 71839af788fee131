//! GPU timestamps: a query pool of a few timestamps written around the work to be timed,
//! read back once the submission's fence has been waited on.

use std::sync::Arc;

use ash::vk;

use super::in_use::{Handle, InUse};
use super::{Gpu, VkError};

/// `count` timestamp queries, reset and written by each timed submission.
pub struct TimestampQueries {
    pool: Arc<Handle<vk::QueryPool>>,
    count: u32,
    /// Nanoseconds per tick (VkPhysicalDeviceLimits::timestampPeriod).
    period_ns: f64,
    /// The queue's timestampValidBits: ticks wrap at 2^bits.
    valid_bits: u32,
    gpu: Arc<Gpu>,
}

impl TimestampQueries {
    /// None where the device's graphics queue cannot write timestamps.
    pub fn new(gpu: &Arc<Gpu>, count: u32) -> Result<Option<TimestampQueries>, VkError> {
        // SAFETY: a query on the live instance about the device's own queue family.
        let families = unsafe {
            gpu.instance
                .raw
                .get_physical_device_queue_family_properties(gpu.physical)
        };
        let valid_bits = families
            .get(gpu.queue_family as usize)
            .map_or(0, |f| f.timestamp_valid_bits);
        if valid_bits == 0 || count == 0 {
            return Ok(None);
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(count);
        // SAFETY: valid create info on a live device.
        let pool = unsafe { gpu.device.create_query_pool(&info, None) }
            .map_err(|r| VkError::call("vkCreateQueryPool", r))?;
        Ok(Some(TimestampQueries {
            pool: Arc::new(Handle::new(gpu, pool)),
            count,
            period_ns: f64::from(gpu.info().limits.timestamp_period),
            valid_bits,
            gpu: gpu.clone(),
        }))
    }

    pub(super) fn raw(&self) -> vk::QueryPool {
        self.pool.raw
    }

    /// Keeps the query pool alive for a command buffer that writes it.
    pub(super) fn in_use(&self) -> InUse {
        self.pool.clone()
    }

    /// How many queries the pool holds.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Seconds between timestamps `from` and `to` of the last submission, which the caller
    /// has waited on (its fence).
    pub fn elapsed_s(&self, from: u32, to: u32) -> Result<f64, VkError> {
        let mut ticks = vec![0u64; self.count as usize];
        // SAFETY: the submission that wrote the queries has completed; WAIT makes the call
        // return only available results.
        unsafe {
            self.gpu.device.get_query_pool_results(
                self.pool.raw,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .map_err(|r| VkError::call("vkGetQueryPoolResults", r))?;
        // The low `valid_bits` bits (1 to 64: `new` makes no queries without any).
        let mask = u64::MAX >> (64 - self.valid_bits.min(64));
        let (a, b) = (ticks[from as usize] & mask, ticks[to as usize] & mask);
        Ok((b.wrapping_sub(a) & mask) as f64 * self.period_ns * 1e-9)
    }
}
