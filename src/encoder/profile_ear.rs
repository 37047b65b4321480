//! The ear in the profile photo (10.2 ear top, 10.6 lobe bottom) by a
//! deformable template in the spirit of thesis §4.2.2: a tilted ellipse of the
//! ear's proportions whose back, top and bottom arcs should lie on the ear's
//! rim. Each candidate (centre, size, backward tilt) is scored by how well the
//! image gradient lines up with the ellipse normal along those arcs (normal
//! component minus tangential component, so hair texture with its random
//! gradient directions scores about zero while the helix's contour against
//! hair or neck scores high). The front arc is left out: in front of the ear
//! the tragus and cheek give no clean contour. Sizes are fractions of the
//! README's length unit `l` (9.12–2.1): an adult ear is about half of it tall.
//! Knows nothing about the rest of the profile.

use mimic_proto::FeatureId;

use super::raster::{sobel, Plane};

/// Half width and half height of the ear ellipse at scale 1, in units of `l`.
const HALF_WIDTH: f32 = 0.15;
const HALF_HEIGHT: f32 = 0.26;
/// Relative sizes tried (ears vary by about ±12 % against `l`).
const SCALES: [f32; 5] = [0.88, 0.94, 1.0, 1.06, 1.12];
/// Backward tilts tried (radians; the top of the ear leans towards the back
/// of the head).
const TILTS: [f32; 5] = [0.0, 0.15, 0.3, 0.45, 0.6];
/// Search window of the ellipse centre relative to 9.12, in units of `l`
/// (x negative = behind the bridge).
const CENTRE_X: (f32, f32) = (-1.2, -0.75);
const CENTRE_Y: (f32, f32) = (-0.1, 0.5);
/// Contour samples over the whole ellipse; those facing forward are skipped.
const SAMPLES: usize = 64;
/// Samples with cos(angle) at or above this (the front arc) are not scored.
const FRONT_ARC_COS: f32 = 0.3;

/// The fitted ear: top and lobe-bottom points (working pixels) and the
/// alignment score relative to the mean gradient magnitude around it (≈ 0 for
/// no contour; 1–3 on the rims of the London set's ears).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EarFit {
    pub top: [f32; 2],
    pub bottom: [f32; 2],
    pub strength: f32,
}

/// Fits the ear template behind the nose bridge `bridge` (9.12) with length
/// unit `l` (pixels). Returns None when the search window leaves the image.
pub fn fit(gray: &Plane, bridge: [f32; 2], l: f32) -> Option<EarFit> {
    let (w, h) = (gray.w as f32, gray.h as f32);
    let x0 = (bridge[0] + CENTRE_X.0 * l).max(0.0);
    let x1 = (bridge[0] + CENTRE_X.1 * l).min(w - 1.0);
    let y0 = (bridge[1] + CENTRE_Y.0 * l).max(0.0);
    let y1 = (bridge[1] + CENTRE_Y.1 * l).min(h - 1.0);
    if l < 20.0 || x1 < x0 || y1 < y0 {
        return None;
    }
    // Gradients of a crop that holds every candidate ellipse (the blur's
    // border effects stay in the margin), so the inner loop indexes directly.
    let reach = HALF_HEIGHT.max(HALF_WIDTH) * SCALES[SCALES.len() - 1] * l;
    let blur_r = (0.01 * l).max(1.0) as usize;
    let margin = reach.ceil() as isize + blur_r as isize + 2;
    let (ox, oy) = (x0 as isize - margin, y0 as isize - margin);
    let cw = (x1 as isize + margin + 1 - ox) as usize;
    let ch = (y1 as isize + margin + 1 - oy) as usize;
    let mut crop = Plane::new(cw, ch);
    for (y, row) in crop.data.chunks_exact_mut(cw).enumerate() {
        for (x, v) in row.iter_mut().enumerate() {
            *v = gray.at(ox + x as isize, oy + y as isize);
        }
    }
    let (gx, gy, mag) = sobel(&crop.box_blur(blur_r));
    let grad: Vec<[f32; 2]> = gx
        .data
        .iter()
        .zip(&gy.data)
        .map(|(&u, &v)| [u, v])
        .collect();
    let step = (0.01 * l).round().max(1.0) as usize;
    let (cx0, cx1) = ((x0 as isize - ox) as usize, (x1 as isize - ox) as usize);
    let (cy0, cy1) = ((y0 as isize - oy) as usize, (y1 as isize - oy) as usize);
    let mut best: Option<(f32, [usize; 2], f32, f32)> = None;
    for &scale in &SCALES {
        for &tilt in &TILTS {
            let arc = contour(l * scale, tilt);
            // Sample positions as index offsets from the centre pixel.
            let offsets: Vec<isize> = arc
                .iter()
                .map(|s| s.offset[1].round() as isize * cw as isize + s.offset[0].round() as isize)
                .collect();
            let norm = 1.0 / arc.len() as f32;
            for cy in (cy0..=cy1).step_by(step) {
                for cx in (cx0..=cx1).step_by(step) {
                    let centre = (cy * cw + cx) as isize;
                    let mut sum = 0.0;
                    for (s, &off) in arc.iter().zip(&offsets) {
                        let [u, v] = grad[(centre + off) as usize];
                        let along = (u * s.normal[0] + v * s.normal[1]).abs();
                        let across = (u * s.normal[1] - v * s.normal[0]).abs();
                        sum += along - across;
                    }
                    let score = sum * norm;
                    if best.is_none_or(|b| score > b.0) {
                        best = Some((score, [cx, cy], scale, tilt));
                    }
                }
            }
        }
    }
    let (score, [bx, by], scale, tilt) = best?;
    let r = (0.15 * l) as isize;
    let local = mag
        .mean_rect(
            bx as isize - r,
            by as isize - r,
            bx as isize + r,
            by as isize + r,
        )
        .max(1.0);
    let centre = [(bx as isize + ox) as f32, (by as isize + oy) as f32];
    let (a, b) = (HALF_WIDTH * l * scale, HALF_HEIGHT * l * scale);
    // Extremes in y of the tilted ellipse, found by dense sampling.
    let mut top = [centre[0], f32::MAX];
    let mut bottom = [centre[0], f32::MIN];
    for k in 0..360 {
        let t = (k as f32).to_radians();
        let p = rotate([a * t.cos(), b * t.sin()], tilt);
        let q = [centre[0] + p[0], centre[1] + p[1]];
        if q[1] < top[1] {
            top = q;
        }
        if q[1] > bottom[1] {
            bottom = q;
        }
    }
    Some(EarFit {
        top,
        bottom,
        strength: score / local,
    })
}

/// Below this template strength the ear is placed by proportion instead.
const MIN_STRENGTH: f32 = 0.5;

/// 10.2 and 10.6 with confidences: from the template when its rim is clear,
/// else by the mean adult proportions from 9.12 (low confidence).
pub fn place(gray: &Plane, bridge: [f32; 2], l: f32) -> [(FeatureId, [f32; 2], f32); 2] {
    let (top, bottom) = (FeatureId::of(10, 2), FeatureId::of(10, 6));
    match fit(gray, bridge, l) {
        Some(e) if e.strength >= MIN_STRENGTH => {
            let c = (0.25 + 0.2 * e.strength).min(0.75);
            [(top, e.top, c), (bottom, e.bottom, c)]
        }
        _ => [
            (top, [bridge[0] - 1.04 * l, bridge[1] - 0.08 * l], 0.15),
            (bottom, [bridge[0] - 0.91 * l, bridge[1] + 0.42 * l], 0.15),
        ],
    }
}

/// One contour sample: offset from the centre and unit outward normal.
struct ArcSample {
    offset: [f32; 2],
    normal: [f32; 2],
}

/// Rotates an offset so that the top (negative y) moves towards −x by `tilt`.
fn rotate(p: [f32; 2], tilt: f32) -> [f32; 2] {
    let (s, c) = tilt.sin_cos();
    [p[0] * c + p[1] * s, -p[0] * s + p[1] * c]
}

/// The scored (back, top, bottom) arc of the ellipse at size `l`·scale.
fn contour(l: f32, tilt: f32) -> Vec<ArcSample> {
    let (a, b) = (HALF_WIDTH * l, HALF_HEIGHT * l);
    (0..SAMPLES)
        .filter_map(|k| {
            let t = k as f32 * std::f32::consts::TAU / SAMPLES as f32;
            let (sin, cos) = t.sin_cos();
            if cos >= FRONT_ARC_COS {
                return None;
            }
            let n = [cos / a, sin / b];
            let len = (n[0] * n[0] + n[1] * n[1]).sqrt();
            Some(ArcSample {
                offset: rotate([a * cos, b * sin], tilt),
                normal: rotate([n[0] / len, n[1] / len], tilt),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bright tilted ellipse on a dark textured ground is found where it was drawn.
    #[test]
    fn finds_a_drawn_ear_outline() {
        let (w, h) = (400, 400);
        let l = 200.0;
        let bridge = [360.0, 150.0];
        let centre = [bridge[0] - 0.95 * l, bridge[1] + 0.2 * l];
        let (a, b, tilt) = (HALF_WIDTH * l, HALF_HEIGHT * l, 0.3f32);
        let mut g = Plane::new(w, h);
        for y in 0..h {
            for x in 0..w {
                // Undo the tilt to test membership in the axis-aligned ellipse.
                let d = [x as f32 - centre[0], y as f32 - centre[1]];
                let u = rotate(d, -tilt);
                let inside = (u[0] / a).powi(2) + (u[1] / b).powi(2) <= 1.0;
                let texture = if (x / 3 + y / 7) % 2 == 0 { 10.0 } else { 0.0 };
                g.data[y * w + x] = if inside { 180.0 } else { 40.0 + texture };
            }
        }
        let fit = fit(&g, bridge, l).expect("window inside the image");
        let top_y = centre[1] - (a * tilt.sin()).hypot(b * tilt.cos());
        assert!((fit.top[1] - top_y).abs() < 6.0, "top {:?}", fit.top);
        assert!(fit.top[0] < centre[0], "the tilted top leans back");
        assert!((fit.bottom[1] - (2.0 * centre[1] - top_y)).abs() < 6.0);
        assert!(fit.strength > MIN_STRENGTH, "strength {}", fit.strength);
    }

    /// A flat image has no rim: the fit exists but is weak.
    #[test]
    fn flat_image_gives_a_weak_fit() {
        let mut g = Plane::new(300, 300);
        g.data.iter_mut().for_each(|v| *v = 120.0);
        let fit = fit(&g, [280.0, 100.0], 150.0).unwrap();
        assert!(fit.strength < MIN_STRENGTH);
    }

    #[test]
    fn window_outside_the_image_is_none() {
        let g = Plane::new(50, 50);
        assert!(fit(&g, [-400.0, 10.0], 100.0).is_none());
    }
}
