//! `gouraud probe SCENE --pixel X,Y [--pixel X,Y ...] [--json]`: why each pixel has its
//! colour (`gouraud::probe`), from a render of the scene as `gouraud render` draws it. It
//! writes no file.

use std::path::PathBuf;

use anyhow::Context as _;
use gouraud::probe;
use gouraud::render;
use gouraud::vk::Gpu;

use crate::{DeviceArgs, Failure, bad_input, gpu_options};

#[derive(clap::Args)]
pub struct ProbeArgs {
    /// The scene file (TOML), or a model (.obj, .ply, .stl, .gltf, .glb) in its default scene;
    /// the built-in Exercise 1 scene when absent.
    scene: Option<PathBuf>,
    /// Load warnings (a missing MTL, an unknown material) are errors.
    #[arg(long)]
    strict: bool,
    /// The files a model names (glTF buffers, OBJ mtllib) may be outside its folder (as
    /// `allow_outside = true` in the scene file); by default only its folder and below.
    #[arg(long)]
    allow_outside: bool,
    /// A pixel to explain, X,Y in PNG coordinates (row 0 at the top); give it again for more.
    #[arg(long = "pixel", value_name = "X,Y", required = true)]
    pixels: Vec<String>,
    /// One JSON object per pixel, one per line, instead of text.
    #[arg(long)]
    json: bool,
    /// The language of the text: en, ca (the lecture's) or es; by default the locale's
    /// (LC_ALL, LC_MESSAGES, LANG), English where it is none of these. JSON stays English.
    #[arg(long, value_name = "en|ca|es", value_parser = gouraud::lang::Lang::parse)]
    lang: Option<gouraud::lang::Lang>,
    /// The camera and background flags of `render`, so that the probe sees its picture.
    #[command(flatten)]
    camera: crate::view_flags::CameraArgs,
    #[command(flatten)]
    device: DeviceArgs,
}

pub fn run(args: ProbeArgs, settings: &gouraud::Settings) -> Result<(), Failure> {
    // Malformed pixels are refused before anything is read or drawn.
    let pixels: Vec<(u32, u32)> = args
        .pixels
        .iter()
        .map(|p| probe::parse_pixel(p).map_err(|e| bad_input(format!("--pixel: {e}"))))
        .collect::<Result<_, _>>()?;
    let mut loaded = crate::source::load(args.scene.as_deref(), args.allow_outside)?;
    loaded.scene.strict |= args.strict;
    let bounds = loaded.bounds();
    args.camera.apply(&mut loaded.scene, bounds)?;
    let scene = loaded.scene.clone();
    let (width, height) = (scene.output.width, scene.output.height);
    for &p in &pixels {
        probe::check_pixel(p, width, height).map_err(|e| {
            bad_input(format!(
                "--pixel: {e} of {} ([output] width and height)",
                scene.display_name()
            ))
        })?;
    }
    let prepared = crate::source::prepare(&mut loaded)?;
    let gpu = Gpu::new(&gpu_options(&args.device, settings))?;
    let image = render::render_prepared(&gpu, &prepared)
        .with_context(|| format!("drawing {}", scene.display_name()))?;
    crate::finish(gpu)?;
    let probes = probe::probe_pixels(&prepared, &image, &pixels)
        .map_err(|e| bad_input(format!("--pixel: {e}")))?;
    let texts = gouraud::lang::Texts::new(crate::figure::lang_or_locale(args.lang));
    let out: String = probes
        .iter()
        .map(|p| match args.json {
            true => format!("{}\n", p.to_json()),
            false => p.to_text_in(&texts),
        })
        .collect();
    print!("{out}");
    Ok(())
}
