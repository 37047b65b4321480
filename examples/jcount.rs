//! Dev tool: encodes one 256² Gouraud frame of the test head N times as JPEG
//! q80, with the renderer's encoder (`ours`) or the `jpeg-encoder` crate
//! (`crate`), for instruction counting under valgrind. Not part of the product.
use mimic::render::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let which = a.get(2).map(String::as_str).unwrap_or("ours");
    let (model, posed) = testface::test_head(22, 20);
    let frame = Renderer::new(256, 256)
        .render(&model, &posed, &RenderOptions::default())
        .clone();
    let mut enc = FrameEncoder::new();
    let mut out = Vec::new();
    for _ in 0..n {
        let len = if which == "crate" {
            out.clear();
            let mut j = jpeg_encoder::Encoder::new(&mut out, 80);
            j.set_sampling_factor(jpeg_encoder::SamplingFactor::F_2_2);
            j.encode(&frame.rgba, 256, 256, jpeg_encoder::ColorType::Rgba)
                .unwrap();
            out.len()
        } else {
            enc.encode(&frame, ImageFormat::Jpeg { quality: 80 })
                .unwrap()
                .len()
        };
        std::hint::black_box(len);
    }
}
