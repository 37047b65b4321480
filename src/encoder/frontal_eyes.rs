//! Eyes of the frontal pipeline ([`super::frontal`]): corners and lids of both
//! eyes (3.1–3.4, 3.7, 3.8, 3.11, 3.12) around the pupils found there.
//!
//! The corners and upper lids come from the lid parabolas of the deformable
//! template ([`super::eye_template`], thesis §4.2.2); each corner is the mean
//! of the parabolas' end and a second measurement ([`super::eye_corners`]):
//! the tip of the sclera wedge outside, the end of the lid line inside. The lower lid is measured
//! directly: below the pupil the dark iris gives way to the lower lid and the
//! cheek skin, and the lid margin is where the brightness profile along the
//! face's vertical crosses halfway from the iris' darkest level to the skin
//! level below the eye (the parabola's lower arc is only weakly driven there,
//! since the iris rim masks it). Does not find the pupils.

use super::eye_corners;
use super::eye_template;
use super::frontal::{f, Ctx, Found, Frame};

pub(super) fn eyes(
    c: &Ctx,
    fr: &Frame,
    pl: [f32; 2],
    pr: [f32; 2],
    r: f32,
    refine: bool,
    out: &mut Found,
) {
    let theta = fr.e1[1].atan2(fr.e1[0]);
    let local = c.gray.box_blur((0.08 * fr.d).max(2.0) as usize);
    // Valley term: local mean minus the lightly blurred gray.
    let mut valley = c.gray.clone();
    for (v, (b, m)) in valley
        .data
        .iter_mut()
        .zip(c.blur.data.iter().zip(&local.data))
    {
        *v = (m - b).max(0.0);
    }
    for (pupil, subject_left) in [(pl, false), (pr, true)] {
        let fit = if refine {
            eye_template::fit_lids(&valley, &c.mag, pupil, r, theta)
        } else {
            // Thesis baseline: corners and lids by the eye's proportions.
            let e1 = fr.e1;
            let e2 = fr.e2;
            let b = 2.6 * r;
            eye_template::EyeFit {
                pupil,
                iris_radius: r,
                corner_left: [pupil[0] - b * e1[0], pupil[1] - b * e1[1]],
                corner_right: [pupil[0] + b * e1[0], pupil[1] + b * e1[1]],
                upper_lid: [pupil[0] - 0.8 * r * e2[0], pupil[1] - 0.8 * r * e2[1]],
                lower_lid: [pupil[0] + 0.8 * r * e2[0], pupil[1] + 0.8 * r * e2[1]],
                quality: 0.2,
            }
        };
        let mut fit = fit;
        if refine {
            // Each corner is the mean of the parabolas' end and a second
            // measurement whose error tends the other way. Outside: the tip of
            // the sclera wedge (the lashes run on past the canthus; a shadowed
            // sclera ends early; weights 0.3–0.7 score alike on the London
            // set). Inside: the end of the lid line bending down toward the
            // caruncle (weights 0.5 / 0.75 / 1.0 score alike).
            let outer = eye_corners::sclera_tip(&valley, &fit, theta, subject_left);
            let inner = eye_corners::lid_line_end(&valley, &fit, theta, !subject_left);
            let (outer_corner, inner_corner) = if subject_left {
                (&mut fit.corner_right, &mut fit.corner_left)
            } else {
                (&mut fit.corner_left, &mut fit.corner_right)
            };
            for (corner, measured) in [(outer_corner, outer), (inner_corner, inner)] {
                if let Some(p) = measured {
                    *corner = [0.5 * (corner[0] + p[0]), 0.5 * (corner[1] + p[1])];
                }
            }
        }
        let q = (0.3 + fit.quality).clamp(0.2, 0.8);
        let (lower_lid, lower_q) = if refine {
            lower_lid_margin(c, fr, pupil).unwrap_or((fit.lower_lid, 0.2))
        } else {
            (fit.lower_lid, q)
        };
        // Subject's left eye is on the image's right: its outer corner is the
        // image-right corner.
        if subject_left {
            out.insert(f(3, 7), (fit.corner_right, q));
            out.insert(f(3, 11), (fit.corner_left, q));
            out.insert(f(3, 1), (fit.upper_lid, q));
            out.insert(f(3, 3), (lower_lid, lower_q));
        } else {
            out.insert(f(3, 8), (fit.corner_left, q));
            out.insert(f(3, 12), (fit.corner_right, q));
            out.insert(f(3, 2), (fit.upper_lid, q));
            out.insert(f(3, 4), (lower_lid, lower_q));
        }
    }
}

/// The lower lid margin below `pupil`: the halfway crossing of the vertical
/// brightness profile (a narrow band around the pupil column) between the
/// darkest iris level just below the pupil and the skin level under the eye.
/// `None` when the contrast is too small to measure.
fn lower_lid_margin(c: &Ctx, fr: &Frame, pupil: [f32; 2]) -> Option<([f32; 2], f32)> {
    let px = fr.px();
    let pu = fr.uv(pupil);
    let level_at = |dv: f32| fr.row_mean(&c.blur, pu[1] + dv, pu[0] - 0.03, pu[0] + 0.03);
    // Darkest point of the iris just below the pupil centre.
    let mut dark = (0.0f32, f32::MAX);
    let mut v = -0.02;
    while v <= 0.06 {
        let l = level_at(v);
        if l < dark.1 {
            dark = (v, l);
        }
        v += px;
    }
    // Skin under the eye (above the lid-cheek crease).
    let n = ((0.05 / px).ceil() as usize).max(1);
    let skin = (0..=n)
        .map(|k| level_at(0.17 + 0.05 * k as f32 / n as f32))
        .sum::<f32>()
        / (n + 1) as f32;
    let contrast = skin - dark.1;
    if contrast < 15.0 {
        return None;
    }
    let half = dark.1 + 0.5 * contrast;
    let mut v = dark.0;
    while v < 0.17 && level_at(v) < half {
        v += px;
    }
    let conf = (contrast / 80.0).clamp(0.25, 0.75);
    Some((fr.img(pu[0], v), conf))
}
