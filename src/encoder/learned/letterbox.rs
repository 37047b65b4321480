//! Letterbox of a whole photo into the detector's small square input: the photo
//! is centred on a black square of side max(width, height) and that square is
//! resized with a bilinear (triangle) filter widened by the scale factor, in the
//! same 22-bit fixed-point arithmetic and horizontal-then-vertical order as
//! Pillow's `Image.resize(…, BILINEAR)`, so the result is byte-identical to the
//! Python reference's. It reads the `u8` photo directly (the black border is
//! never materialised). No normalisation or model code here.

use image::RgbImage;

/// Fixed-point precision of the filter weights (Pillow's `PRECISION_BITS`).
const PRECISION_BITS: u32 = 22;

/// Where the photo sits in its letterbox square.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Placement {
    /// Side of the square in photo pixels: max(width, height).
    pub side: u32,
    /// Photo origin inside the square: ((side − width) / 2, (side − height) / 2).
    pub offset: [u32; 2],
}

impl Placement {
    /// Square coordinates normalised to 0..1 → photo pixels.
    pub fn to_photo(self, p: [f32; 2]) -> [f32; 2] {
        let s = self.side as f32;
        [
            p[0] * s - self.offset[0] as f32,
            p[1] * s - self.offset[1] as f32,
        ]
    }
}

/// The filter taps of one output sample: input indices `start..start + weights.len()`.
#[derive(Debug)]
struct Taps {
    start: usize,
    weights: Vec<i32>,
}

/// Pillow's `precompute_coeffs` + `normalize_coeffs_8bpc` for a bilinear filter.
fn coefficients(in_size: usize, out_size: usize) -> Vec<Taps> {
    let scale = in_size as f64 / out_size as f64;
    let filterscale = scale.max(1.0);
    let support = filterscale;
    let ss = 1.0 / filterscale;
    (0..out_size)
        .map(|xx| {
            let center = (xx as f64 + 0.5) * scale;
            // `as` truncates towards zero like C's (int) cast.
            let xmin = ((center - support + 0.5) as i64).max(0);
            let xmax = ((center + support + 0.5) as i64).min(in_size as i64);
            let raw: Vec<f64> = (xmin..xmax)
                .map(|x| (1.0 - ((x as f64 - center + 0.5) * ss).abs()).max(0.0))
                .collect();
            let total: f64 = raw.iter().sum();
            let one = f64::from(1u32 << PRECISION_BITS);
            let weights = raw
                .iter()
                .map(|&w| {
                    let w = if total != 0.0 { w / total } else { w };
                    if w < 0.0 {
                        (-0.5 + w * one) as i32
                    } else {
                        (0.5 + w * one) as i32
                    }
                })
                .collect();
            Taps {
                start: xmin as usize,
                weights,
            }
        })
        .collect()
}

/// Fixed-point accumulator → byte (Pillow's `clip8`).
fn clip8(acc: i32) -> u8 {
    (acc >> PRECISION_BITS).clamp(0, 255) as u8
}

/// `taps` (over the square) restricted to the photo's `len` pixels at `offset`
/// in it: taps on the black border add nothing.
fn clipped(taps: &[Taps], offset: usize, len: usize) -> Vec<Taps> {
    taps.iter()
        .map(|t| {
            let lo = t.start.max(offset);
            let hi = (t.start + t.weights.len()).min(offset + len);
            if hi <= lo {
                return Taps {
                    start: 0,
                    weights: Vec::new(),
                };
            }
            Taps {
                start: lo - offset,
                weights: t.weights[lo - t.start..hi - t.start].to_vec(),
            }
        })
        .collect()
}

/// The photo letterboxed into an `n`×`n` RGB square (row-major, 3 bytes a
/// pixel) and where the photo sits in the square.
pub(super) fn letterbox(photo: &RgbImage, n: usize) -> (Vec<u8>, Placement) {
    let (w, h) = (photo.width() as usize, photo.height() as usize);
    let side = w.max(h);
    let (ox, oy) = ((side - w) / 2, (side - h) / 2);
    let taps = coefficients(side, n);
    let across = clipped(&taps, ox, w);
    let raw = photo.as_raw();
    // Sums fit in i32: the weights add up to 2^22 and pixels are < 2^8.
    let half = 1i32 << (PRECISION_BITS - 1);

    // Horizontal pass over the square's rows that the vertical pass reads;
    // border rows stay 0.
    let first = taps[0].start;
    let last = taps[n - 1].start + taps[n - 1].weights.len();
    let mut rows = vec![0u8; (last - first) * n * 3];
    for r in first.max(oy)..last.min(oy + h) {
        let src = &raw[(r - oy) * w * 3..(r - oy + 1) * w * 3];
        let dst = &mut rows[(r - first) * n * 3..(r - first + 1) * n * 3];
        for (out, t) in dst.chunks_exact_mut(3).zip(&across) {
            let px = &src[t.start * 3..(t.start + t.weights.len()) * 3];
            let mut acc = [half; 3];
            for (p, &k) in px.chunks_exact(3).zip(&t.weights) {
                acc[0] += i32::from(p[0]) * k;
                acc[1] += i32::from(p[1]) * k;
                acc[2] += i32::from(p[2]) * k;
            }
            for c in 0..3 {
                out[c] = clip8(acc[c]);
            }
        }
    }

    // Vertical pass.
    let mut out = vec![0u8; n * n * 3];
    let mut acc = vec![0i32; n * 3];
    for (yy, t) in taps.iter().enumerate() {
        acc.fill(half);
        for (i, &k) in t.weights.iter().enumerate() {
            let r = t.start + i - first;
            for (a, &v) in acc.iter_mut().zip(&rows[r * n * 3..(r + 1) * n * 3]) {
                *a += i32::from(v) * k;
            }
        }
        for (o, &a) in out[yy * n * 3..(yy + 1) * n * 3].iter_mut().zip(&acc) {
            *o = clip8(a);
        }
    }
    let placement = Placement {
        side: side as u32,
        offset: [ox as u32, oy as u32],
    };
    (out, placement)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    #[test]
    fn weights_sum_to_one_and_cover_the_input() {
        let taps = coefficients(1350, 128);
        assert_eq!(taps.len(), 128);
        for t in &taps {
            let sum: i64 = t.weights.iter().map(|&k| i64::from(k)).sum();
            assert!((sum - (1 << PRECISION_BITS)).abs() <= t.weights.len() as i64);
            assert!(t.start + t.weights.len() <= 1350);
        }
        assert_eq!(taps[0].start, 0);
        assert_eq!(taps[127].start + taps[127].weights.len(), 1350);
    }

    #[test]
    fn uniform_photo_stays_uniform_and_border_is_black() {
        // 400 wide, 200 high: rows 0..100 and 300..400 of the square are border.
        let photo = RgbImage::from_pixel(400, 200, Rgb([200, 100, 50]));
        let (sq, place) = letterbox(&photo, 128);
        assert_eq!(place.side, 400);
        assert_eq!(place.offset, [0, 100]);
        let px = |x: usize, y: usize| &sq[(y * 128 + x) * 3..(y * 128 + x) * 3 + 3];
        assert_eq!(px(64, 64), [200, 100, 50]);
        assert_eq!(px(5, 10), [0, 0, 0]);
        assert_eq!(px(100, 120), [0, 0, 0]);
        // The middle row of the photo's band is the photo's colour.
        assert_eq!(px(0, 50), [200, 100, 50]);
    }

    #[test]
    fn downscale_averages_a_checkerboard() {
        let photo = RgbImage::from_fn(256, 256, |x, y| {
            if (x + y) % 2 == 0 {
                Rgb([255, 255, 255])
            } else {
                Rgb([0, 0, 0])
            }
        });
        let (sq, _) = letterbox(&photo, 128);
        // Away from the edges (where the filter is cut and renormalised) every
        // output pixel is half white.
        for y in 1..127 {
            for &v in &sq[(y * 128 + 1) * 3..(y * 128 + 127) * 3] {
                assert!((127..=128).contains(&v), "{v} in row {y}");
            }
        }
    }

    #[test]
    fn letterbox_equals_resizing_the_padded_square() {
        // A wide and a tall photo with texture, against the same photo padded
        // by hand (where nothing is clipped).
        for (w, h) in [(301u32, 170u32), (150, 333)] {
            let photo = RgbImage::from_fn(w, h, |x, y| {
                Rgb([(x * 7 + y * 3) as u8, (x * y) as u8, (x ^ y) as u8])
            });
            let side = w.max(h);
            let (ox, oy) = ((side - w) / 2, (side - h) / 2);
            let mut padded = RgbImage::new(side, side);
            image::imageops::overlay(&mut padded, &photo, ox.into(), oy.into());
            let (a, place) = letterbox(&photo, 128);
            let (b, _) = letterbox(&padded, 128);
            assert_eq!(place.offset, [ox, oy]);
            assert!(a == b, "{w}×{h}");
        }
    }

    #[test]
    fn placement_maps_the_square_back_to_photo_pixels() {
        let place = Placement {
            side: 400,
            offset: [0, 100],
        };
        assert_eq!(place.to_photo([0.5, 0.5]), [200.0, 100.0]);
        assert_eq!(place.to_photo([0.0, 0.25]), [0.0, 0.0]);
    }
}
