//! Every SPIR-V module build.rs embedded passes spirv-val for Vulkan 1.0.

#[test]
fn every_embedded_module_passes_spirv_val() {
    let modules = gouraud::shaders::all_modules();
    assert!(
        modules.len() > 100,
        "every variant is baked ({} modules)",
        modules.len()
    );
    let dir = tempfile::tempdir().unwrap();
    for (name, words) in modules {
        let path = dir.path().join("module.spv");
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        std::fs::write(&path, bytes).unwrap();
        let out = std::process::Command::new("spirv-val")
            .args(["--target-env", "vulkan1.0"])
            .arg(&path)
            .output()
            .expect("spirv-val is installed (apt-get install spirv-tools)");
        assert!(
            out.status.success(),
            "{name}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
