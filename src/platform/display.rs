//! What the viewer says when it cannot open a window: on Linux the display server is found
//! through `DISPLAY` (X11) or `WAYLAND_DISPLAY`; macOS and Windows have one window system,
//! reachable from a desktop session.

/// The message of a viewer whose event loop cannot start.
#[cfg(target_os = "linux")]
pub const NO_DISPLAY: &str = "cannot open the display (is DISPLAY or WAYLAND_DISPLAY set?)";

/// The message of a viewer whose event loop cannot start.
#[cfg(target_os = "macos")]
pub const NO_DISPLAY: &str = "cannot open a window (gouraud-view needs the macOS window server: \
     run it from a logged-in desktop session, not over ssh)";

/// The message of a viewer whose event loop cannot start.
#[cfg(not(any(target_os = "linux", target_os = "macos")))]
pub const NO_DISPLAY: &str =
    "cannot open a window (gouraud-view needs an interactive desktop session)";
