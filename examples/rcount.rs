//! Dev tool: renders N frames of one mode of the procedural test head, for
//! instruction counting under `valgrind --tool=callgrind`
//! (`cargo run --release --example rcount -- SIZE FRAMES MODE [OUT.png]`;
//! with OUT.png the last frame is saved; with `MIMIC_ANCHOR_DATA=DIR` the
//! render anchors' mesh is drawn instead, animated and framed as in
//! `benches/render_anchor.rs`). Not part of the product.
use mimic::render::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let parsed = (|| -> Option<(u32, u32, RenderMode)> {
        Some((
            a.get(1)?.parse().ok()?,
            a.get(2)?.parse().ok()?,
            a.get(3)?.parse().ok()?,
        ))
    })();
    let Some((size, frames, mode)) = parsed else {
        eprintln!("usage: rcount SIZE FRAMES wireframe|flat|gouraud|textured");
        std::process::exit(2);
    };
    if let Some(dir) = std::env::var_os("MIMIC_ANCHOR_DATA") {
        let mut scene = anchor_mesh::AnchorScene::load(dir.as_ref()).expect("anchor data");
        let (fill, _) = scene.fill_for_coverage(size, anchor_mesh::COVERAGE);
        let mut o = scene.options(mode, fill);
        let mut r = Renderer::new(size, size);
        for f in 0..frames {
            scene.animate(f, &mut o);
            std::hint::black_box(r.render(&scene.model, &scene.posed, &o).rgba[0]);
        }
        if let Some(out) = a.get(4) {
            r.frame().to_image().save(out).expect("writes the PNG");
        }
        return;
    }
    let (model, posed) = testface::test_head(22, 20);
    // A 512² texture with per-texel grain, as in benches/render.rs.
    let mut rgba = Vec::with_capacity(512 * 512 * 4);
    let mut seed = 0x1234_5678u32;
    for _ in 0..512 * 512 {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let grain = (seed >> 27) as u8;
        rgba.extend_from_slice(&[200 + grain / 2, 150 + grain, 120 + grain, 255]);
    }
    let tex = std::sync::Arc::new(Texture::from_rgba(512, 512, &rgba).unwrap());
    let mut r = Renderer::new(size, size);
    let mut o = RenderOptions::with_mode(mode);
    o.texture = Some(tex);
    for _ in 0..frames {
        std::hint::black_box(r.render(&model, &posed, &o).rgba[0]);
    }
    if let Some(out) = a.get(4) {
        r.frame().to_image().save(out).expect("writes the PNG");
    }
}
