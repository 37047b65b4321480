//! Dev tool: writes the renderer's procedural test head in the render-anchors'
//! mesh format, so their llvmpipe program draws the same face in the same run
//! (`cargo run --release --example anchor_mesh -- OUT_DIR`). Not part of the product.
use mimic::render::*;
use std::io::Write;
fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or("/tmp/anchors/data".into());
    let (model, posed) = testface::test_head(22, 20);
    let (lo, hi) = model.bounds();
    let c = (lo + hi) * 0.5;
    let s = 0.85 / ((hi - lo).max_element() * 0.5);
    let mut uv = Vec::new();
    texture::default_uvs(&model.positions, &mut uv);
    let mut edges = std::collections::BTreeSet::new();
    for t in &model.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            edges.insert((a.min(b), a.max(b)));
        }
    }
    std::fs::create_dir_all(&dir).expect("creates OUT_DIR");
    let mut f = std::fs::File::create(format!("{dir}/face.mesh")).unwrap();
    writeln!(
        f,
        "counts {} {} {}",
        model.positions.len(),
        model.triangles.len(),
        edges.len()
    )
    .unwrap();
    for ((p, n), t) in model.positions.iter().zip(&posed.normals).zip(&uv) {
        let p = (*p - c) * s;
        writeln!(
            f,
            "v {} {} {} {} {} {} {} {}",
            p.x,
            p.y,
            p.z,
            n.x,
            n.y,
            n.z,
            t.x,
            1.0 - t.y
        )
        .unwrap();
    }
    for t in &model.triangles {
        writeln!(f, "t {} {} {}", t[0], t[1], t[2]).unwrap();
    }
    for (a, b) in edges {
        writeln!(f, "e {a} {b}").unwrap();
    }
    let tex = mimic::render::testface::grain_rgba();
    std::fs::write(format!("{dir}/texture.rgba"), tex).unwrap();
}
