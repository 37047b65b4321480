//! Burt–Adelson multiresolution spline (Burt & Adelson, "A multiresolution
//! spline with application to image mosaics", ACM ToG 2(4), 1983), the seam
//! hiding the thesis cites for two-photo face textures (§6.1.1, after Lee &
//! Magnenat-Thalmann): Gaussian pyramids by REDUCE (5-tap binomial blur then
//! subsampling), Laplacian pyramids as the difference to the EXPANDed next
//! level, per-level blending with the Gaussian pyramid of the mask, and the
//! collapse. Works on linear RGB float images; does no colour management.

/// An RGB float image, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    pub width: usize,
    pub height: usize,
    pub data: Vec<[f32; 3]>,
}

const KERNEL: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];

impl Plane {
    pub fn new(width: usize, height: usize) -> Plane {
        Plane {
            width,
            height,
            data: vec![[0.0; 3]; width * height],
        }
    }

    pub fn get(&self, x: isize, y: isize) -> [f32; 3] {
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.data[y * self.width + x]
    }

    /// Bilinear sample at texel coordinates (texel centres at integers),
    /// clamped to the edge.
    pub fn bilinear(&self, x: f32, y: f32) -> [f32; 3] {
        let (x0, y0) = (x.floor(), y.floor());
        let (tx, ty) = (x - x0, y - y0);
        let (xi, yi) = (x0 as isize, y0 as isize);
        let (a, b) = (self.get(xi, yi), self.get(xi + 1, yi));
        let (c, d) = (self.get(xi, yi + 1), self.get(xi + 1, yi + 1));
        [0, 1, 2].map(|k| {
            let top = a[k] + (b[k] - a[k]) * tx;
            let bottom = c[k] + (d[k] - c[k]) * tx;
            top + (bottom - top) * ty
        })
    }

    fn blur(&self) -> Plane {
        let mut tmp = Plane::new(self.width, self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                let mut s = [0.0; 3];
                for (k, w) in KERNEL.iter().enumerate() {
                    let p = self.get(x as isize + k as isize - 2, y as isize);
                    for c in 0..3 {
                        s[c] += w * p[c];
                    }
                }
                tmp.data[y * self.width + x] = s;
            }
        }
        let mut out = Plane::new(self.width, self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                let mut s = [0.0; 3];
                for (k, w) in KERNEL.iter().enumerate() {
                    let p = tmp.get(x as isize, y as isize + k as isize - 2);
                    for c in 0..3 {
                        s[c] += w * p[c];
                    }
                }
                out.data[y * self.width + x] = s;
            }
        }
        out
    }

    /// REDUCE: blur, keep every second pixel.
    pub fn reduce(&self) -> Plane {
        let b = self.blur();
        let (w, h) = (self.width.div_ceil(2), self.height.div_ceil(2));
        let mut out = Plane::new(w, h);
        for y in 0..h {
            for x in 0..w {
                out.data[y * w + x] = b.get(2 * x as isize, 2 * y as isize);
            }
        }
        out
    }

    /// EXPAND to `width × height`: bilinear upsampling then the binomial
    /// blur, which together interpolate like Burt–Adelson's EXPAND.
    pub fn expand(&self, width: usize, height: usize) -> Plane {
        let mut out = Plane::new(width, height);
        for y in 0..height {
            let fy = (y as f32 * 0.5).min(self.height as f32 - 1.0);
            let (y0, ty) = (fy.floor() as isize, fy.fract());
            for x in 0..width {
                let fx = (x as f32 * 0.5).min(self.width as f32 - 1.0);
                let (x0, tx) = (fx.floor() as isize, fx.fract());
                let (a, b) = (self.get(x0, y0), self.get(x0 + 1, y0));
                let (c, d) = (self.get(x0, y0 + 1), self.get(x0 + 1, y0 + 1));
                let mut p = [0.0; 3];
                for k in 0..3 {
                    let top = a[k] + (b[k] - a[k]) * tx;
                    let bot = c[k] + (d[k] - c[k]) * tx;
                    p[k] = top + (bot - top) * ty;
                }
                out.data[y * width + x] = p;
            }
        }
        out
    }

    fn zip(&self, other: &Plane, f: impl Fn(f32, f32) -> f32) -> Plane {
        let data = self
            .data
            .iter()
            .zip(&other.data)
            .map(|(a, b)| [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2])])
            .collect();
        Plane {
            width: self.width,
            height: self.height,
            data,
        }
    }
}

/// The Gaussian pyramid, finest first, down to about 8 pixels.
pub fn gaussian_pyramid(img: &Plane, levels: usize) -> Vec<Plane> {
    let mut out = vec![img.clone()];
    while out.len() < levels {
        let last = out.last().expect("non-empty");
        if last.width <= 8 || last.height <= 8 {
            break;
        }
        out.push(last.reduce());
    }
    out
}

/// The Laplacian pyramid: band-pass levels plus the coarsest Gaussian level.
pub fn laplacian_pyramid(img: &Plane, levels: usize) -> Vec<Plane> {
    let g = gaussian_pyramid(img, levels);
    let mut out = Vec::with_capacity(g.len());
    for i in 0..g.len() - 1 {
        let up = g[i + 1].expand(g[i].width, g[i].height);
        out.push(g[i].zip(&up, |a, b| a - b));
    }
    out.push(g[g.len() - 1].clone());
    out
}

/// Sums a Laplacian pyramid back into an image.
pub fn collapse(pyr: &[Plane]) -> Plane {
    let mut img = pyr[pyr.len() - 1].clone();
    for level in pyr[..pyr.len() - 1].iter().rev() {
        img = level.zip(&img.expand(level.width, level.height), |a, b| a + b);
    }
    img
}

/// Blends `a` (where `mask` is 1) and `b` (where 0) with the multiresolution
/// spline: each frequency band is joined over a transition as wide as that
/// band's wavelength, which hides a lighting seam without blurring detail.
pub fn multiresolution_blend(a: &Plane, b: &Plane, mask: &Plane, levels: usize) -> Plane {
    let la = laplacian_pyramid(a, levels);
    let lb = laplacian_pyramid(b, levels);
    let gm = gaussian_pyramid(mask, levels);
    let joined: Vec<Plane> = la
        .iter()
        .zip(&lb)
        .zip(&gm)
        .map(|((pa, pb), m)| {
            let data = pa
                .data
                .iter()
                .zip(&pb.data)
                .zip(&m.data)
                .map(|((x, y), w)| {
                    let w = w[0];
                    [
                        x[0] * w + y[0] * (1.0 - w),
                        x[1] * w + y[1] * (1.0 - w),
                        x[2] * w + y[2] * (1.0 - w),
                    ]
                })
                .collect();
            Plane {
                width: pa.width,
                height: pa.height,
                data,
            }
        })
        .collect();
    collapse(&joined)
}

/// Fills the texels that are not `valid` from the valid ones (push–pull):
/// a pyramid of validity-weighted means is built up to one texel, then each
/// level's gaps are filled from the level above, so a hole takes the colours
/// round it, smoothly, however large it is. Valid texels are kept as they are.
/// With no valid texel at all the plane is set to mid-grey.
pub fn fill_from_valid(plane: &mut Plane, valid: &[bool]) {
    let weights: Vec<f32> = valid.iter().map(|v| if *v { 1.0 } else { 0.0 }).collect();
    // Push: levels 1, 2, … of validity-weighted means, up to one texel.
    let mut levels = vec![push_level(plane, &weights)];
    while levels
        .last()
        .is_some_and(|(p, _)| p.width > 1 || p.height > 1)
    {
        let (p, w) = levels.last().expect("a level");
        levels.push(push_level(p, w));
    }
    if let Some((top, w)) = levels.last_mut().filter(|(_, w)| w[0] <= 0.0) {
        top.data[0] = [0.5; 3];
        w[0] = 1.0;
    }
    // Pull: each level's gaps from the (filled) level above, down to the plane.
    for l in (0..levels.len() - 1).rev() {
        let (lower, upper) = levels.split_at_mut(l + 1);
        let (cur, w) = &mut lower[l];
        pull_level(cur, w, &upper[0].0);
    }
    let mut base_weights = weights;
    pull_level(plane, &mut base_weights, &levels[0].0);
}

/// Fills the texels of `cur` whose weight is below 1 from `parent` (half
/// the size), bilinearly, in proportion to the missing weight.
fn pull_level(cur: &mut Plane, w: &mut [f32], parent: &Plane) {
    for y in 0..cur.height {
        for x in 0..cur.width {
            let i = y * cur.width + x;
            let wi = w[i].min(1.0);
            if wi >= 1.0 {
                continue;
            }
            let from = parent.bilinear((x as f32 + 0.5) * 0.5 - 0.5, (y as f32 + 0.5) * 0.5 - 0.5);
            let c = cur.data[i];
            cur.data[i] = [0, 1, 2].map(|k| c[k] * wi + from[k] * (1.0 - wi));
            w[i] = 1.0;
        }
    }
}

/// One push step: 2×2 blocks, colours averaged by weight, weights summed
/// (capped at 1).
fn push_level(p: &Plane, w: &[f32]) -> (Plane, Vec<f32>) {
    let (nw, nh) = (p.width.div_ceil(2), p.height.div_ceil(2));
    let mut out = Plane::new(nw, nh);
    let mut ow = vec![0.0f32; nw * nh];
    for y in 0..nh {
        for x in 0..nw {
            let (mut s, mut k) = ([0.0f32; 3], 0.0f32);
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (xx, yy) = (2 * x + dx, 2 * y + dy);
                if xx < p.width && yy < p.height {
                    let j = yy * p.width + xx;
                    let c = p.data[j];
                    for ch in 0..3 {
                        s[ch] += c[ch] * w[j];
                    }
                    k += w[j];
                }
            }
            let i = y * nw + x;
            if k > 0.0 {
                out.data[i] = s.map(|v| v / k);
            }
            ow[i] = k.min(1.0);
        }
    }
    (out, ow)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> Plane {
        let mut p = Plane::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let v = ((x * 7 + y * 13) % 17) as f32 / 17.0;
                p.data[y * w + x] = [v, 1.0 - v, 0.5 * v];
            }
        }
        p
    }

    #[test]
    fn holes_take_the_colours_round_them_and_valid_texels_stay() {
        let (w, h) = (64, 48);
        let mut p = Plane::new(w, h);
        let mut valid = vec![false; w * h];
        for y in 0..h {
            for x in 0..w {
                // Valid: a red left band and a blue right band; a hole between.
                if x < 16 {
                    p.data[y * w + x] = [1.0, 0.0, 0.0];
                    valid[y * w + x] = true;
                } else if x >= 48 {
                    p.data[y * w + x] = [0.0, 0.0, 1.0];
                    valid[y * w + x] = true;
                }
            }
        }
        fill_from_valid(&mut p, &valid);
        assert_eq!(p.get(3, 5), [1.0, 0.0, 0.0]);
        assert_eq!(p.get(60, 5), [0.0, 0.0, 1.0]);
        let near_red = p.get(17, 20);
        let near_blue = p.get(46, 20);
        assert!(near_red[0] > 0.6 && near_red[2] < 0.4, "{near_red:?}");
        assert!(near_blue[2] > 0.6 && near_blue[0] < 0.4, "{near_blue:?}");
        for c in p.data.iter().flatten() {
            assert!((0.0..=1.0).contains(c));
        }
        let mut none = Plane::new(4, 4);
        fill_from_valid(&mut none, &[false; 16]);
        assert_eq!(none.get(2, 2), [0.5; 3]);
    }

    #[test]
    fn a_laplacian_pyramid_collapses_back_to_its_image() {
        let img = ramp(37, 23);
        let back = collapse(&laplacian_pyramid(&img, 6));
        for (a, b) in img.data.iter().zip(&back.data) {
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn the_spline_hides_a_step_but_keeps_each_side_far_from_the_seam() {
        let (w, h) = (128, 64);
        let mut a = Plane::new(w, h);
        let mut b = Plane::new(w, h);
        let mut mask = Plane::new(w, h);
        for y in 0..h {
            for x in 0..w {
                a.data[y * w + x] = [0.8; 3];
                b.data[y * w + x] = [0.2; 3];
                mask.data[y * w + x] = [if x < w / 2 { 1.0 } else { 0.0 }; 3];
            }
        }
        let out = multiresolution_blend(&a, &b, &mask, 6);
        assert!((out.get(1, 8)[0] - 0.8).abs() < 0.05);
        assert!((out.get(126, 8)[0] - 0.2).abs() < 0.05);
        // The step is spread out: no jump bigger than a fraction of it.
        let max_jump = (1..w)
            .map(|x| (out.get(x as isize, 8)[0] - out.get(x as isize - 1, 8)[0]).abs())
            .fold(0.0, f32::max);
        assert!(max_jump < 0.1, "largest step {max_jump}");
    }
}
