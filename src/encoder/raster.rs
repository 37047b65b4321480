//! Raster basics of the thesis pipeline (§4.3): float image planes, grayscale by
//! eq. 4.7, Sobel gradients by eq. 4.9–4.10 (c = 2) and their magnitude, the 3×3
//! median filter, box smoothing, and thresholds chosen from each image's own
//! histogram (Otsu's between-class variance and percentiles) instead of the
//! thesis' fixed 85 and 40. No feature logic lives here.

/// One channel of floats, row-major, values usually 0..=255.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    pub w: usize,
    pub h: usize,
    pub data: Vec<f32>,
}

impl Plane {
    pub fn new(w: usize, h: usize) -> Plane {
        Plane {
            w,
            h,
            data: vec![0.0; w * h],
        }
    }

    /// Value at (x, y) with coordinates clamped to the image.
    #[inline]
    pub fn at(&self, x: isize, y: isize) -> f32 {
        let x = x.clamp(0, self.w as isize - 1) as usize;
        let y = y.clamp(0, self.h as isize - 1) as usize;
        self.data[y * self.w + x]
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> f32 {
        self.data[y * self.w + x]
    }

    /// Bilinear sample at a real position (clamped).
    pub fn sample(&self, x: f32, y: f32) -> f32 {
        let x0 = x.floor();
        let y0 = y.floor();
        let fx = x - x0;
        let fy = y - y0;
        let (xi, yi) = (x0 as isize, y0 as isize);
        let a = self.at(xi, yi) * (1.0 - fx) + self.at(xi + 1, yi) * fx;
        let b = self.at(xi, yi + 1) * (1.0 - fx) + self.at(xi + 1, yi + 1) * fx;
        a * (1.0 - fy) + b * fy
    }

    /// Mean over the clamped rectangle [x0, x1) × [y0, y1); 0 when empty.
    pub fn mean_rect(&self, x0: isize, y0: isize, x1: isize, y1: isize) -> f32 {
        let x0 = x0.clamp(0, self.w as isize) as usize;
        let x1 = x1.clamp(0, self.w as isize) as usize;
        let y0 = y0.clamp(0, self.h as isize) as usize;
        let y1 = y1.clamp(0, self.h as isize) as usize;
        if x1 <= x0 || y1 <= y0 {
            return 0.0;
        }
        let mut s = 0.0f64;
        for y in y0..y1 {
            for v in &self.data[y * self.w + x0..y * self.w + x1] {
                s += f64::from(*v);
            }
        }
        (s / ((x1 - x0) * (y1 - y0)) as f64) as f32
    }

    /// Separable box blur with radius `r` (window 2r+1), edges clamped.
    ///
    /// Both passes walk the image row by row (the vertical pass keeps one running
    /// sum per column), so memory is read in order.
    pub fn box_blur(&self, r: usize) -> Plane {
        if r == 0 || self.data.is_empty() {
            return self.clone();
        }
        let (w, h) = (self.w, self.h);
        let n = (2 * r + 1) as f32;
        let mut tmp = Plane::new(w, h);
        for (row, dst) in self.data.chunks_exact(w).zip(tmp.data.chunks_exact_mut(w)) {
            let clamp = |i: isize| row[i.clamp(0, w as isize - 1) as usize];
            let mut acc: f32 = (-(r as isize)..=r as isize).map(clamp).sum();
            // Columns whose add and drop samples are both inside the row need
            // no clamping.
            let lo = r.min(w);
            let hi = w.saturating_sub(r + 1).max(lo);
            for (x, d) in dst.iter_mut().enumerate().take(lo) {
                *d = acc / n;
                acc += clamp(x as isize + r as isize + 1) - clamp(x as isize - r as isize);
            }
            for x in lo..hi {
                dst[x] = acc / n;
                acc += row[x + r + 1] - row[x - r];
            }
            for (x, d) in dst.iter_mut().enumerate().skip(hi) {
                *d = acc / n;
                acc += clamp(x as isize + r as isize + 1) - clamp(x as isize - r as isize);
            }
        }
        let mut out = Plane::new(w, h);
        let row_at = |y: isize| {
            let y = y.clamp(0, h as isize - 1) as usize;
            &tmp.data[y * w..(y + 1) * w]
        };
        let mut acc = vec![0.0f32; w];
        for k in -(r as isize)..=r as isize {
            for (a, v) in acc.iter_mut().zip(row_at(k)) {
                *a += v;
            }
        }
        for (y, dst) in out.data.chunks_exact_mut(w).enumerate() {
            for (d, a) in dst.iter_mut().zip(&acc) {
                *d = a / n;
            }
            let add = row_at(y as isize + r as isize + 1);
            let sub = row_at(y as isize - r as isize);
            for ((a, p), m) in acc.iter_mut().zip(add).zip(sub) {
                *a += p - m;
            }
        }
        out
    }

    /// 3×3 median filter (thesis §4.3: removes dot-like noise from edge maps).
    pub fn median3(&self) -> Plane {
        let mut out = self.clone();
        if self.w < 3 || self.h < 3 {
            return out;
        }
        let mut win = [0.0f32; 9];
        for y in 1..self.h - 1 {
            for x in 1..self.w - 1 {
                let mut k = 0;
                for dy in 0..3 {
                    let base = (y + dy - 1) * self.w + x - 1;
                    win[k..k + 3].copy_from_slice(&self.data[base..base + 3]);
                    k += 3;
                }
                win.sort_unstable_by(f32::total_cmp);
                out.data[y * self.w + x] = win[4];
            }
        }
        out
    }

    /// Binary image: 255 where `value > t`, else 0 (the thesis' "peak" image).
    pub fn threshold(&self, t: f32) -> Plane {
        Plane {
            w: self.w,
            h: self.h,
            data: self
                .data
                .iter()
                .map(|&v| if v > t { 255.0 } else { 0.0 })
                .collect(),
        }
    }

    /// 256-bin histogram of values clamped to 0..=255.
    pub fn histogram(&self) -> [u32; 256] {
        let mut h = [0u32; 256];
        for &v in &self.data {
            h[v.clamp(0.0, 255.0) as usize] += 1;
        }
        h
    }

    /// Value below which `q` (0..1) of the pixels lie.
    pub fn percentile(&self, q: f32) -> f32 {
        let hist = self.histogram();
        let target = (q.clamp(0.0, 1.0) * self.data.len() as f32) as u64;
        let mut acc = 0u64;
        for (i, &c) in hist.iter().enumerate() {
            acc += u64::from(c);
            if acc > target {
                return i as f32;
            }
        }
        255.0
    }

    pub fn mean(&self) -> f32 {
        if self.data.is_empty() {
            return 0.0;
        }
        (self.data.iter().map(|&v| f64::from(v)).sum::<f64>() / self.data.len() as f64) as f32
    }
}

/// Otsu's threshold on a 256-bin histogram: the level maximising the
/// between-class variance. Replaces the thesis' fixed thresholds (85, 40), which
/// assume a dark background.
pub fn otsu(hist: &[u32; 256]) -> f32 {
    let total: f64 = hist.iter().map(|&c| f64::from(c)).sum();
    if total == 0.0 {
        return 128.0;
    }
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &c)| i as f64 * f64::from(c))
        .sum();
    let (mut w0, mut sum0, mut best, mut best_t) = (0.0f64, 0.0f64, -1.0f64, 128usize);
    for (t, &c) in hist.iter().enumerate() {
        w0 += f64::from(c);
        sum0 += t as f64 * f64::from(c);
        let w1 = total - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let m0 = sum0 / w0;
        let m1 = (sum_all - sum0) / w1;
        let between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if between > best {
            best = between;
            best_t = t;
        }
    }
    best_t as f32
}

/// Three colour planes.
#[derive(Clone, Debug)]
pub struct Rgb {
    pub r: Plane,
    pub g: Plane,
    pub b: Plane,
}

impl Rgb {
    pub fn new(w: usize, h: usize) -> Rgb {
        Rgb {
            r: Plane::new(w, h),
            g: Plane::new(w, h),
            b: Plane::new(w, h),
        }
    }

    pub fn w(&self) -> usize {
        self.r.w
    }

    pub fn h(&self) -> usize {
        self.r.h
    }

    /// Grayscale by thesis eq. 4.7: 0.212671 R + 0.715169 G + 0.072169 B.
    pub fn luminance(&self) -> Plane {
        let mut p = Plane::new(self.w(), self.h());
        for i in 0..p.data.len() {
            p.data[i] =
                0.212671 * self.r.data[i] + 0.715169 * self.g.data[i] + 0.072169 * self.b.data[i];
        }
        p
    }

    /// ITU-R BT.601 chroma Cr (red difference) of every pixel, 128-centred.
    pub fn chroma_cr(&self) -> Plane {
        let mut p = Plane::new(self.w(), self.h());
        for i in 0..p.data.len() {
            let (r, g, b) = (self.r.data[i], self.g.data[i], self.b.data[i]);
            p.data[i] = 128.0 + 0.5 * r - 0.418688 * g - 0.081312 * b;
        }
        p
    }

    /// ITU-R BT.601 chroma Cb (blue difference), 128-centred.
    pub fn chroma_cb(&self) -> Plane {
        let mut p = Plane::new(self.w(), self.h());
        for i in 0..p.data.len() {
            let (r, g, b) = (self.r.data[i], self.g.data[i], self.b.data[i]);
            p.data[i] = 128.0 - 0.168736 * r - 0.331264 * g + 0.5 * b;
        }
        p
    }

    /// A weighted sum of the BT.601 chromas, `128 + kr (Cr − 128) + kb (Cb −
    /// 128)`, in one pass (e.g. a colour direction along which two materials
    /// differ).
    pub fn chroma_mix(&self, kr: f32, kb: f32) -> Plane {
        let mut p = Plane::new(self.w(), self.h());
        for i in 0..p.data.len() {
            let (r, g, b) = (self.r.data[i], self.g.data[i], self.b.data[i]);
            let cr = 0.5 * r - 0.418688 * g - 0.081312 * b;
            let cb = -0.168736 * r - 0.331264 * g + 0.5 * b;
            p.data[i] = 128.0 + kr * cr + kb * cb;
        }
        p
    }
}

/// Sobel gradients (thesis eq. 4.9–4.10 with c = 2): returns (Sx, Sy, magnitude).
/// Sx is positive where the image gets brighter to the right, Sy where it gets
/// brighter downwards.
pub fn sobel(p: &Plane) -> (Plane, Plane, Plane) {
    let (w, h) = (p.w, p.h);
    let mut gx = Plane::new(w, h);
    let mut gy = Plane::new(w, h);
    let mut mag = Plane::new(w, h);
    const C: f32 = 2.0;
    let mut put = |x: usize, y: usize, sx: f32, sy: f32| {
        let i = y * w + x;
        gx.data[i] = sx;
        gy.data[i] = sy;
        mag.data[i] = (sx * sx + sy * sy).sqrt();
    };
    // Neighbour labels as in thesis fig. 4.6: a0 top-left, clockwise.
    let kernel = |a: [f32; 8]| {
        let sx = (a[2] + C * a[3] + a[4]) - (a[0] + C * a[7] + a[6]);
        let sy = (a[6] + C * a[5] + a[4]) - (a[0] + C * a[1] + a[2]);
        (sx, sy)
    };
    for y in 0..h {
        let interior_row = y > 0 && y + 1 < h;
        for x in 0..w {
            let a = if interior_row && x > 0 && x + 1 < w {
                let (up, mid, down) = ((y - 1) * w + x, y * w + x, (y + 1) * w + x);
                let d = &p.data;
                [
                    d[up - 1],
                    d[up],
                    d[up + 1],
                    d[mid + 1],
                    d[down + 1],
                    d[down],
                    d[down - 1],
                    d[mid - 1],
                ]
            } else {
                let (x, y) = (x as isize, y as isize);
                [
                    p.at(x - 1, y - 1),
                    p.at(x, y - 1),
                    p.at(x + 1, y - 1),
                    p.at(x + 1, y),
                    p.at(x + 1, y + 1),
                    p.at(x, y + 1),
                    p.at(x - 1, y + 1),
                    p.at(x - 1, y),
                ]
            };
            let (sx, sy) = kernel(a);
            put(x, y, sx, sy);
        }
    }
    (gx, gy, mag)
}

/// Edge map: 255 where the gradient magnitude exceeds `t`, median-filtered (§4.3).
pub fn edge_map(mag: &Plane, t: f32) -> Plane {
    mag.threshold(t).median3()
}
