//! Encoder tests on synthetic images drawn here (no reference data needed):
//! intake errors and limits, raster operations, the snake, the eye template,
//! the profile outline rules, alignment, corrections and bad photos.

use std::collections::BTreeMap;
use std::io::Cursor;

use image::{ImageFormat, Rgb, RgbImage};
use mimic::encoder::raster::{otsu, sobel, Plane};
use mimic::encoder::{self, align, correct, eye_template, intake, segment, snake};
use mimic::encoder::{
    Corrections, EncodeError, EncodeMethod, EncodeOptions, Refusal, View, ViewPoints,
};
use mimic_proto::FeatureId;

fn png(img: &RgbImage) -> Vec<u8> {
    let mut v = Vec::new();
    img.write_to(&mut Cursor::new(&mut v), ImageFormat::Png)
        .unwrap();
    v
}

#[test]
fn intake_rejects_non_images_truncated_and_tiny() {
    let opts = EncodeOptions::default();
    let err = encoder::encode_pair(b"hello, not an image", b"x", &opts).unwrap_err();
    assert!(
        matches!(err, EncodeError::NotAnImage { view: View::Front }),
        "{err:?}"
    );

    let img = RgbImage::from_pixel(200, 200, Rgb([120, 90, 60]));
    let bytes = png(&img);
    let cut = &bytes[..bytes.len() / 2];
    let err = intake::decode(cut, View::Profile, 1 << 30, 700).unwrap_err();
    assert!(
        matches!(
            err,
            EncodeError::Truncated { .. } | EncodeError::Corrupt { .. }
        ),
        "{err:?}"
    );

    let tiny = png(&RgbImage::new(20, 20));
    let err = intake::decode(&tiny, View::Front, 1 << 30, 700).unwrap_err();
    assert!(
        matches!(err, EncodeError::TooSmall { width: 20, .. }),
        "{err:?}"
    );
}

#[test]
fn intake_refuses_oversized_images_before_decoding() {
    // A 3000×3000 black PNG is a few kB: a small decompression bomb.
    let img = image::GrayImage::new(3000, 3000);
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), ImageFormat::Png)
        .unwrap();
    assert!(bytes.len() < 200_000);
    let err = intake::decode(&bytes, View::Front, 1_000_000, 700).unwrap_err();
    assert!(
        matches!(
            err,
            EncodeError::TooBig {
                width: 3000,
                height: 3000,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn intake_downscales_and_maps_coordinates_back() {
    let img = RgbImage::from_pixel(1400, 700, Rgb([255, 0, 0]));
    let w = intake::decode(&png(&img), View::Front, 1 << 30, 700).unwrap();
    assert_eq!((w.input_width, w.input_height, w.factor), (1400, 700, 2));
    assert_eq!((w.gray.w, w.gray.h), (700, 350));
    // Eq. 4.7 weights: pure red → 0.212671 · 255.
    assert!((w.gray.get(10, 10) - 0.212671 * 255.0).abs() < 0.01);
    let p = w.to_input(w.to_work([321.0, 123.0]));
    assert!((p[0] - 321.0).abs() < 1e-3 && (p[1] - 123.0).abs() < 1e-3);
}

#[test]
fn sobel_median_and_otsu_behave() {
    let mut p = Plane::new(20, 20);
    for y in 0..20 {
        for x in 10..20 {
            p.data[y * 20 + x] = 100.0;
        }
    }
    let (gx, gy, mag) = sobel(&p);
    // Step at x = 10: (a2 + 2a3 + a4) − (a0 + 2a7 + a6) = 4 · 100.
    assert_eq!(gx.get(10, 5), 400.0);
    assert_eq!(gy.get(10, 5), 0.0);
    assert_eq!(mag.get(3, 5), 0.0);
    let mut dot = Plane::new(9, 9);
    dot.data[4 * 9 + 4] = 255.0;
    assert_eq!(dot.median3().get(4, 4), 0.0);
    let mut hist = [0u32; 256];
    hist[40] = 500;
    hist[200] = 500;
    let t = otsu(&hist);
    assert!((40.0..200.0).contains(&t), "{t}");
}

#[test]
fn greedy_snake_contracts_onto_a_disk_edge() {
    let (w, h) = (80, 80);
    let mut p = Plane::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let d = ((x as f32 - 40.0).powi(2) + (y as f32 - 40.0).powi(2)).sqrt();
            p.data[y * w + x] = if d < 15.0 { 200.0 } else { 20.0 };
        }
    }
    let (_, _, mag) = sobel(&p);
    let init: Vec<[f32; 2]> = (0..24)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 24.0;
            [40.0 + 19.0 * a.cos(), 40.0 + 19.0 * a.sin()]
        })
        .collect();
    let out = snake::greedy(&init, &mag, &snake::SnakeParams::thesis(), true);
    let mean_r: f32 = out
        .iter()
        .map(|q| ((q[0] - 40.0).powi(2) + (q[1] - 40.0).powi(2)).sqrt())
        .sum::<f32>()
        / out.len() as f32;
    assert!((mean_r - 15.0).abs() < 2.0, "mean radius {mean_r}");
}

/// A grey "skin" patch with a white almond eye and a dark iris at (cx, cy).
fn draw_eye(cx: f32, cy: f32) -> Plane {
    let (w, h) = (120, 80);
    let mut p = Plane::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let (dx, dy) = (x as f32 - 60.0, y as f32 - 40.0);
            let in_eye = dx.abs() < 22.0 && dy.abs() < 10.0 * (1.0 - (dx / 22.0).powi(2));
            let iris = ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt() < 9.0;
            p.data[y * w + x] = if in_eye && iris {
                30.0
            } else if in_eye {
                230.0
            } else {
                150.0
            };
        }
    }
    p
}

#[test]
fn eye_template_finds_the_iris_and_corners() {
    let p = draw_eye(63.0, 40.0);
    let (c, r, _) = eye_template::fit_iris(&p, [58.0, 37.0], 9.0, 8.0);
    assert!(
        (c[0] - 63.0).abs() <= 1.5 && (c[1] - 40.0).abs() <= 1.5,
        "{c:?}"
    );
    assert!((r - 9.0).abs() < 3.0);
    let local = p.box_blur(6);
    let mut valley = p.clone();
    for (v, m) in valley.data.iter_mut().zip(&local.data) {
        *v = (m - *v).max(0.0);
    }
    let (_, _, mag) = sobel(&p);
    let fit = eye_template::fit_lids(&valley, &mag, c, r, 0.0);
    // Corners lie either side of the iris on the eye line.
    assert!(
        fit.corner_left[0] < 54.0 && fit.corner_right[0] > 72.0,
        "{fit:?}"
    );
    assert!((fit.corner_left[1] - 40.0).abs() < 4.0, "{fit:?}");
    assert!(
        fit.upper_lid[1] < 40.0 && fit.lower_lid[1] > 40.0,
        "{fit:?}"
    );
}

/// Draws a profile silhouette facing right on a light background: a head
/// disc, a triangular nose, and a chin above a narrower neck.
fn draw_profile() -> RgbImage {
    let (w, h) = (400u32, 400u32);
    RgbImage::from_fn(w, h, |x, y| {
        let (fx, fy) = (x as f32, y as f32);
        let head = ((fx - 200.0).powi(2) + (fy - 170.0).powi(2)).sqrt() < 100.0;
        // Nose: triangle from (290,150)-(290,200) to the tip (320,190).
        let nose = (150.0..=200.0).contains(&fy)
            && fx >= 290.0
            && fx <= 290.0 + 30.0 * (fy - 150.0) / 40.0
            && fy <= 190.0
            || (190.0..=200.0).contains(&fy) && fx >= 290.0 && fx <= 320.0 - 3.0 * (fy - 190.0);
        let neck = fy > 240.0 && (150.0..=240.0).contains(&fx);
        if head || nose || neck {
            Rgb([200, 150, 120])
        } else {
            Rgb([225, 228, 230])
        }
    })
}

#[test]
fn profile_outline_rules_find_the_nose_tip_and_head_top() {
    let img = draw_profile();
    let work = intake::from_rgb8(&img, 700);
    let bg = segment::background(&work.rgb, 0.95);
    let fg = segment::foreground(&bg);
    let skin = segment::skin(&work.rgb, &fg);
    let found = encoder::profile::locate(&work.gray, &fg, &skin, true).unwrap();
    let tip = found[&FeatureId::of(9, 3)].0;
    assert!(
        (tip[0] - 318.0).abs() < 4.0 && (tip[1] - 190.0).abs() < 6.0,
        "{tip:?}"
    );
    let top = found[&FeatureId::of(11, 4)].0;
    assert!((top[1] - 70.0).abs() < 4.0, "{top:?}");
    for id in mimic_proto::feature::PROFILE_FEATURES {
        let (p, c) = found[id];
        assert!(
            p[0].is_finite() && p[1].is_finite() && (0.0..=1.0).contains(&c),
            "{id}"
        );
    }
}

#[test]
fn bad_photos_give_typed_errors_not_panics() {
    let opts = EncodeOptions::default();
    let blank = png(&RgbImage::from_pixel(600, 600, Rgb([200, 200, 200])));
    let err = encoder::encode_pair(&blank, &blank, &opts).unwrap_err();
    assert_eq!(
        err,
        EncodeError::Refused(Refusal::NoFace { view: View::Front })
    );
    // The thesis method says why it found no head.
    let thesis = EncodeOptions {
        method: EncodeMethod::Thesis,
        ..EncodeOptions::default()
    };
    let err = encoder::encode_pair(&blank, &blank, &thesis).unwrap_err();
    assert!(
        matches!(
            err,
            EncodeError::NoFace {
                view: View::Front,
                ..
            }
        ),
        "{err:?}"
    );
    // Noise and a plain coloured square: must not panic; errors are typed.
    let mut seed = 12345u32;
    let noise = RgbImage::from_fn(300, 300, |_, _| {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        Rgb([(seed >> 24) as u8, (seed >> 16) as u8, (seed >> 8) as u8])
    });
    let square = RgbImage::from_fn(300, 300, |x, y| {
        if (100..200).contains(&x) && (100..200).contains(&y) {
            Rgb([20, 30, 200])
        } else {
            Rgb([230, 230, 230])
        }
    });
    for a in [png(&noise), png(&square)] {
        match encoder::encode_pair(&a, &a, &opts) {
            Ok(enc) => assert!(enc.front.mean_confidence() < 0.6, "confident on a non-face"),
            Err(e) => assert!(
                matches!(e, EncodeError::NoFace { .. } | EncodeError::Refused(_)),
                "{e:?}"
            ),
        }
    }
}

fn vp(view: View, pts: &[(FeatureId, [f32; 2])]) -> ViewPoints {
    let mut v = ViewPoints::new(1000, 1000, view);
    for (id, p) in pts {
        v.set(*id, *p, 0.8);
    }
    v
}

#[test]
fn alignment_recovers_scale_offset_and_repairs_an_outlier() {
    let ids = align::SHARED;
    let mut front_pts = Vec::new();
    let mut prof_pts = Vec::new();
    for (k, id) in ids.iter().enumerate() {
        let yp = 300.0 + 40.0 * k as f32;
        prof_pts.push((*id, [500.0, yp]));
        front_pts.push((*id, [400.0, 1.2 * yp + 30.0]));
    }
    front_pts[2].1[1] += 150.0; // one badly placed frontal point
    let mut front = vp(View::Front, &front_pts);
    front.confidence.insert(ids[2], 0.3);
    let mut profile = vp(View::Profile, &prof_pts);
    let al = align::align(&mut front, &mut profile, &[]);
    assert!(
        (al.scale - 1.2).abs() < 1e-3 && (al.offset - 30.0).abs() < 0.5,
        "{al:?}"
    );
    assert_eq!(al.repaired, vec![(ids[2], View::Front)]);
    let fixed = front.get(ids[2]).unwrap()[1];
    assert!((fixed - (1.2 * (300.0 + 80.0) + 30.0)).abs() < 0.5);
}

#[test]
fn corrections_are_kept_and_parameters_recomputed() {
    let mut front_pts: Vec<(FeatureId, [f32; 2])> = Vec::new();
    for (k, id) in mimic_proto::feature::MODEL_FEATURES.iter().enumerate() {
        if *id != FeatureId::Throat {
            front_pts.push((*id, [300.0 + (k % 7) as f32 * 20.0, 300.0 + k as f32 * 8.0]));
        }
    }
    let front = vp(View::Front, &front_pts);
    let prof_pts: Vec<(FeatureId, [f32; 2])> = mimic_proto::feature::PROFILE_FEATURES
        .iter()
        .enumerate()
        .map(|(k, id)| (*id, [600.0 - k as f32 * 5.0, 300.0 + k as f32 * 20.0]))
        .collect();
    let profile = vp(View::Profile, &prof_pts);
    let base = correct::finish(front.clone(), profile.clone(), &Corrections::default()).unwrap();
    let mut fixes = Corrections::default();
    let corner = FeatureId::of(8, 3);
    let old = front.get(corner).unwrap();
    fixes.front.insert(corner, [old[0] + 60.0, old[1]]);
    let enc = correct::finish(front.clone(), profile.clone(), &fixes).unwrap();
    assert_eq!(enc.front.get(corner).unwrap(), [old[0] + 60.0, old[1]]);
    assert_eq!(enc.front.confidence[&corner], 1.0);
    assert!((enc.params.mw - 1.572).abs() < 1e-4);
    assert!(
        (enc.params.px_per_unit - base.params.px_per_unit).abs() > 1.0,
        "{} {}",
        enc.params.px_per_unit,
        base.params.px_per_unit
    );
    let mut bad = Corrections::default();
    bad.profile.insert(FeatureId::of(9, 3), [f32::NAN, 3.0]);
    assert!(matches!(
        correct::finish(front, profile, &bad),
        Err(EncodeError::BadCorrection {
            view: View::Profile,
            ..
        })
    ));
}

#[test]
fn encoding_json_has_the_documented_layout() {
    let front = vp(
        View::Front,
        &[
            (FeatureId::of(8, 3), [10.0, 20.0]),
            (FeatureId::of(8, 4), [2.0, 20.0]),
        ],
    );
    let profile = vp(View::Profile, &[(FeatureId::of(9, 3), [5.0, 6.0])]);
    let enc = correct::finish(front, profile, &Corrections::default()).unwrap();
    let v: serde_json::Value = serde_json::to_value(&enc).unwrap();
    for key in ["front", "profile", "alignment", "fdp", "fapu", "params"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["front"]["view"], "front");
    assert_eq!(v["front"]["points"]["8.3"], serde_json::json!([10.0, 20.0]));
    assert!(v["front"]["confidence"]["8.3"].is_number());
    assert!(v["params"]["Pmw"].is_number() && v["params"]["kz"].is_number());
    let back: mimic::encoder::Encoding = serde_json::from_value(v).unwrap();
    assert_eq!(back.front.points.len(), 2);
    let _unused: BTreeMap<FeatureId, [f32; 2]> = back.profile.points;
}
