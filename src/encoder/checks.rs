//! Plausibility of an encoding, per view and for the pair, and the refusal
//! that follows from it: a result below [`PLAUSIBLE`] is never turned into
//! a model (a monster), the caller gets a [`Refusal`] saying what is wrong.
//!
//! Per view the score combines the face-presence score (Face Mesh's
//! frontally, the detector's in profile) with the shape residual of
//! [`super::shape_check`]. For the pair, the heights of the points both
//! photos show must agree after the alignment, and the skin tones of the two
//! faces must match: a frontal and a profile of two people differ in one or
//! both (not always: people of like proportions and tone pass). Thresholds were set on the 12 tuning people only
//! (their largest values, with margin; BENCHMARKS.md lists them and what is
//! refused on the development set). It computes nothing about the points
//! themselves.

use mimic_proto::FeatureId;

use super::intake::View;
use super::shape_check;
use super::types::{Encoding, Plausibility, Refusal, ViewCheck, ViewPoints, PLAUSIBLE};

/// Shape residual (normaliser units), frontal and profile, that still
/// scores 1, and the one that scores 0; [`PLAUSIBLE`] lies halfway. The
/// tuning people's encodings reach 0.043 frontally and 0.072 in profile
/// (the development set's profiles, which have no truth but a residual all
/// the same, 0.077).
pub const RESIDUAL_OK: [f32; 2] = [0.08, 0.08];
const RESIDUAL_BAD: [f32; 2] = [0.16, 0.14];
/// Face-presence score that scores 1 and the one that scores 0.
const FACE_OK: f32 = 0.8;
const FACE_BAD: f32 = 0.3;
/// Height disagreement (fraction of the frontal eye–chin height) above which
/// the two photos are taken for two people: the tuning people's own pairs
/// reach 0.032 — and so do pairs of two different people (0.014–0.035), so
/// this catches only gross mismatches of proportion.
pub const MAX_HEIGHT_DISAGREEMENT: f32 = 0.06;
/// Cheek-chromaticity distance (per cent) above which the photos are taken
/// for two people: 1.5 × the largest of the tuning people's own pairs
/// (2.35); it catches 30 % of the pairs of two different tuning people.
pub const MAX_SKIN_TONE_DIFFERENCE: f32 = 3.5;

fn ramp(x: f32, good: f32, bad: f32) -> f32 {
    ((x - bad) / (good - bad)).clamp(0.0, 1.0)
}

/// One view's check from its points, face-presence score and sharpness.
pub fn view_check(points: &ViewPoints, face_score: f32, sharpness: f32) -> ViewCheck {
    let k = match points.view {
        View::Front => 0,
        View::Profile => 1,
    };
    let shape_residual =
        shape_check::residual(points.view, &points.points).unwrap_or(f32::INFINITY);
    let shape = ramp(shape_residual, RESIDUAL_OK[k], RESIDUAL_BAD[k]);
    let face = ramp(face_score, FACE_OK, FACE_BAD);
    ViewCheck {
        score: shape.min(face),
        face_score,
        shape_residual,
        sharpness,
    }
}

/// The RMS height disagreement of the alignment over the frontal eye–chin
/// height (0 when that height is unknown).
pub fn height_disagreement(enc: &Encoding) -> f32 {
    let f = &enc.front;
    let (Some(a), Some(b), Some(chin)) = (
        f.get(FeatureId::of(3, 5)),
        f.get(FeatureId::of(3, 6)),
        f.get(FeatureId::of(2, 1)),
    ) else {
        return 0.0;
    };
    let height = (chin[1] - 0.5 * (a[1] + b[1])).abs();
    if height < 1.0 {
        return 0.0;
    }
    enc.alignment.rms_px / height
}

/// All checks of an encoding, from each view's (face-presence score,
/// sharpness).
pub fn evaluate(enc: &Encoding, front: (f32, f32), profile: (f32, f32)) -> Plausibility {
    Plausibility {
        front: view_check(&enc.front, front.0, front.1),
        profile: view_check(&enc.profile, profile.0, profile.1),
        height_disagreement: height_disagreement(enc),
        skin_tone_difference: 0.0,
    }
}

/// The refusal the checks call for, if any.
pub fn refusal(p: &Plausibility) -> Option<Refusal> {
    for (view, c) in [(View::Front, &p.front), (View::Profile, &p.profile)] {
        if c.score < PLAUSIBLE {
            let detail = if c.face_score < 0.5 * (FACE_OK + FACE_BAD) {
                format!("the face model's score is {:.2}", c.face_score)
            } else if c.shape_residual.is_finite() {
                format!(
                    "their layout is {:.2} away from any face shape",
                    c.shape_residual
                )
            } else {
                "too few points were found".to_string()
            };
            return Some(Refusal::Implausible { view, detail });
        }
    }
    if p.height_disagreement > MAX_HEIGHT_DISAGREEMENT {
        return Some(Refusal::NotOnePerson {
            detail: format!(
                "the heights of eyes, nose, mouth and chin disagree by {:.1} % of the face after aligning the photos",
                100.0 * p.height_disagreement
            ),
        });
    }
    if p.skin_tone_difference > MAX_SKIN_TONE_DIFFERENCE {
        return Some(Refusal::NotOnePerson {
            detail: format!(
                "the skin tones of the two faces differ by {:.1} (the same person under the same light differs by less than {MAX_SKIN_TONE_DIFFERENCE})",
                p.skin_tone_difference
            ),
        });
    }
    None
}
