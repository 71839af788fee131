//! The scene parser and the CPU half of rendering on arbitrary bytes: see `src/lib.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| gouraud_fuzz::scene(data));
