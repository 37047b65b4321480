//! Criterion benchmark of the renderer on the render anchors' own workload
//! (`render::anchor_mesh`), for a like-for-like comparison with their
//! llvmpipe program (`../shared/tools/render-anchors`, `gl/bench_gl_egl`):
//! their 512-vertex / 878-triangle mesh and 512² texture, their per-frame
//! deformation and moving light, and the same share of the frame covered.
//!
//! Differences: we light each vertex by eq. 6.1 every frame (their shader
//! does the same diffuse sum), and we pick a mip level per triangle where
//! they sample level 0 (GL_LINEAR). Their textured mode writes the bilinear
//! texel alone (decal): that is our `textured_unlit` case
//! (`Lighting::unlit`). Our `textured` case also multiplies the texel by the
//! vertex light, which is more work than theirs.
//!
//! The data directory is `MIMIC_ANCHOR_DATA`, else
//! `../shared/tools/render-anchors/data` (where their `gen_mesh` writes it);
//! without it the bench prints `skipped: anchor data not found` and
//! measures nothing. With `MIMIC_ANCHOR_PNG=DIR`, frame 0 of each case is
//! saved there. It does not run the GL program itself.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mimic::render::anchor_mesh::{AnchorScene, COVERAGE};
use mimic::render::{FrameEncoder, ImageFormat, Lighting, RenderMode, Renderer};
use std::hint::black_box;
use std::path::PathBuf;

fn bench_anchor(c: &mut Criterion) {
    let dir = std::env::var_os("MIMIC_ANCHOR_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/tools/render-anchors/data"));
    let mut scene = match AnchorScene::load(&dir) {
        Ok(scene) => scene,
        Err(e) => {
            println!("skipped: anchor data not found ({e}); run the render anchors' gen_mesh and set MIMIC_ANCHOR_DATA");
            return;
        }
    };
    let mut group = c.benchmark_group("render_anchor");
    for size in [256u32, 512] {
        let (fill, covered) = scene.fill_for_coverage(size, COVERAGE);
        println!(
            "anchor mesh at {size}²: camera fill {fill:.3} covers {:.1} % of the frame",
            covered * 100.0
        );
        let cases = [
            ("gouraud", RenderMode::Gouraud, false),
            ("textured", RenderMode::Textured, false),
            ("textured_unlit", RenderMode::Textured, true),
        ];
        for (name, mode, unlit) in cases {
            let mut opts = scene.options(mode, fill);
            if unlit {
                opts.lighting = Lighting::unlit();
            }
            let mut renderer = Renderer::new(size, size);
            if let Some(dir) = std::env::var_os("MIMIC_ANCHOR_PNG") {
                let path = PathBuf::from(dir).join(format!("anchor-{name}-{size}.png"));
                let frame = renderer.render(&scene.model, &scene.posed, &opts);
                frame.to_image().save(&path).expect("writes the PNG");
            }
            let mut frame = 0u32;
            group.bench_function(BenchmarkId::new(name, size), |b| {
                b.iter(|| {
                    frame = frame.wrapping_add(1);
                    scene.animate(frame, &mut opts);
                    black_box(renderer.render(&scene.model, &scene.posed, &opts).rgba[0])
                })
            });
        }
        // A whole frame for a thin receiver: render, then JPEG q80 4:2:0.
        let mut opts = scene.options(RenderMode::Gouraud, fill);
        let mut renderer = Renderer::new(size, size);
        let mut encoder = FrameEncoder::new();
        let mut frame = 0u32;
        group.bench_function(BenchmarkId::new("gouraud_jpeg_q80", size), |b| {
            b.iter(|| {
                frame = frame.wrapping_add(1);
                scene.animate(frame, &mut opts);
                let image = renderer.render(&scene.model, &scene.posed, &opts);
                let jpeg = encoder.encode(image, ImageFormat::Jpeg { quality: 80 });
                black_box(jpeg.expect("encodes").len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_anchor);
criterion_main!(benches);
