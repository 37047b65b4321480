//! Eyebrows of the frontal pipeline ([`super::frontal`]): 4.1–4.6.
//!
//! A brow is a dark ridge above the eye: darker than the skin a little above
//! and below it. The ridge is seeded at its strongest point near the pupil
//! column and then followed column by column (its height may change by at most
//! a pixel per column, so it cannot jump to hair or to the eye), inward and
//! outward, until its contrast fades below a fraction of the seed's for a
//! sustained stretch. Outward the contrast is against the skin above and
//! below, down to a tenth of the seed's (the README's tail end is where the
//! thin tail has all but faded); inward it is against the skin above only
//! (below the brow head lies the shadowed eye socket), with the forehead's
//! own shading slope taken off, and the head ends where that falls under
//! three quarters of the seed's. The tail may fall well below
//! the seed, and beyond the outer eye corner the skin sample below the ridge
//! may go down to the eye line. The ends of the track are the inner and outer
//! brow ends; the top (4.3/4.4) is the upper brow edge just outside the pupil
//! column. Where the outer tail fades too early (thin or light brows) its end
//! is placed by proportion with a lower confidence.

use super::frontal::{f, Ctx, Found, Frame};

/// Mean brow ends from the pupil (outward u, down v; pupil distances), the
/// two sides averaged: the inner end is about over the inner eye corner, the
/// tail a fifth of a pupil distance beyond the outer one and 0.14 above the
/// eye line. Measured on the London set's templates (12 people).
const INNER_END: [f32; 2] = [-0.257, -0.25];
const OUTER_END: [f32; 2] = [0.42, -0.14];

/// Weight of the measured brow end against its mean position. Chosen
/// leave-one-out (means from 11 people, the 12th scored): 0.5 / 0.6 / 0.7 give
/// 0.047 / 0.045 / 0.045 over the four ends, both halves of the set best at 0.6.
const MEASURED_WEIGHT: f32 = 0.6;

/// The inner track ends where the contrast against the skin above falls
/// under this fraction of the seed's: the brow head's dark hair ends there
/// (the contrast keeps a plateau along the brow and halves within ≈ 0.06
/// pupil distances beyond the templates' inner end).
const INNER_KEEP: f32 = 0.75;

/// Ridge contrast at frame (u, v): the darker of skin above and below, minus the
/// ridge; `floor` keeps the lower sample above the eye.
fn ridge(c: &Ctx, fr: &Frame, u: f32, v: f32, floor: f32) -> f32 {
    let s = |u: f32, v: f32| {
        let q = fr.img(u, v);
        c.blur.sample(q[0], q[1])
    };
    s(u, v - 0.14).min(s(u, (v + 0.1).min(floor))) - s(u, v)
}

/// Share of the forehead's own brightness slope (from 0.28 to 0.14 above the
/// track) that is taken as shading continuing down to the track. 0.25 / 0.5 /
/// 0.75 / 1.0 give dlib-28 0.0289 / 0.0288 / 0.0288 / 0.0289 on the London
/// set (0 gives 0.0290), both halves better at each.
const SHADING_SLOPE: f32 = 0.5;

/// Contrast of frame (u, v) against the skin above it only: toward the nose
/// the skin below the brow head is the shadowed eye socket, so the two-sided
/// [`ridge`] fades there while the brow still goes on.
fn upper_contrast(c: &Ctx, fr: &Frame, u: f32, v: f32) -> f32 {
    let s = |u: f32, v: f32| {
        let q = fr.img(u, v);
        c.blur.sample(q[0], q[1])
    };
    shading_corrected_contrast(s(u, v - 0.28), s(u, v - 0.14), s(u, v))
}

/// How much darker `here` is than the skin `above` it, after the shading
/// slope of the forehead (`far_above` to `above`, the same distance again
/// higher) is continued down to `here` at [`SHADING_SLOPE`]. Between the
/// brows the skin darkens steadily from the lit forehead toward the nose
/// root, so bare skin there is darker than the skin above it without being
/// brow; the plain step kept the inner track running past the brow head on
/// such faces (4.1 of 006 and 008, 4.2 of 025 and 042). A brow is a step
/// that the slope above does not predict.
fn shading_corrected_contrast(far_above: f32, above: f32, here: f32) -> f32 {
    above - here - SHADING_SLOPE * (far_above - above)
}

/// One track step: the best of v−px … v+2px in column u by `contrast` (a brow
/// tail may fall steeply at its end).
fn step(px: f32, u: f32, v: f32, contrast: &impl Fn(f32, f32) -> f32) -> (f32, f32) {
    [v - px, v, v + px, v + 2.0 * px]
        .into_iter()
        .map(|vv| (vv, contrast(u, vv)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((v, 0.0))
}

/// Follows the ridge from (u0, v0) in direction `dir` (±1 in u) for at most
/// `len`, by `contrast(u, v)`; returns the visited (u, v, contrast) and the
/// index of the last column still clearly on the brow (contrast ≥ `keep`).
fn follow(
    px: f32,
    start: (f32, f32),
    dir: f32,
    len: f32,
    keep: f32,
    contrast: impl Fn(f32, f32) -> f32,
) -> (Vec<(f32, f32, f32)>, usize) {
    let (mut u, mut v) = start;
    let mut track = Vec::new();
    let mut last = 0;
    let mut gap = 0.0;
    while (u - start.0).abs() < len {
        u += dir * px;
        let (nv, s) = step(px, u, v, &contrast);
        // A brow rises by well under 0.15 pupil distances from its seed; its
        // tail falls by up to about 0.25 (4.3 to 4.5: ≈ 0.23, Farkas 1994 ex–os).
        v = nv.clamp(start.1 - 0.15, start.1 + 0.25);
        track.push((u, v, s));
        if s >= keep {
            last = track.len() - 1;
            gap = 0.0;
        } else {
            gap += px;
            if gap > 0.05 {
                break;
            }
        }
    }
    (track, last)
}

pub(super) fn brows(c: &Ctx, fr: &Frame, pl: [f32; 2], pr: [f32; 2], out: &mut Found) {
    let px = fr.px();
    for (pupil, subject_left) in [(pl, false), (pr, true)] {
        let pu = fr.uv(pupil);
        // Outward direction in u: toward the image edge on this side.
        let out_dir = if subject_left { 1.0 } else { -1.0 };
        // The lower ridge sample stays above the eye; beyond the outer eye
        // corner (≈ 0.22 pupil distances out from the pupil) there is no eye
        // below the brow tail, only the temple.
        let floor = |u: f32| {
            if (u - pu[0]) * out_dir > 0.25 {
                pu[1] + 0.1
            } else {
                pu[1] - 0.1
            }
        };
        // Seed: strongest ridge over the columns near the pupil.
        let mut seed = (pu[0], pu[1] - 0.35, f32::MIN);
        let mut k = -0.1;
        while k <= 0.15 {
            let u = pu[0] + out_dir * k;
            let mut v = pu[1] - 0.65;
            while v <= pu[1] - 0.15 {
                let s = ridge(c, fr, u, v, floor(u));
                if s > seed.2 {
                    seed = (u, v, s);
                }
                v += px;
            }
            k += 2.0 * px;
        }
        let keep = 0.1 * seed.2.max(1.0);
        // Inward stops short of the midline; outward up to 0.75 pupil distances.
        let inward_len = (seed.0.abs() - 0.04).max(0.05);
        let keep_in = INNER_KEEP * upper_contrast(c, fr, seed.0, seed.1).max(1.0);
        let (inner_track, i_in) = follow(
            px,
            (seed.0, seed.1),
            -out_dir,
            inward_len,
            keep_in,
            |u, v| upper_contrast(c, fr, u, v),
        );
        let outward_len = 0.75 - (seed.0 - pu[0]) * out_dir;
        let (outer_track, i_out) =
            follow(px, (seed.0, seed.1), out_dir, outward_len, keep, |u, v| {
                ridge(c, fr, u, v, floor(u))
            });
        let conf = (seed.2 / 40.0).clamp(0.15, 0.75);
        let inner = inner_track
            .get(i_in)
            .map(|p| (p.0, p.1))
            .unwrap_or((seed.0, seed.1));
        let outer_end = outer_track
            .get(i_out)
            .map(|p| (p.0, p.1))
            .unwrap_or((seed.0, seed.1));
        // Tail beyond the pupil (anthropometrically ≈ 0.3–0.5 pupil distances):
        // a track that fades earlier is extended along its own line.
        let reach = (outer_end.0 - pu[0]) * out_dir;
        let (outer, outer_conf) = if reach >= 0.25 {
            (outer_end, conf * 0.9)
        } else {
            let u = pu[0] + out_dir * 0.4;
            ((u, outer_end.1 + 0.3 * (u - outer_end.0).abs() * 0.3), 0.2)
        };
        // Top (4.3/4.4): the README's point is the mean of "top of the brow
        // above the pupil" and "top of the brow", which sit just outside the
        // pupil column; its height is the upper brow edge (halfway from the
        // ridge to the skin above) on the track at that column.
        let u_top = pu[0] + out_dir * 0.04;
        let v_ridge = inner_track[..=i_in.min(inner_track.len().saturating_sub(1))]
            .iter()
            .chain(std::iter::once(&(seed.0, seed.1, seed.2)))
            .chain(outer_track[..=i_out.min(outer_track.len().saturating_sub(1))].iter())
            .min_by(|a, b| (a.0 - u_top).abs().total_cmp(&(b.0 - u_top).abs()))
            .map_or(seed.1, |p| p.1);
        let sample = |u: f32, v: f32| {
            let q = fr.img(u, v);
            c.blur.sample(q[0], q[1])
        };
        let half = 0.5 * (sample(u_top, v_ridge) + sample(u_top, v_ridge - 0.2));
        let mut v = v_ridge;
        while v > v_ridge - 0.2 && sample(u_top, v) <= half {
            v -= px;
        }
        let top = (u_top, v);
        let (inner_id, top_id, outer_id) = if subject_left {
            (f(4, 1), f(4, 3), f(4, 5))
        } else {
            (f(4, 2), f(4, 4), f(4, 6))
        };
        // The brow ends are where the ridge fades, which a tracker finds with
        // much scatter; each is averaged with its mean position from the
        // pupil, the measurement weighted 0.6 (a shape prior, as in a point
        // distribution model).
        let prior = |du: f32, dv: f32| (pu[0] + out_dir * du, pu[1] + dv);
        let blend = |m: (f32, f32), p: (f32, f32)| {
            let w = MEASURED_WEIGHT;
            (w * m.0 + (1.0 - w) * p.0, w * m.1 + (1.0 - w) * p.1)
        };
        let inner = blend(inner, prior(INNER_END[0], INNER_END[1]));
        let outer = blend(outer, prior(OUTER_END[0], OUTER_END[1]));
        out.insert(inner_id, (fr.img(inner.0, inner.1), conf));
        out.insert(outer_id, (fr.img(outer.0, outer.1), outer_conf));
        out.insert(top_id, (fr.img(top.0, top.1), conf));
    }
}

#[cfg(test)]
mod tests {
    use super::shading_corrected_contrast;

    /// A synthetic forehead column: brightness falls 1 level per pixel from
    /// the hairline toward the nose (shading), with a 30-level dark brow at
    /// rows 40..50. Samples are 14 px apart, as 0.14 pupil distances are at
    /// 100 px per pupil distance.
    fn column(row: f32) -> f32 {
        let skin = 200.0 - row;
        if (40.0..50.0).contains(&row) {
            skin - 30.0
        } else {
            skin
        }
    }

    fn contrast_at(row: f32) -> f32 {
        shading_corrected_contrast(column(row - 28.0), column(row - 14.0), column(row))
    }

    #[test]
    fn shaded_bare_skin_scores_below_the_plain_step() {
        // Bare skin below the brow: the plain step sees 14 levels of
        // "contrast" from shading alone; the corrected one half of that.
        let row = 80.0;
        let plain = column(row - 14.0) - column(row);
        assert!((plain - 14.0).abs() < 1e-4);
        assert!(contrast_at(row) < 0.6 * plain, "{}", contrast_at(row));
    }

    #[test]
    fn brow_on_a_shaded_forehead_still_stands_out() {
        let brow = contrast_at(45.0);
        let skin = contrast_at(80.0);
        assert!(brow > 30.0, "brow contrast {brow}");
        assert!(brow > 4.0 * skin, "brow {brow} vs skin {skin}");
    }

    #[test]
    fn flat_lighting_leaves_the_step_unchanged() {
        assert_eq!(shading_corrected_contrast(150.0, 150.0, 120.0), 30.0);
    }
}
