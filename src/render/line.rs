//! Anti-aliased 2D drawing into an RGBA buffer: Xiaolin Wu's lines (two
//! pixels per step across the line, weighted by distance) with optional depth
//! testing against the frame's depth buffer, and filled anti-aliased discs.
//!
//! Why not tiny-skia here (it was a dependency and was removed unused): it has
//! no depth buffer (hidden lines need one), its paths allocate, stroking the
//! ~1,400 edges of a face costs 16–18× a Bresenham pass (render-anchors
//! RESULTS.md §3), and it draws no text, so the overlay labels would need our
//! own glyphs ([`super::font`]) anyway. Wu's algorithm gives the same
//! one-pixel anti-aliased look for a small fraction of that.

use super::raster::floor_fast;

/// A colour to draw with: linear 0–255 per channel, and opacity 0–1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ink {
    pub rgb: [f32; 3],
    pub alpha: f32,
}

impl Ink {
    pub fn rgba(c: [u8; 4]) -> Ink {
        Ink {
            rgb: [c[0] as f32, c[1] as f32, c[2] as f32],
            alpha: c[3] as f32 / 255.0,
        }
    }
}

/// Where lines go: colour buffer, and a depth buffer with its frame epoch
/// (see `raster::Target`) when they are depth tested.
pub(crate) struct Canvas<'a> {
    pub rgba: &'a mut [u8],
    pub depth: Option<(&'a [u32], u32)>,
    pub width: usize,
    pub height: usize,
}

impl Canvas<'_> {
    /// Blends `ink` over pixel (x, y) with coverage `cov`, if inside and (when
    /// testing depth) `q` is not behind the depth buffer.
    #[inline]
    fn plot(&mut self, x: i32, y: i32, cov: f32, q: f32, ink: &Ink) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            return;
        }
        let i = y as usize * self.width + x as usize;
        if let Some((depth, epoch)) = self.depth {
            if (q as u32 | epoch) < depth[i] {
                return;
            }
        }
        let a = (cov * ink.alpha).clamp(0.0, 1.0);
        let px = &mut self.rgba[i * 4..i * 4 + 3];
        for (c, s) in px.iter_mut().zip(ink.rgb) {
            let d = *c as f32;
            *c = (d + (s - d) * a + 0.5) as u8;
        }
    }

    /// A 1-pixel anti-aliased line from `a` to `b` (pixel coordinates, centres
    /// at +0.5) with depth `qa`→`qb` and colour `ia`→`ib` interpolated along it.
    pub fn line(&mut self, a: [f32; 2], b: [f32; 2], qa: f32, qb: f32, ia: &Ink, ib: &Ink) {
        // Work in coordinates where pixel centres are integers.
        let (mut x0, mut y0) = (a[0] - 0.5, a[1] - 0.5);
        let (mut x1, mut y1) = (b[0] - 0.5, b[1] - 0.5);
        if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
            return;
        }
        // Skip lines wholly outside the canvas (and keep loops bounded).
        let (w, h) = (self.width as f32, self.height as f32);
        if (x0 < -1.0 && x1 < -1.0)
            || (y0 < -1.0 && y1 < -1.0)
            || (x0 > w && x1 > w)
            || (y0 > h && y1 > h)
        {
            return;
        }
        let lim = 4.0 * (w + h);
        if x0.abs().max(x1.abs()).max(y0.abs()).max(y1.abs()) > lim {
            return;
        }
        let steep = (y1 - y0).abs() > (x1 - x0).abs();
        if steep {
            std::mem::swap(&mut x0, &mut y0);
            std::mem::swap(&mut x1, &mut y1);
        }
        let (mut qa, mut qb, mut ia, mut ib) = (qa, qb, *ia, *ib);
        if x0 > x1 {
            std::mem::swap(&mut x0, &mut x1);
            std::mem::swap(&mut y0, &mut y1);
            std::mem::swap(&mut qa, &mut qb);
            std::mem::swap(&mut ia, &mut ib);
        }
        let dx = x1 - x0;
        let gradient = if dx < 1e-6 { 0.0 } else { (y1 - y0) / dx };
        let xs = floor_fast(x0 + 0.5) as i32;
        let xe = floor_fast(x1 + 0.5) as i32;
        let span = (xe - xs).max(1) as f32;
        for (k, x) in (xs..=xe).enumerate() {
            let t = (k as f32 / span).min(1.0);
            // End caps get the fraction of the pixel the segment covers.
            let mut cover = 1.0;
            if x == xs {
                cover = (xs as f32 + 0.5 - x0).clamp(0.0, 1.0);
            }
            if x == xe {
                cover = cover.min((x1 - (xe as f32 - 0.5)).clamp(0.0, 1.0));
            }
            if xs == xe {
                cover = dx.clamp(0.0, 1.0);
            }
            let y = y0 + gradient * (x as f32 - x0);
            let yf = floor_fast(y);
            let frac = y - yf;
            let q = qa + (qb - qa) * t;
            let ink = Ink {
                rgb: [
                    ia.rgb[0] + (ib.rgb[0] - ia.rgb[0]) * t,
                    ia.rgb[1] + (ib.rgb[1] - ia.rgb[1]) * t,
                    ia.rgb[2] + (ib.rgb[2] - ia.rgb[2]) * t,
                ],
                alpha: ia.alpha + (ib.alpha - ia.alpha) * t,
            };
            let yi = yf as i32;
            if steep {
                self.plot(yi, x, (1.0 - frac) * cover, q, &ink);
                self.plot(yi + 1, x, frac * cover, q, &ink);
            } else {
                self.plot(x, yi, (1.0 - frac) * cover, q, &ink);
                self.plot(x, yi + 1, frac * cover, q, &ink);
            }
        }
    }

    /// A filled anti-aliased disc (no depth test).
    pub fn disc(&mut self, c: [f32; 2], radius: f32, ink: &Ink) {
        if !(c[0].is_finite() && c[1].is_finite() && radius.is_finite()) || radius <= 0.0 {
            return;
        }
        let r = radius + 1.0;
        let x0 = (c[0] - r).floor().max(0.0) as i32;
        let y0 = (c[1] - r).floor().max(0.0) as i32;
        let x1 = ((c[0] + r).ceil() as i32).min(self.width as i32 - 1);
        let y1 = ((c[1] + r).ceil() as i32).min(self.height as i32 - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let dx = x as f32 + 0.5 - c[0];
                let dy = y as f32 + 0.5 - c[1];
                let cov = (radius + 0.5 - (dx * dx + dy * dy).sqrt()).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.plot(x, y, cov, f32::INFINITY, ink);
                }
            }
        }
    }

    /// Fills a rectangle (no depth test), e.g. a label's backing.
    pub fn rect(&mut self, x: i32, y: i32, w: i32, h: i32, ink: &Ink) {
        for yy in y.max(0)..(y + h).min(self.height as i32) {
            for xx in x.max(0)..(x + w).min(self.width as i32) {
                self.plot(xx, yy, 1.0, f32::INFINITY, ink);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horizontal_line_on_pixel_centres_is_solid_and_one_pixel_wide() {
        let mut rgba = vec![0u8; 10 * 5 * 4];
        let mut c = Canvas {
            rgba: &mut rgba,
            depth: None,
            width: 10,
            height: 5,
        };
        let white = Ink::rgba([255; 4]);
        c.line([1.5, 2.5], [8.5, 2.5], 0.0, 0.0, &white, &white);
        for x in 2..8 {
            assert_eq!(rgba[(2 * 10 + x) * 4], 255);
            assert_eq!(rgba[(10 + x) * 4], 0);
            assert_eq!(rgba[(3 * 10 + x) * 4], 0);
        }
    }

    #[test]
    fn depth_test_hides_line_behind_surface() {
        let mut rgba = vec![0u8; 10 * 5 * 4];
        let depth = vec![7u32 << 24 | 1000; 50];
        let mut c = Canvas {
            rgba: &mut rgba,
            depth: Some((&depth, 7 << 24)),
            width: 10,
            height: 5,
        };
        let white = Ink::rgba([255; 4]);
        c.line([0.5, 2.5], [9.5, 2.5], 999.0, 999.0, &white, &white);
        assert!(c.rgba.iter().all(|&b| b == 0));
        c.line([0.5, 2.5], [9.5, 2.5], 1001.0, 1001.0, &white, &white);
        assert_eq!(rgba[(2 * 10 + 5) * 4], 255);
    }

    #[test]
    fn offscreen_and_nan_lines_are_ignored() {
        let mut rgba = vec![0u8; 4 * 4 * 4];
        let mut c = Canvas {
            rgba: &mut rgba,
            depth: None,
            width: 4,
            height: 4,
        };
        let w = Ink::rgba([255; 4]);
        c.line([f32::NAN, 0.0], [1.0, 1.0], 0.0, 0.0, &w, &w);
        c.line([-1e9, 0.0], [1e9, 1.0], 0.0, 0.0, &w, &w);
        c.disc([1e30, 0.0], 3.0, &w);
        assert!(rgba.iter().all(|&b| b == 0));
    }
}
