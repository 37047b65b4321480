//! A square window of a photo resampled into a working image: centre,
//! side and rotation, so the image-analysis steps see
//! every face at the same size and upright, whatever the photo's framing
//! (a left-facing profile is mirrored before, by the caller). Points found in the window map back into
//! the photo exactly ([`Window::to_photo`]). Pixels outside the photo repeat
//! its nearest edge, or, when a background colour is given, take it beside
//! the photo (left and right; above and below, hair and body go on). It
//! finds no feature.

use image::RgbImage;

use super::intake::{self, WorkImage};

/// Where a window lies in the photo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Window centre in photo pixels.
    pub center: [f32; 2],
    /// Side in photo pixels.
    pub side: f32,
    /// Rotation in radians: the window's x axis is the photo's turned by it.
    pub angle: f32,
    /// Side in working pixels.
    pub size: u32,
}

impl Window {
    /// Photo pixels per working pixel.
    pub fn scale(&self) -> f32 {
        self.side / self.size as f32
    }

    /// Working-image coordinates → photo coordinates (continuous, pixel
    /// centres at +0.5 in both).
    pub fn to_photo(&self, p: [f32; 2]) -> [f32; 2] {
        let s = self.scale();
        let half = self.size as f32 / 2.0;
        let u = (p[0] + 0.5 - half) * s;
        let v = (p[1] + 0.5 - half) * s;
        let (c, sn) = (self.angle.cos(), self.angle.sin());
        [
            self.center[0] + c * u - sn * v - 0.5,
            self.center[1] + sn * u + c * v - 0.5,
        ]
    }

    /// Photo coordinates → working-image coordinates.
    pub fn to_work(&self, p: [f32; 2]) -> [f32; 2] {
        let (dx, dy) = (p[0] + 0.5 - self.center[0], p[1] + 0.5 - self.center[1]);
        let (c, sn) = (self.angle.cos(), self.angle.sin());
        let u = c * dx + sn * dy;
        let v = -sn * dx + c * dy;
        let s = self.scale();
        let half = self.size as f32 / 2.0;
        [u / s + half - 0.5, v / s + half - 0.5]
    }

    /// The window's pixels, bilinear from the photo (area-averaged first
    /// when the window shrinks the photo by 2 or more).
    pub fn sample(&self, photo: &RgbImage) -> RgbImage {
        self.sample_with(photo, None)
    }

    /// [`Window::sample`], with pixels beyond the photo's left and right
    /// edges (and level with it) set to `background` when it is given.
    pub fn sample_with(&self, photo: &RgbImage, background: Option<[u8; 3]>) -> RgbImage {
        let shrink = self.scale().floor().max(1.0) as u32;
        let reduced;
        let (src, pre) = if shrink >= 2 {
            reduced = box_reduce(photo, shrink);
            (&reduced, shrink as f32)
        } else {
            (photo, 1.0)
        };
        let n = self.size;
        let (w, h) = (photo.width() as f32, photo.height() as f32);
        let mut out = RgbImage::new(n, n);
        for y in 0..n {
            for x in 0..n {
                let p = self.to_photo([x as f32, y as f32]);
                let beside = p[0] < -0.5 || p[0] > w - 0.5;
                let px = match background {
                    Some(bg) if beside && (-0.5..=h - 0.5).contains(&p[1]) => bg,
                    _ => bilinear(src, [(p[0] + 0.5) / pre - 0.5, (p[1] + 0.5) / pre - 0.5]),
                };
                out.put_pixel(x, y, image::Rgb(px));
            }
        }
        out
    }

    /// The working planes of the window.
    pub fn work_image(&self, photo: &RgbImage) -> WorkImage {
        intake::from_rgb8(&self.sample(photo), self.size)
    }

    /// [`Window::work_image`] from [`Window::sample_with`].
    pub fn work_image_with(&self, photo: &RgbImage, background: Option<[u8; 3]>) -> WorkImage {
        intake::from_rgb8(&self.sample_with(photo, background), self.size)
    }
}

/// Per-channel median of column `x` of the photo.
pub fn column_median(img: &RgbImage, x: u32) -> [u8; 3] {
    let mut ch: [Vec<u8>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for y in 0..img.height() {
        let p = img.get_pixel(x.min(img.width() - 1), y).0;
        for k in 0..3 {
            ch[k].push(p[k]);
        }
    }
    ch.map(|mut v| {
        let m = v.len() / 2;
        *v.select_nth_unstable(m).1
    })
}

fn bilinear(img: &RgbImage, p: [f32; 2]) -> [u8; 3] {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let x0 = p[0].floor();
    let y0 = p[1].floor();
    let (fx, fy) = (p[0] - x0, p[1] - y0);
    let at = |x: i64, y: i64| {
        img.get_pixel(x.clamp(0, w - 1) as u32, y.clamp(0, h - 1) as u32)
            .0
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let (a, b, c, d) = (
        at(x0, y0),
        at(x0 + 1, y0),
        at(x0, y0 + 1),
        at(x0 + 1, y0 + 1),
    );
    let mut out = [0u8; 3];
    for k in 0..3 {
        let top = f32::from(a[k]) * (1.0 - fx) + f32::from(b[k]) * fx;
        let bottom = f32::from(c[k]) * (1.0 - fx) + f32::from(d[k]) * fx;
        out[k] = (top * (1.0 - fy) + bottom * fy).round().clamp(0.0, 255.0) as u8;
    }
    out
}

/// Mean of each `f` × `f` block (the last partial blocks are dropped).
fn box_reduce(img: &RgbImage, f: u32) -> RgbImage {
    let (w, h) = ((img.width() / f).max(1), (img.height() / f).max(1));
    let mut out = RgbImage::new(w, h);
    let norm = 1.0 / (f * f) as f32;
    for y in 0..h {
        for x in 0..w {
            let mut s = [0u32; 3];
            for dy in 0..f {
                for dx in 0..f {
                    let px = img
                        .get_pixel(
                            (x * f + dx).min(img.width() - 1),
                            (y * f + dy).min(img.height() - 1),
                        )
                        .0;
                    for k in 0..3 {
                        s[k] += u32::from(px[k]);
                    }
                }
            }
            out.put_pixel(x, y, image::Rgb(s.map(|v| (v as f32 * norm).round() as u8)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_go_there_and_back() {
        let w = Window {
            center: [400.0, 300.0],
            side: 500.0,
            angle: 0.35,
            size: 250,
        };
        for p in [[0.0, 0.0], [120.5, 33.0], [249.0, 249.0]] {
            let q = w.to_work(w.to_photo(p));
            assert!(
                (q[0] - p[0]).abs() < 1e-3 && (q[1] - p[1]).abs() < 1e-3,
                "{p:?} {q:?}"
            );
        }
    }

    #[test]
    fn a_marked_pixel_lands_where_the_mapping_says() {
        let mut photo = RgbImage::from_pixel(300, 200, image::Rgb([10, 10, 10]));
        for y in 118..123 {
            for x in 78..83 {
                photo.put_pixel(x, y, image::Rgb([250, 250, 250]));
            }
        }
        let w = Window {
            center: [150.0, 100.0],
            side: 200.0,
            angle: -0.5,
            size: 200,
        };
        let img = w.sample(&photo);
        let q = w.to_work([80.0, 120.0]);
        let px = img.get_pixel(q[0].round() as u32, q[1].round() as u32).0;
        assert!(px[0] > 200, "{px:?} at {q:?}");
    }
}

/// How a view's working image maps to its photo: the thesis path's integer
/// box reduction of the whole photo, or a [`Window`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WorkMap {
    Reduced { factor: u32 },
    Window(Window),
}

impl WorkMap {
    pub fn to_photo(&self, p: [f32; 2]) -> [f32; 2] {
        match self {
            WorkMap::Reduced { factor } => {
                let f = (*factor).max(1) as f32;
                [(p[0] + 0.5) * f - 0.5, (p[1] + 0.5) * f - 0.5]
            }
            WorkMap::Window(w) => w.to_photo(p),
        }
    }

    pub fn to_work(&self, p: [f32; 2]) -> [f32; 2] {
        match self {
            WorkMap::Reduced { factor } => {
                let f = (*factor).max(1) as f32;
                [(p[0] + 0.5) / f - 0.5, (p[1] + 0.5) / f - 0.5]
            }
            WorkMap::Window(w) => w.to_work(p),
        }
    }
}
