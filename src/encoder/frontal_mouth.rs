//! Mouth of the frontal pipeline ([`super::frontal`]): the lip line (2.2, 2.3),
//! mouth corners (8.3, 8.4), lip borders (8.1, 8.2) and Cupid's-bow peaks
//! (8.9, 8.10), measured by integral projections along the face frame.
//!
//! The lip line is the row of the mouth band that is a narrow dark valley (a
//! short-range contrast, not the darkest row: the shadow under the lower lip is
//! often darker, especially on dark skin), weighted by the anthropometric
//! position of the stomion below the subnasale (sn–sto ≈ 20–22 mm, Farkas 1994,
//! ≈ 0.35 of the ≈ 62 mm pupil distance). The lower lip border is the upper
//! edge of the shadow band under the lower lip, the upper border the strongest
//! skin-to-lip change of colour ([`lip_chroma`]) and brightness. Does not look at the chin
//! (it only moves the chin's midline points to the mouth's midline afterwards).

use super::frontal::{f, scan, Ctx, Found, Frame};
use super::raster::{Plane, Rgb};

/// Stomion below the subnasale in pupil distances (anthropometric norm) and
/// the spread allowed around it (a weak prior, wider than the population's).
const STO_BELOW_SN: f32 = 0.35;
const STO_SPREAD: f32 = 0.12;

/// How far from the lip line's central level toward the cheek's the line may
/// brighten and still count as the mouth (see [`mouth_corners`]; 0.35 / 0.5 /
/// 0.7 score alike on the London set).
const LINE_DARK: f32 = 0.5;

/// Weight of Cb against Cr in [`lip_chroma`] (2.5 / 3 / 4 / 6 score alike
/// on the London set, dlib-28 0.0307 / 0.0306 / 0.0305 / 0.0304; 0.5–1.75
/// 0.0311–0.0313; Cr alone 0.0317).
const LIP_CB_WEIGHT: f32 = 4.0;

/// The colour direction in which lips differ from the skin around them: the
/// vermilion is bluer (higher Cb) than the skin above it on every face of the
/// London set, light or dark (the skin is yellower), while it is redder
/// (higher Cr) only on light skin, and on dark skin often less red. So Cb
/// carries most of the weight and Cr the rest: `Cr + 4 Cb` (128-centred).
pub(super) fn lip_chroma(rgb: &Rgb) -> Plane {
    rgb.chroma_mix(1.0, LIP_CB_WEIGHT)
}

/// Returns the frame v of the lip line.
pub(super) fn mouth(c: &Ctx, fr: &Frame, v15: f32, out: &mut Found) -> f32 {
    let px = fr.px();
    let row = |v: f32| fr.row_mean(&c.blur, v, -0.15, 0.15);
    // Row profile of the mouth band, sampled once.
    let (va, vb) = (v15 + 0.05, v15 + 0.85);
    let n = ((vb - va) / px).ceil().max(2.0) as usize;
    let prof: Vec<(f32, f32)> = (0..=n)
        .map(|k| {
            let v = va + (vb - va) * k as f32 / n as f32;
            (v, row(v))
        })
        .collect();
    let max_in = |lo: f32, hi: f32| {
        prof.iter()
            .filter(|p| p.0 >= lo && p.0 <= hi)
            .map(|p| p.1)
            .fold(f32::MIN, f32::max)
    };
    let reach = 0.06;
    let mut best = (v15 + STO_BELOW_SN, f32::MIN, 0.0f32);
    for &(v, r) in &prof {
        if v < v15 + 0.12 || v > v15 + 0.7 {
            continue;
        }
        let contrast = 0.5 * (max_in(v - reach, v) + max_in(v, v + reach)) - r;
        let z = (v - v15 - STO_BELOW_SN) / STO_SPREAD;
        let score = contrast * (-0.5 * z * z).exp();
        if score > best.1 {
            best = (v, score, contrast);
        }
    }
    let (vm, _, contrast) = best;
    let conf = (contrast / 25.0).clamp(0.2, 0.85);
    out.insert(f(2, 2), (fr.img(0.0, vm), conf));
    out.insert(f(2, 3), (fr.img(0.0, vm + 0.01), conf));
    let corners = mouth_corners(c, fr, vm, conf, out);
    let mw = corners[0] + corners[1];
    lip_borders(c, fr, vm, mw, &prof, out);
    vm
}

/// Follows the dark valley of the lip line outward (the darkest of the rows
/// ±1 px at each column) and ends the corner where the valley's contrast
/// against the lips 0.06 pupil distances above and below drops under half of
/// its contrast near the midline, or the line itself brightens past halfway
/// from its central level to the cheek's (the commissure is where the lips'
/// dark line ends; the crease beyond it has contrast against the skin around
/// it, more than the line between the lips has against the lips, but it is
/// not as dark). Returns the corners'
/// |u| (image-right, -left).
fn mouth_corners(c: &Ctx, fr: &Frame, vm: f32, conf: f32, out: &mut Found) -> [f32; 2] {
    let px = fr.px();
    let sample = |u: f32, v: f32| {
        let q = fr.img(u, v);
        c.blur.sample(q[0], q[1])
    };
    let mut corners = [0.0f32; 2];
    for (k, side) in [1.0f32, -1.0].into_iter().enumerate() {
        let mut track = Vec::new();
        let (mut u, mut v) = (0.05, vm);
        while u < 0.75 {
            u += px;
            v = [v - px, v, v + px]
                .into_iter()
                .min_by(|a, b| sample(side * u, *a).total_cmp(&sample(side * u, *b)))
                .unwrap_or(v);
            let ring = 0.5 * (sample(side * u, v - 0.06) + sample(side * u, v + 0.06));
            track.push((u, v, ring - sample(side * u, v)));
        }
        let mut central: Vec<f32> = track.iter().filter(|t| t.0 < 0.15).map(|t| t.2).collect();
        central.sort_by(f32::total_cmp);
        let reference = central.get(central.len() / 2).copied().unwrap_or(0.0);
        let keep = (0.5 * reference).max(5.0);
        let mut last = (0.25, vm);
        let mut found = false;
        let mut misses = 0;
        // The line between the lips is dark in itself; a crease in the cheek
        // beyond the commissure has contrast against the skin around it but
        // is not as dark: the line must also stay darker than halfway from its
        // central level to the cheek's.
        let mut line: Vec<f32> = track
            .iter()
            .filter(|t| t.0 < 0.15)
            .map(|t| sample(side * t.0, t.1))
            .collect();
        line.sort_by(f32::total_cmp);
        let line_level = line.get(line.len() / 2).copied().unwrap_or(0.0);
        let cheek = sample(side * 0.6, vm);
        let dark_enough = |u: f32, v: f32| {
            cheek - line_level < 10.0
                || sample(side * u, v) < line_level + LINE_DARK * (cheek - line_level)
        };
        for &(u, v, contrast) in &track {
            if contrast > keep && dark_enough(u, v) {
                last = (u, v);
                found = true;
                misses = 0;
            } else {
                misses += 1;
                if misses as f32 * px > 0.04 {
                    break;
                }
            }
        }
        corners[k] = last.0;
        let id = if side > 0.0 { f(8, 3) } else { f(8, 4) };
        let q = if found && last.0 > 0.2 { 0.85 } else { 0.3 };
        out.insert(id, (fr.img(side * last.0, last.1), conf * q));
    }
    corners
}

/// 8.1, 8.2 on the midline and the Cupid's-bow peaks 8.9, 8.10.
fn lip_borders(c: &Ctx, fr: &Frame, vm: f32, mw: f32, prof: &[(f32, f32)], out: &mut Found) {
    let px = fr.px();
    // Skin-to-lip change going toward the lip line: more lip-coloured
    // (`lip_chroma`) and darker.
    let lip_edge = |u: f32, v0: f32, v1: f32, upward: bool| -> (f32, f32) {
        scan(v0, v1, px, |v| {
            let d = 0.03;
            let (a, b) = if upward {
                (v - d, v + d)
            } else {
                (v + d, v - d)
            };
            // a is on the skin side, b on the lip side.
            let qa = fr.img(u, a);
            let qb = fr.img(u, b);
            (c.lip_chroma.sample(qb[0], qb[1]) - c.lip_chroma.sample(qa[0], qa[1]))
                + 0.3 * (c.blur.sample(qa[0], qa[1]) - c.blur.sample(qb[0], qb[1]))
        })
    };
    let (v81, s81) = lip_edge(0.0, vm - 0.3, vm - 0.04, true);
    out.insert(f(8, 1), (fr.img(0.0, v81), (s81 / 12.0).clamp(0.2, 0.8)));
    // Lower border: the shadow band under the lower lip is the darkest part
    // of the projection below the lower lip; the border is its upper edge
    // (a quarter of the way from the band's bottom value up to the lip's).
    let below: Vec<&(f32, f32)> = prof
        .iter()
        .filter(|p| p.0 > vm + 0.08 && p.0 < vm + 0.4)
        .collect();
    let shadow = below
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|p| (p.0, p.1));
    let lip_top = prof
        .iter()
        .filter(|p| p.0 > vm + 0.03 && shadow.is_some_and(|s| p.0 < s.0))
        .map(|p| p.1)
        .fold(f32::MIN, f32::max);
    let (v82, c82) = match shadow {
        Some((vs, dark)) if lip_top - dark > 8.0 => {
            let level = dark + 0.25 * (lip_top - dark);
            let mut v = vs;
            while v > vm + 0.06 && fr.row_mean(&c.blur, v - px, -0.15, 0.15) < level {
                v -= px;
            }
            (v, ((lip_top - dark) / 40.0).clamp(0.25, 0.8))
        }
        _ => {
            let (v, s) = lip_edge(0.0, vm + 0.06, vm + 0.4, false);
            (v, (s / 12.0).clamp(0.2, 0.5))
        }
    };
    out.insert(f(8, 2), (fr.img(0.0, v82), c82));
    let ub = 0.14 * mw;
    // The peaks stand only a little above the bow's dip 8.1 (a Cupid's bow is
    // shallow): they are searched in a narrow band around its height, so a
    // philtrum or nostril shadow higher up cannot win.
    let (v89, s89) = lip_edge(-ub, v81 - 0.08, v81 + 0.02, true);
    let (v810, s810) = lip_edge(ub, v81 - 0.08, v81 + 0.02, true);
    out.insert(f(8, 9), (fr.img(-ub, v89), (s89 / 12.0).clamp(0.2, 0.7)));
    out.insert(f(8, 10), (fr.img(ub, v810), (s810 / 12.0).clamp(0.2, 0.7)));
}

/// The lips and chin are measured on the frame's midline (the perpendicular
/// through the pupils' midpoint), but with the head a little turned or the face
/// a little asymmetric the lower face's midline runs through the middle of the
/// mouth instead: the mouth and chin midline points are moved sideways to the
/// mouth corners' midpoint (their heights stay as measured), and with them
/// the chin corners placed beside the chin bottom.
pub(super) fn centre_lower_midline(fr: &Frame, out: &mut Found) {
    let (Some(a), Some(b)) = (out.get(&f(8, 3)), out.get(&f(8, 4))) else {
        return;
    };
    let mid = 0.5 * (fr.uv(a.0)[0] + fr.uv(b.0)[0]);
    // Corners found far off-centre are not trusted to move the midline.
    if mid.abs() > 0.1 {
        return;
    }
    let shift = [mid * fr.d * fr.e1[0], mid * fr.d * fr.e1[1]];
    for id in [
        f(2, 2),
        f(2, 3),
        f(8, 1),
        f(8, 2),
        f(8, 9),
        f(8, 10),
        f(2, 1),
        f(2, 10),
        f(2, 11),
        f(2, 12),
    ] {
        if let Some((p, _)) = out.get_mut(&id) {
            p[0] += shift[0];
            p[1] += shift[1];
        }
    }
}
