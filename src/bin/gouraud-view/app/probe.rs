//! A probed pixel (a click, `--probe`): `gouraud::probe`'s explanation of it, and where its
//! surface point and triangle are in the window now.

use std::sync::Arc;

use gouraud::lang::{Texts, number};
use gouraud::probe::{DrawnMode, PixelProbe, SurfaceProbe};
use gouraud::render::PreparedScene;
use gouraud::vk::Gpu;

use glam::{DMat4, DVec3};
use gouraud::figure::vectors::{self, At, END_ON, Vector};

use crate::panel::ProbeText;
use crate::panes::{PaneRect, Panes};

/// What the panel shows of `probe`: a summary (the colour each shading gives the pixel and the
/// PNG's value), then `gouraud probe`'s text.
pub fn probe_text(probe: &PixelProbe, texts: &Texts) -> ProbeText {
    let triple = |c: glam::DVec3| format!("({}, {}, {})", number(c.x), number(c.y), number(c.z));
    let [r, g, b] = probe.rgb8;
    let t = |id: &str| texts.get(id, &[]);
    let rows = match &probe.surface {
        Some(s) => vec![
            (t("view-flat"), triple(s.flat)),
            (t("view-smooth"), triple(s.smooth)),
            (t("view-fragment"), triple(s.fragment)),
        ],
        None => vec![(t("view-background"), triple(probe.background))],
    };
    let mode = t(match probe.mode {
        DrawnMode::Flat => "view-flat",
        DrawnMode::Smooth => "view-smooth",
        DrawnMode::Fragment => "view-fragment",
    });
    let rgb8 = ("rgb8".to_string(), format!("({r}, {g}, {b}), {mode}"));
    let width = rows
        .iter()
        .map(|(l, _)| l.chars().count())
        .max()
        .unwrap_or(0);
    let summary = rows
        .into_iter()
        .chain([rgb8])
        .map(|(label, value)| format!("{label:<width$} {value}"))
        .collect::<Vec<_>>()
        .join("\n");
    ProbeText {
        summary,
        detail: probe.to_text_in(texts),
    }
}

/// The probed surface point and its triangle in the object's model space, fixed at the click,
/// so that the mark follows the surface as the view moves, resizes or splits.
#[derive(Clone, Debug, PartialEq)]
pub struct Anchor {
    pub object: usize,
    /// The triangle's vertices in its own order (the last is flat shading's).
    pub corners: [DVec3; 3],
    /// The surface point at the probed pixel's centre: the perspective-correct weights of the
    /// corners (model to eye is affine, so they hold in model space too).
    pub point: DVec3,
    /// The lecture's vectors at the point as the click found them (`figure::vectors`: N, V,
    /// and per light L, R, H with Blinn), each with its direction taken into model space so
    /// that it turns with the surface.
    pub vectors: Vec<(DVec3, Vector)>,
}

/// One of the lecture's vectors where it is drawn now, in window pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct ArrowMark {
    pub label: String,
    pub color: [u8; 3],
    pub from: [f32; 2],
    /// None: seen end-on (within `END_ON` pixels of the ray), towards the eye or away.
    pub to: Option<[f32; 2]>,
    pub towards_eye: bool,
}

/// The last probe: what it found, and its surface point (None on the background).
pub struct Probed {
    pub probe: PixelProbe,
    pub anchor: Option<Anchor>,
}

/// Where the marks go in one pane, in window pixels: the corners, then the point.
#[derive(Clone, Debug, PartialEq)]
pub struct PaneMarks {
    pub pane: usize,
    pub rect: PaneRect,
    /// None: the point is outside the pane or behind the eye now (nothing is drawn).
    pub marks: Option<[[f32; 2]; 4]>,
    /// The vectors at the point (none while it is out of view).
    pub arrows: Vec<ArrowMark>,
}

impl Probed {
    /// Probes the window's pixel (x, y): the pane under it, the pixel within the pane, as
    /// `gouraud probe` explains it (for a difference pane, its smooth scene). The numbers go
    /// to the panel and to standard error; the triangle and the point are marked. Outside
    /// every pane (on the panel) nothing is probed (None).
    pub fn new(
        gpu: &Arc<Gpu>,
        panes: &Panes,
        texts: &Texts,
        x: f64,
        y: f64,
    ) -> anyhow::Result<Option<Probed>> {
        let under = panes
            .panes
            .iter()
            .enumerate()
            .find(|(_, p)| p.rect.contains(x, y));
        let Some((index, pane)) = under else {
            return Ok(None);
        };
        let r = pane.rect;
        let (px, py) = (x.floor() as u32 - r.x, y.floor() as u32 - r.y);
        let prepared = &pane.scenes[0];
        let probe = gouraud::probe::render_and_probe(gpu, prepared, &[(px, py)])?
            .into_iter()
            .next()
            .expect("one pixel probed");
        let (mode, text) = (pane.mode.name(), probe.to_text_in(texts));
        eprintln!("gouraud-view: probe of pane {index} ({mode}) at ({px}, {py}):\n{text}");
        let anchor = probe
            .surface
            .as_ref()
            .and_then(|surface| Anchor::new(surface, prepared));
        Ok(Some(Probed { probe, anchor }))
    }

    /// Where the probed triangle and point are now in every pane that shows its object (the
    /// view may have turned, the window resized, the split changed since the click).
    pub fn marks(&self, panes: &Panes) -> Vec<PaneMarks> {
        let Some(anchor) = &self.anchor else {
            return Vec::new();
        };
        panes
            .panes
            .iter()
            .enumerate()
            .filter_map(|(i, pane)| {
                let prepared = pane.scenes.first()?;
                let object = prepared.objects.get(anchor.object)?;
                let rect = pane.rect;
                let to_window = |p: DVec3| {
                    let clip = prepared.projection * (object.model_view * p.extend(1.0));
                    if clip.w <= 0.0 {
                        return None;
                    }
                    let ndc = clip.truncate() / clip.w;
                    Some([
                        f64::from(rect.x) + (ndc.x + 1.0) / 2.0 * f64::from(rect.width),
                        f64::from(rect.y) + (ndc.y + 1.0) / 2.0 * f64::from(rect.height),
                    ])
                };
                let marks = (|| {
                    let point = to_window(anchor.point).filter(|p| rect.contains(p[0], p[1]))?;
                    let [a, b, c] = anchor.corners.map(to_window);
                    let f = |p: [f64; 2]| [p[0] as f32, p[1] as f32];
                    Some([f(a?), f(b?), f(c?), f(point)])
                })();
                let arrows = marks.map_or_else(Vec::new, |_| {
                    arrows(anchor, &prepared.projection, &object.model_view, rect)
                });
                Some(PaneMarks {
                    pane: i,
                    rect,
                    marks,
                    arrows,
                })
            })
            .collect()
    }

    /// At the end of a scripted run: where each pane's probe mark is, in the pane's own
    /// pixels (what `gouraud probe --pixel` of that pane takes), for scripts and tests.
    pub fn print_marks(&self, panes: &Panes) {
        for m in self.marks(panes) {
            let pane = m.pane;
            let mode = panes.panes[pane].mode.name();
            match m.marks {
                Some([.., [x, y]]) => {
                    eprintln!(
                        "gouraud-view: probe mark in pane {pane} ({mode}) at ({:.2}, {:.2})",
                        f64::from(x) - f64::from(m.rect.x),
                        f64::from(y) - f64::from(m.rect.y)
                    );
                    let labels: Vec<&str> = m.arrows.iter().map(|a| a.label.as_str()).collect();
                    let labels = labels.join(", ");
                    eprintln!("gouraud-view: vectors in pane {pane}: {labels}");
                }
                None => eprintln!("gouraud-view: probe mark in pane {pane} ({mode}): out of view"),
            }
        }
    }
}

impl Anchor {
    /// The probed `surface` point of `prepared` in its object's model space (None where its
    /// object or a corner is not there).
    fn new(surface: &SurfaceProbe, prepared: &PreparedScene) -> Option<Anchor> {
        let object = prepared.objects.get(surface.object)?;
        let mut corners = [DVec3::ZERO; 3];
        for (corner, vertex) in corners.iter_mut().zip(&surface.vertices) {
            let p = object.mesh.positions.get(vertex.index as usize)?;
            *corner = DVec3::new(p[0].into(), p[1].into(), p[2].into());
        }
        let w = surface.barycentric;
        let to_model = object.model_view.inverse();
        let vectors = vectors::vectors(surface, At::Fragment, prepared.options.blinn)
            .map(|(_, list)| {
                let in_model = |v: Vector| (to_model.transform_vector3(v.direction), v);
                list.into_iter().map(in_model).collect()
            })
            .unwrap_or_default();
        Some(Anchor {
            object: surface.object,
            corners,
            point: corners[0] * w[0] + corners[1] * w[1] + corners[2] * w[2],
            vectors,
        })
    }
}

/// The anchor's vectors in `rect` now: from the point, along each direction (model space,
/// through `model_view`), as long as the headless figure draws them at this pane's size
/// (`figure::vectors::arrow_length`), projected by the pane's own projection.
fn arrows(
    anchor: &Anchor,
    projection: &DMat4,
    model_view: &DMat4,
    rect: PaneRect,
) -> Vec<ArrowMark> {
    let point = model_view.transform_point3(anchor.point);
    let (w, h) = (rect.width, rect.height);
    let offset = glam::DVec2::new(f64::from(rect.x), f64::from(rect.y));
    let Some(origin) = vectors::project(projection, w, h, point) else {
        return Vec::new();
    };
    let length = vectors::arrow_length(projection, w, h, point);
    let towards_eye = if projection.z_axis.w != 0.0 {
        (-point).normalize_or_zero()
    } else {
        DVec3::Z
    };
    let f = |p: glam::DVec2| [(p.x + offset.x) as f32, (p.y + offset.y) as f32];
    anchor
        .vectors
        .iter()
        .map(|(model, v)| {
            let direction = model_view.transform_vector3(*model).normalize_or_zero();
            let tip = vectors::project(projection, w, h, point + direction * length)
                .filter(|tip| (*tip - origin).length() >= END_ON);
            ArrowMark {
                label: v.label.clone(),
                color: v.color,
                from: f(origin),
                to: tip.map(f),
                towards_eye: direction.dot(towards_eye) >= 0.0,
            }
        })
        .collect()
}
