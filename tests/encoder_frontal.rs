//! Frontal-pipeline tests on a synthetic face drawn here (no reference data):
//! the raster helpers the detectors lean on (box blur against a direct sum,
//! hole filling) and the lip line, lower lip border, mouth corners, lower lids
//! and brows on a drawn face whose true positions are known, and the lip
//! colour direction on light and dark skin.

use image::{Rgb, RgbImage};
use mimic::encoder::raster::{Plane, Rgb as RgbPlanes};
use mimic::encoder::segment::Mask;
use mimic::encoder::{correct, intake, EncodeOptions, View};
use mimic_proto::FeatureId;

fn naive_blur(p: &Plane, r: usize) -> Plane {
    let mut out = Plane::new(p.w, p.h);
    let r = r as isize;
    for y in 0..p.h as isize {
        for x in 0..p.w as isize {
            let mut s = 0.0;
            for dy in -r..=r {
                for dx in -r..=r {
                    s += p.at(x + dx, y + dy);
                }
            }
            out.data[y as usize * p.w + x as usize] = s / ((2 * r + 1) * (2 * r + 1)) as f32;
        }
    }
    out
}

#[test]
fn box_blur_equals_the_clamped_window_mean() {
    let mut seed = 99u32;
    for (w, h) in [(1, 1), (5, 3), (40, 30)] {
        let mut p = Plane::new(w, h);
        for v in &mut p.data {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            *v = (seed >> 24) as f32;
        }
        for r in [1, 3, 50] {
            let fast = p.box_blur(r);
            let slow = naive_blur(&p, r);
            for (a, b) in fast.data.iter().zip(&slow.data) {
                assert!((a - b).abs() < 1e-2, "{w}x{h} r={r}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn fill_holes_fills_enclosed_background_only() {
    let (w, h) = (20, 12);
    let mut m = Mask::new(w, h);
    for y in 2..10 {
        for x in 2..10 {
            // A square ring, and a bar touching the right border.
            m.data[y * w + x] = !(4..8).contains(&x) || !(4..8).contains(&y);
        }
        m.data[y * w + 15] = true;
    }
    let filled = m.fill_holes();
    assert!(filled.get(5, 5), "the ring's hole is filled");
    assert!(!filled.get(0, 0) && !filled.get(12, 5) && !filled.get(19, 5));
    assert_eq!(filled.count(), 64 + 8);
}

fn fill_ellipse(img: &mut RgbImage, c: (f32, f32), a: f32, b: f32, colour: [u8; 3]) {
    for y in (c.1 - b) as u32..=(c.1 + b) as u32 {
        for x in (c.0 - a) as u32..=(c.0 + a) as u32 {
            let (dx, dy) = ((x as f32 - c.0) / a, (y as f32 - c.1) / b);
            if dx * dx + dy * dy <= 1.0 {
                img.put_pixel(x, y, Rgb(colour));
            }
        }
    }
}

fn fill_rect(img: &mut RgbImage, x0: u32, y0: u32, x1: u32, y1: u32, colour: [u8; 3]) {
    for y in y0..y1 {
        for x in x0..x1 {
            img.put_pixel(x, y, Rgb(colour));
        }
    }
}

/// A plain drawn face, 600×600: pupils at (245, 270) and (355, 270), lip line
/// at y = 420 from x = 258 to 342, lower lip border at y = 434 (a shadow band
/// below), lower lids at y = 281, brows from y = 236 to 246.
fn drawn_face() -> RgbImage {
    let skin = [205, 150, 120];
    let mut img = RgbImage::from_pixel(600, 600, Rgb([225, 225, 228]));
    fill_rect(&mut img, 240, 470, 360, 600, skin); // neck
    fill_ellipse(&mut img, (300.0, 320.0), 150.0, 195.0, skin);
    // Hair cap.
    for y in 120..200 {
        for x in 150..450 {
            let (dx, dy) = ((x as f32 - 300.0) / 150.0, (y as f32 - 320.0) / 195.0);
            if dx * dx + dy * dy <= 1.0 {
                img.put_pixel(x, y, Rgb([45, 35, 30]));
            }
        }
    }
    for cx in [245.0f32, 355.0] {
        fill_ellipse(&mut img, (cx, 271.0), 27.0, 10.0, [235, 232, 228]); // sclera
        fill_ellipse(&mut img, (cx, 270.0), 9.5, 9.5, [70, 50, 40]); // iris
        fill_ellipse(&mut img, (cx, 270.0), 4.0, 4.0, [20, 15, 15]); // pupil
        fill_rect(
            &mut img,
            cx as u32 - 27,
            259,
            cx as u32 + 27,
            262,
            [50, 35, 30],
        ); // lashes
        fill_rect(
            &mut img,
            cx as u32 - 33,
            236,
            cx as u32 + 33,
            246,
            [75, 55, 45],
        ); // brow
    }
    // Nose base and nostrils.
    fill_ellipse(&mut img, (287.0, 365.0), 8.0, 5.0, [90, 55, 45]);
    fill_ellipse(&mut img, (313.0, 365.0), 8.0, 5.0, [90, 55, 45]);
    // Lips, the line between them and the shadow under the lower lip.
    fill_ellipse(&mut img, (300.0, 420.0), 42.0, 14.0, [180, 85, 85]);
    fill_rect(&mut img, 262, 419, 339, 422, [80, 35, 35]);
    fill_rect(&mut img, 275, 434, 326, 440, [150, 105, 85]);
    img
}

#[test]
fn drawn_face_mouth_lids_and_brows_are_found_where_drawn() {
    let img = drawn_face();
    let work = intake::from_rgb8(&img, 700);
    let a = correct::analyse_work(work, View::Front, &EncodeOptions::default()).unwrap();
    let at = |g: u8, i: u8| a.points.get(FeatureId::of(g, i)).unwrap();
    let near = |id: (u8, u8), want: [f32; 2], tol: [f32; 2]| {
        let p = at(id.0, id.1);
        assert!(
            (p[0] - want[0]).abs() <= tol[0] && (p[1] - want[1]).abs() <= tol[1],
            "{}.{} at {p:?}, drawn at {want:?}",
            id.0,
            id.1
        );
    };
    near((3, 5), [355.0, 270.0], [3.0, 3.0]);
    near((3, 6), [245.0, 270.0], [3.0, 3.0]);
    near((2, 2), [300.0, 420.0], [3.0, 3.0]);
    near((8, 1), [300.0, 406.0], [3.0, 4.0]);
    near((8, 2), [300.0, 434.0], [3.0, 4.0]);
    near((8, 3), [341.0, 420.0], [8.0, 4.0]);
    near((8, 4), [259.0, 420.0], [8.0, 4.0]);
    near((3, 3), [355.0, 281.0], [3.0, 3.0]);
    near((3, 4), [245.0, 281.0], [3.0, 3.0]);
    for (id, cx) in [((4, 3), 355.0), ((4, 4), 245.0)] {
        near(id, [cx, 237.0], [30.0, 4.0]);
    }
    for (id, x) in [((4, 1), 322.0), ((4, 2), 278.0)] {
        near(id, [x, 241.0], [8.0, 5.0]);
    }
}

/// Two pixels: skin above the lip and the vermilion.
fn two_pixels(skin: [f32; 3], lip: [f32; 3]) -> RgbPlanes {
    let mut p = RgbPlanes::new(2, 1);
    for (i, c) in [skin, lip].into_iter().enumerate() {
        p.r.data[i] = c[0];
        p.g.data[i] = c[1];
        p.b.data[i] = c[2];
    }
    p
}

#[test]
fn chroma_mix_weights_cr_and_cb_and_separates_lips_on_dark_skin() {
    let px = two_pixels([205.0, 150.0, 120.0], [180.0, 85.0, 85.0]);
    let (cr, cb) = (px.chroma_cr(), px.chroma_cb());
    let mix = px.chroma_mix(1.0, 4.0);
    for i in 0..2 {
        let want = 128.0 + (cr.data[i] - 128.0) + 4.0 * (cb.data[i] - 128.0);
        assert!(
            (mix.data[i] - want).abs() < 1e-3,
            "{} vs {want}",
            mix.data[i]
        );
    }
    // Light skin: red lips are redder and bluer than the skin.
    assert!(cr.data[1] > cr.data[0] && mix.data[1] > mix.data[0]);
    // Dark skin (colours as on the London set's person 042): the lip is less
    // red than the brown skin above it, but bluer, and the mix says so.
    let dark = two_pixels([83.0, 61.0, 53.0], [87.0, 71.0, 72.0]);
    assert!(dark.chroma_cr().data[1] < dark.chroma_cr().data[0]);
    let mix = dark.chroma_mix(1.0, 4.0);
    assert!(mix.data[1] > mix.data[0] + 10.0, "{:?}", mix.data);
}
