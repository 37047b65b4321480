//! Dev tool: renders N frames of one mode of the procedural test head, for
//! instruction counting under `valgrind --tool=callgrind`
//! (`cargo run --release --example rcount -- SIZE FRAMES MODE [OUT.png]`;
//! with OUT.png the last frame is saved; with `MIMIC_ANCHOR_DATA=DIR` the
//! render anchors' mesh is drawn instead, animated and framed as in
//! `benches/render_anchor.rs`, and `MIMIC_UNLIT=1` draws it under
//! `Lighting::unlit`). Not part of the product.
use mimic::render::*;
/// Draws frame `f` of the chosen scene.
type DrawFrame = dyn FnMut(&mut Renderer, u32);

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
    let mut r = Renderer::new(size, size);
    let mut draw: Box<DrawFrame> = if let Some(dir) = std::env::var_os("MIMIC_ANCHOR_DATA") {
        let mut scene = anchor_mesh::AnchorScene::load(dir.as_ref()).expect("anchor data");
        let (fill, _) = scene.fill_for_coverage(size, anchor_mesh::COVERAGE);
        let mut o = scene.options(mode, fill);
        if std::env::var_os("MIMIC_UNLIT").is_some() {
            o.lighting = Lighting::unlit();
        }
        Box::new(move |r, f| {
            scene.animate(f, &mut o);
            std::hint::black_box(r.render(&scene.model, &scene.posed, &o).rgba[0]);
        })
    } else {
        let (model, posed) = testface::test_head(22, 20);
        let mut o = RenderOptions::with_mode(mode);
        o.texture = Some(std::sync::Arc::new(testface::grain_texture()));
        Box::new(move |r, _| {
            std::hint::black_box(r.render(&model, &posed, &o).rgba[0]);
        })
    };
    for f in 0..frames {
        draw(&mut r, f);
    }
    if let Some(out) = a.get(4) {
        r.frame().to_image().save(out).expect("writes the PNG");
    }
}
