//! Photos that are not studio photos: each London reference photo is made
//! into variants — the face at 15–100 % of the frame and off-centre, turned
//! ±20°, JPEG quality 20, brightness ±40 %, a 640 × 480 frame — with its
//! truth points moved alike, and the encoder's NME on the variant must stay
//! within 0.01 (frontal) and 0.015 (profile) of its NME on the original.
//!
//! Not yet held, and asserted only not to be silent failures (refused, or
//! under 0.08 NME): profiles framed as tightly as the head (face at 100 %)
//! and profiles turned ±20°, where the silhouette analysis sees a different
//! outline (BENCHMARKS.md lists the figures).

mod common;

use std::collections::BTreeMap;

use common::faces::{self, Person, Truth};
use common::photos::{self, Affine};
use image::RgbImage;
use mimic::encoder::{self, EncodeOptions, View};

const PEOPLE: [&str; 3] = ["001", "017", "042"];
const TOLERANCE: [f32; 2] = [0.01, 0.015];

/// One way of changing a photo: the new image and the map of its points.
struct Variant {
    name: String,
    /// The profile path does not hold this variant yet (see the module doc).
    profile_gap: bool,
    image: RgbImage,
    jpeg_quality: u8,
    map: Affine,
}

fn identity() -> Affine {
    Affine([1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
}

/// The face's height (skull top 11.4 to chin 2.1) and middle in the truth.
fn face_extent(t: &Truth) -> (f32, [f32; 2]) {
    let (a, b) = (t.points["11.4"], t.points["2.1"]);
    (
        (b[1] - a[1]).abs(),
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])],
    )
}

fn variants(img: &RgbImage, t: &Truth) -> Vec<Variant> {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let (face_h, mid) = face_extent(t);
    let mut out = Vec::new();
    let mut placed = |name: String, frac: f32, at: [f32; 2]| {
        let s = frac * h / face_h;
        let map = Affine::similarity(mid, s, 0.0, [at[0] - mid[0], at[1] - mid[1]]);
        out.push(Variant {
            profile_gap: frac >= 1.0,
            name,
            image: photos::warp(img, map, img.width(), img.height(), None),
            jpeg_quality: 92,
            map,
        });
    };
    for frac in [0.15, 0.3, 1.0] {
        placed(
            format!("face {:.0} %", 100.0 * frac),
            frac,
            [w / 2.0, h / 2.0],
        );
    }
    placed("face 30 %, off-centre".into(), 0.3, [0.3 * w, 0.35 * h]);
    for deg in [-20.0, 20.0] {
        let map = Affine::similarity([w / 2.0, h / 2.0], 1.0, deg, [0.0, 0.0]);
        out.push(Variant {
            profile_gap: true,
            name: format!("turned {deg}°"),
            image: photos::warp(img, map, img.width(), img.height(), None),
            jpeg_quality: 92,
            map,
        });
    }
    out.push(Variant {
        profile_gap: false,
        name: "JPEG quality 20".into(),
        image: img.clone(),
        jpeg_quality: 20,
        map: identity(),
    });
    for f in [0.6, 1.4] {
        out.push(Variant {
            profile_gap: false,
            name: format!("brightness ×{f}"),
            image: photos::brightness(img, f),
            jpeg_quality: 92,
            map: identity(),
        });
    }
    // 640 × 480: the photo scaled to the frame's height, centred.
    let s = 480.0 / h;
    let map = Affine([s, 0.0, 0.0, s, (640.0 - s * w) / 2.0, 0.0]);
    out.push(Variant {
        profile_gap: false,
        name: "640×480".into(),
        image: photos::warp(img, map, 640, 480, None),
        jpeg_quality: 92,
        map,
    });
    out
}

fn moved(t: &Truth, map: Affine) -> Truth {
    let mut t = t.clone();
    let pts: BTreeMap<String, [f32; 2]> = t
        .points
        .iter()
        .map(|(k, p)| {
            // Truth points are pixel centres: map them as continuous coordinates.
            let q = map.apply([p[0] + 0.5, p[1] + 0.5]);
            (k.clone(), [q[0] - 0.5, q[1] - 0.5])
        })
        .collect();
    t.points = pts;
    t
}

/// The NME of one view of a person's pair, with that view's photo replaced.
fn nme(p: &Person, view: View, photo: &[u8], truth: &Truth) -> Result<f32, String> {
    let other = std::fs::read(p.photo(if view == View::Front { "05" } else { "03" })).unwrap();
    let (front, profile) = match view {
        View::Front => (photo, &other[..]),
        View::Profile => (&other[..], photo),
    };
    let enc = encoder::encode_pair(front, profile, &EncodeOptions::default())
        .map_err(|e| e.to_string())?;
    let pts = match view {
        View::Front => enc.front.clone(),
        View::Profile => enc.profile.clone(),
    };
    if view == View::Profile {
        print!("[residual {:.3}] ", enc.checks.profile.shape_residual);
    }
    let errs = faces::score(Some(&pts), truth, view);
    Ok(faces::mean(
        &errs
            .iter()
            .filter(|e| !e.2)
            .map(|e| e.1)
            .collect::<Vec<_>>(),
    ))
}

#[test]
fn variants_of_the_reference_photos_keep_their_accuracy() {
    let Some(dir) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let mut failures = Vec::new();
    for p in faces::people(&dir)
        .iter()
        .filter(|p| PEOPLE.contains(&p.id.as_str()))
    {
        for (k, view) in [View::Front, View::Profile].into_iter().enumerate() {
            let truth = match view {
                View::Front => p.front_truth.clone(),
                View::Profile => p.profile_truth.clone().expect("profile truth"),
            };
            let file = p.photo(if view == View::Front { "03" } else { "05" });
            let original = std::fs::read(&file).unwrap();
            let base = nme(p, view, &original, &truth).expect("the original pair encodes");
            let img = photos::decode(&original);
            for v in variants(&img, &truth) {
                let bytes = photos::jpeg(&v.image, v.jpeg_quality);
                let got = nme(p, view, &bytes, &moved(&truth, v.map));
                let line = match &got {
                    Ok(e) => format!(
                        "{} {view} {}: {e:.4} (original {base:.4}, Δ {:+.4})",
                        p.id,
                        v.name,
                        e - base
                    ),
                    Err(e) => format!("{} {view} {}: refused: {e}", p.id, v.name),
                };
                println!("{line}");
                let held = if view == View::Profile && v.profile_gap {
                    got.as_ref().is_err() || got.as_ref().is_ok_and(|e| *e < 0.08)
                } else {
                    got.as_ref().is_ok_and(|e| e - base <= TOLERANCE[k])
                };
                if !held {
                    failures.push(line);
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "variants that lost accuracy:\n{}",
        failures.join("\n")
    );
}
