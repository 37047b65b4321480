//! Dev tool: statistics of the procedural test head's projected triangles
//! (rows and pixel centres covered) at a frame size. Not part of the product.
use mimic::render::camera::ViewTransform;
use mimic::render::*;
fn main() {
    let size: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(256);
    let (model, posed) = testface::test_head(22, 20);
    let (lo, hi) = model.bounds();
    let view = ViewTransform::new(&Camera::default(), Framing::from_bounds(lo, hi), size, size);
    let p: Vec<_> = posed.positions.iter().map(|&v| view.project(v)).collect();
    let (mut rows, mut px, mut front, mut empty) = (0usize, 0usize, 0usize, 0usize);
    for t in &model.triangles {
        let [a, b, c] = t.map(|i| p[i as usize]);
        let area2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        front += (area2 < 0.0) as usize;
        let (y0, y1) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
        let r = ((y1 - 0.5).ceil() - (y0 - 0.5).ceil()).max(0.0) as usize;
        rows += r;
        px += (area2.abs() / 2.0).round() as usize;
        empty += (area2.abs() < 2.0) as usize;
    }
    println!(
        "{} tris, {front} front, {rows} rows, ~{px} px, {empty} under 1 px",
        model.triangles.len()
    );
}
