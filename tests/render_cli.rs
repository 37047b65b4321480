//! `mimic render` and `mimic bench render` through the binary, on the
//! built-in face: output formats and sizes, overlays, textures with and
//! without lights, and clear errors for bad arguments.

mod common;

use common::cli::{mimic, ok};
use std::path::PathBuf;

/// The pixels of `path` that are not the corner (background) colour.
fn face_pixels(path: &PathBuf) -> (image::RgbaImage, Vec<[u8; 4]>) {
    let img = image::open(path).unwrap().to_rgba8();
    let background = img.get_pixel(0, 0).0;
    let face = img
        .pixels()
        .map(|p| p.0)
        .filter(|p| *p != background)
        .collect();
    (img, face)
}

#[test]
fn renders_png_jpeg_and_raw_at_the_asked_size() {
    let png = tmp("face.png");
    ok(&mimic(&[
        "render",
        "--expression",
        "happiness",
        "--size",
        "96x64",
        "--out",
        png.to_str().unwrap(),
    ]));
    let (img, face) = face_pixels(&png);
    assert_eq!(img.dimensions(), (96, 64));
    assert!(
        face.len() > 96 * 64 / 5,
        "the face fills the frame: {}",
        face.len()
    );
    // The middle of the frame is face, not background.
    assert_ne!(img.get_pixel(48, 32).0, img.get_pixel(0, 0).0);

    let jpg = tmp("face.jpg");
    ok(&mimic(&[
        "render",
        "--mode",
        "wireframe",
        "--quality",
        "70",
        "--size",
        "80x80",
        "--out",
        jpg.to_str().unwrap(),
    ]));
    let bytes = std::fs::read(&jpg).unwrap();
    assert_eq!(&bytes[..2], &[0xff, 0xd8], "a JPEG");
    assert_eq!(image::load_from_memory(&bytes).unwrap().width(), 80);

    let raw = tmp("face.rgba");
    ok(&mimic(&[
        "render",
        "--size",
        "40x30",
        "--out",
        raw.to_str().unwrap(),
    ]));
    assert_eq!(std::fs::read(&raw).unwrap().len(), 40 * 30 * 4);
}

#[test]
fn overlays_draw_over_the_face() {
    let plain = tmp("plain.png");
    let overlaid = tmp("overlaid.png");
    let base = ["render", "--size", "128x128", "--yaw", "35"];
    ok(&mimic(
        &[&base[..], &["--out", plain.to_str().unwrap()]].concat(),
    ));
    ok(&mimic(
        &[
            &base[..],
            &["--muscle-overlay", "--wire-overlay"],
            &["--out", overlaid.to_str().unwrap()],
        ]
        .concat(),
    ));
    let a = image::open(&plain).unwrap().to_rgba8();
    let b = image::open(&overlaid).unwrap().to_rgba8();
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed > 500, "overlays changed {changed} pixels");
}

#[test]
fn unlit_textured_render_shows_the_texture_as_it_is() {
    let texture = tmp("solid.png");
    let colour = [190u8, 130, 90, 255];
    image::RgbaImage::from_pixel(32, 32, image::Rgba(colour))
        .save(&texture)
        .unwrap();
    let mut drawn = Vec::new();
    for unlit in [true, false] {
        let out = tmp(&format!("textured-{unlit}.png"));
        let mut args = vec![
            "render",
            "--mode",
            "textured",
            "--texture",
            texture.to_str().unwrap(),
            "--size",
            "96x96",
            "--out",
            out.to_str().unwrap(),
        ];
        if unlit {
            args.push("--unlit");
        }
        ok(&mimic(&args));
        drawn.push(face_pixels(&out).1);
    }
    // Unlit: every face pixel is the texel, except the eyes (their own colours).
    let unchanged = drawn[0].iter().filter(|p| **p == colour).count();
    assert!(
        unchanged as f64 > 0.9 * drawn[0].len() as f64,
        "{unchanged} of {} unlit pixels are the texel",
        drawn[0].len()
    );
    // Lit: shaded, so few pixels keep the texel's exact colour.
    let lit_unchanged = drawn[1].iter().filter(|p| **p == colour).count();
    assert!(
        lit_unchanged * 10 < drawn[1].len(),
        "{lit_unchanged} lit pixels unshaded"
    );
}

#[test]
fn bad_arguments_are_refused_with_a_reason() {
    let out = tmp("never.png");
    let cases: [(&[&str], &str); 3] = [
        (
            &["--mode", "cubist"],
            "[possible values: wireframe, flat, gouraud, textured]",
        ),
        (&["--size", "0x10"], "sides must be 1 to"),
        (
            &["--texture", "/nonexistent/skin.png", "--mode", "textured"],
            "skin.png",
        ),
    ];
    for (extra, reason) in cases {
        let args = [&["render", "--out", out.to_str().unwrap()], extra].concat();
        let o = mimic(&args);
        assert!(!o.status.success(), "{extra:?} was accepted");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains(reason), "{extra:?}: {stderr}");
    }
    assert!(!out.exists(), "no file written on error");
}

#[test]
fn bench_render_reports_frame_rates() {
    let stdout = ok(&mimic(&[
        "bench", "render", "--mode", "textured", "--unlit", "--size", "64x64", "--frames", "20",
        "--encode", "jpeg",
    ]));
    for line in ["render:", "encode:", "render+encode:"] {
        let l = stdout
            .lines()
            .find(|l| l.starts_with(line))
            .unwrap_or_else(|| panic!("no {line} line in {stdout}"));
        let ms: f64 = l.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!(ms > 0.0 && ms.is_finite(), "{l}");
        assert!(l.contains("frames/s"), "{l}");
    }
    assert!(stdout.contains("64x64, 20 frames"), "{stdout}");
}

fn tmp(name: &str) -> PathBuf {
    common::cli::tmp("render-cli", name)
}
