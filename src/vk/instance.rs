//! The Vulkan loader, the instance, and the validation layer's messenger.

use std::ffi::{CStr, CString, c_void};
use std::sync::{Arc, Mutex};

use ash::{ext, vk};

use super::VkError;
use super::portability::choose_instance_extensions;

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Called with each validation message as it arrives, on whatever thread the layer reports
/// from: the binaries print it to stderr, a library caller may log it. The library itself
/// prints nothing.
#[derive(Clone, Default)]
pub struct ValidationListener(Option<Arc<ListenerFn>>);

type ListenerFn = dyn Fn(&str) + Send + Sync;

impl ValidationListener {
    /// Calls `f` with each message.
    pub fn new(f: impl Fn(&str) + Send + Sync + 'static) -> ValidationListener {
        ValidationListener(Some(Arc::new(f)))
    }

    /// Prints each message to standard error (what the binaries do).
    pub fn stderr() -> ValidationListener {
        ValidationListener::new(|m| eprintln!("{m}"))
    }
}

impl std::fmt::Debug for ValidationListener {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "ValidationListener(set)"
        } else {
            "ValidationListener(none)"
        })
    }
}

/// The validation layer's WARNING and ERROR messages, collected so that a caller (a test) can
/// fail on any, and handed to the listener as they arrive. INFO and VERBOSE are loader
/// chatter and are not requested.
#[derive(Debug, Default)]
pub struct ValidationLog {
    messages: Mutex<Vec<String>>,
    listener: ValidationListener,
}

impl ValidationLog {
    /// The WARNING and ERROR messages so far, in the order reported.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn push(&self, message: String) {
        if let Some(listener) = &self.listener.0 {
            listener(&message);
        }
        if let Ok(mut m) = self.messages.lock() {
            m.push(message);
        }
    }
}

/// Refuses validation where the Khronos layer is not installed.
fn check_validation_layer(entry: &ash::Entry) -> Result<(), VkError> {
    // SAFETY: a plain enumeration call on a loaded entry.
    let available = unsafe { entry.enumerate_instance_layer_properties() }
        .map_err(|r| VkError::call("vkEnumerateInstanceLayerProperties", r))?;
    available
        .iter()
        .any(|l| l.layer_name_as_c_str().ok() == Some(VALIDATION_LAYER))
        .then_some(())
        .ok_or(VkError::NoValidationLayer)
}

/// The messenger of WARNING and ERROR messages of every type, into `log` (`debug_callback`'s
/// user data).
fn messenger_info(log: &Arc<ValidationLog>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

/// Owns the loader, the instance and (with validation) the debug messenger. Dropped last of
/// all Vulkan objects: every other owner keeps it alive through `Gpu`.
pub struct Instance {
    // `Drop` destroys the messenger and the instance; the loader library (`entry`) is
    // unloaded after, when the fields drop.
    pub(crate) raw: ash::Instance,
    messenger: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    log: Arc<ValidationLog>,
    enabled_extensions: Vec<String>,
    /// Holds the loader library loaded: it must outlive every handle above.
    pub(crate) entry: ash::Entry,
}

impl Instance {
    /// Loads the Vulkan loader and creates an instance. With `validate`, enables the Khronos
    /// validation layer with synchronization validation and a messenger that records every
    /// warning and error into the instance's log and hands it to `listener`. `extensions` are
    /// extra instance extensions (surfaces, for the viewer); portability enumeration is added
    /// wherever the loader offers it (`vk::portability`). `library` is the loader to load
    /// instead of the system's.
    pub fn new(
        validate: bool,
        extensions: &[&CStr],
        listener: ValidationListener,
        library: Option<&std::path::Path>,
    ) -> Result<Instance, VkError> {
        let entry = load_entry(library)?;

        let mut layers: Vec<*const std::ffi::c_char> = Vec::new();
        let mut required: Vec<&CStr> = extensions.to_vec();
        if validate {
            check_validation_layer(&entry)?;
            layers.push(VALIDATION_LAYER.as_ptr());
            required.push(ext::debug_utils::NAME);
        }
        // SAFETY: a plain enumeration call on a loaded entry.
        let offered = unsafe { entry.enumerate_instance_extension_properties(None) }
            .map_err(|r| loader_error("vkEnumerateInstanceExtensionProperties", r))?;
        let offered: Vec<&CStr> = offered
            .iter()
            .filter_map(|e| e.extension_name_as_c_str().ok())
            .collect();
        let (enabled, flags) = choose_instance_extensions(&offered, &required);
        let ext_names: Vec<*const std::ffi::c_char> = enabled.iter().map(|e| e.as_ptr()).collect();
        let enabled_extensions: Vec<String> = enabled
            .iter()
            .map(|e| e.to_string_lossy().into_owned())
            .collect();

        let app_name = CString::new("gouraud").expect("no NUL");
        let app_info = vk::ApplicationInfo::default()
            .application_name(&app_name)
            .application_version(1)
            .engine_name(&app_name)
            .api_version(vk::API_VERSION_1_1);

        let log = Arc::new(ValidationLog {
            messages: Mutex::default(),
            listener,
        });
        // One copy chained into the instance create info, so that instance creation and
        // destruction are checked too; a fresh one (pNext must be null) for the messenger.
        let mut chained_messenger_info = messenger_info(&log);
        let enabled_features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);

        let mut create_info = vk::InstanceCreateInfo::default()
            .flags(flags)
            .application_info(&app_info)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&ext_names);
        if validate {
            create_info = create_info
                .push_next(&mut features)
                .push_next(&mut chained_messenger_info);
        }
        // SAFETY: every pointer in create_info outlives the call.
        let raw = unsafe { entry.create_instance(&create_info, None) }
            .map_err(|r| loader_error("vkCreateInstance", r))?;

        let messenger = if validate {
            let loader = ext::debug_utils::Instance::new(&entry, &raw);
            // SAFETY: the callback's user data (the log) is kept alive by `self.log`, which
            // outlives the messenger (destroyed first in Drop).
            match unsafe { loader.create_debug_utils_messenger(&messenger_info(&log), None) } {
                Ok(m) => Some((loader, m)),
                Err(r) => {
                    // SAFETY: nothing else was created from this instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(VkError::call("vkCreateDebugUtilsMessengerEXT", r));
                }
            }
        } else {
            None
        };
        Ok(Instance {
            raw,
            messenger,
            log,
            enabled_extensions,
            entry,
        })
    }

    /// Whether the validation layer and its messenger are on.
    pub fn validation_enabled(&self) -> bool {
        self.messenger.is_some()
    }

    /// The instance extensions it was created with: the window's surface extensions,
    /// `VK_EXT_debug_utils` with validation, and `VK_KHR_portability_enumeration` wherever the
    /// loader offers it (with `ENUMERATE_PORTABILITY_KHR`, so that MoltenVK is listed).
    pub fn enabled_extensions(&self) -> &[String] {
        &self.enabled_extensions
    }

    /// Where the validation layer's messages are collected.
    pub fn validation_log(&self) -> &Arc<ValidationLog> {
        &self.log
    }
}

/// The error of a call the loader answers before any instance exists. It answers a driver
/// manifest it cannot parse (VK_ICD_FILENAMES naming a broken JSON file) with "out of host
/// memory", from the extension enumeration or from vkCreateInstance: at this point that is a
/// driver that could not be loaded far more often than memory.
fn loader_error(what: &'static str, r: vk::Result) -> VkError {
    match r {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER => {
            VkError::NoDevice("the Vulkan loader found no driver (ICD)".to_string())
        }
        vk::Result::ERROR_OUT_OF_HOST_MEMORY | vk::Result::ERROR_INITIALIZATION_FAILED => {
            VkError::NoDevice(format!(
                "the Vulkan loader could not load a driver (ICD): {what} returned {r:?}, which \
                 the loader also returns for a driver manifest it cannot read (the JSON files \
                 VK_DRIVER_FILES or VK_ICD_FILENAMES name, or the system's)"
            ))
        }
        other => VkError::call(what, other),
    }
}

/// Loads the Vulkan loader: `library` (GOURAUD_VULKAN_LIBRARY, `Settings`), or the system's
/// (`libvulkan.so.1` on the library path).
fn load_entry(library: Option<&std::path::Path>) -> Result<ash::Entry, VkError> {
    match library {
        // SAFETY: loading a Vulkan loader library the user named; it is kept alive in `entry`.
        Some(path) => unsafe { ash::Entry::load_from(path) }.map_err(|e| {
            VkError::NoLoader(format!("GOURAUD_VULKAN_LIBRARY={}: {e}", path.display()))
        }),
        None => load_system_entry(),
    }
}

/// The system's loader, or else the first of the platform's usual places that loads
/// (`platform::vulkan::LOADER_FALLBACKS`: Homebrew's on a Mac).
fn load_system_entry() -> Result<ash::Entry, VkError> {
    // SAFETY: loading the system's Vulkan loader; it is kept alive in `entry`.
    let first = match unsafe { ash::Entry::load() } {
        Ok(entry) => return Ok(entry),
        Err(e) => e.to_string(),
    };
    let fallbacks = crate::platform::vulkan::LOADER_FALLBACKS;
    for path in fallbacks {
        // SAFETY: loading a Vulkan loader library from the platform's usual place; it is
        // kept alive in `entry`.
        if let Ok(entry) = unsafe { ash::Entry::load_from(path) } {
            return Ok(entry);
        }
    }
    Err(VkError::NoLoader(if fallbacks.is_empty() {
        first
    } else {
        format!("{first}; nor in {}", fallbacks.join(", "))
    }))
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every object created from this instance has been destroyed by its owner,
        // which all hold the instance alive (through Gpu) until they are gone.
        unsafe {
            if let Some((loader, messenger)) = self.messenger.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

/// The messenger's callback.
///
/// # Safety
/// Called by the validation layer with valid callback data for the duration of the call, and
/// the `user_data` the messenger was created with: the instance's `Arc<ValidationLog>`, alive
/// while the messenger exists.
unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call; user_data is
    // the Arc<ValidationLog> pointer given at creation, alive while the messenger exists.
    unsafe {
        let message = data
            .as_ref()
            .and_then(|d| d.message_as_c_str())
            .map_or("(no message)".into(), |m| m.to_string_lossy().into_owned());
        let level = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            "error"
        } else {
            "warning"
        };
        let line = format!("validation {level}: {message}");
        if !user_data.is_null() {
            (*(user_data as *const ValidationLog)).push(line);
        }
    }
    vk::FALSE
}
