//! Frontal pipeline (thesis §4.3.1, extended). The face is the largest skin
//! region inside the head silhouette; its column sums give the symmetry axis and
//! sides. The eyes are the best symmetric pair of dark compact blobs (a
//! centre-surround filter at iris scale) in the upper face, refined by the iris
//! circle of the eye template (with white of the eye on both sides); the eye
//! line then fixes a face frame (unit = pupil distance) in which the steps
//! measure: the nose here (nostril row, wings, base), the eyes in
//! [`super::frontal_eyes`] (lid parabolas, lower-lid profile), the brows in
//! [`super::frontal_brows`] (ridge tracking), the mouth in
//! [`super::frontal_mouth`] (projections and lip colour), and chin, jaw,
//! cheeks, hairline, head top and ears in [`super::frontal_lower`] (projections
//! and the skin and head masks). Points that cannot be measured (cheeks,
//! cheekbones, ears under hair) are placed by proportion with a low confidence.
//! Works in working pixels.

use std::collections::BTreeMap;

use mimic_proto::FeatureId;

use super::eye_template;
use super::frontal_brows;
use super::frontal_eyes;
use super::frontal_lower;
use super::frontal_mouth;
use super::raster::{sobel, Plane, Rgb};
use super::segment::Mask;

/// Points of the frontal view with confidences (working pixels).
pub type Found = BTreeMap<FeatureId, ([f32; 2], f32)>;

pub(super) const fn f(g: u8, i: u8) -> FeatureId {
    FeatureId::of(g, i)
}

/// Face frame: origin between the pupils, `e1` along the eye line toward the
/// image's right, `e2` perpendicular pointing down, unit = pupil distance `d`.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub origin: [f32; 2],
    pub e1: [f32; 2],
    pub e2: [f32; 2],
    pub d: f32,
}

impl Frame {
    /// The frame of two pupils: `pl` the subject's right (image-left).
    pub fn from_pupils(pl: [f32; 2], pr: [f32; 2]) -> Frame {
        let (dx, dy) = (pr[0] - pl[0], pr[1] - pl[1]);
        let d = (dx * dx + dy * dy).sqrt().max(4.0);
        Frame {
            origin: [(pl[0] + pr[0]) / 2.0, (pl[1] + pr[1]) / 2.0],
            e1: [dx / d, dy / d],
            e2: [-dy / d, dx / d],
            d,
        }
    }

    pub fn img(&self, u: f32, v: f32) -> [f32; 2] {
        [
            self.origin[0] + self.d * (u * self.e1[0] + v * self.e2[0]),
            self.origin[1] + self.d * (u * self.e1[1] + v * self.e2[1]),
        ]
    }

    pub fn uv(&self, p: [f32; 2]) -> [f32; 2] {
        let (dx, dy) = (p[0] - self.origin[0], p[1] - self.origin[1]);
        [
            (dx * self.e1[0] + dy * self.e1[1]) / self.d,
            (dx * self.e2[0] + dy * self.e2[1]) / self.d,
        ]
    }

    /// Mean of `p` along the frame row `v` for u in [u0, u1].
    pub fn row_mean(&self, p: &Plane, v: f32, u0: f32, u1: f32) -> f32 {
        let n = ((u1 - u0) * self.d).abs().max(1.0) as usize;
        let mut s = 0.0;
        for k in 0..=n {
            let u = u0 + (u1 - u0) * k as f32 / n as f32;
            let q = self.img(u, v);
            s += p.sample(q[0], q[1]);
        }
        s / (n + 1) as f32
    }

    /// Mean of `p` along the frame column `u` for v in [v0, v1].
    pub fn col_mean(&self, p: &Plane, u: f32, v0: f32, v1: f32) -> f32 {
        let n = ((v1 - v0) * self.d).abs().max(1.0) as usize;
        let mut s = 0.0;
        for k in 0..=n {
            let v = v0 + (v1 - v0) * k as f32 / n as f32;
            let q = self.img(u, v);
            s += p.sample(q[0], q[1]);
        }
        s / (n + 1) as f32
    }

    /// One frame step (a working pixel) in frame units.
    pub fn px(&self) -> f32 {
        1.0 / self.d
    }
}

/// Working data shared by the steps.
pub(super) struct Ctx<'a> {
    pub(super) gray: &'a Plane,
    pub(super) blur: Plane,
    /// Skin-to-lip colour direction ([`frontal_mouth::lip_chroma`]).
    pub(super) lip_chroma: Plane,
    pub(super) gx: Plane,
    pub(super) mag: Plane,
    pub(super) fg: &'a Mask,
    pub(super) skin: &'a Mask,
}

impl<'a> Ctx<'a> {
    /// The planes the steps read, smoothed for a pupil distance of `d` pixels.
    fn new(gray: &'a Plane, rgb: &Rgb, fg: &'a Mask, skin: &'a Mask, d: f32) -> Ctx<'a> {
        let (gx, _, mag) = sobel(gray);
        let r = (0.01 * d).max(1.0) as usize;
        Ctx {
            gray,
            blur: gray.box_blur(r),
            lip_chroma: frontal_mouth::lip_chroma(rgb).box_blur(r),
            gx,
            mag,
            fg,
            skin,
        }
    }
}

/// Arg-min / arg-max over a sampled range.
pub(super) fn scan(v0: f32, v1: f32, step: f32, mut score: impl FnMut(f32) -> f32) -> (f32, f32) {
    let mut best = (v0, f32::MIN);
    let mut v = v0;
    while v <= v1 {
        let s = score(v);
        if s > best.1 {
            best = (v, s);
        }
        v += step;
    }
    best
}

/// Fraction of skin pixels on a ring of radius `r` around (x, y): eyes sit in
/// skin, dark spots in the hair or background do not.
fn skin_ring(skin: &Mask, x: usize, y: usize, r: usize) -> f32 {
    let n = 16;
    let mut hits = 0;
    for k in 0..n {
        let a = k as f32 * std::f32::consts::TAU / n as f32;
        let px = x as f32 + r as f32 * a.cos();
        let py = y as f32 + r as f32 * a.sin();
        if skin.at(px.round() as isize, py.round() as isize) {
            hits += 1;
        }
    }
    hits as f32 / n as f32
}

/// Finds the frontal points.
pub fn locate(
    gray: &Plane,
    rgb: &Rgb,
    fg: &Mask,
    skin: &Mask,
    refine: bool,
) -> Result<(Found, Frame), String> {
    let (w, h) = (gray.w, gray.h);
    let face = skin.largest_component();
    let face_px = face.count();
    if face_px < (w * h) / 200 {
        return Err("no skin-coloured face region".into());
    }
    // Face extent from row widths of the face component.
    let mut rows: Vec<(usize, usize, usize)> = Vec::new();
    for y in 0..h {
        let xs: Vec<usize> = (0..w).filter(|&x| face.get(x, y)).collect();
        if xs.len() > 2 {
            rows.push((y, xs[0], xs[xs.len() - 1]));
        }
    }
    let y0 = rows.first().map(|r| r.0).ok_or("empty face region")?;
    let upper: Vec<&(usize, usize, usize)> =
        rows.iter().filter(|r| r.0 < y0 + (h - y0) / 2).collect();
    let wf = upper.iter().map(|r| (r.2 - r.1) as f32).fold(0.0, f32::max);
    if wf < 24.0 {
        return Err("face too small".into());
    }
    let band: Vec<&(usize, usize, usize)> = rows
        .iter()
        .filter(|r| r.0 < y0 + (1.2 * wf) as usize)
        .collect();
    let axis =
        band.iter().map(|r| (r.1 + r.2) as f32 / 2.0).sum::<f32>() / band.len().max(1) as f32;

    // Eye candidates: centre-surround darkness at iris scale.
    let r1 = (0.03 * wf).max(1.0) as usize;
    let b1 = gray.box_blur(r1);
    let b2 = gray.box_blur(3 * r1);
    let ys = y0 + (0.15 * wf) as usize;
    let ye = (y0 + (0.8 * wf) as usize).min(h - 1);
    let xs0 = (axis - 0.5 * wf).max(0.0) as usize;
    let xs1 = ((axis + 0.5 * wf) as usize).min(w - 1);
    let mut cands: Vec<(f32, usize, usize)> = Vec::new();
    let step = (r1 / 2).max(1);
    for y in (ys..ye).step_by(step) {
        for x in (xs0..xs1).step_by(step) {
            if !fg.get(x, y)
                || (x as f32 - axis).abs() < 0.08 * wf
                || (x as f32 - axis).abs() > 0.32 * wf
            {
                continue;
            }
            let s = b2.get(x, y) - b1.get(x, y);
            if s > 2.0 && skin_ring(&face, x, y, 4 * r1) > 0.45 {
                cands.push((s, x, y));
            }
        }
    }
    cands.sort_by(|a, b| b.0.total_cmp(&a.0));
    // Non-maximum suppression.
    let mut kept: Vec<(f32, usize, usize)> = Vec::new();
    for c in cands {
        if kept.iter().all(|k| {
            let dx = k.1 as f32 - c.1 as f32;
            let dy = k.2 as f32 - c.2 as f32;
            (dx * dx + dy * dy).sqrt() > 1.5 * r1 as f32
        }) {
            kept.push(c);
        }
        if kept.len() >= 40 {
            break;
        }
    }
    let face_level = {
        let mut v: Vec<f32> = (0..w * h)
            .filter(|&i| face.data[i])
            .map(|i| gray.data[i])
            .collect();
        let m = v.len() / 2;
        v.select_nth_unstable_by(m, f32::total_cmp);
        v[m]
    };
    type Pair = (f32, (usize, usize), (usize, usize));
    let mut best_pair: Option<Pair> = None;
    for a in &kept {
        for b in &kept {
            if a.1 >= b.1 || (a.1 as f32) > axis || (b.1 as f32) < axis {
                continue;
            }
            let dx = b.1 as f32 - a.1 as f32;
            let dy = b.2 as f32 - a.2 as f32;
            if !(0.26 * wf..=0.56 * wf).contains(&dx) || dy.abs() > 0.2 * dx {
                continue;
            }
            let asym = ((a.1 as f32 + b.1 as f32) / 2.0 - axis).abs() / wf;
            // Brows: a darker band 0.25–0.45 pupil distances above each eye,
            // brighter skin between; mouth corners and nostrils lack it.
            let brow = |c: &(f32, usize, usize)| -> f32 {
                let (x, y) = (c.1 as isize, c.2 as f32);
                let mut darkest = f32::MAX;
                let mut k = 0.25;
                while k <= 0.5 {
                    darkest = darkest.min(b1.at(x, (y - k * dx) as isize));
                    k += 0.05;
                }
                let between = b1
                    .at(x, (y - 0.15 * dx) as isize)
                    .max(b1.at(x, (y + 0.3 * dx) as isize));
                (between - darkest).max(0.0)
            };
            // Eyes below a candidate pair mean it is the brows.
            let below = |c: &(f32, usize, usize)| -> f32 {
                let (x, y) = (c.1 as isize, c.2 as f32);
                let mut darkest = f32::MAX;
                let mut k = 0.2;
                while k <= 0.45 {
                    darkest = darkest.min(b1.at(x, (y + k * dx) as isize));
                    k += 0.05;
                }
                let between = b1.at(x, (y + 0.1 * dx) as isize);
                (between - darkest).max(0.0)
            };
            let darkness =
                (face_level - b1.get(a.1, a.2)).max(0.0) + (face_level - b1.get(b.1, b.2)).max(0.0);
            let score =
                a.0.min(b.0) + 0.5 * (a.0 + b.0) + 0.25 * darkness + 0.5 * (brow(a) + brow(b))
                    - 0.7 * (below(a) + below(b))
                    - 150.0 * asym
                    - 20.0 * (dy.abs() / dx);
            if best_pair.is_none_or(|p| score > p.0) {
                best_pair = Some((score, (a.1, a.2), (b.1, b.2)));
            }
        }
    }
    if std::env::var_os("MIMIC_ENCODER_TRACE").is_some() {
        eprintln!(
            "axis {axis} y0 {y0} wf {wf} kept {:?} best {:?}",
            kept.iter()
                .map(|k| (k.0 as i32, k.1, k.2))
                .collect::<Vec<_>>(),
            best_pair
        );
    }
    let (pair_score, l, r) = best_pair.ok_or("no pair of eyes found")?;
    let r_iris = 0.09 * (r.0 as f32 - l.0 as f32);
    let (pl, rl, sl) = eye_template::fit_iris(gray, [l.0 as f32, l.1 as f32], r_iris, 2.2 * r_iris);
    let (pr, rr, sr) = eye_template::fit_iris(gray, [r.0 as f32, r.1 as f32], r_iris, 2.2 * r_iris);
    let eye_conf = ((sl.min(sr) / 25.0) * 0.5 + (pair_score / 60.0).min(0.5)).clamp(0.2, 0.95);
    let fr = Frame::from_pupils(pl, pr);
    let ctx = Ctx::new(gray, rgb, fg, skin, fr.d);
    let mut out = Found::new();
    out.insert(f(3, 6), (pl, eye_conf));
    out.insert(f(3, 5), (pr, eye_conf));
    frontal_eyes::eyes(&ctx, &fr, pl, pr, (rl + rr) / 2.0, refine, &mut out);
    frontal_brows::brows(&ctx, &fr, pl, pr, &mut out);
    let nose_v = nose(&ctx, &fr, &mut out);
    let lip_v = frontal_mouth::mouth(&ctx, &fr, nose_v, &mut out);
    frontal_lower::chin_and_jaw(&ctx, &fr, lip_v, &face, &mut out);
    frontal_lower::upper_head(&ctx, &fr, &mut out);
    frontal_mouth::centre_lower_midline(&fr, &mut out);
    for (p, _) in out.values_mut() {
        p[0] = p[0].clamp(0.0, (w - 1) as f32);
        p[1] = p[1].clamp(0.0, (h - 1) as f32);
    }
    Ok((out, fr))
}

/// Hairline (11.1–11.3), skull top (11.4) and ears (10.1, 10.2, 10.5, 10.6)
/// measured in the image around known pupils `pl` (the subject's right,
/// image-left) and `pr` (working pixels): the learned method's seed for the
/// points its landmark model does not give.
pub fn head_outline(
    gray: &Plane,
    rgb: &Rgb,
    fg: &Mask,
    skin: &Mask,
    pl: [f32; 2],
    pr: [f32; 2],
) -> Found {
    let fr = Frame::from_pupils(pl, pr);
    let ctx = Ctx::new(gray, rgb, fg, skin, fr.d);
    let mut out = Found::new();
    frontal_lower::upper_head(&ctx, &fr, &mut out);
    out
}

/// Returns the frame v of the nose base (9.15).
fn nose(c: &Ctx, fr: &Frame, out: &mut Found) -> f32 {
    let px = fr.px();
    // Nostril row: the darkest row of the nose band.
    let (vn, s) = scan(0.4, 0.95, px, |v| -fr.row_mean(&c.blur, v, -0.2, 0.2));
    let row_dark = -s;
    let skin_level = fr.row_mean(&c.blur, vn - 0.15, -0.2, 0.2);
    let conf = ((skin_level - row_dark) / 25.0).clamp(0.2, 0.8);
    // Nostril centres: darkest points either side of the midline.
    let mut bottoms = Vec::new();
    for (side, wing_id, bottom_id) in [(1.0f32, f(9, 1), f(9, 5)), (-1.0, f(9, 2), f(9, 4))] {
        let mut best = (f32::MAX, 0.1, vn);
        let mut u = 0.03;
        while u <= 0.3 {
            let mut v = vn - 0.08;
            while v <= vn + 0.08 {
                let q = fr.img(side * u, v);
                let g = c.blur.sample(q[0], q[1]);
                if g < best.0 {
                    best = (g, u, v);
                }
                v += px;
            }
            u += px;
        }
        let (dark, nu, nv) = best;
        let half = 0.5 * (dark + skin_level);
        let mut vb = nv;
        while vb < nv + 0.15 {
            let q = fr.img(side * nu, vb);
            if c.blur.sample(q[0], q[1]) > half {
                break;
            }
            vb += px;
        }
        bottoms.push(vb);
        out.insert(bottom_id, (fr.img(side * (nu + 0.03), vb), conf * 0.8));
        // Wing: strongest horizontal gradient outside the nostril.
        let v_wing = nv - 0.06;
        let (uw, gs) = scan(nu + 0.04, 0.45, px, |u| {
            let q = fr.img(side * u, v_wing);
            c.gx.sample(q[0], q[1]).abs()
        });
        let wconf = (gs / (4.0 * c.mag.mean().max(1.0))).clamp(0.15, 0.7);
        out.insert(wing_id, (fr.img(side * uw, v_wing), wconf));
    }
    let v15 = bottoms.iter().sum::<f32>() / bottoms.len().max(1) as f32;
    // 9.15 (subnasale, where the columella meets the lip): the darkest point
    // of the midline's shadow under the columella, just below the nostrils.
    let (v_sn, _) = scan(v15 - 0.05, v15 + 0.1, px, |v| {
        -[-0.02f32, 0.0, 0.02]
            .iter()
            .map(|&u| {
                let q = fr.img(u, v);
                c.blur.sample(q[0], q[1])
            })
            .sum::<f32>()
    });
    out.insert(f(9, 15), (fr.img(0.0, v_sn), conf));
    // Nose tip: by proportion above the base, on the midline.
    out.insert(f(9, 3), (fr.img(0.0, v15 - 0.2), conf * 0.6));
    // Bridge (frontal approximation): midline at pupil level.
    out.insert(f(9, 12), (fr.img(0.0, -0.02), 0.6));
    v15
}
