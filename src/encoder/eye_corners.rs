//! Second measurements of the eye corners, beside the lid parabolas' ends:
//! the outer corner as the tip of the sclera wedge, the inner corner as the
//! end of the lid line.
//!
//! The lid parabolas of the eye template ([`super::eye_template`]) end where
//! their valley and edge response fades; beyond the outer canthus the upper
//! lashes (and eyeliner) often run on along the eye line, so the parabola's end
//! lies past the corner. The corner itself is where the two lid margins meet:
//! the end of the bright wedge of sclera between them. On the valley image
//! (local mean minus the lightly blurred gray, large on dark lines) the sclera
//! is low and the lid lines high, so the wedge is followed outward from beside
//! the iris, column by column across the eye line, while the column holds a
//! run of pixels, connected to the track, that stay closer to the sclera's
//! level than to the lid line's; the corner
//! is the first column past them, at the height the wedge has drifted to. Does not fit
//! the lids or find the pupil, and never moves a corner outward past the
//! template's (the wedge is searched only inside the parabolas).
//!
//! At the inner corner the parabolas end too early and too high: the upper
//! lid bends down toward the caruncle to meet the lower lid below the
//! parabolas' corner line. There the lid line is followed on from the
//! template's corner toward the nose, falling freely and barely rising, to
//! where its darkness fades ([`lid_line_end`]).

use super::eye_template::EyeFit;
use super::raster::Plane;

/// How far from the sclera's valley level toward the upper lid line's a column
/// may rise and still count as open eye (halfway; 0.4 / 0.5 / 0.6 score alike
/// on the London set, 0.7 a little worse).
const OPEN_FRACTION: f32 = 0.5;

/// The tip of the sclera wedge toward one corner of a fitted eye, or `None`
/// when the sclera beside the iris is not clearly lighter than the lid line
/// (then the template's corner stands). `toward_right` picks the corner on the
/// image's right (`fit.corner_right`); `theta` is the eye-line angle.
pub fn sclera_tip(
    valley: &Plane,
    fit: &EyeFit,
    theta: f32,
    toward_right: bool,
) -> Option<[f32; 2]> {
    let r = fit.iris_radius.max(1.0);
    let (e1, e2) = ([theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]);
    let xe = [
        0.5 * (fit.corner_left[0] + fit.corner_right[0]),
        0.5 * (fit.corner_left[1] + fit.corner_right[1]),
    ];
    let dot = |p: [f32; 2], e: [f32; 2]| (p[0] - xe[0]) * e[0] + (p[1] - xe[1]) * e[1];
    let corner = if toward_right {
        fit.corner_right
    } else {
        fit.corner_left
    };
    // Along e1 toward the chosen corner.
    let s = if dot(corner, e1) >= 0.0 { 1.0 } else { -1.0 };
    let b = dot(corner, e1).abs().max(r);
    let at = |x1: f32, x2: f32| {
        valley.sample(
            xe[0] + x1 * e1[0] + x2 * e2[0],
            xe[1] + x1 * e1[1] + x2 * e2[1],
        )
    };
    let p1 = dot(fit.pupil, e1);
    // Lid line level: the upper lid beside the iris (its darkest pixel near
    // the parabola in each of a few columns, where the parabola stands well
    // above the corner line).
    let a = -dot(fit.upper_lid, e2);
    let lid_columns: Vec<f32> = (0..=8)
        .map(|k| p1 + s * (1.4 * r + 0.1 * r * k as f32))
        .filter(|x1| x1.abs() <= 0.85 * b)
        .map(|x1| {
            let h = a * (1.0 - (x1 / b).powi(2));
            (-2..=2)
                .map(|j| at(x1, -h + 0.25 * j as f32))
                .fold(f32::MIN, f32::max)
        })
        .collect();
    if lid_columns.is_empty() {
        return None;
    }
    let lid = lid_columns.iter().sum::<f32>() / lid_columns.len() as f32;
    // Lower lid height of the template at the corner line's centre.
    let c = dot(fit.lower_lid, e2);
    // The template's lid envelope at x1 (widened by one pixel).
    let envelope = |x1: f32| {
        let taper = (1.0 - (x1 / b).powi(2)).max(0.0);
        (-a * taper - 1.0, c * taper + 1.0)
    };
    // The least dark pixel of a column, searched within `half` of `mid` and
    // inside the envelope.
    let col_min = |x1: f32, mid: f32, half: f32| {
        let (lo, hi) = envelope(x1);
        let mut best = (mid, f32::MAX);
        let mut x2 = (mid - half).max(lo);
        while x2 <= (mid + half).min(hi) {
            let v = at(x1, x2);
            if v < best.1 {
                best = (x2, v);
            }
            x2 += 0.5;
        }
        best
    };
    // The run of open pixels (valley under `open`) of a column that holds the
    // track or lies within a pixel of it, no further than `half` from it and
    // inside the envelope: the wedge is one connected region, so open skin
    // beyond a lid line does not count. Returns the run's least dark pixel.
    let open_run = |x1: f32, mid: f32, half: f32, open: f32| {
        let (lo, hi) = envelope(x1);
        let inside = |x2: f32| x2 >= lo && x2 <= hi && (x2 - mid).abs() <= half;
        let seed = [0.0, -0.5, 0.5, -1.0, 1.0]
            .into_iter()
            .map(|d| mid + d)
            .find(|&x2| inside(x2) && at(x1, x2) < open)?;
        let mut best = (seed, at(x1, seed));
        for step in [-0.5f32, 0.5] {
            let mut x2 = seed + step;
            while inside(x2) {
                let v = at(x1, x2);
                if v >= open {
                    break;
                }
                if v < best.1 {
                    best = (x2, v);
                }
                x2 += step;
            }
        }
        Some(best)
    };
    // Sclera beside the iris, between the lids' heights there.
    let start = p1 + s * 1.45 * r;
    let (x2_start, sclera) = col_min(start, 0.0, 0.5 * r);
    if lid - sclera < 4.0 {
        return None;
    }
    let open = sclera + OPEN_FRACTION * (lid - sclera);
    let (mut x1, mut track) = (start, x2_start);
    let mut last = None;
    while x1 * s <= b {
        let Some((x2, _)) = open_run(x1, track, 0.3 * r, open) else {
            break;
        };
        track += (x2 - track).clamp(-0.25, 0.25);
        last = Some((x1, track));
        x1 += s * 0.5;
    }
    let (x1, x2) = last?;
    let x1 = x1 + s * 0.5;
    Some([
        xe[0] + x1 * e1[0] + x2 * e2[0],
        xe[1] + x1 * e1[1] + x2 * e2[1],
    ])
}

/// How far the lid line's darkness may fade, as a fraction of its level at
/// the template's inner corner, before the track ends (0.4 / 0.5 / 0.6 / 0.7
/// score alike on the London set).
const LID_FADE: f32 = 0.5;

/// The inner corner as the end of the lid line: toward the canthus the upper
/// lid bends down to meet the lower one, past the parabolas' end. From the
/// template's inner corner the darkest line is followed toward the nose,
/// column by column across the eye line, free to fall up to three pixels per
/// pixel and to rise one pixel in four, until its valley response fades under
/// [`LID_FADE`] of its level at the start (at most 0.6 iris radii on).
/// `toward_right` picks the corner on the image's right. `None` when the
/// line is too faint to follow.
pub fn lid_line_end(
    valley: &Plane,
    fit: &EyeFit,
    theta: f32,
    toward_right: bool,
) -> Option<[f32; 2]> {
    let r = fit.iris_radius.max(1.0);
    let (e1, e2) = ([theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]);
    let o = if toward_right {
        fit.corner_right
    } else {
        fit.corner_left
    };
    let s = if toward_right { 1.0 } else { -1.0 };
    let at = |x1: f32, x2: f32| {
        valley.sample(
            o[0] + x1 * e1[0] + x2 * e2[0],
            o[1] + x1 * e1[1] + x2 * e2[1],
        )
    };
    let col_max = |x1: f32, lo: f32, hi: f32| {
        let mut best = (lo, f32::MIN);
        let mut x2 = lo;
        while x2 <= hi {
            let v = at(x1, x2);
            if v > best.1 {
                best = (x2, v);
            }
            x2 += 0.5;
        }
        best
    };
    let (mut track, level) = col_max(0.0, -1.0, 1.0);
    if level < 4.0 {
        return None;
    }
    let fade = LID_FADE * level;
    let mut x1 = 0.0f32;
    let mut last = (0.0, track);
    while x1.abs() < 0.6 * r {
        x1 += s * 0.5;
        let (x2, v) = col_max(x1, track - 0.125, track + 1.5);
        if v < fade {
            break;
        }
        track = x2;
        last = (x1, track);
    }
    Some([
        o[0] + last.0 * e1[0] + last.1 * e2[0],
        o[1] + last.0 * e1[1] + last.1 * e2[1],
    ])
}
