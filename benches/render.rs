//! Criterion benchmarks of the renderer: one frame per mode at 256² and 512²
//! (clear, vertex lighting, rasterization; the frame ends in the renderer's
//! RGBA buffer), encoding one rendered frame per format (JPEG both with the
//! renderer's own encoder and, for comparison, the `jpeg-encoder` crate it
//! replaced), and a whole 256² Gouraud frame rendered and JPEG-encoded.
//!
//! The face is the built-in model when it is available, else the procedural
//! 880-triangle test head (the size of the render anchors' face mask). Every
//! iteration moves the vertices slightly (a breathing scale), so nothing is
//! cached between frames beyond what a stream would reuse.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mimic::render::{testface, FrameEncoder, ImageFormat, RenderMode, RenderOptions, Renderer};
use std::hint::black_box;
use std::sync::Arc;

fn bench_render(c: &mut Criterion) {
    let (model, neutral) = testface::test_head(22, 20);
    let texture = Arc::new(testface::grain_texture());
    let mut group = c.benchmark_group("render");
    for size in [256u32, 512] {
        for mode in RenderMode::ALL {
            let mut opts = RenderOptions::with_mode(mode);
            opts.texture = Some(texture.clone());
            let mut renderer = Renderer::new(size, size);
            let mut posed = neutral.clone();
            let mut t = 0u32;
            group.bench_function(BenchmarkId::new(mode.name(), size), |b| {
                b.iter(|| {
                    t = t.wrapping_add(1);
                    let s = 1.0 + 0.01 * ((t % 16) as f32 / 16.0);
                    for (p, n) in posed.positions.iter_mut().zip(&neutral.positions) {
                        *p = *n * s;
                    }
                    black_box(renderer.render(&model, &posed, &opts).rgba[0])
                })
            });
        }
    }
    group.finish();
}

fn bench_encode(c: &mut Criterion) {
    let (model, posed) = testface::test_head(22, 20);
    let mut group = c.benchmark_group("encode");
    for size in [256u32, 512] {
        let mut renderer = Renderer::new(size, size);
        let frame = renderer
            .render(&model, &posed, &RenderOptions::default())
            .clone();
        let mut enc = FrameEncoder::new();
        for (name, format) in [
            ("raw", ImageFormat::Raw),
            ("png_fast", ImageFormat::Png),
            ("jpeg_q80", ImageFormat::Jpeg { quality: 80 }),
        ] {
            group.bench_function(BenchmarkId::new(name, size), |b| {
                b.iter(|| black_box(enc.encode(&frame, format).expect("encodes").len()))
            });
        }
        let mut out = Vec::new();
        group.bench_function(BenchmarkId::new("jpeg_q80_crate", size), |b| {
            b.iter(|| {
                out.clear();
                let mut jpeg = jpeg_encoder::Encoder::new(&mut out, 80);
                jpeg.set_sampling_factor(jpeg_encoder::SamplingFactor::F_2_2);
                let side = size as u16;
                jpeg.encode(&frame.rgba, side, side, jpeg_encoder::ColorType::Rgba)
                    .expect("encodes");
                black_box(out.len())
            })
        });
    }
    group.finish();
}

fn bench_frame(c: &mut Criterion) {
    let (model, neutral) = testface::test_head(22, 20);
    let mut renderer = Renderer::new(256, 256);
    let mut enc = FrameEncoder::new();
    let opts = RenderOptions::default();
    let mut posed = neutral.clone();
    let mut t = 0u32;
    c.bench_function("frame/gouraud_jpeg_q80/256", |b| {
        b.iter(|| {
            t = t.wrapping_add(1);
            let s = 1.0 + 0.01 * ((t % 16) as f32 / 16.0);
            for (p, n) in posed.positions.iter_mut().zip(&neutral.positions) {
                *p = *n * s;
            }
            let frame = renderer.render(&model, &posed, &opts);
            let jpeg = enc.encode(frame, ImageFormat::Jpeg { quality: 80 });
            black_box(jpeg.expect("encodes").len())
        })
    });
}

criterion_group!(benches, bench_render, bench_encode, bench_frame);
criterion_main!(benches);
