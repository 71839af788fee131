//! Physical-device choice, the logical device, its queue and the memory allocator: `Gpu`, the
//! context every other Vulkan owner holds (through an `Arc`) so that it is destroyed last.

use std::ffi::{CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

use ash::{ext, vk};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use super::VkError;
use super::instance::{Instance, ValidationListener, ValidationLog};
use super::portability::{PORTABILITY_SUBSET, PortabilitySubset, choose_device_extensions};
use super::swapchain::Surface;

/// What gouraud knows and reports about a physical device.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    /// VkPhysicalDeviceProperties::deviceName.
    pub name: String,
    /// Discrete, integrated, virtual, CPU (lavapipe) or other.
    pub kind: vk::PhysicalDeviceType,
    /// The Vulkan version the device supports (VK_MAKE_API_VERSION).
    pub api_version: u32,
    /// The driver's own version number, encoded as its vendor chooses.
    pub driver_version: u32,
    /// VkPhysicalDeviceDriverProperties::driverName where the device reports it, else empty.
    pub driver_name: String,
    /// VkPhysicalDeviceDriverProperties::driverInfo (Mesa's version, for one), else empty.
    pub driver_info: String,
    /// VK_EXT_provoking_vertex with provokingVertexLast: OpenGL's flat convention in hardware.
    pub provoking_vertex_last: bool,
    /// The largePoints feature: points wider than one pixel (the overlays' dots and marks).
    pub large_points: bool,
    /// The device's limits (image size, push constants, sample counts, timestamp period).
    pub limits: vk::PhysicalDeviceLimits,
    /// The depth attachment format used (D32_SFLOAT where the device has it).
    pub depth_format: vk::Format,
    /// The first queue family with graphics; None: the device cannot draw.
    pub graphics_queue_family: Option<u32>,
    /// maxMemoryAllocationSize (Vulkan 1.1), never more than the largest heap.
    pub max_allocation_size: vk::DeviceSize,
    /// Every device extension the device offers.
    pub extensions: Vec<CString>,
    /// What the device leaves out of core Vulkan, where it offers VK_KHR_portability_subset
    /// (MoltenVK); None on a conformant implementation.
    pub portability_subset: Option<PortabilitySubset>,
}

impl DeviceInfo {
    /// `kind` in words, for `gouraud info` and reports.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
            vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
            vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
            vk::PhysicalDeviceType::CPU => "CPU",
            _ => "other",
        }
    }

    /// `api_version` as MAJOR.MINOR.PATCH.
    pub fn api_version_string(&self) -> String {
        let v = self.api_version;
        format!(
            "{}.{}.{}",
            vk::api_version_major(v),
            vk::api_version_minor(v),
            vk::api_version_patch(v)
        )
    }

    /// Preference: discrete > integrated > virtual > CPU.
    fn rank(&self) -> u32 {
        match self.kind {
            vk::PhysicalDeviceType::DISCRETE_GPU => 4,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 3,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 1,
            _ => 0,
        }
    }

    /// The device extensions gouraud enables on it: `required` (the swapchain, for the
    /// viewer), VK_EXT_provoking_vertex where it has provokingVertexLast (unless `options`
    /// turn it off), VK_KHR_portability_subset wherever offered.
    pub fn extensions_to_enable<'a>(
        &self,
        options: &GpuOptions,
        required: &[&'a CStr],
    ) -> Vec<&'a CStr> {
        let offered: Vec<&CStr> = self.extensions.iter().map(|e| e.as_c_str()).collect();
        let provoking = self.provoking_vertex_last && !options.no_provoking_vertex_ext;
        choose_device_extensions(&offered, required, provoking)
    }

    /// Whether gouraud can render with it at all.
    pub fn usable(&self) -> bool {
        self.graphics_queue_family.is_some()
            && self.depth_format != vk::Format::UNDEFINED
            && self.api_version >= vk::API_VERSION_1_1
    }
}

/// Choices made when the device is created.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Enable the validation layer (with synchronization validation).
    pub validate: bool,
    /// Pick the device whose name contains this (case-insensitive), or with this index.
    pub device: Option<String>,
    /// Ignore VK_EXT_provoking_vertex even where present (tests the portable flat path).
    pub no_provoking_vertex_ext: bool,
    /// Fill device-local buffers through staging buffers and a copy even where the memory
    /// is host-visible (lavapipe), so that the path a discrete GPU takes runs here too.
    pub force_staging: bool,
    /// Receives each validation message as it arrives (besides the log).
    pub validation_listener: ValidationListener,
    /// Lowers the largest single allocation below the device's, to see how gouraud meets a
    /// smaller device: meshes are then packed into more, smaller buffers, and a mesh or image
    /// too large is refused with a message naming the limit.
    pub max_allocation: Option<u64>,
    /// Frames cut into render passes of at most this many triangles (0: never cut), where
    /// the renderer leaves it to the device (`render::PassSplit::Auto`); None: the device's
    /// default.
    pub pass_triangles: Option<usize>,
    /// The Vulkan loader library to load instead of the system's.
    pub vulkan_library: Option<std::path::PathBuf>,
}

impl GpuOptions {
    /// The instance these options ask for, with `extensions` besides the ones gouraud enables
    /// itself (a window's surface extensions).
    pub fn instance(&self, extensions: &[&'static CStr]) -> Result<Instance, VkError> {
        Instance::new(
            self.validate,
            extensions,
            self.validation_listener.clone(),
            self.vulkan_library.as_deref(),
        )
    }
}

/// The device, its graphics queue and the allocator. Drop order: allocator, device, surface
/// (if any), instance. Its handles are the backend's: other modules reach the device only
/// through the owners in `vk`, which destroy what they make.
pub struct Gpu {
    /// Shared (an `Arc`) only with the UI renderer (`vk::ui`), which allocates through it.
    allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    pub(super) device: ash::Device,
    pub(super) queue: vk::Queue,
    pub(super) queue_family: u32,
    pub(super) physical: vk::PhysicalDevice,
    info: DeviceInfo,
    /// The device was created with VK_EXT_provoking_vertex (LAST_VERTEX available).
    provoking_vertex_enabled: bool,
    force_staging: bool,
    pass_triangles: Option<usize>,
    /// The window surface of a viewer's Gpu (`Gpu::for_window`); dropped before the instance.
    pub(super) surface: Option<Surface>,
    pub(super) instance: Instance,
}

const PROVOKING_VERTEX_EXT: &CStr = ext::provoking_vertex::NAME;

/// Lists every physical device the loader sees, with what gouraud knows of it.
pub fn enumerate_devices(instance: &Instance) -> Result<Vec<DeviceInfo>, VkError> {
    Ok(enumerate(instance)?.into_iter().map(|(_, d)| d).collect())
}

fn enumerate(instance: &Instance) -> Result<Vec<(vk::PhysicalDevice, DeviceInfo)>, VkError> {
    // SAFETY: queries on a live instance.
    let physicals = unsafe { instance.raw.enumerate_physical_devices() }
        .map_err(|r| VkError::call("vkEnumeratePhysicalDevices", r))?;
    physicals
        .into_iter()
        .map(|p| Ok((p, describe(instance, p)?)))
        .collect()
}

fn describe(instance: &Instance, physical: vk::PhysicalDevice) -> Result<DeviceInfo, VkError> {
    let raw = &instance.raw;
    // SAFETY: queries on a live instance and one of its physical devices.
    unsafe {
        let props = raw.get_physical_device_properties(physical);
        let extensions = raw
            .enumerate_device_extension_properties(physical)
            .map_err(|r| VkError::call("vkEnumerateDeviceExtensionProperties", r))?;
        let has_ext = |name: &CStr| {
            extensions
                .iter()
                .any(|e| e.extension_name_as_c_str().ok() == Some(name))
        };
        // Each structure is chained only where the device has it: Properties2 and
        // Maintenance3 are Vulkan 1.1, the driver's name 1.2 or VK_KHR_driver_properties.
        // A device without them keeps the defaults (no driver name; the largest heap).
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut maint3 = vk::PhysicalDeviceMaintenance3Properties::default()
            .max_memory_allocation_size(u64::MAX);
        if props.api_version >= vk::API_VERSION_1_1 {
            let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut maint3);
            if props.api_version >= vk::API_VERSION_1_2 || has_ext(vk::KHR_DRIVER_PROPERTIES_NAME) {
                props2 = props2.push_next(&mut driver);
            }
            raw.get_physical_device_properties2(physical, &mut props2);
        }
        let heaps = raw.get_physical_device_memory_properties(physical);
        let largest_heap = heaps.memory_heaps[..heaps.memory_heap_count as usize]
            .iter()
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        let max_allocation_size = maint3.max_memory_allocation_size.min(largest_heap);

        let provoking_vertex_last = has_ext(PROVOKING_VERTEX_EXT) && {
            let mut pv = vk::PhysicalDeviceProvokingVertexFeaturesEXT::default();
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut pv);
            raw.get_physical_device_features2(physical, &mut f2);
            pv.provoking_vertex_last == vk::TRUE
        };

        let large_points = raw.get_physical_device_features(physical).large_points == vk::TRUE;

        let graphics_queue_family = raw
            .get_physical_device_queue_family_properties(physical)
            .iter()
            .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))
            .map(|i| i as u32);

        Ok(DeviceInfo {
            name: text(props.device_name_as_c_str()),
            kind: props.device_type,
            api_version: props.api_version,
            driver_version: props.driver_version,
            driver_name: text(driver.driver_name_as_c_str()),
            driver_info: text(driver.driver_info_as_c_str()),
            provoking_vertex_last,
            large_points,
            limits: props.limits,
            depth_format: depth_format(raw, physical),
            graphics_queue_family,
            max_allocation_size,
            extensions: extensions
                .iter()
                .filter_map(|e| e.extension_name_as_c_str().ok().map(CStr::to_owned))
                .collect(),
            portability_subset: has_ext(PORTABILITY_SUBSET)
                .then(|| portability_subset(raw, physical)),
        })
    }
}

/// A name the driver wrote, as text (empty where it is not NUL-terminated).
fn text(name: Result<&CStr, std::ffi::FromBytesUntilNulError>) -> String {
    name.map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The first depth format of the device's that a depth attachment may use (UNDEFINED: none,
/// which makes the device unusable).
fn depth_format(raw: &ash::Instance, physical: vk::PhysicalDevice) -> vk::Format {
    [
        vk::Format::D32_SFLOAT,
        vk::Format::X8_D24_UNORM_PACK32,
        vk::Format::D16_UNORM,
    ]
    .into_iter()
    .find(|&f| {
        // SAFETY: a query on a live instance and one of its physical devices.
        unsafe { raw.get_physical_device_format_properties(physical, f) }
            .optimal_tiling_features
            .contains(vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT)
    })
    .unwrap_or(vk::Format::UNDEFINED)
}

/// What a device of the portability subset (it has VK_KHR_portability_subset) leaves out.
fn portability_subset(raw: &ash::Instance, physical: vk::PhysicalDevice) -> PortabilitySubset {
    let mut features = vk::PhysicalDevicePortabilitySubsetFeaturesKHR::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut features);
    let mut properties = vk::PhysicalDevicePortabilitySubsetPropertiesKHR::default();
    let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut properties);
    // SAFETY: queries on a live instance and one of its physical devices, which has the
    // extension.
    unsafe {
        raw.get_physical_device_features2(physical, &mut f2);
        raw.get_physical_device_properties2(physical, &mut p2);
    }
    PortabilitySubset::new(&features, &properties)
}

/// The device to use: the one named by `wanted` (a name substring or an index), or the
/// best-ranked usable one.
fn choose(
    devices: Vec<(vk::PhysicalDevice, DeviceInfo)>,
    wanted: Option<&str>,
) -> Result<(vk::PhysicalDevice, DeviceInfo), VkError> {
    let names = || {
        devices
            .iter()
            .enumerate()
            .map(|(i, (_, d))| format!("{i}: {} ({})", d.name, d.kind_name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if devices.is_empty() {
        return Err(VkError::NoDevice(
            "the Vulkan loader lists no physical device".to_string(),
        ));
    }
    if let Some(wanted) = wanted {
        let lower = wanted.to_lowercase();
        let found = wanted.parse::<usize>().ok().filter(|i| *i < devices.len());
        let Some(i) = found.or_else(|| {
            devices
                .iter()
                .position(|(_, d)| d.name.to_lowercase().contains(&lower))
        }) else {
            return Err(VkError::DeviceNotFound {
                wanted: wanted.to_string(),
                available: names(),
            });
        };
        if !devices[i].1.usable() {
            return Err(VkError::NoDevice(format!(
                "device '{}' cannot render (needs Vulkan 1.1, a graphics queue and a depth format)",
                devices[i].1.name
            )));
        }
        return Ok(devices.into_iter().nth(i).expect("index checked"));
    }
    let available = names();
    devices
        .into_iter()
        .filter(|(_, d)| d.usable())
        .max_by_key(|(_, d)| d.rank())
        .ok_or(VkError::NoDevice(format!(
            "no device can render (needs Vulkan 1.1, a graphics queue and a depth format): {available}"
        )))
}

impl Gpu {
    /// The device `options` choose (by name, or the best: discrete before integrated before
    /// CPU), with the validation layer where asked for; headless (no window surface).
    pub fn new(options: &GpuOptions) -> Result<Arc<Gpu>, VkError> {
        let instance = options.instance(&[])?;
        Gpu::create(instance, None, options, &[])
    }

    /// The device for a window: an instance with the surface extensions the window system
    /// needs, the window's surface, and a queue family that can both draw and present to it,
    /// with the swapchain extension. The Gpu owns the surface: it is destroyed after the
    /// device and before the instance, so every swapchain (which holds the Gpu) goes first.
    /// The window must outlive the Gpu.
    pub fn for_window(
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
        options: &GpuOptions,
    ) -> Result<Arc<Gpu>, VkError> {
        let extensions: Vec<&'static CStr> = ash_window::enumerate_required_extensions(display)
            .map_err(|r| VkError::call("ash_window::enumerate_required_extensions", r))?
            .iter()
            // SAFETY: ash-window returns pointers to its static, NUL-terminated names.
            .map(|&p| unsafe { CStr::from_ptr(p) })
            .collect();
        let instance = options.instance(&extensions)?;
        // SAFETY: the handles are the caller's live window, which outlives the Gpu (and so
        // the surface it owns); the instance has the extensions ash-window asked for.
        let surface = unsafe {
            ash_window::create_surface(&instance.entry, &instance.raw, display, window, None)
        }
        .map_err(|r| VkError::call("vkCreate*SurfaceKHR", r))?;
        let surface = Surface::adopt(&instance, surface);
        Gpu::create(
            instance,
            Some(surface),
            options,
            &[ash::khr::swapchain::NAME],
        )
    }

    fn create(
        instance: Instance,
        surface: Option<Surface>,
        options: &GpuOptions,
        device_extensions: &[&CStr],
    ) -> Result<Arc<Gpu>, VkError> {
        // Locals drop in reverse order: on an error below, the surface goes before the
        // instance.
        let instance = instance;
        let surface = surface;
        let (physical, mut info) = choose(enumerate(&instance)?, options.device.as_deref())?;
        if let Some(cap) = options.max_allocation {
            info.max_allocation_size = info.max_allocation_size.min(cap.max(1));
        }
        let queue_family = match &surface {
            None => info.graphics_queue_family.expect("usable() checked it"),
            Some(surface) => surface.graphics_present_family(&instance, physical, &info.name)?,
        };

        let enabled = info.extensions_to_enable(options, device_extensions);
        let use_provoking = enabled.contains(&PROVOKING_VERTEX_EXT);
        let device_exts: Vec<*const std::ffi::c_char> =
            enabled.iter().map(|e| e.as_ptr()).collect();
        let priorities = [1.0f32];
        let queue_infos = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let mut pv_features =
            vk::PhysicalDeviceProvokingVertexFeaturesEXT::default().provoking_vertex_last(true);
        // largePoints where the device has it: the overlays' dots are points several pixels
        // wide (without it they are one pixel). It changes nothing else that is drawn.
        let features = vk::PhysicalDeviceFeatures::default().large_points(info.large_points);
        let mut create_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .enabled_extension_names(&device_exts)
            .enabled_features(&features);
        if use_provoking {
            create_info = create_info.push_next(&mut pv_features);
        }
        // A subset device gets every subset feature it has enabled, so that what
        // `vk::portability::check_pipeline` lets through is what the device was created with.
        let mut subset_features = info.portability_subset.map(|s| s.features);
        if let Some(features) = &mut subset_features {
            create_info = create_info.push_next(features);
        }
        // SAFETY: pointers in create_info outlive the call; the physical device is live.
        let device = unsafe { instance.raw.create_device(physical, &create_info, None) }
            .map_err(|r| VkError::call("vkCreateDevice", r))?;
        // SAFETY: the queue family and index exist (requested above).
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|source| {
            // SAFETY: nothing was created from the device yet.
            unsafe { device.destroy_device(None) };
            VkError::Allocation {
                what: "the memory allocator".to_string(),
                bytes: 0,
                source,
            }
        })?;
        Ok(Arc::new(Gpu {
            allocator: ManuallyDrop::new(Arc::new(Mutex::new(allocator))),
            device,
            queue,
            queue_family,
            physical,
            info,
            provoking_vertex_enabled: use_provoking,
            force_staging: options.force_staging,
            pass_triangles: options.pass_triangles,
            surface,
            instance,
        }))
    }

    /// What the device is and can do.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// VK_EXT_provoking_vertex is enabled: flat shading can take the last vertex in hardware.
    pub fn provoking_vertex_enabled(&self) -> bool {
        self.provoking_vertex_enabled
    }

    /// The device was created with largePoints: a point may be wider than one pixel, up to
    /// `limits.point_size_range[1]`.
    pub fn large_points_enabled(&self) -> bool {
        // Enabled wherever the device has it (`Gpu::create`).
        self.info.large_points
    }

    /// Device-local buffers are filled through staging copies even where host-visible.
    pub fn force_staging(&self) -> bool {
        self.force_staging
    }

    /// `GpuOptions::pass_triangles`: what `PassSplit::Auto` cuts frames at, if set.
    pub fn pass_triangles(&self) -> Option<usize> {
        self.pass_triangles
    }

    pub(super) fn allocator(&self) -> std::sync::MutexGuard<'_, Allocator> {
        // A panic while allocating poisons the lock; the allocator itself is still sound.
        self.allocator.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The allocator itself, for a third-party renderer inside `vk` that takes it shared.
    pub(super) fn shared_allocator(&self) -> Arc<Mutex<Allocator>> {
        Arc::clone(&self.allocator)
    }

    /// Where the validation layer's messages are collected (empty without validation).
    pub fn validation_log(&self) -> &Arc<ValidationLog> {
        self.instance.validation_log()
    }

    /// The validation layer's warnings and errors so far (empty without validation).
    pub fn validation_messages(&self) -> Vec<String> {
        self.instance.validation_log().messages()
    }

    /// Blocks until the device has finished everything submitted (vkDeviceWaitIdle).
    pub fn wait_idle(&self) {
        // SAFETY: the device is live; the result only matters on device loss, which the next
        // submission reports.
        let _ = unsafe { self.device.device_wait_idle() };
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        self.wait_idle();
        // SAFETY: every buffer and image holds an Arc<Gpu>, so all allocations have been freed
        // by now; the allocator's blocks go first (its other holder, the UI renderer, holds
        // the Gpu too and so is gone already), then the device. The surface and instance
        // fields are dropped after this body, in that order.
        unsafe {
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
        }
    }
}
