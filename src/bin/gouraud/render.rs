//! `gouraud render [SCENE|MODEL|-] [-o OUT.png] [flags]`: one picture (or a turntable, a
//! split figure, the terms apart), written atomically once every picture is made.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use clap::ValueEnum;
use gouraud::Settings;
use gouraud::render::{self, OverlaySet, PreparedScene, Renderer};
use gouraud::scene::{NormalSource, Scene, ShadingMode, Terms};
use gouraud::vk::{ColorFormat, Gpu};

use crate::{
    DeviceArgs, Failure, bad_input, figure, finish, gpu_options, shard, source, turntable,
};

#[derive(clap::Args)]
pub struct RenderArgs {
    /// The scene file (TOML, docs/scene-format.md) or model file; `-`: a model read from
    /// standard input, in the format --format names.
    scene: Option<PathBuf>,
    /// With `-`: the model's format, obj, ply, stl, gltf or glb (standard input has no
    /// extension to tell it by).
    #[arg(long, value_name = "obj|ply|stl|glb")]
    format: Option<String>,
    /// Also write the scene drawn (with the options applied) as a scene file, which
    /// `gouraud render` draws the same: a bare model's default scene, to edit.
    #[arg(long, value_name = "OUT.toml")]
    save_scene: Option<PathBuf>,
    /// Load warnings (a missing MTL, a material no MTL defines) are errors (as
    /// `strict = true` in the scene file).
    #[arg(long)]
    strict: bool,
    /// The files a model names (glTF buffers, OBJ mtllib) may be outside its folder (as
    /// `allow_outside = true` in the scene file); by default only its folder and below.
    #[arg(long)]
    allow_outside: bool,
    /// Output PNG; written atomically (a failed render leaves any existing file as it was);
    /// `-`: to standard output. With --turntable, a pattern with one frame number: %d or %0Nd (e.g.
    /// 'frames/%04d.png').
    #[arg(short, long, default_value = "gouraud.png")]
    output: PathBuf,
    /// Render N frames with the camera orbiting the target about the up axis, frame i at
    /// i * 360 / N degrees; frames in flight, PNG encoding on other threads.
    #[arg(long, value_name = "N", conflicts_with = "explain")]
    turntable: Option<u32>,
    /// With --turntable: render only frames I, I+N, I+2N, ... (one shard of N). "auto":
    /// I and N from a Slurm job array task or a Kubernetes Indexed Job (docs/cluster.md).
    #[arg(long, value_name = "I/N|auto", requires = "turntable")]
    shard: Option<String>,
    /// With --shard auto: N shards, the array or completion index being the shard index
    /// (needed for Kubernetes, and to re-run chosen shards of a Slurm array).
    #[arg(long, value_name = "N", requires = "shard")]
    shard_count: Option<usize>,
    /// With --turntable: the plain loop (one frame at a time, all triangles, encoding on
    /// the main thread): the baseline the batch path is measured against.
    #[arg(long, requires = "turntable")]
    serial: bool,
    /// Override [output] width.
    #[arg(long)]
    width: Option<u32>,
    /// Override [output] height.
    #[arg(long)]
    height: Option<u32>,
    /// Override shading.mode.
    #[arg(long)]
    mode: Option<ModeArg>,
    /// Override shading.normals.
    #[arg(long)]
    normals: Option<NormalsArg>,
    /// Override shading.terms: a comma-separated list of ambient, diffuse, specular
    /// (or "none").
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    terms: Option<Vec<TermArg>>,
    /// Print what the scene uses and what was left out (terms, lights, attributes,
    /// buffers, the pipeline variant).
    #[arg(long)]
    explain: bool,
    /// Also write each term apart, beside OUT: OUT-stem.ambient.png (with any emission),
    /// and OUT-stem.lightI.diffuse.png / .specular.png for each light. They sum to the
    /// final image wherever nothing clamps.
    #[arg(long)]
    decompose: bool,
    /// Draw overlays into the PNG, a comma-separated list of wireframe, normals, vertices
    /// (each vertex a dot in its lit colour), provoking (flat mode: the vertex whose colour
    /// a triangle takes) and lights (docs/teaching.md). Only where they draw do pixels
    /// change. `vectors` (with --pixel): the lecture's N, V, L, R (H with Blinn) as
    /// arrows at the probed point, with Φ and α.
    #[arg(long, value_name = "LIST", conflicts_with_all = ["turntable", "decompose"])]
    overlay: Option<String>,
    #[command(flatten)]
    figure: Box<figure::FigureArgs>,
    #[command(flatten)]
    camera: crate::view_flags::CameraArgs,
    #[command(flatten)]
    picture: crate::view_flags::PictureArgs,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Flat,
    Smooth,
    /// Per fragment (Phong shading): the model evaluated at every pixel.
    Fragment,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum TermArg {
    Ambient,
    Diffuse,
    Specular,
    /// No term (positions only).
    None,
}

#[derive(Clone, Copy, ValueEnum)]
enum NormalsArg {
    Face,
    Vertex,
    File,
}

pub fn run(args: RenderArgs, settings: &Settings) -> Result<(), Failure> {
    let started = Instant::now();
    let to_stdout = args.output.as_os_str() == "-";
    // `-o -` takes one PNG: the flags that write more are refused.
    let more = [
        (args.turntable.is_some(), "--turntable"),
        (args.decompose, "--decompose"),
        (args.explain, "--explain"),
    ];
    if let Some((_, flag)) = more.iter().find(|(given, _)| to_stdout && *given) {
        return Err(bad_input(format!(
            "-o - and {flag}: standard output takes one PNG and nothing else"
        )));
    }
    let (overlays, vectors) = match &args.overlay {
        Some(list) => gouraud::figure::parse_overlay_list(list)
            .map_err(|e| bad_input(format!("--overlay {list:?}: {e}")))?,
        None => (OverlaySet::NONE, false),
    };
    let figure = &args.figure;
    let vectors = figure::VectorsArgs::check(vectors, figure.pixel, figure.at)?;
    if vectors.is_some() && args.picture.transparent {
        return Err(bad_input(
            "--overlay vectors and --transparent: the figure is drawn on an opaque picture",
        ));
    }
    let turntable = turntable_plan(&args)?;
    let (source, mut loaded) = source::open(
        args.scene.as_deref(),
        args.format.as_deref(),
        args.allow_outside,
    )?;
    let from_stdin = matches!(source, gouraud::source::Source::Stdin(_));
    let rereads = [
        (turntable.is_some(), "--turntable"),
        (args.decompose, "--decompose"),
        (args.save_scene.is_some(), "--save-scene"),
    ];
    if let Some((_, flag)) = rereads.iter().find(|(given, _)| from_stdin && *given) {
        return Err(bad_input(format!(
            "{flag}: needs the model in a file (it reads it again, or names it); it came \
             from standard input"
        )));
    }
    let bounds = loaded.bounds();
    apply_overrides(&mut loaded.scene, &args)?;
    // After the size: a box fit depends on the aspect.
    args.camera.apply(&mut loaded.scene, bounds)?;

    let scene = loaded.scene.clone();
    let saved_scene = args.save_scene.as_ref().map(|path| {
        gouraud::scene::scene_to_toml(&scene, "gouraud render")
            .map(|text| (path, text))
            .map_err(|e| bad_input(format!("--save-scene {}: {e}", path.display())))
    });
    let saved_scene = saved_scene.transpose()?;
    if let Some(plan) = turntable {
        if let Some((path, text)) = &saved_scene {
            gouraud::output::write_atomic(path, text.as_bytes())?;
        }
        let options = gpu_options(&args.device, settings);
        return Ok(turntable::run(&plan, &scene, &options, settings)?);
    }
    if figure.split.is_some() && (args.picture.transparent || from_stdin) {
        return Err(bad_input(
            "--split: not with --transparent, nor with a model from standard input (each pane \
             reads it)",
        ));
    }
    let mut prepared = source::prepare(&mut loaded)?;
    prepared.transparent = args.picture.transparent;
    let gpu = Gpu::new(&gpu_options(&args.device, settings))?;
    let samples = args.picture.samples(&gpu)?;
    let picture = Picture {
        args: &args,
        scene: &scene,
        prepared: &prepared,
        overlays,
        samples,
        to_stdout,
    };
    match &figure.split {
        Some(figure::Panes(panes)) => picture.write_split(gpu, panes),
        None => {
            let (images, rgba) = picture.draw(&gpu, vectors.as_ref())?;
            finish(gpu)?;
            picture.write(&images, rgba.as_ref(), saved_scene.as_ref(), started)
        }
    }
}

/// A turntable's pattern and shard, checked before anything is read or written.
fn turntable_plan(args: &RenderArgs) -> Result<Option<turntable::Plan>, Failure> {
    match args.turntable {
        Some(0) => Err(bad_input("--turntable 0: needs at least 1 frame")),
        Some(n) => {
            let pattern =
                turntable::Pattern::parse(&args.output.to_string_lossy()).map_err(bad_input)?;
            let shard = match &args.shard {
                Some(s) => shard::resolve(s, args.shard_count)
                    .and_then(|s| shard::check_fits(s, n as usize, "frames"))
                    .map_err(bad_input)?,
                None => (0, 1),
            };
            Ok(Some(turntable::Plan {
                frames: n as usize,
                pattern,
                shard,
                serial: args.serial,
            }))
        }
        None => Ok(None),
    }
}

/// The scene file's values that flags override: size, shading mode, normals, terms.
fn apply_overrides(scene: &mut Scene, args: &RenderArgs) -> Result<(), Failure> {
    scene.strict |= args.strict;
    if let Some(w) = args.width {
        scene.output.width = crate::check_side("--width", w)?;
    }
    if let Some(h) = args.height {
        scene.output.height = crate::check_side("--height", h)?;
    }
    if let Some(m) = args.mode {
        scene.shading.mode = match m {
            ModeArg::Flat => ShadingMode::Flat,
            ModeArg::Smooth => ShadingMode::Smooth,
            ModeArg::Fragment => ShadingMode::Fragment,
        };
    }
    if let Some(n) = args.normals {
        scene.shading.normals = match n {
            NormalsArg::Face => NormalSource::Face,
            NormalsArg::Vertex => NormalSource::Vertex,
            NormalsArg::File => NormalSource::File,
        };
    }
    if let Some(t) = &args.terms {
        scene.shading.terms = Terms {
            ambient: t.contains(&TermArg::Ambient),
            diffuse: t.contains(&TermArg::Diffuse),
            specular: t.contains(&TermArg::Specular),
        };
    }
    Ok(())
}

/// The pictures of one prepared scene and where they go.
struct Picture<'a> {
    args: &'a RenderArgs,
    scene: &'a Scene,
    prepared: &'a PreparedScene,
    overlays: OverlaySet,
    samples: u32,
    to_stdout: bool,
}

impl Picture<'_> {
    /// `--split`: the panes side by side in one PNG.
    fn write_split(
        &self,
        gpu: std::sync::Arc<Gpu>,
        panes: &[gouraud::figure::split::Pane],
    ) -> Result<(), Failure> {
        let figure = &self.args.figure;
        let labels = figure
            .labels
            .then(|| gouraud::lang::Texts::new(figure::lang_or_locale(figure.lang)));
        let image = figure::render_split(self.scene, panes, labels.as_ref(), |p| {
            Renderer::with_samples(&gpu, p, ColorFormat::Unorm8, self.overlays, self.samples)
        })?;
        finish(gpu)?;
        if self.to_stdout {
            write_png_to_stdout(&image, None)?;
        } else {
            gouraud::output::write_png(&image, &self.args.output)?;
        }
        eprintln!(
            "gouraud: {} -> {} ({} panes of {}x{}, {}x{})",
            self.scene.display_name(),
            self.args.output.display(),
            panes.len(),
            self.prepared.width,
            self.prepared.height,
            image.width(),
            image.height()
        );
        Ok(())
    }

    /// The picture (with --decompose, each term apart after it, named by its path) and its
    /// RGBA where it is transparent. Every image is made before any is written: a failure
    /// writes nothing.
    #[allow(clippy::type_complexity)]
    fn draw(
        &self,
        gpu: &std::sync::Arc<Gpu>,
        vectors: Option<&figure::VectorsArgs>,
    ) -> Result<(Vec<(PathBuf, render::RgbImage)>, Option<image::RgbaImage>), Failure> {
        let (scene, prepared, args) = (self.scene, self.prepared, self.args);
        let drawing = || {
            format!(
                "drawing {} ({}x{}, {} triangles)",
                scene.display_name(),
                prepared.width,
                prepared.height,
                prepared.triangle_count()
            )
        };
        let mut renderer = Renderer::with_samples(
            gpu,
            prepared,
            ColorFormat::Unorm8,
            self.overlays,
            self.samples,
        )
        .with_context(drawing)?;
        renderer.render_frame(prepared).with_context(drawing)?;
        let rgba = args.picture.transparent.then(|| renderer.read_rgba8());
        let rgba = rgba.transpose()?;
        let mut image = match rgba {
            Some(_) => render::RgbImage::new(0, 0),
            None => renderer.read_rgb8()?,
        };
        if let Some(v) = vectors {
            v.draw(prepared, &mut image)?;
        }
        if args.explain {
            crate::explain::print(scene, prepared, &renderer);
        }
        drop(renderer);
        let mut images = vec![(args.output.clone(), image)];
        if args.decompose {
            for part in render::decompose::parts(scene) {
                let prepared = render::prepare(&part.scene)?;
                let image = render::render_prepared(gpu, &prepared)?;
                images.push((
                    render::decompose::part_path(&args.output, &part.name),
                    image,
                ));
            }
        }
        Ok((images, rgba))
    }

    /// Writes what `draw` made (and the scene file, with --save-scene) and says so.
    fn write(
        &self,
        images: &[(PathBuf, render::RgbImage)],
        rgba: Option<&image::RgbaImage>,
        saved_scene: Option<&(&PathBuf, String)>,
        started: Instant,
    ) -> Result<(), Failure> {
        let rendering = || format!("rendering {}", self.scene.display_name());
        if self.to_stdout {
            write_png_to_stdout(&images[0].1, rgba).with_context(rendering)?;
        } else if let Some(rgba) = rgba {
            gouraud::output::write_png_rgba(rgba, &self.args.output).with_context(rendering)?;
        } else {
            // All or nothing: with --decompose a disk that fills leaves none of the set.
            gouraud::output::write_pngs(images).with_context(rendering)?;
        }
        if let Some((path, text)) = saved_scene {
            gouraud::output::write_atomic(path, text.as_bytes())?;
            eprintln!("gouraud: wrote {}", path.display());
        }
        for (path, _) in &images[1..] {
            eprintln!("gouraud: wrote {}", path.display());
        }
        eprintln!(
            "gouraud: {} -> {} ({}x{}, {} triangles, {:.0} ms)",
            self.scene.display_name(),
            if self.to_stdout {
                "standard output".into()
            } else {
                self.args.output.display().to_string()
            },
            self.prepared.width,
            self.prepared.height,
            self.prepared.triangle_count(),
            started.elapsed().as_secs_f64() * 1e3
        );
        Ok(())
    }
}

/// `render -o -`: the PNG (RGBA where given) to standard output, encoded whole first, so a
/// failed encoding writes nothing.
fn write_png_to_stdout(
    image: &render::RgbImage,
    rgba: Option<&image::RgbaImage>,
) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut bytes = Vec::new();
    match rgba {
        Some(rgba) => gouraud::output::encode_png_rgba(rgba, &mut bytes),
        None => gouraud::output::encode_png(image, &mut bytes),
    }
    .context("encoding the PNG")?;
    let mut out = std::io::stdout().lock();
    out.write_all(&bytes)
        .and_then(|()| out.flush())
        .context("writing the PNG to standard output")
}
