# Hosted CI (GitHub Actions): Linux runs the whole suite on lavapipe with the validation layer;
# macOS and Windows build everything and run the tests that need no Vulkan device
# (.ci/cpu-tests), since their runners have no Vulkan driver gouraud's suite is written for.
# Not run on this project's own machines, which run .ci/run (README, "Install").
name: ci

on:
  push:
  pull_request:

env:
  CARGO_TERM_COLOR: always

jobs:
  linux:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: clippy, rustfmt
      # lavapipe, the validation layer, spirv-tools, Xvfb and imagemagick (with sudo).
      - run: sh .ci/install-deps
      - run: cargo fmt --all -- --check
      - run: cargo clippy --locked --all-targets -- -D warnings
      - run: vulkaninfo --summary
      # The README's test command; the Slurm and OpenGL-peer tests say SKIPPED here (.ci/run
      # installs and requires them).
      - run: cargo test --locked

  macos:
    runs-on: macos-14
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: clippy
      - run: cargo clippy --locked --all-targets -- -D warnings
      - run: cargo build --locked --all-targets
      - run: bash .ci/cpu-tests

  windows:
    runs-on: windows-2022
    defaults:
      run:
        shell: bash
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: clippy
      - run: cargo clippy --locked --all-targets -- -D warnings
      - run: cargo build --locked --all-targets
      - run: bash .ci/cpu-tests
