//! `gouraud info`: the devices the loader sees, their drivers, and what gouraud uses of them.

use gouraud::vk::{GpuOptions, Instance, VkError, enumerate_devices};

pub fn print(options: &GpuOptions) -> Result<(), VkError> {
    let instance = Instance::new(
        options.validate,
        &[],
        options.validation_listener.clone(),
        options.vulkan_library.as_deref(),
    )?;
    let devices = enumerate_devices(&instance)?;
    if devices.is_empty() {
        println!("no Vulkan devices (install mesa-vulkan-drivers for lavapipe, the CPU driver)");
    }
    for (i, d) in devices.iter().enumerate() {
        println!("device {i}: {} ({})", d.name, d.kind_name());
        println!(
            "  Vulkan {}; driver {} {} (version {:#x})",
            d.api_version_string(),
            d.driver_name,
            d.driver_info,
            d.driver_version
        );
        println!(
            "  flat shading: {}",
            if d.provoking_vertex_last {
                "VK_EXT_provoking_vertex, last vertex (OpenGL's convention)"
            } else {
                "rotated indices (no VK_EXT_provoking_vertex)"
            }
        );
        println!("  depth format: {:?}", d.depth_format);
        println!(
            "  max image: {0}x{0}; max allocation: {1} MiB; max uniform block: {2} B",
            d.limits.max_image_dimension2_d,
            d.max_allocation_size
                .min(options.max_allocation.unwrap_or(u64::MAX))
                >> 20,
            d.limits.max_uniform_buffer_range
        );
        let samples: Vec<String> = gouraud::vk::sample_count_list(&d.limits)
            .iter()
            .map(u32::to_string)
            .collect();
        println!("  --msaa samples per pixel: {}", samples.join(", "));
        println!(
            "  usable by gouraud: {}",
            if d.usable() { "yes" } else { "no" }
        );
    }
    println!(
        "validation layer: {}",
        if instance.validation_enabled() {
            "on"
        } else {
            "off (--validate)"
        }
    );
    Ok(())
}
