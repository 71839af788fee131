//! `render --overlay vectors --pixel X,Y [--at POINT]`: the options checked before anything
//! is drawn, and the figure drawn over the render (`gouraud::figure`).

use anyhow::Context as _;
use gouraud::figure::split::{self, Pane};
use gouraud::figure::{self, VectorsDrawn, vectors::At};
use gouraud::lang::{Lang, Texts};
use gouraud::probe;
use gouraud::render::Renderer;
use gouraud::render::{PreparedScene, RgbImage};
use gouraud::scene::{Scene, ShadingMode};
use gouraud::vk::VkError;

use crate::{Failure, bad_input};

/// The render command's figure options (boxed in its variant: they are many).
#[derive(clap::Args)]
pub struct FigureArgs {
    /// With --overlay vectors: the pixel whose surface point the vectors are drawn at, X,Y in
    /// PNG coordinates (row 0 at the top).
    #[arg(long, value_name = "X,Y", requires = "overlay", value_parser = probe::parse_pixel)]
    pub pixel: Option<(u32, u32)>,
    /// With --overlay vectors: draw them at the fragment (the pixel's surface point, the
    /// interpolated normal) or at vertex 0, 1 or 2 of its triangle.
    #[arg(
        long,
        value_name = "fragment|0|1|2",
        default_value = "fragment",
        requires = "pixel",
        value_parser = parse_at
    )]
    pub at: At,
    /// Panes side by side, no gap: one to four of flat, smooth, fragment, diff (|smooth -
    /// fragment| x 16), each what --mode M draws at --width x --height (a pane's size); with
    /// --overlay, on each pane.
    #[arg(long, value_name = "LIST", value_parser = parse_split,
          conflicts_with_all = ["turntable", "decompose", "mode", "pixel", "explain"])]
    pub split: Option<Panes>,
    /// With --split: a strip above the panes naming each (never over them).
    #[arg(long, requires = "split")]
    pub labels: bool,
    /// The labels' language: en, ca (the lecture's) or es; by default the locale's (LC_ALL,
    /// LC_MESSAGES, LANG), English where it is none of these.
    #[arg(long, value_name = "en|ca|es", value_parser = Lang::parse)]
    pub lang: Option<Lang>,
}

/// `--lang`, or the language the locale's environment names.
pub fn lang_or_locale(lang: Option<Lang>) -> Lang {
    lang.unwrap_or_else(|| Lang::from_locale_env(|name| std::env::var(name).ok()))
}

/// The vectors figure asked for: where.
pub struct VectorsArgs {
    pixel: (u32, u32),
    at: At,
}

/// The panes of `--split LIST` (one value: clap would take a bare Vec for many).
#[derive(Clone, Debug)]
pub struct Panes(pub Vec<Pane>);

/// `--split LIST`.
pub fn parse_split(text: &str) -> Result<Panes, String> {
    split::parse_split(text).map(Panes)
}

/// The split figure: each pane's mode prepared from `scene` and drawn by a renderer made by
/// `renderer` (the single render's: the same overlays and samples), read back, and put side
/// by side, with the labels' strip above where asked for.
pub fn render_split(
    scene: &Scene,
    panes: &[Pane],
    labels: Option<&Texts>,
    renderer: impl Fn(&PreparedScene) -> Result<Renderer, VkError>,
) -> Result<RgbImage, Failure> {
    let mut pictures = Vec::new();
    let mut drawn: Vec<(ShadingMode, RgbImage)> = Vec::new();
    for pane in panes {
        for &mode in pane.modes() {
            if drawn.iter().any(|(m, _)| *m == mode) {
                continue;
            }
            let mut scene = scene.clone();
            scene.shading.mode = mode;
            let prepared = gouraud::render::prepare(&scene)?;
            let what = || format!("drawing {} ({})", scene.display_name(), pane.name());
            let mut r = renderer(&prepared).with_context(what)?;
            r.render_frame(&prepared).with_context(what)?;
            drawn.push((mode, r.read_rgb8()?));
        }
        let picture = |mode| &drawn.iter().find(|(m, _)| *m == mode).expect("drawn").1;
        pictures.push(match pane {
            Pane::Shading(mode) => picture(*mode).clone(),
            Pane::Diff => {
                split::difference(picture(ShadingMode::Smooth), picture(ShadingMode::Fragment))
            }
        });
    }
    let names: Option<Vec<String>> =
        labels.map(|t| panes.iter().map(|p| t.get(p.label_id(), &[])).collect());
    Ok(split::side_by_side(&pictures, names.as_deref()))
}

/// `--at fragment|0|1|2`.
pub fn parse_at(text: &str) -> Result<At, String> {
    At::parse(text).ok_or_else(|| {
        format!("'{text}': expected fragment, or a vertex of the triangle: 0, 1 or 2")
    })
}

impl VectorsArgs {
    /// None where the list names no `vectors`; --pixel is needed with it and refused
    /// without it.
    pub fn check(wanted: bool, pixel: Option<(u32, u32)>, at: At) -> Result<Option<Self>, Failure> {
        match (wanted, pixel) {
            (false, None) => Ok(None),
            (false, Some(_)) => Err(bad_input(
                "--pixel: only with --overlay vectors (the point the vectors are drawn at)",
            )),
            (true, None) => Err(bad_input(
                "--overlay vectors: needs --pixel X,Y (the point to draw the vectors at)",
            )),
            (true, Some(pixel)) => Ok(Some(VectorsArgs { pixel, at })),
        }
    }

    /// Draws the vectors over `image`, saying on stderr what was drawn or why nothing was.
    pub fn draw(&self, prepared: &PreparedScene, image: &mut RgbImage) -> Result<(), Failure> {
        let (x, y) = self.pixel;
        let drawn = figure::draw_vectors_at_pixel(prepared, image, self.pixel, self.at)
            .map_err(|e| bad_input(format!("--pixel: {e}")))?;
        match drawn {
            VectorsDrawn::Drawn(names) => {
                eprintln!("gouraud: vectors at pixel {x},{y}: {}", names.join(", "))
            }
            VectorsDrawn::Background => eprintln!(
                "gouraud: vectors: not drawn: no surface covers pixel {x},{y} (the background)"
            ),
            VectorsDrawn::Unlit => {
                eprintln!("gouraud: vectors: not drawn: the scene is unlit (no normal, no light)")
            }
        }
        Ok(())
    }
}
