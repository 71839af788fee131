//! `gouraud info`: the devices the loader sees, their drivers, and what gouraud uses of them.

use gouraud::vk::{GpuOptions, VkError, enumerate_devices};

pub fn print(options: &GpuOptions) -> Result<(), VkError> {
    let instance = options.instance(&[])?;
    let devices = enumerate_devices(&instance)?;
    if devices.is_empty() {
        println!(
            "no Vulkan devices ({})",
            gouraud::platform::vulkan::INSTALL_DRIVER
        );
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
        let extensions = d.extensions_to_enable(options, &[]);
        println!(
            "  device extensions enabled: {}",
            names(extensions.iter().map(|e| e.to_string_lossy()))
        );
        match &d.portability_subset {
            None => println!("  portability subset: no (a conformant implementation)"),
            Some(subset) => println!(
                "  portability subset: yes (VK_KHR_portability_subset); lacks {}; vertex \
                 strides aligned to {} bytes",
                names(subset.missing().into_iter().map(Into::into)),
                subset.min_vertex_input_binding_stride_alignment
            ),
        }
        println!("  depth format: {:?}", d.depth_format);
        println!(
            "  max image: {0}x{0}; max allocation: {1} MiB; max uniform block: {2} B",
            d.limits.max_image_dimension2_d,
            d.max_allocation_size
                .min(options.max_allocation.unwrap_or(u64::MAX))
                >> 20,
            d.limits.max_uniform_buffer_range
        );
        let samples = crate::joined(gouraud::vk::sample_count_list(&d.limits), ", ");
        println!("  --msaa samples per pixel: {samples}");
        println!(
            "  usable by gouraud: {}",
            if d.usable() { "yes" } else { "no" }
        );
    }
    println!(
        "instance extensions enabled: {}",
        names(instance.enabled_extensions().iter().map(|e| e.into()))
    );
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

/// Names joined by commas, or "none".
fn names<'a>(names: impl Iterator<Item = std::borrow::Cow<'a, str>>) -> String {
    let joined = names.collect::<Vec<_>>().join(", ");
    if joined.is_empty() {
        "none".to_string()
    } else {
        joined
    }
}
