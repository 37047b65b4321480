//! Photo variants for encoder tests, made from the reference photos: scaled,
//! shifted and rotated copies on a canvas of the photo's own background
//! colour (with the same transform for truth points), JPEG re-encoding,
//! brightness changes, blur, side-by-side pairs.

use image::{Rgb, RgbImage};

/// A 2D affine map `p' = [a b; c d] p + [e f]`.
#[derive(Clone, Copy, Debug)]
pub struct Affine(pub [f32; 6]);

impl Affine {
    pub fn apply(&self, p: [f32; 2]) -> [f32; 2] {
        let m = self.0;
        [
            m[0] * p[0] + m[1] * p[1] + m[4],
            m[2] * p[0] + m[3] * p[1] + m[5],
        ]
    }

    pub fn inverse(&self) -> Affine {
        let [a, b, c, d, e, f] = self.0;
        let det = a * d - b * c;
        let (ia, ib, ic, id) = (d / det, -b / det, -c / det, a / det);
        Affine([ia, ib, ic, id, -(ia * e + ib * f), -(ic * e + id * f)])
    }

    /// Scale `s` and rotation `deg` about `center`, then a shift.
    pub fn similarity(center: [f32; 2], s: f32, deg: f32, shift: [f32; 2]) -> Affine {
        let (sn, c) = deg.to_radians().sin_cos();
        let (a, b, cc, d) = (s * c, -s * sn, s * sn, s * c);
        Affine([
            a,
            b,
            cc,
            d,
            center[0] - a * center[0] - b * center[1] + shift[0],
            center[1] - cc * center[0] - d * center[1] + shift[1],
        ])
    }
}

/// The mean colour of the photo's top rows (the studio background).
pub fn background(img: &RgbImage) -> Rgb<u8> {
    let mut s = [0u64; 3];
    let mut n = 0u64;
    for y in 0..(img.height() / 20).max(1) {
        for x in 0..img.width() {
            let p = img.get_pixel(x, y).0;
            for k in 0..3 {
                s[k] += u64::from(p[k]);
            }
            n += 1;
        }
    }
    Rgb(s.map(|v| (v / n.max(1)) as u8))
}

/// `src` warped by `map` (source pixel → output pixel) onto a `w` × `h`
/// canvas, bilinear, area-averaged first when shrinking by 2 or more. Canvas
/// pixels outside the source take `fill`, or with `None` the source's
/// nearest edge pixel (the background going on, as a wider shot would show).
pub fn warp(src: &RgbImage, map: Affine, w: u32, h: u32, fill: Option<Rgb<u8>>) -> RgbImage {
    let scale = (map.0[0] * map.0[3] - map.0[1] * map.0[2]).abs().sqrt();
    let (src, map) = if scale < 0.5 {
        let f = (1.0 / scale).floor() as u32;
        let small = image::imageops::resize(
            src,
            src.width() / f,
            src.height() / f,
            image::imageops::FilterType::Triangle,
        );
        let pre = Affine([1.0 / f as f32, 0.0, 0.0, 1.0 / f as f32, 0.0, 0.0]);
        (small, compose(map, pre.inverse()))
    } else {
        (src.clone(), map)
    };
    let inv = map.inverse();
    let mut out = RgbImage::from_pixel(w, h, fill.unwrap_or(Rgb([0, 0, 0])));
    let (mw, mh) = ((src.width() - 1) as f32, (src.height() - 1) as f32);
    for y in 0..h {
        for x in 0..w {
            let q = inv.apply([x as f32 + 0.5, y as f32 + 0.5]);
            let (mut qx, mut qy) = (q[0] - 0.5, q[1] - 0.5);
            if qx < 0.0 || qy < 0.0 || qx > mw || qy > mh {
                if fill.is_some() {
                    continue;
                }
                qx = qx.clamp(0.0, mw);
                qy = qy.clamp(0.0, mh);
            }
            let (x0, y0) = (qx.floor() as u32, qy.floor() as u32);
            let (x1, y1) = (
                (x0 + 1).min(src.width() - 1),
                (y0 + 1).min(src.height() - 1),
            );
            let (fx, fy) = (qx - x0 as f32, qy - y0 as f32);
            let px: [u8; 3] = std::array::from_fn(|k| {
                let v = |xx, yy| f32::from(src.get_pixel(xx, yy).0[k]);
                let t = v(x0, y0) * (1.0 - fx) + v(x1, y0) * fx;
                let b = v(x0, y1) * (1.0 - fx) + v(x1, y1) * fx;
                (t * (1.0 - fy) + b * fy).round() as u8
            });
            out.put_pixel(x, y, Rgb(px));
        }
    }
    out
}

/// `a` after `b`.
fn compose(a: Affine, b: Affine) -> Affine {
    let [a0, a1, a2, a3, a4, a5] = a.0;
    let [b0, b1, b2, b3, b4, b5] = b.0;
    Affine([
        a0 * b0 + a1 * b2,
        a0 * b1 + a1 * b3,
        a2 * b0 + a3 * b2,
        a2 * b1 + a3 * b3,
        a0 * b4 + a1 * b5 + a4,
        a2 * b4 + a3 * b5 + a5,
    ])
}

pub fn jpeg(img: &RgbImage, quality: u8) -> Vec<u8> {
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality)
        .encode_image(img)
        .unwrap();
    out
}

pub fn png(img: &RgbImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

pub fn brightness(img: &RgbImage, factor: f32) -> RgbImage {
    let mut out = img.clone();
    for p in out.pixels_mut() {
        for v in &mut p.0 {
            *v = (f32::from(*v) * factor).round().clamp(0.0, 255.0) as u8;
        }
    }
    out
}

/// Two photos side by side.
pub fn side_by_side(a: &RgbImage, b: &RgbImage) -> RgbImage {
    let h = a.height().max(b.height());
    let mut out = RgbImage::from_pixel(a.width() + b.width(), h, background(a));
    image::imageops::replace(&mut out, a, 0, 0);
    image::imageops::replace(&mut out, b, i64::from(a.width()), 0);
    out
}

pub fn decode(bytes: &[u8]) -> RgbImage {
    image::load_from_memory(bytes).unwrap().to_rgb8()
}
