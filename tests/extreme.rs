//! The extreme cases of examples/extreme/: for each scene file and each shading mode, the
//! renderer (lavapipe, validation on) draws into an R32G32B32A32_SFLOAT target, so that a NaN
//! or an infinity would reach a pixel unclamped; none may. The picture must then agree with
//! the f64 evaluation of the same pipeline (src/reference/raster.rs, an independent CPU
//! computation) within the bound stated here for the case (and in docs/accuracy.md). Input
//! that cannot be drawn must get a clear error instead.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use common::*;
use gouraud::reference::{self, RasterOptions};
use gouraud::render::{self, PreparedScene, Renderer, RgbImage};
use gouraud::scene::{Scene, ShadingMode};
use gouraud::vk::{ColorFormat, Gpu};

/// How far a case may be from its f64 evaluation: every pixel within `levels` 8-bit levels,
/// except at most `share` of them (pixels where the model itself is discontinuous, or
/// where float32 moves a sliver's edge across a pixel centre).
#[derive(Clone, Copy, Debug)]
struct Bound {
    levels: u8,
    share: f64,
}

const EXACT: Bound = Bound {
    levels: 1,
    share: 0.0,
};

/// One level, except at most 0.25% of the pixels (10 of 4096): those where the picture's
/// gradient is so steep (a saturating light 1e4 bright at a silhouette, a highlight on the
/// rim of a disc 1e-4 thick, cos^0 switching on at the limb) that float32's rounding of
/// positions and barycentrics, ~1e-7 of a pixel, moves a pixel by more.
const STEEP: Bound = Bound {
    levels: 1,
    share: 0.0025,
};

fn file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/extreme")
        .join(format!("{name}.toml"))
}

struct Measured {
    /// The largest channel error of any pixel, in levels.
    worst: u8,
    /// Where, and the renderer's and the f64 pipeline's values there.
    worst_at: (u32, u32, [u8; 3], [u8; 3]),
    /// The share of pixels off by more than the bound's levels.
    over: f64,
    covered: usize,
}

/// Renders `prepared` into a float target; panics if any channel of any pixel is NaN or
/// infinite. Returns the picture as the UNORM target would store it.
fn render_float(gpu: &Arc<Gpu>, prepared: &PreparedScene, what: &str) -> RgbImage {
    let mut renderer = Renderer::new(gpu, prepared, ColorFormat::Float32)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    renderer.render_frame(prepared).unwrap();
    let texels = renderer.read_rgba_f32().unwrap();
    let bad = texels
        .iter()
        .filter(|t| t.iter().any(|c| !c.is_finite()))
        .count();
    assert_eq!(bad, 0, "{what}: {bad} pixels are NaN or infinite");
    RgbImage::from_raw(
        prepared.width,
        prepared.height,
        texels
            .iter()
            .flat_map(|t| [t[0], t[1], t[2]].map(|c| reference::model::unorm8(c as f64)))
            .collect(),
    )
    .expect("3 bytes per pixel")
}

fn measure(gpu: &Arc<Gpu>, prepared: &PreparedScene, bound: Bound, what: &str) -> Measured {
    let image = render_float(gpu, prepared, what);
    let f64_pipeline = reference::render_f64(
        prepared,
        RasterOptions {
            subpixel_bits: Some(gpu.info().limits.sub_pixel_precision_bits),
        },
    );
    let expect = f64_pipeline.to_rgb8();
    let mut worst = 0u8;
    let mut worst_at = (0, 0, [0; 3], [0; 3]);
    let mut over = 0usize;
    for (i, (a, b)) in image
        .as_raw()
        .chunks_exact(3)
        .zip(expect.as_raw().chunks_exact(3))
        .enumerate()
    {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
        if d > worst {
            let (x, y) = (i as u32 % image.width(), i as u32 / image.width());
            worst_at = (x, y, [a[0], a[1], a[2]], [b[0], b[1], b[2]]);
            worst = d;
        }
        over += usize::from(d > bound.levels);
    }
    Measured {
        worst,
        worst_at,
        over: over as f64 / (image.width() as f64 * image.height() as f64),
        covered: f64_pipeline.covered.iter().filter(|c| **c).count(),
    }
}

/// Every mode of every named case within its bound; prints what was measured (the table of
/// docs/accuracy.md).
fn check_cases(cases: &[(&str, Bound)]) {
    let gpu = Gpu::new(&validating()).unwrap();
    let mut failures = Vec::new();
    for &(name, bound) in cases {
        let scene = Scene::from_file(&file(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        for mode in [
            ShadingMode::Flat,
            ShadingMode::Smooth,
            ShadingMode::Fragment,
        ] {
            let mut s = scene.clone();
            s.shading.mode = mode;
            let what = format!("{name} ({mode:?})");
            let prepared = render::prepare(&s).unwrap_or_else(|e| panic!("{what}: {e}"));
            let m = measure(&gpu, &prepared, bound, &what);
            eprintln!(
                "measured: {what}: worst {} levels, {:.3}% over {} levels, {} pixels drawn",
                m.worst,
                m.over * 100.0,
                bound.levels,
                m.covered
            );
            if m.covered == 0 {
                failures.push(format!("{what}: nothing drawn"));
            }
            if m.over > bound.share {
                failures.push(format!(
                    "{what}: {:.3}% of pixels are more than {} levels off the f64 pipeline \
                     (allowed {:.3}%; worst {} at {:?}: renderer, f64)",
                    m.over * 100.0,
                    bound.levels,
                    bound.share * 100.0,
                    m.worst,
                    m.worst_at
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let log = gpu.validation_log().clone();
    drop(gpu);
    render::check_log(&log).unwrap();
}

#[test]
fn shininess_from_0_to_1e6() {
    check_cases(&[
        ("shininess-0", STEEP),
        ("shininess-1e-3", EXACT),
        ("shininess-1", EXACT),
        ("shininess-1e4", EXACT),
        ("shininess-1e6", EXACT),
        ("shininess-1e6-closeup", EXACT),
    ]);
}

#[test]
fn lights_at_a_vertex_inside_far_grazing_and_bright() {
    check_cases(&[
        ("light-at-vertex", EXACT),
        ("light-1e-7-from-vertex", EXACT),
        ("light-inside-object", EXACT),
        ("light-1e6-away", EXACT),
        ("grazing-light", EXACT),
        ("grazing-light-in-plane", EXACT),
        ("bright-lights", STEEP),
        ("light-1e35-away", EXACT),
    ]);
}

#[test]
fn bad_normals_and_degenerate_triangles() {
    check_cases(&[
        ("bad-normals", EXACT),
        ("zero-area-triangles", EXACT),
        ("sliver-triangles", EXACT),
    ]);
}

#[test]
fn extreme_transforms_depth_and_image_sizes() {
    check_cases(&[
        ("scale-1e-4", STEEP),
        ("scale-1e4", STEEP),
        ("scale-zero-unlit", EXACT),
        ("scale-negative", EXACT),
        ("far-from-origin", EXACT),
        ("depth-near-1e-5-far-1e5", EXACT),
        ("size-1x1", EXACT),
        ("size-16384x1", EXACT),
    ]);
}

/// Renders a scene file (or a scene) to 8-bit RGB on a validating device, UNORM target.
fn render_unorm(scene: &Scene) -> RgbImage {
    render_scene(scene, &validating())
}

#[test]
fn a_zero_scale_that_is_lit_is_refused_with_a_clear_error() {
    let scene = Scene::from_file(&file("scale-zero-lit")).unwrap();
    let Err(e) = render::prepare(&scene) else {
        panic!("a lit object with a singular normal matrix was drawn");
    };
    let message = e.to_string();
    assert!(e.is_bad_input(), "{message}");
    for part in ["scale-zero-lit.toml", "object[0]", "singular", "zero scale"] {
        assert!(message.contains(part), "{message} lacks {part}");
    }
}

#[test]
fn images_beyond_the_device_limit_are_refused() {
    let gpu = Gpu::new(&validating()).unwrap();
    let max = gpu.info().limits.max_image_dimension2_d;
    let mut prepared = render::prepare(&Scene::from_file(&file("size-1x1")).unwrap()).unwrap();
    prepared.width = max + 1;
    let Err(e) = Renderer::new(&gpu, &prepared, ColorFormat::Float32) else {
        panic!("a {}x1 target was made", max + 1);
    };
    assert!(e.is_bad_input(), "{e}");
    assert!(e.to_string().contains(&format!("1..={max}")), "{e}");
    drop(gpu);
}

#[test]
fn hand_worked_pixels_of_the_extreme_scenes() {
    // Depth: the centre ray hits both planes (1000 and 1001 away); the nearer, red one must
    // win. Per fragment, with the light at the eye and N = +z there (to 1e-3):
    // 0.2 * 0.3 + 0.8 * 1 = 0.86 -> 219.
    let mut scene = Scene::from_file(&file("depth-near-1e-5-far-1e5")).unwrap();
    scene.shading.mode = ShadingMode::Fragment;
    let depth = render_unorm(&scene);
    assert_close(
        depth.get_pixel(32, 32).0,
        [219, 0, 0],
        1,
        "the nearer plane at the centre",
    );
    // Beyond the red plane's right edge (x > 150 at 1000 away: 0.15 of the 0.577 half
    // width, pixel 32 + 32 * 0.26 = 40.3), the green plane shows.
    let g = depth.get_pixel(50, 32).0;
    assert!(
        g[1] > 100 && g[0] == 0,
        "the farther plane beside it: {g:?}"
    );
    // The tiny sphere (1e-3 away) and the far one (5e4 away) are drawn too.
    assert!(
        depth
            .as_raw()
            .chunks_exact(3)
            .any(|p| p[2] > 100 && p[0] == 0)
    );
    assert!(
        depth
            .as_raw()
            .chunks_exact(3)
            .any(|p| p[0] > 100 && p[1] > 100)
    );

    // A light inside the sphere: every visible face turns away from it, so ambient only:
    // 0.3 * (0.5, 0.6, 0.7) = (0.15, 0.18, 0.21) -> (38, 46, 54).
    let inside = render_unorm(&Scene::from_file(&file("light-inside-object")).unwrap());
    let mut object = 0;
    for p in inside.as_raw().chunks_exact(3).filter(|p| *p != [0, 0, 0]) {
        assert_close([p[0], p[1], p[2]], [38, 46, 54], 1, "ambient only");
        object += 1;
    }
    assert!(object > 1000, "{object}");
}

#[test]
fn far_from_the_origin_is_the_same_picture_as_at_the_origin() {
    let far = Scene::from_file(&file("far-from-origin")).unwrap();
    let mut near = far.clone();
    let shift = far.objects[0].translate;
    near.objects[0].translate -= shift;
    near.camera.eye -= shift;
    near.camera.target -= shift;
    for light in &mut near.lights {
        light.position -= shift;
    }
    let (a, b) = (render_unorm(&far), render_unorm(&near));
    let s = reference::compare(&a, &b, None);
    assert!(s.max_err <= 1.0 / 255.0, "{s:?}");
    assert!(a.as_raw().iter().any(|v| *v > 100), "the sphere is drawn");
}

#[test]
fn a_light_beyond_1e30_lights_as_its_direction() {
    let far = Scene::from_file(&file("light-1e35-away")).unwrap();
    let mut direction = far.clone();
    direction.lights[0].position = far.lights[0].position.normalize() * 1e6;
    let s = reference::compare(&render_unorm(&far), &render_unorm(&direction), None);
    assert!(s.max_err <= 1.0 / 255.0, "{s:?}");
}

#[test]
fn a_mirrored_sphere_keeps_its_outside_and_matches_the_exact_picture() {
    let scene = Scene::from_file(&file("scale-negative")).unwrap();
    let mut fine = scene.clone();
    fine.shading.mode = ShadingMode::Fragment;
    fine.objects[0].geometry = gouraud::scene::Geometry::Sphere {
        stacks: 128,
        slices: 256,
    };
    let prepared = render::prepare(&fine).unwrap();
    assert!(prepared.objects[0].mirrored);
    let exact = reference::render_exact(
        &prepared,
        &reference::analytic_objects(&fine, &prepared).unwrap(),
    );
    let both: Vec<bool> = exact.covered.clone();
    let s = reference::compare_where(&render_unorm(&fine), &exact.to_rgb8(), None, Some(&both));
    // Inside out (back faces drawn) would be off by tens of levels over the whole disc.
    assert!(s.rmse < 1.0 / 255.0 && s.over_8 < 0.01, "{s:?}");
}

#[test]
fn zero_and_nan_normals_in_a_file_become_finite_unit_normals() {
    let scene = Scene::from_file(&file("bad-normals")).unwrap();
    let prepared = render::prepare(&scene).unwrap();
    let normals = prepared.objects[0].mesh.normals.as_ref().unwrap();
    assert!(!normals.is_empty());
    for n in normals {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!(
            n.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-5,
            "{n:?}"
        );
    }
}
