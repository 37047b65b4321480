//! The rotated square region of interest (ROI) the landmark model looks at:
//! its mapping between crop coordinates (0..n, x right, y down) and photo
//! pixels, its inverse, and the bilinear sampling of an n×n crop from the
//! full-resolution photo with pixels outside the photo black. Coordinates are
//! continuous (pixel i spans i..i + 1, its centre is i + 0.5) on both sides.
//! How an ROI is chosen is in `mesh.rs`.

use image::RgbImage;

/// A square of side `size` photo pixels centred on `center`, rotated by
/// `angle` radians (image y down: positive turns the crop's x axis towards
/// the photo's +y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Roi {
    pub center: [f64; 2],
    pub size: f64,
    pub angle: f64,
}

impl Roi {
    /// Crop coordinates of an `n`-pixel crop → photo pixels (one point; the
    /// code maps many with [`Roi::mapping`]).
    #[cfg(test)]
    pub fn to_photo(self, p: [f64; 2], n: usize) -> [f64; 2] {
        self.mapping(n)(p)
    }

    /// Crop coordinates of an `n`-pixel crop → photo pixels, the rotation
    /// computed once.
    pub fn mapping(self, n: usize) -> impl Fn([f64; 2]) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        let n = n as f64;
        move |p| {
            let u = p[0] / n - 0.5;
            let v = p[1] / n - 0.5;
            [
                self.center[0] + self.size * (u * c - v * s),
                self.center[1] + self.size * (u * s + v * c),
            ]
        }
    }

    /// Photo pixels → crop coordinates of an `n`-pixel crop (inverse of
    /// [`Roi::to_photo`]; the tests' check of the mapping).
    #[cfg(test)]
    pub fn to_crop(self, q: [f64; 2], n: usize) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        let dx = (q[0] - self.center[0]) / self.size;
        let dy = (q[1] - self.center[1]) / self.size;
        [
            (dx * c + dy * s + 0.5) * n as f64,
            (-dx * s + dy * c + 0.5) * n as f64,
        ]
    }

    /// Whether the ROI can be sampled (finite, positive size).
    pub fn is_valid(self) -> bool {
        self.center.iter().all(|v| v.is_finite())
            && self.angle.is_finite()
            && self.size.is_finite()
            && self.size > 0.0
    }
}

/// ⌊v⌋ for the finite values of crop coordinates (the baseline x86-64 target
/// has no rounding instruction, so `f64::floor` is a library call).
fn floor(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v {
        t - 1
    } else {
        t
    }
}

/// The `n`×`n` crop of `photo` under `roi`, bilinear, RGB interleaved row by
/// row, each channel divided by 255 (so 0..1); outside the photo is black.
pub(super) fn crop(photo: &RgbImage, roi: &Roi, n: usize) -> Vec<f32> {
    let (w, h) = (photo.width() as i64, photo.height() as i64);
    let raw = photo.as_raw();
    let pixel = |x: i64, y: i64| -> [f64; 3] {
        if x < 0 || y < 0 || x >= w || y >= h {
            return [0.0; 3];
        }
        let i = ((y * w + x) * 3) as usize;
        [raw[i] as f64, raw[i + 1] as f64, raw[i + 2] as f64]
    };
    let to_photo = roi.mapping(n);
    let mut out = Vec::with_capacity(n * n * 3);
    for j in 0..n {
        for i in 0..n {
            let [x, y] = to_photo([i as f64 + 0.5, j as f64 + 0.5]);
            let (x0, y0) = (floor(x - 0.5), floor(y - 0.5));
            let (fx, fy) = (x - 0.5 - x0 as f64, y - 0.5 - y0 as f64);
            let (p00, p01) = (pixel(x0, y0), pixel(x0 + 1, y0));
            let (p10, p11) = (pixel(x0, y0 + 1), pixel(x0 + 1, y0 + 1));
            for c in 0..3 {
                let v = p00[c] * ((1.0 - fx) * (1.0 - fy))
                    + p01[c] * (fx * (1.0 - fy))
                    + p10[c] * ((1.0 - fx) * fy)
                    + p11[c] * (fx * fy);
                out.push((v / 255.0) as f32);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;
    use std::f64::consts::FRAC_PI_2;

    fn at(crop: &[f32], n: usize, i: usize, j: usize) -> [f32; 3] {
        let k = (j * n + i) * 3;
        [crop[k], crop[k + 1], crop[k + 2]]
    }

    #[test]
    fn rotated_crop_puts_a_marked_pixel_where_the_mapping_says() {
        // A dark photo with one white pixel at (70, 40) (centre 70.5, 40.5).
        let mut photo = RgbImage::from_pixel(100, 80, Rgb([10, 10, 10]));
        photo.put_pixel(70, 40, Rgb([255, 255, 255]));
        // A quarter turn: the crop's +x runs along the photo's +y, its +y
        // along the photo's −x. Side 64 photo px in 64 crop px (1:1).
        let roi = Roi {
            center: [50.0, 40.0],
            size: 64.0,
            angle: FRAC_PI_2,
        };
        // 20.5 px right of the centre in the photo is 20.5 px up in the crop.
        let [i, j] = roi.to_crop([70.5, 40.5], 64);
        assert!(
            (i - 32.5).abs() < 1e-9 && (j - 11.5).abs() < 1e-9,
            "{i} {j}"
        );
        let c = crop(&photo, &roi, 64);
        assert!((at(&c, 64, 32, 11)[0] - 1.0).abs() < 1e-5);
        assert!((at(&c, 64, 33, 11)[0] - 10.0 / 255.0).abs() < 1e-5);
        assert!((at(&c, 64, 32, 12)[0] - 10.0 / 255.0).abs() < 1e-5);
        let brightest = (0..64 * 64)
            .max_by(|&a, &b| c[a * 3].total_cmp(&c[b * 3]))
            .unwrap();
        assert_eq!((brightest % 64, brightest / 64), (32, 11));
    }

    #[test]
    fn outside_the_photo_is_black_and_edges_blend() {
        let photo = RgbImage::from_pixel(10, 10, Rgb([255, 0, 0]));
        // Twice the photo, unrotated, centred on it: 20 photo px in 40 crop px,
        // so crop pixel i samples photo x = (i + 0.5) / 2 − 5.
        let roi = Roi {
            center: [5.0, 5.0],
            size: 20.0,
            angle: 0.0,
        };
        let c = crop(&photo, &roi, 40);
        assert_eq!(at(&c, 40, 0, 0), [0.0; 3]);
        assert_eq!(at(&c, 40, 20, 20), [1.0, 0.0, 0.0]);
        // x = −0.75 is black, −0.25 a quarter and 0.25 three quarters into the
        // first column (whose centre is x = 0.5).
        assert_eq!(at(&c, 40, 8, 20)[0], 0.0);
        assert!((at(&c, 40, 9, 20)[0] - 0.25).abs() < 1e-6);
        assert!((at(&c, 40, 10, 20)[0] - 0.75).abs() < 1e-6);
        assert_eq!(at(&c, 40, 11, 20)[0], 1.0);
    }

    #[test]
    fn to_crop_inverts_to_photo() {
        let roi = Roi {
            center: [612.3, 480.9],
            size: 377.0,
            angle: -0.31,
        };
        for p in [[0.0, 0.0], [96.0, 96.0], [191.5, 3.25], [-20.0, 250.0]] {
            let q = roi.to_photo(p, 192);
            let back = roi.to_crop(q, 192);
            assert!((back[0] - p[0]).abs() < 1e-9 && (back[1] - p[1]).abs() < 1e-9);
        }
        // The crop centre is the ROI centre; a corner is size/√2 from it.
        assert_eq!(roi.to_photo([96.0, 96.0], 192), roi.center);
        let q = roi.to_photo([0.0, 0.0], 192);
        let d = ((q[0] - roi.center[0]).powi(2) + (q[1] - roi.center[1]).powi(2)).sqrt();
        assert!((d - 377.0 / 2f64.sqrt()).abs() < 1e-9);
    }
}
