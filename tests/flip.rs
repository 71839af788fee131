//! gouraud's FLIP (src/reference/flip.rs, NVIDIA's C++ through nv-flip) against the Python
//! reference implementation, on image pairs this test generates.
//!
//! The reference figures below were computed once, outside the test, with NVIDIA's
//! `flip-evaluator` 1.7 from PyPI (`pip install flip-evaluator==1.7`, Python 3.11, Linux
//! x86_64 wheel), on the PNGs this test writes when asked:
//!
//! ```sh
//! GOURAUD_FLIP_PAIRS=/tmp/pairs cargo test --test flip
//! cd /tmp/pairs && for p in *-ref.png; do
//!     flip -r "$p" -t "${p%-ref.png}-test.png" -v 1     # prints "Mean: 0.xxxxxx"
//! done
//! ```
//!
//! (LDR-FLIP, its default observer of 67 pixels per degree; computed on 2026-12-15.) nv-flip
//! wraps an older release of the same C++ code; the means agree to within 1e-4.

use std::path::Path;

use gouraud::reference;
use gouraud::render::RgbImage;

/// A small deterministic generator (64-bit LCG, Knuth's constants), so that the pairs are the
/// same bytes on every machine.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u8 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 56) as u8
    }
}

fn picture(w: u32, h: u32, mut f: impl FnMut(u32, u32) -> [u8; 3]) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| image::Rgb(f(x, y)))
}

fn disc(w: u32, h: u32, r: f64, colour: [u8; 3]) -> RgbImage {
    picture(w, h, |x, y| {
        let (dx, dy) = (
            x as f64 + 0.5 - w as f64 / 2.0,
            y as f64 + 0.5 - h as f64 / 2.0,
        );
        if dx * dx + dy * dy <= r * r {
            colour
        } else {
            [20, 20, 30]
        }
    })
}

/// The pairs: (name, reference, test).
fn pairs() -> Vec<(&'static str, RgbImage, RgbImage)> {
    let (w, h) = (96, 64);
    let gradient = |offset: i32| {
        picture(w, h, move |x, _| {
            let v = (x as i32 * 255 / (w as i32 - 1) + offset).clamp(0, 255) as u8;
            [v, v / 2, 255 - v]
        })
    };
    let checker = |shift: u32| {
        picture(w, h, move |x, y| {
            if ((x + shift) / 8 + y / 8).is_multiple_of(2) {
                [230, 230, 230]
            } else {
                [25, 25, 25]
            }
        })
    };
    let noise = |amount: u8| {
        let mut base = Lcg(7);
        let mut perturb = Lcg(11);
        picture(w, h, move |_, _| {
            let b = [base.next(), base.next(), base.next()];
            let d = [perturb.next(), perturb.next(), perturb.next()];
            std::array::from_fn(|c| b[c].saturating_add(d[c] % (amount + 1)))
        })
    };
    let banded = picture(w, h, |x, y| {
        let v = ((x + y) * 255 / (w + h - 2)) as u8;
        [v, v, v]
    });
    let quantised = picture(w, h, |x, y| {
        let v = ((x + y) * 255 / (w + h - 2)) as u8 & 0xF0;
        [v, v, v]
    });
    let flat = picture(w, h, |_, _| [120, 120, 120]);
    let one_pixel = picture(w, h, |x, y| {
        if (x, y) == (40, 30) {
            [132, 120, 120]
        } else {
            [120, 120, 120]
        }
    });
    vec![
        ("one-pixel-12-levels", flat, one_pixel),
        ("gradient-offset-1", gradient(0), gradient(1)),
        ("gradient-offset-6", gradient(0), gradient(6)),
        ("checker-shift-2", checker(0), checker(2)),
        (
            "disc-radius-20-21",
            disc(w, h, 20.0, [200, 120, 40]),
            disc(w, h, 21.0, [200, 120, 40]),
        ),
        (
            "disc-colour",
            disc(w, h, 24.0, [200, 120, 40]),
            disc(w, h, 24.0, [190, 130, 40]),
        ),
        ("noise-0-8", noise(0), noise(8)),
        ("gradient-banding", banded, quantised),
        (
            "black-white",
            picture(w, h, |_, _| [0, 0, 0]),
            picture(w, h, |_, _| [255, 255, 255]),
        ),
    ]
}

/// flip-evaluator 1.7's mean FLIP for each pair (see the module's comment for how).
const REFERENCE_MEANS: [(&str, f64); 9] = [
    ("one-pixel-12-levels", 0.000089),
    ("gradient-offset-1", 0.036781),
    ("gradient-offset-6", 0.132113),
    ("checker-shift-2", 0.466507),
    ("disc-radius-20-21", 0.070428),
    ("disc-colour", 0.073607),
    ("noise-0-8", 0.090410),
    ("gradient-banding", 0.139029),
    ("black-white", 0.967325),
];

#[test]
fn flip_means_match_the_reference_implementation() {
    let pairs = pairs();
    if let Ok(dir) = std::env::var("GOURAUD_FLIP_PAIRS") {
        let dir = Path::new(&dir);
        std::fs::create_dir_all(dir).unwrap();
        for (name, a, b) in &pairs {
            a.save(dir.join(format!("{name}-ref.png"))).unwrap();
            b.save(dir.join(format!("{name}-test.png"))).unwrap();
        }
    }
    assert_eq!(pairs.len(), REFERENCE_MEANS.len());
    for ((name, a, b), (ref_name, expected)) in pairs.iter().zip(REFERENCE_MEANS) {
        assert_eq!(*name, ref_name);
        let mean = reference::flip(a, b).mean();
        println!("{name}: {mean:.6} (reference {expected:.6})");
        assert!(
            (mean - expected).abs() <= 1e-3,
            "{name}: FLIP mean {mean} but flip-evaluator 1.7 says {expected}"
        );
    }
}

#[test]
fn the_pairs_span_small_to_large_differences() {
    // Not a trivial set: the means spread over more than two decades.
    let means: Vec<f64> = pairs()
        .iter()
        .map(|(_, a, b)| reference::flip(a, b).mean())
        .collect();
    let (lo, hi) = means.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &m| {
        (lo.min(m), hi.max(m))
    });
    assert!(lo > 0.0 && hi / lo > 100.0, "{means:?}");
}
