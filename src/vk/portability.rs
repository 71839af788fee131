//! Which extensions gouraud enables, and what a Vulkan *portability* implementation (MoltenVK
//! on macOS, Vulkan on Metal) leaves out of what gouraud draws with.
//!
//! The loader lists a portability driver only to an instance created with
//! `VK_KHR_portability_enumeration` and `ENUMERATE_PORTABILITY_KHR`; a device that lists
//! `VK_KHR_portability_subset` must have it enabled, and reports in
//! `VkPhysicalDevicePortabilitySubsetFeaturesKHR` which parts of core Vulkan it lacks. gouraud
//! draws triangle, line and point lists, fills polygons, blends nothing (the viewer's panel:
//! ONE, ONE_MINUS_SRC_ALPHA), has no stencil, samples with no LOD bias and views every image
//! in its own format with identity swizzles, so the one place where a subset device could
//! refuse it is a pipeline's vertex input and topology: `check_pipeline` checks those against
//! the device when a pipeline is made, and names what is missing.
//!
//! The choices are pure functions of the names offered, so that they are tested with the lists
//! a MoltenVK Mac and lavapipe give (`tests` below).

use std::ffi::CStr;

use ash::{ext, khr, vk};

use super::pipeline::{VertexAttribute, VertexBufferLayout};

/// `VK_KHR_portability_enumeration`: the loader shows portability drivers (MoltenVK) only to
/// an instance that enables it.
pub const PORTABILITY_ENUMERATION: &CStr = khr::portability_enumeration::NAME;
/// `VK_KHR_portability_subset`: offered by a device that implements less than core Vulkan;
/// the specification requires it enabled wherever offered.
pub const PORTABILITY_SUBSET: &CStr = khr::portability_subset::NAME;
const PROVOKING_VERTEX: &CStr = ext::provoking_vertex::NAME;

/// The instance extensions to enable and the creation flags: every `required` one (surfaces,
/// debug utils; the loader reports one it lacks), and portability enumeration with its flag
/// where the loader offers it.
pub fn choose_instance_extensions<'a>(
    offered: &[&CStr],
    required: &[&'a CStr],
) -> (Vec<&'a CStr>, vk::InstanceCreateFlags) {
    let portability = offered.contains(&PORTABILITY_ENUMERATION);
    let names = once_each(required, [portability.then_some(PORTABILITY_ENUMERATION)]);
    let mut flags = vk::InstanceCreateFlags::empty();
    if portability {
        flags |= vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR;
    }
    (names, flags)
}

/// The device extensions to enable: every `required` one (the swapchain, for the viewer),
/// `VK_EXT_provoking_vertex` where `provoking_vertex` asks for it and the device offers it,
/// and `VK_KHR_portability_subset` wherever the device offers it.
pub fn choose_device_extensions<'a>(
    offered: &[&CStr],
    required: &[&'a CStr],
    provoking_vertex: bool,
) -> Vec<&'a CStr> {
    let offers = |name: &'static CStr| offered.contains(&name).then_some(name);
    once_each(
        required,
        [
            offers(PROVOKING_VERTEX).filter(|_| provoking_vertex),
            offers(PORTABILITY_SUBSET),
        ],
    )
}

/// `required`, then each of `extra` that is there, each name once, in that order.
fn once_each<'a, const N: usize>(
    required: &[&'a CStr],
    extra: [Option<&'a CStr>; N],
) -> Vec<&'a CStr> {
    let mut names: Vec<&'a CStr> = Vec::with_capacity(required.len() + N);
    for name in required.iter().copied().chain(extra.into_iter().flatten()) {
        if !names.contains(&name) {
            names.push(name);
        }
    }
    names
}

/// What a portability-subset device supports of what it may leave out, and the alignment its
/// vertex buffer strides need.
#[derive(Clone, Copy, Debug)]
pub struct PortabilitySubset {
    /// As the device answered (its `p_next` null).
    pub features: vk::PhysicalDevicePortabilitySubsetFeaturesKHR<'static>,
    /// minVertexInputBindingStrideAlignment.
    pub min_vertex_input_binding_stride_alignment: u32,
}

impl PortabilitySubset {
    /// From the device's answers (features2 and properties2 chains).
    pub fn new(
        features: &vk::PhysicalDevicePortabilitySubsetFeaturesKHR<'static>,
        properties: &vk::PhysicalDevicePortabilitySubsetPropertiesKHR,
    ) -> PortabilitySubset {
        PortabilitySubset {
            features: vk::PhysicalDevicePortabilitySubsetFeaturesKHR {
                p_next: std::ptr::null_mut(),
                ..*features
            },
            min_vertex_input_binding_stride_alignment: properties
                .min_vertex_input_binding_stride_alignment,
        }
    }

    /// Each feature by its name in the specification, and whether the device has it.
    pub fn named(&self) -> [(&'static str, bool); 15] {
        let f = &self.features;
        let on = |b: vk::Bool32| b == vk::TRUE;
        [
            (
                "constantAlphaColorBlendFactors",
                on(f.constant_alpha_color_blend_factors),
            ),
            ("events", on(f.events)),
            (
                "imageViewFormatReinterpretation",
                on(f.image_view_format_reinterpretation),
            ),
            ("imageViewFormatSwizzle", on(f.image_view_format_swizzle)),
            ("imageView2DOn3DImage", on(f.image_view2_d_on3_d_image)),
            ("multisampleArrayImage", on(f.multisample_array_image)),
            (
                "mutableComparisonSamplers",
                on(f.mutable_comparison_samplers),
            ),
            ("pointPolygons", on(f.point_polygons)),
            ("samplerMipLodBias", on(f.sampler_mip_lod_bias)),
            ("separateStencilMaskRef", on(f.separate_stencil_mask_ref)),
            (
                "shaderSampleRateInterpolationFunctions",
                on(f.shader_sample_rate_interpolation_functions),
            ),
            ("tessellationIsolines", on(f.tessellation_isolines)),
            ("tessellationPointMode", on(f.tessellation_point_mode)),
            ("triangleFans", on(f.triangle_fans)),
            (
                "vertexAttributeAccessBeyondStride",
                on(f.vertex_attribute_access_beyond_stride),
            ),
        ]
    }

    /// The features the device lacks, by name.
    pub fn missing(&self) -> Vec<&'static str> {
        self.named()
            .into_iter()
            .filter_map(|(name, supported)| (!supported).then_some(name))
            .collect()
    }
}

/// Whether a subset device can run a pipeline of `topology` reading `buffers`; the error names
/// the feature or limit that is missing and what needed it. A device without the portability
/// subset (`None`) runs everything core Vulkan has.
pub fn check_pipeline(
    subset: Option<&PortabilitySubset>,
    topology: vk::PrimitiveTopology,
    buffers: &[VertexBufferLayout],
) -> Result<(), String> {
    let Some(subset) = subset else {
        return Ok(());
    };
    let f = &subset.features;
    if topology == vk::PrimitiveTopology::TRIANGLE_FAN && f.triangle_fans != vk::TRUE {
        return Err("triangleFans (a pipeline draws a triangle fan)".to_string());
    }
    let alignment = subset.min_vertex_input_binding_stride_alignment.max(1);
    for (binding, buffer) in buffers.iter().enumerate() {
        if !buffer.stride.is_multiple_of(alignment) {
            return Err(format!(
                "minVertexInputBindingStrideAlignment {alignment} (vertex buffer {binding} has a \
                 stride of {} bytes)",
                buffer.stride
            ));
        }
        for &VertexAttribute { offset, format, .. } in &buffer.attributes {
            let Some(size) = format_bytes(format) else {
                return Err(format!("a known size of vertex format {format:?}"));
            };
            if offset + size > buffer.stride && f.vertex_attribute_access_beyond_stride != vk::TRUE
            {
                return Err(format!(
                    "vertexAttributeAccessBeyondStride (vertex buffer {binding} reads {size} \
                     bytes at offset {offset} of a {}-byte stride)",
                    buffer.stride
                ));
            }
        }
    }
    Ok(())
}

/// The size of one element of the vertex formats gouraud and its UI read.
fn format_bytes(format: vk::Format) -> Option<u32> {
    Some(match format {
        vk::Format::R32_SFLOAT | vk::Format::R8G8B8A8_UNORM | vk::Format::R32_UINT => 4,
        vk::Format::R32G32_SFLOAT => 8,
        vk::Format::R32G32B32_SFLOAT => 12,
        vk::Format::R32G32B32A32_SFLOAT => 16,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MoltenVK-like: a Mac's loader with MoltenVK installed (abridged).
    const MAC_LOADER: [&CStr; 8] = [
        c"VK_KHR_device_group_creation",
        c"VK_KHR_external_fence_capabilities",
        c"VK_KHR_get_physical_device_properties2",
        c"VK_KHR_get_surface_capabilities2",
        c"VK_KHR_portability_enumeration",
        c"VK_KHR_surface",
        c"VK_EXT_debug_utils",
        c"VK_EXT_metal_surface",
    ];
    /// A loader older than 1.3.216 (Ubuntu 22.04's 1.3.204): no portability enumeration.
    const OLD_LINUX_LOADER: [&CStr; 5] = [
        c"VK_KHR_get_physical_device_properties2",
        c"VK_KHR_surface",
        c"VK_KHR_xcb_surface",
        c"VK_KHR_wayland_surface",
        c"VK_EXT_debug_utils",
    ];
    /// MoltenVK-like (abridged): the subset, no provoking-vertex control.
    const MOLTENVK_DEVICE: [&CStr; 7] = [
        c"VK_KHR_16bit_storage",
        c"VK_KHR_maintenance1",
        c"VK_KHR_portability_subset",
        c"VK_KHR_swapchain",
        c"VK_KHR_driver_properties",
        c"VK_EXT_memory_budget",
        c"VK_EXT_metal_objects",
    ];
    /// lavapipe-like (abridged): provoking-vertex control, no subset.
    const LAVAPIPE_DEVICE: [&CStr; 6] = [
        c"VK_KHR_maintenance1",
        c"VK_KHR_swapchain",
        c"VK_KHR_driver_properties",
        c"VK_EXT_provoking_vertex",
        c"VK_EXT_line_rasterization",
        c"VK_KHR_dynamic_rendering",
    ];

    #[test]
    fn portability_enumeration_is_enabled_with_its_flag_where_the_loader_offers_it() {
        let (names, flags) =
            choose_instance_extensions(&MAC_LOADER, &[c"VK_KHR_surface", c"VK_EXT_metal_surface"]);
        assert_eq!(
            names,
            [
                c"VK_KHR_surface",
                c"VK_EXT_metal_surface",
                c"VK_KHR_portability_enumeration"
            ]
        );
        assert_eq!(flags, vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR);

        let (names, flags) = choose_instance_extensions(&OLD_LINUX_LOADER, &[]);
        assert!(names.is_empty(), "{names:?}");
        assert_eq!(flags, vk::InstanceCreateFlags::empty());
        // What is required passes through even where the list lacks it (the loader reports
        // it; validation's debug utils come from the layer, not this list), once each.
        let (names, _) =
            choose_instance_extensions(&[], &[c"VK_EXT_debug_utils", c"VK_EXT_debug_utils"]);
        assert_eq!(names, [c"VK_EXT_debug_utils"]);
    }

    #[test]
    fn the_portability_subset_is_enabled_wherever_a_device_offers_it() {
        assert_eq!(
            choose_device_extensions(&MOLTENVK_DEVICE, &[c"VK_KHR_swapchain"], true),
            [c"VK_KHR_swapchain", c"VK_KHR_portability_subset"]
        );
        assert_eq!(
            choose_device_extensions(&MOLTENVK_DEVICE, &[], false),
            [c"VK_KHR_portability_subset"]
        );
        assert_eq!(
            choose_device_extensions(&LAVAPIPE_DEVICE, &[], true),
            [c"VK_EXT_provoking_vertex"]
        );
        // GOURAUD_NO_PROVOKING_VERTEX: left out though offered.
        assert!(choose_device_extensions(&LAVAPIPE_DEVICE, &[], false).is_empty());
    }

    /// MoltenVK on Apple silicon: no triangle fans, point polygons, LOD bias or
    /// tessellation isolines and point mode; strides a multiple of 4.
    fn moltenvk() -> PortabilitySubset {
        let f = vk::PhysicalDevicePortabilitySubsetFeaturesKHR {
            constant_alpha_color_blend_factors: vk::TRUE,
            events: vk::TRUE,
            image_view_format_reinterpretation: vk::TRUE,
            image_view_format_swizzle: vk::TRUE,
            image_view2_d_on3_d_image: vk::TRUE,
            multisample_array_image: vk::TRUE,
            mutable_comparison_samplers: vk::TRUE,
            separate_stencil_mask_ref: vk::TRUE,
            shader_sample_rate_interpolation_functions: vk::TRUE,
            vertex_attribute_access_beyond_stride: vk::TRUE,
            ..Default::default()
        };
        let p = vk::PhysicalDevicePortabilitySubsetPropertiesKHR {
            min_vertex_input_binding_stride_alignment: 4,
            ..Default::default()
        };
        PortabilitySubset::new(&f, &p)
    }

    const VEC3: [(u32, vk::Format); 1] = [(0, vk::Format::R32G32B32_SFLOAT)];

    /// A vertex buffer of `stride` bytes with attributes (offset, format) at locations 0, 1, ...
    fn input(stride: u32, attributes: &[(u32, vk::Format)]) -> VertexBufferLayout {
        VertexBufferLayout {
            stride,
            attributes: (0..)
                .zip(attributes)
                .map(|(location, &(offset, format))| VertexAttribute {
                    location,
                    format,
                    offset,
                })
                .collect(),
            per_instance: false,
        }
    }

    #[test]
    fn what_gouraud_draws_runs_on_moltenvk_and_a_fan_or_an_odd_stride_is_named() {
        let subset = moltenvk();
        assert_eq!(
            subset.missing(),
            [
                "pointPolygons",
                "samplerMipLodBias",
                "tessellationIsolines",
                "tessellationPointMode",
                "triangleFans"
            ]
        );
        // The scene's buffers: positions, normals, colours, each a packed vec3; the overlays'
        // packed vec3 + vec4; the panel's 20-byte vertex.
        let scene = [input(12, &VEC3), input(12, &VEC3)];
        let overlay = [input(
            28,
            &[
                (0, vk::Format::R32G32B32_SFLOAT),
                (12, vk::Format::R32G32B32A32_SFLOAT),
            ],
        )];
        for topology in [
            vk::PrimitiveTopology::TRIANGLE_LIST,
            vk::PrimitiveTopology::LINE_LIST,
            vk::PrimitiveTopology::POINT_LIST,
        ] {
            assert_eq!(check_pipeline(Some(&subset), topology, &scene), Ok(()));
            assert_eq!(check_pipeline(Some(&subset), topology, &overlay), Ok(()));
        }
        let fan =
            check_pipeline(Some(&subset), vk::PrimitiveTopology::TRIANGLE_FAN, &scene).unwrap_err();
        assert!(fan.starts_with("triangleFans"), "{fan}");
        let odd = [input(6, &[(0, vk::Format::R32_SFLOAT)])];
        let err =
            check_pipeline(Some(&subset), vk::PrimitiveTopology::TRIANGLE_LIST, &odd).unwrap_err();
        assert!(
            err.starts_with("minVertexInputBindingStrideAlignment 4"),
            "{err}"
        );
        // A device without the subset (lavapipe, any conformant driver) runs both.
        assert_eq!(
            check_pipeline(None, vk::PrimitiveTopology::TRIANGLE_FAN, &odd),
            Ok(())
        );
    }

    #[test]
    fn reading_beyond_the_stride_needs_its_feature() {
        let mut subset = moltenvk();
        let beyond = [input(8, &[(4, vk::Format::R32G32_SFLOAT)])];
        let topology = vk::PrimitiveTopology::TRIANGLE_LIST;
        assert_eq!(check_pipeline(Some(&subset), topology, &beyond), Ok(()));
        subset.features.vertex_attribute_access_beyond_stride = vk::FALSE;
        let err = check_pipeline(Some(&subset), topology, &beyond).unwrap_err();
        assert!(
            err.starts_with("vertexAttributeAccessBeyondStride"),
            "{err}"
        );
    }
}
