//! The renderer's own JPEG encoder: its files decode (with the `image`
//! crate's decoder) to the frame they came from, uniform frames and blocks
//! (the constant-block shortcut) decode to their colour, odd sizes and noisy
//! content survive, and quality trades size for fidelity.

use mimic::render::jpeg::JpegEncoder;
use mimic::render::{testface, FrameEncoder, ImageFormat, RenderOptions, Renderer};

fn encode(rgba: &[u8], w: u16, h: u16, quality: u8) -> Vec<u8> {
    let mut out = Vec::new();
    JpegEncoder::new().encode(rgba, w, h, quality, &mut out);
    out
}

fn decode(jpeg: &[u8]) -> image::RgbaImage {
    image::load_from_memory_with_format(jpeg, image::ImageFormat::Jpeg)
        .expect("valid JPEG")
        .to_rgba8()
}

/// Peak signal-to-noise ratio over the RGB channels, dB.
fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let (mut se, mut n) = (0.0f64, 0usize);
    for (p, q) in a.chunks(4).zip(b.chunks(4)) {
        for k in 0..3 {
            let d = p[k] as f64 - q[k] as f64;
            se += d * d;
            n += 1;
        }
    }
    10.0 * (255.0f64 * 255.0 / (se / n as f64).max(1e-9)).log10()
}

fn face_frame(side: u32) -> Vec<u8> {
    let (model, posed) = testface::test_head(22, 20);
    let mut r = Renderer::new(side, side);
    r.render(&model, &posed, &RenderOptions::default())
        .rgba
        .clone()
}

#[test]
fn a_rendered_face_decodes_close_to_the_frame() {
    let frame = face_frame(256);
    for (quality, min_db) in [(50u8, 33.0), (80, 36.0), (95, 40.0)] {
        let jpg = encode(&frame, 256, 256, quality);
        let back = decode(&jpg);
        assert_eq!(back.dimensions(), (256, 256));
        let db = psnr(back.as_raw(), &frame);
        assert!(db >= min_db, "q{quality}: {db:.1} dB, {} bytes", jpg.len());
    }
    // The frame encoder uses it for ImageFormat::Jpeg.
    let f = mimic::render::Frame {
        width: 256,
        height: 256,
        rgba: frame.clone(),
    };
    let mut enc = FrameEncoder::new();
    let via_frame_encoder = enc.encode(&f, ImageFormat::Jpeg { quality: 80 }).unwrap();
    assert_eq!(via_frame_encoder, &encode(&frame, 256, 256, 80)[..]);
}

#[test]
fn uniform_frames_decode_to_their_colour_at_any_size() {
    for (w, h) in [(1u16, 1u16), (16, 16), (37, 19), (100, 3)] {
        for colour in [
            [0u8, 0, 0, 255],
            [255, 255, 255, 255],
            [34, 36, 44, 255],
            [250, 10, 128, 255],
        ] {
            let rgba = colour.repeat(w as usize * h as usize);
            let back = decode(&encode(&rgba, w, h, 80));
            assert_eq!(back.dimensions(), (w as u32, h as u32));
            for p in back.pixels() {
                for k in 0..3 {
                    let d = (p[k] as i32 - colour[k] as i32).abs();
                    assert!(d <= 3, "{w}x{h} {colour:?} decoded as {p:?}");
                }
            }
        }
    }
}

#[test]
fn uniform_blocks_beside_detailed_ones_keep_both() {
    // Left half flat background, right half a gradient, with a boundary
    // inside an MCU (x = 24): constant 8×8 luma blocks next to DCT-coded ones.
    let (w, h) = (64usize, 48usize);
    let mut rgba = Vec::with_capacity(w * h * 4);
    for y in 0..h {
        for x in 0..w {
            if x < 24 {
                rgba.extend_from_slice(&[34, 36, 44, 255]);
            } else {
                rgba.extend_from_slice(&[(x * 4) as u8, (y * 5) as u8, 200, 255]);
            }
        }
    }
    let back = decode(&encode(&rgba, w as u16, h as u16, 90));
    assert!(psnr(back.as_raw(), &rgba) > 32.0);
    // Well inside the flat part the colour is exact to rounding.
    for y in 0..h {
        for x in 0..14 {
            let p = back.get_pixel(x as u32, y as u32);
            assert!(
                (p[0] as i32 - 34).abs() <= 2 && (p[2] as i32 - 44).abs() <= 2,
                "{x},{y} {p:?}"
            );
        }
    }
}

#[test]
fn noise_survives_high_quality_and_quality_trades_size() {
    // Noise gives large coefficients in every category and many 0xFF bytes
    // in the entropy-coded data (which must be stuffed).
    let (w, h) = (48u16, 40u16);
    let mut seed = 0x9e37_79b9u32;
    let rgba: Vec<u8> = (0..w as usize * h as usize * 4)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed >> 24) as u8
        })
        .collect();
    let q100 = encode(&rgba, w, h, 100);
    let back = decode(&q100);
    // 4:2:0 loses half the chroma resolution of pure noise; luma stays.
    let luma = |p: &[u8]| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64;
    let err: f64 = back
        .as_raw()
        .chunks(4)
        .zip(rgba.chunks(4))
        .map(|(a, b)| (luma(a) - luma(b)).abs())
        .sum::<f64>()
        / (w as f64 * h as f64);
    assert!(err < 3.0, "mean luma error {err:.2}");
    let frame = face_frame(128);
    let sizes: Vec<usize> = [30u8, 80, 95]
        .iter()
        .map(|&q| encode(&frame, 128, 128, q).len())
        .collect();
    assert!(sizes[0] < sizes[1] && sizes[1] < sizes[2], "{sizes:?}");
}
