//! A probed pixel (a click, `--probe`): `gouraud::probe`'s explanation of it, and where its
//! triangle is in the window now.

use gouraud::lang::number;
use gouraud::probe::PixelProbe;

use super::App;
use crate::panel::ProbeText;

/// What the panel shows of `probe`: a summary (the colour each shading gives the pixel and the
/// PNG's value), then `gouraud probe`'s text.
pub fn probe_text(probe: &PixelProbe) -> ProbeText {
    let triple = |c: glam::DVec3| format!("({}, {}, {})", number(c.x), number(c.y), number(c.z));
    let [r, g, b] = probe.rgb8;
    let mut summary = match &probe.surface {
        Some(s) => format!(
            "flat     {}\nsmooth   {}\nfragment {}\n",
            triple(s.flat),
            triple(s.smooth),
            triple(s.fragment)
        ),
        None => format!("background {}\n", triple(probe.background)),
    };
    summary.push_str(&format!("rgb8     ({r}, {g}, {b}), {}", probe.mode.name()));
    ProbeText {
        summary,
        detail: probe.to_text(),
    }
}

impl App {
    /// Probes the window's pixel (x, y): the pane under it, the pixel within the pane, as
    /// `gouraud probe` explains it (for a difference pane, its smooth scene). The numbers go
    /// to the panel and to standard error; the triangle and its vertices are marked.
    pub fn probe_at(&mut self, x: f64, y: f64) -> anyhow::Result<()> {
        let Some(gfx) = self.gfx.as_ref() else {
            return Ok(());
        };
        let (Ok(x), Ok(y)) = (
            u32::try_from(x.floor() as i64),
            u32::try_from(y.floor() as i64),
        ) else {
            return Ok(());
        };
        let Some((index, pane)) =
            self.panes.panes.iter().enumerate().find(|(_, p)| {
                (p.rect.x..p.rect.x + p.rect.width).contains(&x) && y < p.rect.height
            })
        else {
            return Ok(());
        };
        let pixel = (x - pane.rect.x, y);
        let probe = gouraud::probe::render_and_probe(gfx.gpu(), &pane.scenes[0], &[pixel])?
            .into_iter()
            .next()
            .expect("one pixel probed");
        eprintln!(
            "gouraud-view: probe of pane {} ({}) at ({}, {}):\n{}",
            index,
            pane.mode.name(),
            pixel.0,
            pixel.1,
            probe.to_text()
        );
        self.probed = Some((index, probe));
        self.redraw = true;
        Ok(())
    }

    /// Where the probed triangle's vertices and pixel are now, in window pixels (the view
    /// may have moved since the click): the vertices in the triangle's order (the last is
    /// flat shading's), then the pixel's centre.
    pub(super) fn probe_marks(&self) -> Option<Vec<[f32; 2]>> {
        let (index, probe) = self.probed.as_ref()?;
        let pane = self.panes.panes.get(*index)?;
        let surface = probe.surface.as_ref()?;
        let prepared = pane.scenes.first()?;
        let object = prepared.objects.get(surface.object)?;
        let rect = pane.rect;
        let mut marks = Vec::with_capacity(4);
        for vertex in &surface.vertices {
            let p = object.mesh.positions.get(vertex.index as usize)?;
            let model = glam::DVec4::new(p[0].into(), p[1].into(), p[2].into(), 1.0);
            let clip = prepared.projection * (object.model_view * model);
            if clip.w <= 0.0 {
                return None;
            }
            let ndc = clip.truncate() / clip.w;
            marks.push([
                (f64::from(rect.x) + (ndc.x + 1.0) / 2.0 * f64::from(rect.width)) as f32,
                ((ndc.y + 1.0) / 2.0 * f64::from(rect.height)) as f32,
            ]);
        }
        let (px, py) = probe.pixel;
        marks.push([(rect.x + px) as f32 + 0.5, py as f32 + 0.5]);
        Some(marks)
    }
}
