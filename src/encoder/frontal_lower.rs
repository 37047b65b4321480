//! Lower and outer parts of the frontal pipeline ([`super::frontal`]): chin,
//! jaw and cheeks; hairline, head top and ears (the mouth is in
//! [`super::frontal_mouth`]). Each step measures in the face frame set by the pupils.

use mimic_proto::FeatureId;

use super::frontal::{f, scan, Ctx, Found, Frame};
use super::segment::Mask;

/// Lower lip border (8.2) to chin bottom (2.1) in pupil distances, and the
/// spread allowed around it (a weak prior).
const LI_GN: f32 = 0.6;
const LI_GN_SPREAD: f32 = 0.15;

/// The step detector finds the middle of the chin's soft lower edge; the
/// outline (the templates' chin bottom) is near its dark end. Going down from
/// `v_step`, the first row whose brightness has fallen by
/// [`CHIN_EDGE_FRACTION`] of the way from the chin's brightest row (0.12
/// above) to the shadow's darkest (0.15 below).
fn chin_outline(c: &Ctx, fr: &Frame, v_step: f32) -> f32 {
    let px = fr.px();
    let row = |v: f32| fr.row_mean(&c.blur, v, -0.12, 0.12);
    let rows = |lo: f32, hi: f32| {
        (0..)
            .map(move |k| lo + k as f32 * px)
            .take_while(move |v| *v <= hi)
    };
    let bright = rows(v_step - 0.12, v_step)
        .map(row)
        .fold(f32::MIN, f32::max);
    let below: Vec<(f32, f32)> = rows(v_step, v_step + 0.15).map(|v| (v, row(v))).collect();
    let dark = below.iter().map(|r| r.1).fold(f32::MAX, f32::min);
    let threshold = bright - CHIN_EDGE_FRACTION * (bright - dark);
    below
        .iter()
        .find(|r| r.1 <= threshold)
        .map_or(v_step, |r| r.0)
}

/// See [`chin_outline`]; the templates' chin bottom lies at 0.7–0.94 of the
/// drop (0.9 for most people).
const CHIN_EDGE_FRACTION: f32 = 0.8;

pub(super) fn chin_and_jaw(c: &Ctx, fr: &Frame, vm: f32, face: &Mask, out: &mut Found) {
    let px = fr.px();
    let v82 = out.get(&f(8, 2)).map(|p| fr.uv(p.0)[1]).unwrap_or(vm + 0.2);
    // Chin bottom: bright chin above, shadowed neck below, weighted by the
    // anthropometric lower-lip-to-gnathion height (li–gn ≈ 34–40 mm, Farkas
    // 1994, ≈ 0.6 pupil distances) so the chin boss highlight or a beard edge
    // higher up does not win.
    let step = |v: f32| {
        fr.row_mean(&c.blur, v - 0.04, -0.12, 0.12) - fr.row_mean(&c.blur, v + 0.04, -0.12, 0.12)
    };
    let (v21, _) = scan(v82 + 0.25, v82 + 0.95, px, |v| {
        let z = (v - v82 - LI_GN) / LI_GN_SPREAD;
        step(v) * (-0.5 * z * z).exp()
    });
    let conf = (step(v21) / 25.0).clamp(0.2, 0.8);
    // The chin boss (2.10) is placed from the step's row (the middle of the
    // soft edge), the chin bottom on the outline below it.
    out.insert(
        f(2, 10),
        (fr.img(0.0, v82 + 0.62 * (v21 - v82)), conf * 0.7),
    );
    let v21 = chin_outline(c, fr, v21);
    out.insert(f(2, 1), (fr.img(0.0, v21), conf));
    // Face side at a frame row: first non-face pixel going outward from the axis.
    let side_u = |v: f32, side: f32| -> f32 {
        let mut u = 0.2;
        while u < 1.4 {
            let q = fr.img(side * u, v);
            if !face.at(q[0].round() as isize, q[1].round() as isize) {
                return u;
            }
            u += px;
        }
        u
    };
    // Jaw corners (the README's "where the neck meets the face") about 0.27
    // pupil distances below the lip line, chin corners a third of a pupil
    // distance either side of 2.1 and 0.06 above it (means of the London
    // set's templates, both sides averaged).
    let v_gon = vm + 0.27;
    for (side, gon_id, chin_id) in [(1.0f32, f(2, 13), f(2, 11)), (-1.0, f(2, 14), f(2, 12))] {
        let ug = side_u(v_gon, side);
        let gconf = if ug < 1.3 { 0.35 } else { 0.15 };
        out.insert(gon_id, (fr.img(side * ug, v_gon), gconf));
        out.insert(chin_id, (fr.img(side * 0.33, v21 - 0.06), conf * 0.5));
    }
    // Cheeks and cheekbones: by proportion (the template has no clear edge).
    // The README's cheekbone (the middle of FRL's line under the malar
    // prominence) lies about 0.24 pupil distances outside and 0.47 below the
    // pupil (London templates' mean), and inside the face's side.
    for (side, cheek, bone) in [(1.0f32, f(5, 1), f(5, 3)), (-1.0, f(5, 2), f(5, 4))] {
        let us = side_u(0.47, side);
        out.insert(bone, (fr.img(side * 0.74f32.min(us - 0.05), 0.47), 0.25));
        out.insert(cheek, (fr.img(side * 0.55f32.min(us - 0.1), 0.8), 0.2));
    }
    let _ = &c.skin;
}

/// Mean hairline and skull-top positions in the face frame (u, v in pupil
/// distances from the pupils' midpoint; London templates, 12 people, the two
/// temple corners averaged).
const HAIR_MEANS: [(FeatureId, [f32; 2]); 4] = [
    (f(11, 1), [0.0, -1.18]),
    (f(11, 2), [-0.84, -0.925]),
    (f(11, 3), [0.84, -0.925]),
    (f(11, 4), [0.0, -1.67]),
];

/// Largest distance (pupil distances) of a hairline or skull-top measurement
/// from its mean position that is still trusted (see [`upper_head`]).
const HAIR_GATE: f32 = 0.15;

pub(super) fn upper_head(c: &Ctx, fr: &Frame, out: &mut Found) {
    let px = fr.px();
    // Forehead brightness just above the brows: light-brown hair passes the
    // skin-colour test, but is clearly darker (or its shadowed roots are).
    let forehead = {
        let q = fr.img(0.0, -0.6);
        c.blur.sample(q[0], q[1])
    };
    // The brightness test is used on the midline only: the temples are often
    // shaded, so there the skin-colour test alone decides.
    let is_skin = |u: f32, v: f32| {
        let q = fr.img(u, v);
        c.skin.at(q[0].round() as isize, q[1].round() as isize)
            && (u.abs() > 0.3 || c.blur.sample(q[0], q[1]) > 0.75 * forehead)
    };
    // Hairline: going up from brow level, the first sustained non-skin run.
    let hair_v = |u: f32, v_start: f32| -> Option<f32> {
        let mut v = v_start;
        let mut run = 0.0;
        while v > -2.5 {
            if is_skin(u, v) {
                run = 0.0;
            } else {
                run += px;
                if run >= 0.04 {
                    return Some(v + run);
                }
            }
            v -= px;
        }
        None
    };
    match hair_v(0.0, -0.55) {
        Some(v) => out.insert(f(11, 1), (fr.img(0.0, v), 0.6)),
        None => out.insert(f(11, 1), (fr.img(0.0, -1.2), 0.15)),
    };
    for (side, id) in [(1.0f32, f(11, 3)), (-1.0, f(11, 2))] {
        let u = 0.82;
        match hair_v(side * u, -0.5) {
            Some(v) => out.insert(id, (fr.img(side * u, v), 0.4)),
            None => out.insert(id, (fr.img(side * u, -0.9), 0.15)),
        };
    }
    // Head top: the highest head pixel near the axis.
    let mut v = -1.0;
    let mut top = None;
    while v > -4.0 {
        let hit = [-0.2f32, 0.0, 0.2].iter().any(|&u| {
            let q = fr.img(u, v);
            c.fg.at(q[0].round() as isize, q[1].round() as isize)
        });
        if hit {
            top = Some(v);
        } else if top.is_some() {
            break;
        }
        v -= px;
    }
    // The FDP is the top of the skull: big or pinned-up hair stands far above
    // it, so the silhouette top is capped at 0.75 pupil distances above the
    // hairline (a generous hair thickness).
    let hairline_v = out.get(&f(11, 1)).map(|p| fr.uv(p.0)[1]).unwrap_or(-1.2);
    let top = top.map(|v| v.max(hairline_v - 0.75));
    match top {
        Some(v) if fr.img(0.0, v)[1] > 1.0 => out.insert(f(11, 4), (fr.img(0.0, v), 0.5)),
        Some(v) => out.insert(f(11, 4), (fr.img(0.0, v), 0.25)),
        None => out.insert(f(11, 4), (fr.img(0.0, -1.6), 0.15)),
    };
    // The hairline and skull top are measured with much scatter (fringes,
    // blond hair that passes the skin test, big hair): each is averaged with
    // equal weight with its mean position in the face frame, a shape prior as
    // in a point distribution model. A measurement farther than
    // `HAIR_GATE` from the mean is taken for a failure (the people's own
    // spread about the means is ≈ 0.1) and the mean stands alone.
    for (id, mean) in HAIR_MEANS {
        if let Some((p, conf)) = out.get_mut(&id) {
            let m = fr.uv(*p);
            let q = fr.img(mean[0], mean[1]);
            if (m[0] - mean[0]).hypot(m[1] - mean[1]) < HAIR_GATE {
                *p = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            } else {
                *p = q;
                *conf = conf.min(0.2);
            }
        }
    }
    // Ears: where the outer skin extent bulges beyond the line from the temple
    // to the jaw (the ears stick out of the face outline); by proportion when
    // hair hides them.
    for (side, top_id, lobe_id) in [(1.0f32, f(10, 1), f(10, 5)), (-1.0, f(10, 2), f(10, 6))] {
        let ext = |v: f32| -> f32 {
            let mut u = 0.45;
            let mut last = 0.45;
            while u < 1.7 {
                let q = fr.img(side * u, v);
                if c.skin.at(q[0].round() as isize, q[1].round() as isize) {
                    last = u;
                } else if u - last > 0.12 {
                    break;
                }
                u += px;
            }
            last
        };
        let vs: Vec<f32> = (0..)
            .map(|k| -0.5 + k as f32 * 2.0 * px)
            .take_while(|v| *v <= 1.15)
            .collect();
        let ex: Vec<f32> = vs.iter().map(|&v| ext(v)).collect();
        let mean_at = |lo: f32, hi: f32| {
            let sel: Vec<f32> = vs
                .iter()
                .zip(&ex)
                .filter(|(v, _)| (lo..=hi).contains(*v))
                .map(|(_, e)| *e)
                .collect();
            sel.iter().sum::<f32>() / sel.len().max(1) as f32
        };
        let (temple, jaw) = (mean_at(-0.5, -0.35), mean_at(1.0, 1.15));
        let base = |v: f32| temple + (jaw - temple) * (v + 0.425) / 1.5;
        let mut best: Option<(f32, f32)> = None;
        let mut start: Option<f32> = None;
        for (&v, &e) in vs.iter().zip(&ex) {
            let ear = e - base(v) > 0.08 && (-0.4..=1.0).contains(&v);
            match (ear, start) {
                (true, None) => start = Some(v),
                (false, Some(s0)) => {
                    if best.is_none_or(|b| v - s0 > b.1 - b.0) {
                        best = Some((s0, v));
                    }
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s0) = start {
            if best.is_none_or(|b| 1.0 - s0 > b.1 - b.0) {
                best = Some((s0, 1.0));
            }
        }
        match best {
            Some((v0, v1)) if v1 - v0 >= 0.3 => {
                // The top sits on the ear's outer rim: the widest skin extent
                // over the ear's upper third (hair over the ear's root can cut
                // the skin off at the temple in the top rows themselves).
                let top_u = (0..)
                    .map(|k| v0 + k as f32 * px)
                    .take_while(|v| *v <= v0 + 0.15)
                    .map(ext)
                    .fold(f32::MIN, f32::max)
                    - 0.04;
                let lobe_u = ext(v1 - 0.04) - 0.06;
                // The bulge test starts where the ear already stands well out
                // of the outline; its rim goes on higher, curving in, often
                // with hair between it and the temple. Walk up the rim: in
                // each row the outermost skin beyond the outline, never
                // outside the row below's rim (an ear top is convex) and
                // within 0.05 inside it. At most a quarter of the ear's length
                // (≈ 1 pupil distance, Farkas 1994) higher: blond hair passes
                // the skin test and would carry the walk up along its edge.
                let is_skin = |u: f32, v: f32| {
                    let q = fr.img(side * u, v);
                    c.skin.at(q[0].round() as isize, q[1].round() as isize)
                };
                let (mut rim, mut v_top) = (top_u + 0.04, v0);
                let mut v = v0 - px;
                while v > v0 - 0.25 {
                    let lo = base(v) + 0.02;
                    let mut u = rim + px;
                    while u > lo && !is_skin(u, v) {
                        u -= px;
                    }
                    if u <= lo || rim - u > 0.05 {
                        break;
                    }
                    rim = u;
                    v_top = v;
                    v -= px;
                }
                let top_u = top_u.min(rim);
                let v0 = v_top;
                out.insert(top_id, (fr.img(side * top_u, v0), 0.45));
                out.insert(lobe_id, (fr.img(side * lobe_u, v1), 0.4));
            }
            _ => {
                let e = mean_at(-0.1, 0.3);
                out.insert(top_id, (fr.img(side * (e - 0.05), -0.1), 0.2));
                out.insert(lobe_id, (fr.img(side * (e - 0.2), 0.65), 0.15));
            }
        }
    }
}
