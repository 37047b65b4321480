//! Dev tool: decodes photos as the Rust side does (the `image` crate) and
//! writes them as PNG, so the Python reference
//! (`tools/measure/facemesh_golden.py`) sees exactly the same pixels: JPEG
//! decoders differ by a few levels, which moves profile landmarks by pixels.
//! Usage: `cargo run --release --example photo_png -- IN.jpg OUT.png ...`
//! (pairs). Not part of the product.
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() || args.len() % 2 != 0 {
        eprintln!("usage: photo_png IN OUT [IN OUT ...]");
        std::process::exit(2);
    }
    for pair in args.chunks_exact(2) {
        let img = image::open(&pair[0]).unwrap_or_else(|e| panic!("{}: {e}", pair[0]));
        img.into_rgb8()
            .save(&pair[1])
            .unwrap_or_else(|e| panic!("{}: {e}", pair[1]));
    }
}
