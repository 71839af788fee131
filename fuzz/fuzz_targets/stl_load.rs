//! STL loading through the CLI's path, in every normal mode: see `src/lib.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| gouraud_fuzz::stl(data));
