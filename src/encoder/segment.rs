//! Head/background and skin segmentation on the working image.
//!
//! The background colour is estimated from the image border (top row and the
//! upper parts of the side columns, where a portrait shows no body); the
//! foreground is every pixel whose colour distance to it exceeds an Otsu threshold
//! of that distance (so light and dark backgrounds both work), cleaned to the
//! largest border-free region with holes filled. Skin is the YCbCr box of Chai &
//! Ngan (1999), Cb 77–127, Cr 133–173, restricted to the foreground. No feature
//! points are located here.

use super::numeric::{median, solve};
use super::raster::{otsu, Plane, Rgb};

/// A binary mask.
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    pub w: usize,
    pub h: usize,
    pub data: Vec<bool>,
}

impl Mask {
    pub fn new(w: usize, h: usize) -> Mask {
        Mask {
            w,
            h,
            data: vec![false; w * h],
        }
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> bool {
        self.data[y * self.w + x]
    }

    /// Value at a possibly out-of-range position (outside = false).
    #[inline]
    pub fn at(&self, x: isize, y: isize) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.w
            && (y as usize) < self.h
            && self.get(x as usize, y as usize)
    }

    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }

    /// Keeps only the largest 4-connected component.
    pub fn largest_component(&self) -> Mask {
        let mut label = vec![0u32; self.data.len()];
        let mut best = (0u32, 0usize);
        let mut next = 1u32;
        let mut stack = Vec::new();
        for start in 0..self.data.len() {
            if !self.data[start] || label[start] != 0 {
                continue;
            }
            let mut size = 0usize;
            label[start] = next;
            stack.push(start);
            while let Some(i) = stack.pop() {
                size += 1;
                let (x, y) = (i % self.w, i / self.w);
                let mut visit = |j: usize| {
                    if self.data[j] && label[j] == 0 {
                        label[j] = next;
                        stack.push(j);
                    }
                };
                if x > 0 {
                    visit(i - 1);
                }
                if x + 1 < self.w {
                    visit(i + 1);
                }
                if y > 0 {
                    visit(i - self.w);
                }
                if y + 1 < self.h {
                    visit(i + self.w);
                }
            }
            if size > best.1 {
                best = (next, size);
            }
            next += 1;
        }
        Mask {
            w: self.w,
            h: self.h,
            data: label.iter().map(|&l| l != 0 && l == best.0).collect(),
        }
    }

    /// Fills holes: every false pixel not 4-connected to the border becomes true.
    pub fn fill_holes(&self) -> Mask {
        let (w, h) = (self.w, self.h);
        // `out` starts as "foreground or not yet reached from the border"; the
        // flood from the border clears the background it reaches.
        let mut out = vec![true; self.data.len()];
        let mut stack = Vec::new();
        let seed = |i: usize, out: &mut [bool], stack: &mut Vec<usize>| {
            if !self.data[i] && out[i] {
                out[i] = false;
                stack.push(i);
            }
        };
        for x in 0..w {
            seed(x, &mut out, &mut stack);
            seed((h - 1) * w + x, &mut out, &mut stack);
        }
        for y in 0..h {
            seed(y * w, &mut out, &mut stack);
            seed(y * w + w - 1, &mut out, &mut stack);
        }
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            if x > 0 {
                seed(i - 1, &mut out, &mut stack);
            }
            if x + 1 < w {
                seed(i + 1, &mut out, &mut stack);
            }
            if y > 0 {
                seed(i - w, &mut out, &mut stack);
            }
            if y + 1 < h {
                seed(i + w, &mut out, &mut stack);
            }
        }
        Mask { w, h, data: out }
    }

    /// Majority filter over a (2r+1)² window: smooths ragged mask borders.
    pub fn majority(&self, r: usize) -> Mask {
        let p = Plane {
            w: self.w,
            h: self.h,
            data: self
                .data
                .iter()
                .map(|&b| if b { 1.0 } else { 0.0 })
                .collect(),
        }
        .box_blur(r);
        Mask {
            w: self.w,
            h: self.h,
            data: p.data.iter().map(|&v| v > 0.5).collect(),
        }
    }

    pub fn and(&self, other: &Mask) -> Mask {
        Mask {
            w: self.w,
            h: self.h,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(a, b)| *a && *b)
                .collect(),
        }
    }
}

/// Background colour and the colour-distance plane.
#[derive(Clone, Debug)]
pub struct Background {
    /// Background colour at mid-height (the model varies per row and column).
    pub colour: [f32; 3],
    /// Per-pixel Euclidean RGB distance to `colour`.
    pub distance: Plane,
    /// Threshold chosen on `distance`.
    pub threshold: f32,
    /// How uniform the border is: 95th percentile distance of border pixels to the model.
    pub border_spread: f32,
}

/// Quadratic-surface terms used by the background model, in unit coordinates.
fn terms(u: f64, v: f64) -> [f64; 6] {
    [1.0, u, v, u * u, v * v, u * v]
}

/// Estimates the background as a quadratic colour surface fitted to the image
/// border (top rows and the upper 60 % of both sides, where a portrait shows no
/// body), so vignetting and light gradients do not leak into the foreground. The
/// threshold is set from how far the border pixels stray from that model.
///
/// `right_side_rows` is the fraction of the right border known to be background
/// (0.6 for a frontal portrait; nearly all of it for a profile facing right,
/// whose body is at the left).
pub fn background(rgb: &Rgb, right_side_rows: f32) -> Background {
    let (w, h) = (rgb.w(), rgb.h());
    let band = (w / 100).max(2);
    let valid_rows = (h * 3 / 5).max(1);
    let right_rows = ((h as f32 * right_side_rows.clamp(0.0, 1.0)) as usize).clamp(1, h);
    let chans = [&rgb.r, &rgb.g, &rgb.b];
    let mut samples: Vec<(usize, usize)> = Vec::new();
    let step = (w.max(h) / 200).max(1);
    for x in (0..w).step_by(step) {
        for y in 0..band.min(h) {
            samples.push((x, y));
        }
    }
    for y in (0..valid_rows).step_by(step) {
        for k in 0..band.min(w) {
            samples.push((k, y));
        }
    }
    for y in (0..right_rows).step_by(step) {
        for k in 0..band.min(w) {
            samples.push((w - 1 - k, y));
        }
    }
    let unit = |x: usize, y: usize| (x as f64 / w as f64, y as f64 / h as f64);
    let mut coef = [[0.0f64; 6]; 3];
    // Two rounds: the second drops samples far from the first fit (hair or a
    // shoulder touching the border).
    let mut keep = vec![true; samples.len()];
    for round in 0..2 {
        for (c, plane) in chans.iter().enumerate() {
            let mut ata = vec![vec![0.0f64; 6]; 6];
            let mut atb = vec![0.0f64; 6];
            for (s, &(x, y)) in samples.iter().enumerate() {
                if !keep[s] {
                    continue;
                }
                let (u, v) = unit(x, y);
                let t = terms(u, v);
                let val = f64::from(plane.data[y * w + x]);
                for i in 0..6 {
                    atb[i] += t[i] * val;
                    for j in 0..6 {
                        ata[i][j] += t[i] * t[j];
                    }
                }
            }
            for (i, row) in ata.iter_mut().enumerate() {
                row[i] += 1e-6;
            }
            coef[c] = match solve(ata, atb) {
                Some(x) => [x[0], x[1], x[2], x[3], x[4], x[5]],
                None => [f64::from(plane.mean()), 0.0, 0.0, 0.0, 0.0, 0.0],
            };
        }
        if round == 0 {
            let mut d: Vec<f32> = samples
                .iter()
                .map(|&(x, y)| model_distance(rgb, &coef, x, y, w, h))
                .collect();
            let mut sorted = d.clone();
            let med = median(&mut sorted);
            for (k, dist) in d.iter_mut().enumerate() {
                keep[k] = *dist <= 3.0 * med + 6.0;
            }
        }
    }
    let mut distance = Plane::new(w, h);
    for y in 0..h {
        // Along a row the quadratic surface is a + b·u + c·u² in u = x / w.
        let v = y as f64 / h as f64;
        let row_poly = |k: &[f64; 6]| {
            [
                (k[0] + k[2] * v + k[4] * v * v) as f32,
                (k[1] + k[5] * v) as f32,
                k[3] as f32,
            ]
        };
        let polys = [row_poly(&coef[0]), row_poly(&coef[1]), row_poly(&coef[2])];
        let du = 1.0 / w as f32;
        let base = y * w;
        for x in 0..w {
            let u = x as f32 * du;
            let i = base + x;
            let mut d2 = 0.0f32;
            for (plane, p) in [&rgb.r, &rgb.g, &rgb.b].iter().zip(&polys) {
                let d = plane.data[i] - (p[0] + u * (p[1] + u * p[2]));
                d2 += d * d;
            }
            distance.data[i] = d2.sqrt();
        }
    }
    let mut border: Vec<f32> = samples
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(&(x, y), _)| distance.data[y * w + x])
        .collect();
    let border_spread = {
        let n = border.len();
        if n == 0 {
            0.0
        } else {
            let k = (n * 95 / 100).min(n - 1);
            border.select_nth_unstable_by(k, f32::total_cmp);
            border[k]
        }
    };
    let colour = {
        let t = terms(0.5, 0.3);
        let f = |c: usize| (0..6).map(|i| coef[c][i] * t[i]).sum::<f64>() as f32;
        [f(0), f(1), f(2)]
    };
    // The head differs from the background by more than the border's own 95th
    // percentile spread, and by a good part of the Otsu split between head and
    // background (shadows cast on the backdrop stay below 40 % of it).
    let hist = distance.histogram();
    let threshold = (0.4 * otsu(&hist))
        .min(45.0)
        .max(2.0 * border_spread + 10.0);
    Background {
        colour,
        distance,
        threshold,
        border_spread,
    }
}

fn model_distance(rgb: &Rgb, coef: &[[f64; 6]; 3], x: usize, y: usize, w: usize, h: usize) -> f32 {
    let t = terms(x as f64 / w as f64, y as f64 / h as f64);
    let i = y * w + x;
    let planes = [&rgb.r, &rgb.g, &rgb.b];
    let mut d2 = 0.0f32;
    for c in 0..3 {
        let m: f64 = (0..6).map(|k| coef[c][k] * t[k]).sum();
        let d = planes[c].data[i] - m as f32;
        d2 += d * d;
    }
    d2.sqrt()
}

/// Foreground (head and body) mask: distance above threshold, smoothed, largest
/// region, holes filled.
pub fn foreground(bg: &Background) -> Mask {
    let smooth = bg.distance.box_blur(1);
    let raw = Mask {
        w: smooth.w,
        h: smooth.h,
        data: smooth.data.iter().map(|&d| d > bg.threshold).collect(),
    };
    raw.majority(2).largest_component().fill_holes()
}

/// Skin by the Chai–Ngan YCbCr box, within `within`.
pub fn skin(rgb: &Rgb, within: &Mask) -> Mask {
    let cr = rgb.chroma_cr();
    let cb = rgb.chroma_cb();
    let mut m = Mask::new(rgb.w(), rgb.h());
    for i in 0..m.data.len() {
        let y = 0.299 * rgb.r.data[i] + 0.587 * rgb.g.data[i] + 0.114 * rgb.b.data[i];
        m.data[i] = within.data[i]
            && (133.0..=173.0).contains(&cr.data[i])
            && (77.0..=127.0).contains(&cb.data[i])
            && y > 30.0;
    }
    m.majority(1)
}
