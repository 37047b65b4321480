//! Learned-runtime timing on a 1350×1350 photo (London 001_03 when `../shared`
//! is present, else a synthetic gradient with a fixed face box): the detector
//! (letterbox + BlazeFace + NMS, and at 128² without the resize), the 2-pass
//! mesh and one refine pass. Prints
//! the one-time model load first. Run: `cargo bench --bench learned --
//! --warm-up-time 1 --measurement-time 5`.

use std::path::PathBuf;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use image::{Rgb, RgbImage};
use mimic::encoder::learned::{self, FaceDetection};

fn photo() -> (RgbImage, &'static str) {
    let path = std::env::var_os("MIMIC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared"))
        .join("reference/faces/london_frll/001_03.jpg");
    match image::open(path) {
        Ok(img) => (img.into_rgb8(), "london 001_03"),
        Err(_) => (
            RgbImage::from_fn(1350, 1350, |x, y| {
                Rgb([(x / 6) as u8, (y / 6) as u8, ((x + y) / 12) as u8])
            }),
            "synthetic",
        ),
    }
}

fn bench(c: &mut Criterion) {
    let t = Instant::now();
    learned::prepare().expect("models load");
    eprintln!("model load (both, once): {:?}", t.elapsed());
    let (img, name) = photo();
    let face = learned::detect_faces(&img)
        .expect("detector runs")
        .into_iter()
        .next()
        .unwrap_or(FaceDetection {
            score: 1.0,
            center: [675.0, 700.0],
            size: [500.0, 500.0],
            keypoints: [
                [570.0, 640.0],
                [780.0, 640.0],
                [675.0, 760.0],
                [675.0, 860.0],
                [460.0, 690.0],
                [890.0, 690.0],
            ],
        });
    c.bench_function(&format!("detect_faces {name} 1350x1350"), |b| {
        b.iter(|| learned::detect_faces(&img).unwrap())
    });
    // At 128² the letterbox is an identity: this is the model and NMS alone.
    let small = image::imageops::resize(&img, 128, 128, image::imageops::FilterType::Triangle);
    c.bench_function("detect_faces 128x128 (no resize)", |b| {
        b.iter(|| learned::detect_faces(&small).unwrap())
    });
    c.bench_function(&format!("face_mesh {name} (2 passes)"), |b| {
        b.iter(|| learned::face_mesh(&img, &face).unwrap())
    });
    let mesh = learned::face_mesh(&img, &face).unwrap();
    c.bench_function(&format!("refine_mesh {name} (1 pass)"), |b| {
        b.iter(|| learned::refine_mesh(&img, &mesh).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
