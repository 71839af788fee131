//! What the `GOURAUD_*` environment variables ask for, as one value: each binary reads them
//! once at its start (`Settings::from_vars` with the process's environment) and passes the
//! value down. The library itself reads no environment. A value that cannot be used is
//! refused by name (`Error::Setting`, bad input: exit status 2), never taken as unset.
//!
//! `GOURAUD_VALIDATION` is the `--validate` flag's (clap's `env`, parsed by
//! `validation_switch`), not read here.

use std::ffi::OsString;
use std::path::PathBuf;

use crate::Error;
use crate::vk::{GpuOptions, ValidationListener};

/// The settings of one run; `Default` is what an empty environment gives.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    /// `GOURAUD_NO_PROVOKING_VERTEX=1`: ignore VK_EXT_provoking_vertex (the portable flat
    /// path, rotated indices).
    pub no_provoking_vertex: bool,
    /// `GOURAUD_FORCE_STAGING=1`: fill device buffers through staging copies even where the
    /// memory is host-visible.
    pub force_staging: bool,
    /// `GOURAUD_NO_HOST_READ=1`: read frames back through a copy even on unified memory.
    pub no_host_read: bool,
    /// `GOURAUD_NO_CULL=1`: the batch renderer draws every cluster.
    pub no_cull: bool,
    /// `GOURAUD_FRAMES_IN_FLIGHT=N` (N >= 1): the batch renderer's frames in flight.
    pub frames_in_flight: Option<usize>,
    /// `GOURAUD_PASS_TRIANGLES=N`: frames cut into render passes of at most N triangles
    /// (0: never cut); unset, the device's default.
    pub pass_triangles: Option<usize>,
    /// `GOURAUD_MAX_ALLOCATION=BYTES` (> 0): lowers the largest single allocation below the
    /// device's.
    pub max_allocation: Option<u64>,
    /// `GOURAUD_VULKAN_LIBRARY=PATH`: the Vulkan loader to load instead of the system's.
    pub vulkan_library: Option<PathBuf>,
    /// `GOURAUD_TRACE_STAGES=1`: each load and setup stage's time and memory on stderr.
    pub trace_stages: bool,
    /// `GOURAUD_TRACE_MEMORY=0|1|2`: `gouraud bench`'s memory after each stage (2: with the
    /// largest mappings and the allocator's arenas).
    pub trace_memory: u8,
}

impl Settings {
    /// The settings from `var` (a variable's value, None where unset; the binaries pass
    /// `std::env::var_os`). An empty value counts as unset.
    pub fn from_vars(var: impl Fn(&str) -> Option<OsString>) -> Result<Settings, Error> {
        let read = |name: &'static str| Var::read(name, &var);
        Ok(Settings {
            no_provoking_vertex: read("GOURAUD_NO_PROVOKING_VERTEX").switch()?,
            force_staging: read("GOURAUD_FORCE_STAGING").switch()?,
            no_host_read: read("GOURAUD_NO_HOST_READ").switch()?,
            no_cull: read("GOURAUD_NO_CULL").switch()?,
            frames_in_flight: read("GOURAUD_FRAMES_IN_FLIGHT")
                .number(1.., "must be a number of frames >= 1")?,
            pass_triangles: read("GOURAUD_PASS_TRIANGLES")
                .number(0.., "must be a number of triangles (0: never cut a frame)")?,
            max_allocation: read("GOURAUD_MAX_ALLOCATION")
                .number(1.., "must be a number of bytes > 0")?,
            vulkan_library: read("GOURAUD_VULKAN_LIBRARY").value.map(PathBuf::from),
            trace_stages: read("GOURAUD_TRACE_STAGES").switch()?,
            trace_memory: read("GOURAUD_TRACE_MEMORY")
                .number(0..=2, "must be 0, 1 or 2")?
                .unwrap_or(0),
        })
    }

    /// The options of a device made with these settings: `validate` (the `--validate` flag)
    /// and `device` (`--device`) are the command line's.
    pub fn gpu_options(&self, validate: bool, device: Option<String>) -> GpuOptions {
        GpuOptions {
            validate,
            device,
            no_provoking_vertex_ext: self.no_provoking_vertex,
            force_staging: self.force_staging,
            validation_listener: ValidationListener::stderr(),
            max_allocation: self.max_allocation,
            pass_triangles: self.pass_triangles,
            vulkan_library: self.vulkan_library.clone(),
        }
    }
}

/// `GOURAUD_VALIDATION`, the `--validate` flag's variable: `1` on, `0` off, as every switch
/// of the settings (and clap's own `true` for the flag given); anything else is refused
/// naming it.
pub fn validation_switch(value: &str) -> Result<bool, String> {
    match value {
        "1" | "true" => Ok(true),
        "0" | "false" | "" => Ok(false),
        _ => Err("GOURAUD_VALIDATION must be 1 (on) or 0 (off)".to_string()),
    }
}

/// One variable as read: its name and its value (None where unset or empty).
struct Var {
    name: &'static str,
    value: Option<OsString>,
}

impl Var {
    fn read(name: &'static str, var: &impl Fn(&str) -> Option<OsString>) -> Var {
        Var {
            name,
            value: var(name).filter(|v| !v.is_empty()),
        }
    }

    fn refused(&self, message: &str) -> Error {
        Error::Setting {
            name: self.name,
            value: self
                .value
                .as_ref()
                .map_or_else(String::new, |v| v.to_string_lossy().into_owned()),
            message: message.to_string(),
        }
    }

    /// `1` on, `0` (or unset) off.
    fn switch(&self) -> Result<bool, Error> {
        match self.value.as_ref().map(|v| v.to_str()) {
            None | Some(Some("0")) => Ok(false),
            Some(Some("1")) => Ok(true),
            Some(_) => Err(self.refused("must be 1 (on) or 0 (off)")),
        }
    }

    /// A whole number within `allowed`.
    fn number<T: std::str::FromStr + PartialOrd>(
        &self,
        allowed: impl std::ops::RangeBounds<T>,
        message: &str,
    ) -> Result<Option<T>, Error> {
        let Some(value) = &self.value else {
            return Ok(None);
        };
        match value.to_str().and_then(|v| v.trim().parse::<T>().ok()) {
            Some(n) if allowed.contains(&n) => Ok(Some(n)),
            _ => Err(self.refused(message)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(vars: &[(&str, &str)]) -> Result<Settings, Error> {
        Settings::from_vars(|name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| OsString::from(v))
        })
    }

    #[test]
    fn an_empty_environment_gives_the_defaults() {
        assert_eq!(settings(&[]).unwrap(), Settings::default());
        assert_eq!(
            settings(&[("GOURAUD_NO_CULL", ""), ("GOURAUD_PASS_TRIANGLES", "")]).unwrap(),
            Settings::default()
        );
    }

    #[test]
    fn each_variable_is_read() {
        let s = settings(&[
            ("GOURAUD_NO_PROVOKING_VERTEX", "1"),
            ("GOURAUD_FORCE_STAGING", "1"),
            ("GOURAUD_NO_HOST_READ", "1"),
            ("GOURAUD_NO_CULL", "0"),
            ("GOURAUD_FRAMES_IN_FLIGHT", "2"),
            ("GOURAUD_PASS_TRIANGLES", "0"),
            ("GOURAUD_MAX_ALLOCATION", " 16384 "),
            ("GOURAUD_VULKAN_LIBRARY", "/opt/libvulkan.so.1"),
            ("GOURAUD_TRACE_STAGES", "1"),
            ("GOURAUD_TRACE_MEMORY", "2"),
        ])
        .unwrap();
        assert_eq!(
            s,
            Settings {
                no_provoking_vertex: true,
                force_staging: true,
                no_host_read: true,
                no_cull: false,
                frames_in_flight: Some(2),
                pass_triangles: Some(0),
                max_allocation: Some(16384),
                vulkan_library: Some(PathBuf::from("/opt/libvulkan.so.1")),
                trace_stages: true,
                trace_memory: 2,
            }
        );
    }

    #[test]
    fn a_value_that_cannot_be_used_is_refused_by_name() {
        for (name, value, says) in [
            ("GOURAUD_PASS_TRIANGLES", "abc", "number of triangles"),
            ("GOURAUD_PASS_TRIANGLES", "-1", "number of triangles"),
            ("GOURAUD_MAX_ALLOCATION", "lots", "number of bytes > 0"),
            ("GOURAUD_MAX_ALLOCATION", "0", "number of bytes > 0"),
            ("GOURAUD_FRAMES_IN_FLIGHT", "0", "frames >= 1"),
            ("GOURAUD_NO_CULL", "yes", "1 (on) or 0 (off)"),
            ("GOURAUD_TRACE_MEMORY", "3", "0, 1 or 2"),
        ] {
            let e = settings(&[(name, value)]).unwrap_err();
            assert!(e.is_bad_input());
            let text = e.to_string();
            assert!(text.starts_with(&format!("{name}={value}: ")), "{text}");
            assert!(text.contains(says), "{text}");
        }
    }
}
