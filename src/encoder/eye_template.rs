//! Yuille's deformable eye template (thesis §4.2.2, eq. 4.5–4.6), simplified to
//! a grid search: an iris circle (centre x_c, radius r) drawn to the dark
//! valley, and two parabolas of half-width b, heights a (upper) and c (lower)
//! about the eye centre x_e at the eye-line angle θ, drawn to the lid lines.
//! Energy = −(valley inside the iris) − (lid-line darkness and edges along both
//! parabolas) + internal terms keeping x_e near x_c and b near 2.6 r (the
//! thesis' "width about 4 iris radii" for a half-open eye). Returns the corners,
//! lid apexes and the pupil centre, in image coordinates.

use super::raster::Plane;

/// Result of fitting the template to one eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeFit {
    pub pupil: [f32; 2],
    pub iris_radius: f32,
    /// Corner toward the image's left / right.
    pub corner_left: [f32; 2],
    pub corner_right: [f32; 2],
    pub upper_lid: [f32; 2],
    pub lower_lid: [f32; 2],
    /// Normalised fit quality in [0, 1].
    pub quality: f32,
}

/// A list of pixel offsets from a centre.
type Offsets = Vec<(isize, isize)>;

/// Pixel offsets whose distance from the centre lies in [r0, r1].
fn annulus(r0: f32, r1: f32) -> Offsets {
    let rr = r1.ceil() as isize;
    let mut v = Vec::new();
    for dy in -rr..=rr {
        for dx in -rr..=rr {
            let d = ((dx * dx + dy * dy) as f32).sqrt();
            if d >= r0 && d <= r1 {
                v.push((dx, dy));
            }
        }
    }
    v
}

/// Mean of `p` over `offsets` around the pixel containing `c` (0 when empty).
fn mean_at(p: &Plane, c: [f32; 2], offsets: &[(isize, isize)]) -> f32 {
    if offsets.is_empty() {
        return 0.0;
    }
    let (cx, cy) = (c[0] as isize, c[1] as isize);
    let s: f32 = offsets.iter().map(|&(dx, dy)| p.at(cx + dx, cy + dy)).sum();
    s / offsets.len() as f32
}

/// Weight of the sclera-contrast term in the iris energy.
const SCLERA_WEIGHT: f32 = 0.3;

/// Refines a pupil estimate: the circle (centre within ±`search` px, radius in
/// 0.75–1.2 × `r_guess`) whose inside is darkest relative to the ring around it.
pub fn fit_iris(gray: &Plane, guess: [f32; 2], r_guess: f32, search: f32) -> ([f32; 2], f32, f32) {
    let radii: Vec<(f32, Offsets, Offsets)> = (0..4)
        .map(|k| {
            let r = r_guess * (0.75 + 0.15 * k as f32);
            (r, annulus(0.0, r), annulus(r * 1.15, r * 1.6))
        })
        .collect();
    // Sclera: an iris has white of the eye on both sides along the eye line
    // (lid shadows and brows do not); the duller side counts.
    let sclera_disk = annulus(0.0, (0.35 * r_guess).max(1.0));
    let energy = |c: [f32; 2], inner: &[(isize, isize)], ring: &[(isize, isize)], r: f32| {
        let dark = mean_at(gray, c, inner);
        let side = |s: f32| mean_at(gray, [c[0] + s * 1.9 * r, c[1]], &sclera_disk);
        let sclera = side(-1.0).min(side(1.0));
        dark - mean_at(gray, c, ring) - SCLERA_WEIGHT * (sclera - dark).max(0.0)
    };
    let mut best = (f32::MAX, guess, 0usize);
    let s = search.max(1.0) as isize;
    let step = ((s as f32) / 6.0).max(1.0) as isize;
    let mut dy = -s;
    while dy <= s {
        let mut dx = -s;
        while dx <= s {
            let c = [guess[0] + dx as f32, guess[1] + dy as f32];
            for (k, (r, inner, ring)) in radii.iter().enumerate() {
                let e = energy(c, inner, ring, *r);
                if e < best.0 {
                    best = (e, c, k);
                }
            }
            dx += step;
        }
        dy += step;
    }
    // Second, finer pass around the coarse optimum.
    let coarse = best;
    let (r, inner, ring) = &radii[coarse.2];
    for dy in -step..=step {
        for dx in -step..=step {
            let c = [coarse.1[0] + dx as f32, coarse.1[1] + dy as f32];
            let e = energy(c, inner, ring, *r);
            if e < best.0 {
                best = (e, c, coarse.2);
            }
        }
    }
    (best.1, radii[best.2].0, -best.0)
}

/// Fits the lid parabolas around a known iris. `valley` is a plane that is
/// large on dark lines (e.g. local mean minus gray), `edges` the Sobel magnitude;
/// `theta` the eye-line angle in radians.
pub fn fit_lids(valley: &Plane, edges: &Plane, pupil: [f32; 2], r: f32, theta: f32) -> EyeFit {
    let e1 = [theta.cos(), theta.sin()];
    let e2 = [-theta.sin(), theta.cos()];
    let at = |xe: [f32; 2], x1: f32, x2: f32| {
        [
            xe[0] + x1 * e1[0] + x2 * e2[0],
            xe[1] + x1 * e1[1] + x2 * e2[1],
        ]
    };
    let edge_norm = (edges.mean() * 4.0).max(100.0);
    let valley_norm = 20.0;
    // The iris' own rim is the strongest edge around; lid samples on it are
    // ignored so the parabolas lock onto the lids and corners instead.
    let outside_iris =
        |q: [f32; 2]| ((q[0] - pupil[0]).powi(2) + (q[1] - pupil[1]).powi(2)).sqrt() > 1.35 * r;
    let mut best = (f32::MAX, [0.0f32; 4], pupil);
    for (ti, si) in (-3..=3).flat_map(|t| (0..4).map(move |s| (t, s))) {
        let t = ti as f32 * 0.2 * r;
        // The eye's corner line may sit below the pupil centre (the upper lid
        // covers more of the iris than the lower one), by up to 0.75 r (the
        // inner corners lie lowest; 1.0 r is never chosen).
        let xe = at(pupil, t, si as f32 * 0.25 * r);
        for bi in 0..9 {
            let b = r * (1.7 + 0.2 * bi as f32);
            // Mean lid response along the parabola x2 = h (1 − x1²/b²) (up is
            // −e2), skipping samples on the iris rim.
            let along = |h: f32| {
                let n = 24;
                let mut sum = 0.0;
                for k in 0..=n {
                    let x1 = -b + 2.0 * b * k as f32 / n as f32;
                    let q = at(xe, x1, h * (1.0 - x1 * x1 / (b * b)));
                    if !outside_iris(q) {
                        continue;
                    }
                    sum += valley.sample(q[0], q[1]) / valley_norm
                        + 0.5 * edges.sample(q[0], q[1]) / edge_norm;
                }
                sum / (n + 1) as f32
            };
            // The energy is separable in the lid heights: the best upper (a)
            // and lower (c) parabolas are found independently.
            let best_of = |heights: &mut dyn Iterator<Item = f32>| {
                heights
                    .map(|h| (h, along(h)))
                    .fold(
                        (0.0f32, f32::MIN),
                        |acc, x| if x.1 > acc.1 { x } else { acc },
                    )
            };
            let (a, up) = best_of(&mut (0..6).map(|ai| r * (0.5 + 0.16 * ai as f32)).map(|a| -a));
            let (c, lo) = best_of(&mut (0..5).map(|ci| r * (0.3 + 0.15 * ci as f32)));
            let a = -a;
            let internal = 0.3 * ((b / r - 2.6) / 0.8).powi(2) + 0.3 * (t / r).powi(2);
            let e = -(up + 0.6 * lo) + 0.15 * internal;
            if e < best.0 {
                best = (e, [t, b, a, c], xe);
            }
        }
    }
    let [_, b, a, c] = best.1;
    let xe = best.2;
    let p_minus = at(xe, -b, 0.0);
    let p_plus = at(xe, b, 0.0);
    let (corner_left, corner_right) = if p_minus[0] <= p_plus[0] {
        (p_minus, p_plus)
    } else {
        (p_plus, p_minus)
    };
    EyeFit {
        pupil,
        iris_radius: r,
        corner_left,
        corner_right,
        upper_lid: at(xe, 0.0, -a),
        lower_lid: at(xe, 0.0, c),
        quality: (-best.0).clamp(0.0, 1.0),
    }
}
