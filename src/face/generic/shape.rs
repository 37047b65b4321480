//! The anatomical shape of Mimic's built-in face, as continuous functions.
//!
//! The surface is a *shell* — at every height `y` a horizontal cross-section
//! running from the midline profile to the ear, written as a superellipse
//! quadrant — plus local anatomical reliefs added in depth: nose ridge and alae,
//! brow ridge, orbits with eyelids draped over the eyeball, cheekbones, temples,
//! lips and the dental arch, mentolabial sulcus and chin. Below the jaw line the
//! submental surface is a Bézier sweep from the jaw line back to the throat, and
//! the neck is an elliptic cylinder.
//!
//! Units are centimetres; +x is the subject's left, +y up, +z toward the viewer;
//! y = 0 is the pupil line, z = 0 the plane of the ears (tragion). Target
//! proportions are adult means from Farkas, *Anthropometry of the Head and
//! Face* (2nd ed., 1994), averaged over men and women (see `tests/generic_face.rs`).
//! This module only evaluates positions; `grid` decides where vertices go.

use super::curve::{bump, bump2, lerp, monotone, smoothstep};
use glam::Vec3;
use std::f32::consts::FRAC_PI_2;

/// Horizontal position of the pupils (half the inter-pupil distance, ≈ 6.3 cm).
pub(crate) const PUPIL_X: f32 = 3.15;
/// Inner eye corner (endocanthion) x: en–en ≈ 3.25 cm.
pub(crate) const EN_X: f32 = 1.63;
/// Outer eye corner (exocanthion) x: ex–en ≈ 3.1 cm.
pub(crate) const EX_X: f32 = 4.73;
/// Outer eye corner lift (canthal tilt ≈ 4°).
pub(crate) const EX_LIFT: f32 = 0.2;
/// Mouth corner (cheilion) x: ch–ch ≈ 5.2 cm.
pub(crate) const CH_X: f32 = 2.6;
/// Height of the mouth line (stomion) at the midline.
pub(crate) const STO_Y: f32 = -6.35;
/// Centre and radius of the left eyeball (+x); the right one is its mirror.
pub(crate) const EYE_CENTER: Vec3 = Vec3::new(PUPIL_X, 0.05, 7.55);
pub(crate) const EYE_RADIUS: f32 = 1.25;
/// Semi-axes of the ellipsoid the eyelids drape over (x medial, x lateral,
/// y above, y below the eye centre) — wider than the
/// eyeball so the lids wrap round it to the canthi — and the lid thickness.
const LID_AXES: (f32, f32, f32, f32) = (1.9, 1.62, 1.45, 2.0);
const LID_THICKNESS: f32 = 0.12;

/// Half-width of the head at the ear edge of the mask, by height (bitragion
/// ≈ 14 cm, face width zy–zy ≈ 13.4 cm, narrowing to the temples and neck).
fn half_width(y: f32) -> f32 {
    monotone(
        &[
            (-11.0, 4.9),
            (-9.0, 5.2),
            (-7.0, 5.8),
            (-5.0, 6.4),
            (-2.5, 6.9),
            (0.0, 7.0),
            (2.0, 6.95),
            (4.0, 6.75),
            (6.5, 6.35),
            (8.5, 5.9),
            (10.0, 5.4),
        ],
        y,
    )
}

/// Depth of the mask's ear edge.
fn side_z(y: f32) -> f32 {
    monotone(&[(-11.0, 0.2), (-3.0, 0.5), (5.0, 0.8), (10.0, 2.2)], y)
}

/// Midline profile of the face *base* (without nose, lips and chin relief).
fn base_mid_z(y: f32) -> f32 {
    monotone(
        &[
            (-11.0, 8.9),
            (-9.8, 9.2),
            (-8.5, 9.35),
            (-7.0, 9.5),
            (-6.35, 9.55),
            (-5.5, 9.6),
            (-4.3, 9.5),
            (-3.0, 9.25),
            (-1.5, 9.2),
            (0.0, 9.45),
            (1.0, 9.75),
            (2.0, 10.0),
            (3.5, 10.05),
            (5.0, 9.8),
            (6.5, 9.2),
            (8.2, 8.1),
            (9.5, 6.9),
        ],
        y,
    )
}

/// Superellipse exponent of the horizontal cross-section: larger is flatter in
/// front (forehead, cheeks), 2 is elliptic (mouth, chin).
fn section_exponent(y: f32) -> f32 {
    monotone(
        &[
            (-11.0, 1.9),
            (-6.0, 1.95),
            (-3.0, 2.05),
            (0.0, 2.15),
            (3.0, 2.25),
            (8.0, 2.15),
            (10.0, 2.0),
        ],
        y,
    )
}

/// The shell point at lateral parameter `a` ∈ [0, 1] (0 midline, 1 ear) and
/// height `y`: returns (x, z).
pub(crate) fn shell(a: f32, y: f32) -> (f32, f32) {
    let e = 2.0 / section_exponent(y);
    let th = a.clamp(0.0, 1.0) * FRAC_PI_2;
    let x = half_width(y) * th.sin().max(0.0).powf(e);
    let zs = side_z(y);
    let z = zs + (base_mid_z(y) - zs) * th.cos().max(0.0).powf(e);
    (x, z)
}

/// The lateral parameter whose shell point at height `y` has abscissa `x`.
pub(crate) fn a_for_x(x: f32, y: f32) -> f32 {
    let (mut lo, mut hi) = (0.0_f32, 1.0_f32);
    for _ in 0..26 {
        let mid = 0.5 * (lo + hi);
        if shell(mid, y).0 < x {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Upper vermilion border (labrale superius line) with the Cupid's bow.
/// Tables that start at the midline carry a mirrored knot so the curve is
/// even in x (smooth across the midline).
pub(crate) fn upper_lip_y(x: f32) -> f32 {
    monotone(
        &[
            (-0.55, -5.38),
            (0.0, -5.5),
            (0.55, -5.38),
            (1.0, -5.5),
            (1.63, -5.75),
            (CH_X, -6.12),
            (3.15, -5.75),
            (4.0, -5.5),
        ],
        x,
    )
}

/// Lower vermilion border (labrale inferius line).
pub(crate) fn lower_lip_y(x: f32) -> f32 {
    monotone(
        &[
            (-1.0, -7.15),
            (0.0, -7.25),
            (1.0, -7.15),
            (1.63, -6.95),
            (CH_X, -6.58),
            (3.15, -6.95),
            (4.0, -7.25),
        ],
        x,
    )
}

/// The mouth line (lips in contact, corners slightly raised).
pub(crate) fn mouth_y(x: f32) -> f32 {
    STO_Y + 0.05 * (x / CH_X).min(1.0).powi(2)
}

/// The jaw line (lower border of the mandible) seen from the front, as a
/// function of x: menton at the midline, gonion near x ≈ 5.
pub(crate) fn jaw_line_y(x: f32) -> f32 {
    monotone(
        &[
            (-1.63, -10.5),
            (0.0, -10.8),
            (1.63, -10.5),
            (CH_X, -10.1),
            (3.95, -9.3),
            (4.9, -8.7),
            (6.0, -8.4),
        ],
        x,
    )
}

/// Height of the eye line (the lids' meeting line at the canthi).
pub(crate) fn eye_line_y(x: f32) -> f32 {
    EX_LIFT * smoothstep(EN_X, EX_X, x)
}

/// How far the upper / lower lid margin sits above / below the eye line at x
/// (an almond: highest a little medial of the pupil, lowest a little lateral).
pub(crate) fn lid_opening(x: f32, upper: bool) -> f32 {
    if x <= EN_X || x >= EX_X {
        return 0.0;
    }
    let t = (x - EN_X) / (EX_X - EN_X);
    // Skewed sine: peak at t ≈ 0.45 (upper) or 0.55 (lower).
    let (peak, height) = if upper { (0.45, 0.52) } else { (0.55, 0.5) };
    let s = if t < peak {
        0.5 * t / peak
    } else {
        0.5 + 0.5 * (t - peak) / (1.0 - peak)
    };
    height * (std::f32::consts::PI * s).sin().powf(0.8)
}

/// Depth relief added to the shell at (x, y), x ≥ 0.
pub(crate) fn relief(x: f32, y: f32) -> f32 {
    let x = x.abs();
    let mut dz = 0.0;

    // Nose: a rounded dorsal ridge whose height above the face grows from the
    // nasion to the tip and drops under the columella, and two alar lobes.
    let ridge_h = monotone(
        &[
            (-4.4, 0.0),
            (-4.2, 1.0),
            (-4.0, 2.2),
            (-3.75, 2.5),
            (-3.4, 2.4),
            (-3.0, 2.05),
            (-2.0, 1.45),
            (-1.0, 1.05),
            (0.0, 0.65),
            (1.0, 0.2),
            (1.7, 0.0),
        ],
        y,
    );
    let ridge_w = monotone(
        &[
            (-4.4, 0.75),
            (-3.75, 0.95),
            (-3.0, 0.95),
            (-2.0, 0.9),
            (0.0, 0.8),
            (1.7, 0.9),
        ],
        y,
    );
    let s = x / ridge_w;
    let ridge = if s < 1.0 {
        ridge_h * (1.0 - s * s).powf(1.6)
    } else {
        0.0
    };
    let ala = 1.05 * bump2(x, y, 1.12, -3.85, 0.62, 0.5);
    dz += smooth_max(ridge, ala, 0.25);

    // Brow ridge (supraorbital margin) and glabella.
    let brow_y = 1.65 + 0.3 * bump((x - 2.9) / 2.6);
    dz += 0.32
        * bump((y - brow_y) / 0.85)
        * (1.0 - smoothstep(4.6, 6.0, x))
        * smoothstep(0.2, 1.2, x);
    dz += 0.18 * bump2(x, y, 0.0, 1.9, 1.3, 0.9);

    // Cheekbones (malar eminence) and the hollow of the temples.
    dz += 0.65 * bump2(x, y, 4.4, -1.55, 2.0, 1.4);
    dz -= 0.35 * bump2(x, y, 5.8, 2.6, 1.3, 1.7);
    // Soft cheek fullness lateral to the nasolabial fold.
    dz += 0.5 * bump2(x, y, 3.6, -4.5, 2.4, 2.6);
    dz += 0.35 * bump2(x, y, 4.9, -5.0, 1.6, 2.0);
    // Nasolabial groove beside the alae.
    dz -= 0.1 * bump2(x, y, 2.0, -4.0, 0.5, 1.2);

    // Dental arch: the mouth region curves back faster than the cheeks.
    let arch = monotone(
        &[
            (-10.0, 0.0),
            (-8.5, 0.4),
            (-6.6, 0.65),
            (-5.5, 0.45),
            (-4.5, 0.2),
            (-3.5, 0.0),
        ],
        y,
    );
    dz -= arch * smoothstep(0.0, 3.6, x);

    // Lips: vermilion cushions between each border and the mouth line.
    let lip_fade = 1.0 - smoothstep(CH_X - 1.1, CH_X + 0.1, x);
    let ls = upper_lip_y(x.min(CH_X));
    let li = lower_lip_y(x.min(CH_X));
    let sto = mouth_y(x);
    let up_c = lerp(ls, sto, 0.35);
    let up_h = (sto - ls).abs().max(0.05) * 0.95;
    dz += 0.8 * lip_fade * bump((y - up_c) / up_h);
    let lo_c = lerp(sto, li, 0.5);
    let lo_h = (sto - li).abs().max(0.05) * 0.95;
    dz += 0.8 * lip_fade * bump((y - lo_c) / lo_h);
    // Philtrum: a shallow groove between two ridges.
    dz -= 0.12 * bump2(x, y, 0.0, -4.9, 0.45, 0.6);

    // Mentolabial sulcus and the chin (mental protuberance).
    dz -= 0.22 * bump2(x, y, 0.0, -8.45, 2.2, 0.75);
    dz += 0.5 * bump2(x, y, 0.0, -9.85, 2.1, 1.05);

    dz
}

/// `max(a, b)` rounded over a width `k`.
fn smooth_max(a: f32, b: f32, k: f32) -> f32 {
    let h = (0.5 + 0.5 * (a - b) / k).clamp(0.0, 1.0);
    lerp(b, a, h) + k * h * (1.0 - h) * 0.5
}

/// A point of the face surface (shell + relief + eyelids) at lateral
/// parameter `a` and height `y`, on the x ≥ 0 half.
pub(crate) fn face_point(a: f32, y: f32) -> Vec3 {
    let (x, z0) = shell(a, y);
    // Relief fades out toward the ear so the mask edge stays clean.
    let fade = 1.0 - smoothstep(0.8, 0.97, a);
    let z = z0 + relief(x, y) * fade;
    Vec3::new(x, y, drape_lids(x, y, z))
}

/// Within the orbit, pulls the surface onto an ellipsoid just outside the
/// eyeball so the lids cover it (thesis §3.3.2: the eye sits behind the lids).
fn drape_lids(x: f32, y: f32, z_face: f32) -> f32 {
    let c = EYE_CENTER;
    let dx = (x - c.x) / if x < c.x { LID_AXES.0 } else { LID_AXES.1 };
    let dy = (y - c.y) / if y > c.y { LID_AXES.2 } else { LID_AXES.3 };
    let q = 1.0 - dx * dx - dy * dy;
    let r = EYE_RADIUS + LID_THICKNESS;
    let z_lid = c.z + r * q.max(0.0).sqrt();
    let e = ((x - c.x) / 1.8).hypot((y - c.y - 0.1) / if y > c.y { 1.3 } else { 1.6 });
    let w = 1.0 - smoothstep(0.7, 1.3, e);
    lerp(z_face, z_lid, w)
}

/// Front of the neck at the throat (the cervical point of thesis §5.2).
const THROAT_Y: f32 = -12.1;
const THROAT_Z: f32 = 4.7;
const NECK_HALF_WIDTH: f32 = 5.2;

/// A point of the neck at lateral parameter `a` and midline height `y`
/// (the rows rise a little toward the sides, following the jaw).
pub(crate) fn neck_point(a: f32, y: f32) -> Vec3 {
    let th = a.clamp(0.0, 1.0) * FRAC_PI_2;
    let rise = 1.1 * a * smoothstep(-14.5, THROAT_Y, y);
    let front_z = THROAT_Z - 0.1 * (THROAT_Y - y).max(0.0);
    // The neck's side edge lies in the ear plane (z = 0).
    Vec3::new(
        NECK_HALF_WIDTH * th.sin().max(0.0).powf(0.9),
        y + rise,
        front_z * th.cos().max(0.0).powf(0.9),
    )
}

/// The submental surface between the jaw line point `jaw` (w = 0) and the neck
/// at throat height (w = 1), as a quadratic Bézier that stays under the jaw.
pub(crate) fn under_chin(jaw: Vec3, a: f32, w: f32) -> Vec3 {
    let neck = neck_point(a, THROAT_Y);
    let ctrl = Vec3::new(
        lerp(jaw.x, neck.x, 0.5),
        lerp(jaw.y, neck.y, 0.8),
        lerp(jaw.z, neck.z, 0.4),
    );
    let u = 1.0 - w;
    jaw * (u * u) + ctrl * (2.0 * u * w) + neck * (w * w)
}

/// The top of the head (vertex) with a thin hair shell: head height
/// vertex–menton ≈ 23 cm (Farkas), menton at y = −10.8. The crown closes
/// on a short front-to-back ridge through it, where the halves meet.
pub(crate) const VERTEX: Vec3 = Vec3::new(0.0, 12.1, -1.0);
/// Half the length of the crown's closing ridge.
pub(crate) const RIDGE_HALF: f32 = 5.8;

/// Depth of the back of the head on the midline (opisthocranion ≈ 19.7 cm
/// behind the glabella, the nape and the back of the neck below it).
fn back_mid_z(y: f32) -> f32 {
    monotone(
        &[
            (-14.5, -5.0),
            (-12.0, -5.0),
            (-9.0, -5.6),
            (-6.0, -7.1),
            (-4.0, -8.4),
            (-2.0, -9.3),
            (0.0, -9.7),
            (2.0, -9.8),
            (4.0, -9.5),
            (6.0, -8.7),
            (7.5, -7.9),
        ],
        y,
    )
}

/// Outward (x) relief of the ear on the side of the head at height `y` and
/// depth `z`: a raised oval from brow level to the nose base, just behind
/// the tragion (the mask's edge, which it leaves untouched).
fn ear_relief(y: f32, z: f32) -> f32 {
    1.1 * bump2(z, y, -1.0, -1.4, 1.5, 2.9).powf(0.6)
}

/// A point of the back of the head or neck: from `edge` (the mask's edge
/// point of the same row, in the ear plane) round to the posterior midline
/// at the same height; `f` ∈ [0, 1] is the fraction of the way (1 = the
/// midline). The skull is widest a little behind the ears (euryon).
pub(crate) fn back_point(edge: Vec3, f: f32) -> Vec3 {
    let th = f.clamp(0.0, 1.0) * FRAC_PI_2;
    let y = edge.y;
    let e = 2.0 / lerp(2.0, 2.3, smoothstep(-9.0, -4.0, y));
    let euryon = 1.0 + 0.1 * (2.0 * th).sin() * smoothstep(-4.0, 1.0, y);
    let x = edge.x * th.cos().max(0.0).powf(e) * euryon;
    let z = edge.z + (back_mid_z(y) - edge.z) * th.sin().max(0.0).powf(e);
    let ear = if f < 0.5 { ear_relief(y, z) } else { 0.0 };
    Vec3::new(if f >= 1.0 { 0.0 } else { x + ear }, y, z)
}

/// A point of the crown between `p0` (on the head's top ring, where the
/// surface runs in direction `up`) at `t` = 0 and the ridge point at depth
/// `ridge_z` at `t` = 1: a quadratic Bézier in the vertical plane through
/// both, tangent to the surface below at `p0` and level at the ridge (so
/// the halves meet there smoothly).
pub(crate) fn crown_point(p0: Vec3, up: Vec3, ridge_z: f32, t: f32) -> Vec3 {
    // The ridge follows the sagittal curve of the skull, lower at its ends.
    let along = (ridge_z - VERTEX.z) / RIDGE_HALF;
    let end = Vec3::new(0.0, VERTEX.y - 0.8 * along * along, ridge_z);
    let axis = Vec3::new(0.0, p0.y, ridge_z);
    let h = p0 - axis;
    let radius = h.length().max(1e-4);
    let hn = h / radius;
    let rise = end.y - p0.y;
    let s = if up.y > 0.05 {
        rise / up.y
    } else {
        rise * 20.0
    };
    let reach = (up * s).dot(hn);
    let r = (radius + reach).clamp(0.45 * radius, radius);
    let ctrl = axis + hn * r + Vec3::Y * rise;
    let u = 1.0 - t;
    p0 * (u * u) + ctrl * (2.0 * u * t) + end * (t * t)
}

/// Height of the throat row.
pub(crate) const fn throat_y() -> f32 {
    THROAT_Y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateral_parameter_inverts_the_shell() {
        for y in [-10.0, -6.35, -3.75, 0.0, 2.2, 8.0] {
            let mut last = -1.0;
            for i in 0..=20 {
                let a = i as f32 / 20.0;
                let (x, _) = shell(a, y);
                assert!(x > last, "shell x not increasing at y {y}");
                last = x;
                assert!((shell(a_for_x(x, y), y).0 - x).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn the_nose_tip_is_the_most_forward_point_of_the_profile() {
        let tip = face_point(0.0, -3.75).z;
        for i in 0..=180 {
            let y = -10.8 + i as f32 * 0.1;
            assert!(
                face_point(0.0, y).z <= tip + 1e-4,
                "profile at y {y} ahead of the tip"
            );
        }
        // Lips ahead of the chin's sulcus, chin ahead of the sulcus too.
        let z = |y: f32| face_point(0.0, y).z;
        assert!(z(-5.8) > z(-8.45) && z(-9.85) > z(-8.45));
    }
}
