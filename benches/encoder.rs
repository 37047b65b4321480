//! Encoder timing: a 1350×1350 frontal + profile pair (the London photos when
//! `../shared` is present, else synthetic 1350×1350 images) and bad photos
//! (blank wall, noise). Run: `cargo bench --bench encoder -- --warm-up-time 1
//! --measurement-time 3`.

use std::io::Cursor;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use image::{ImageFormat, Rgb, RgbImage};
use mimic::encoder::{self, correct, intake, EncodeOptions, View};

fn jpeg(img: &RgbImage) -> Vec<u8> {
    let mut v = Vec::new();
    img.write_to(&mut Cursor::new(&mut v), ImageFormat::Jpeg)
        .unwrap();
    v
}

fn london_pair() -> Option<(Vec<u8>, Vec<u8>)> {
    let dir = std::env::var_os("MIMIC_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared"))
        .join("reference/faces/london_frll");
    Some((
        std::fs::read(dir.join("001_03.jpg")).ok()?,
        std::fs::read(dir.join("001_05.jpg")).ok()?,
    ))
}

fn bench(c: &mut Criterion) {
    let opts = EncodeOptions::default();
    if let Some((front, profile)) = london_pair() {
        c.bench_function("encode_pair london 001 (1350x1350 JPEG pair)", |b| {
            b.iter(|| encoder::encode_pair(&front, &profile, &opts))
        });
        let thesis = EncodeOptions {
            method: encoder::EncodeMethod::Thesis,
            ..EncodeOptions::default()
        };
        c.bench_function("encode_pair london 001, thesis method", |b| {
            b.iter(|| encoder::encode_pair(&front, &profile, &thesis))
        });
        let decoded = |bytes: &[u8], view| intake::decode_oriented(bytes, view, u64::MAX).unwrap();
        let (f, p) = (
            decoded(&front, View::Front),
            decoded(&profile, View::Profile),
        );
        c.bench_function("stage learned front (decoded)", |b| {
            b.iter(|| encoder::learned_front::analyse(&f, &opts).unwrap())
        });
        c.bench_function("stage learned profile (decoded)", |b| {
            b.iter(|| encoder::learned_profile::analyse(&p, &opts).unwrap())
        });
        stages(c, &front, &profile, &opts);
    }
    let blank = jpeg(&RgbImage::from_pixel(1350, 1350, Rgb([200, 200, 200])));
    c.bench_function("encode_pair blank wall 1350x1350", |b| {
        b.iter(|| encoder::encode_pair(&blank, &blank, &opts))
    });
    let mut seed = 7u32;
    let noise = jpeg(&RgbImage::from_fn(1350, 1350, |_, _| {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        Rgb([(seed >> 24) as u8, (seed >> 16) as u8, (seed >> 8) as u8])
    }));
    c.bench_function("encode_pair noise 1350x1350", |b| {
        b.iter(|| encoder::encode_pair(&noise, &noise, &opts))
    });
}

/// Stage timings of one pair: decoding to the working image, then the
/// analysis (segmentation and point search) of each view.
fn stages(c: &mut Criterion, front: &[u8], profile: &[u8], opts: &EncodeOptions) {
    let decode = |bytes: &[u8], view| {
        intake::decode(bytes, view, opts.max_pixels, opts.working_size).unwrap()
    };
    c.bench_function("stage decode front (to working image)", |b| {
        b.iter(|| decode(front, View::Front))
    });
    for (name, bytes, view) in [
        ("front", front, View::Front),
        ("profile", profile, View::Profile),
    ] {
        let work = decode(bytes, view);
        c.bench_function(&format!("stage analyse {name} (decoded)"), |b| {
            b.iter(|| correct::analyse_work(work.clone(), view, opts).unwrap())
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
