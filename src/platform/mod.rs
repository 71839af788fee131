//! What differs between Linux, macOS and Windows: one module per concern, each saying what it
//! does on every system. What only Linux has (/proc, glibc's allocator, the X11 and Wayland
//! display variables, /usr/share/fonts) is used here behind `cfg(target_os = "linux")`, and
//! `tests/platform_gate.rs` fails where such a call appears outside such code anywhere in
//! `src/`. docs/ARCHITECTURE.md ("Platforms") says which module each system touches.

pub mod display;
pub mod fonts;
pub mod memory;
pub mod vulkan;
