//! Region labels, feature points and jaw weights of the built-in face.
//!
//! Regions follow the parts thesis §5.2 deforms one by one (upper and lower
//! lip, nose bottom/middle/upper, eyelids, eyebrows, forehead, chin, throat,
//! cheeks) plus the jaw and the rigid sides. Feature points are MPEG-4 FDP
//! points (`research/mpeg4-fba.md` §6), placed on key grid nodes so they exist
//! at every level of detail. This module labels an already built mesh; it does
//! not move vertices.

use super::curve::smoothstep;
use super::grid::{col, row, HalfMesh, VertexInfo, VertexKind};
use super::shape::CH_X;
use crate::face::{FeatureId, Region};

/// Where a feature point sits: a key node, or the eye socket apex.
enum Place {
    /// Key row, key column, upper side of a slit.
    Node(usize, usize, bool),
    /// The vertex at the eyeball centre, whose x and y are the pupil's.
    Pupil,
}

/// Which half a feature point is on.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// x = 0.
    Mid,
    /// Subject's left, +x.
    Left,
    /// Subject's right, −x.
    Right,
}

/// Every feature point of `MODEL_FEATURES`, with its place on the half mesh.
fn feature_places() -> Vec<(FeatureId, Side, Place)> {
    use col::*;
    use row::*;
    use Place::Node as N;
    use Side::*;
    let f = FeatureId::of;
    vec![
        (f(2, 1), Mid, N(JAW, MID, false)),
        (f(2, 2), Mid, N(MOUTH, MID, true)),
        (f(2, 3), Mid, N(MOUTH, MID, false)),
        (f(2, 10), Mid, N(CHIN, MID, false)),
        (f(2, 11), Left, N(CHIN, EN, false)),
        (f(2, 12), Right, N(CHIN, EN, false)),
        (f(2, 13), Left, N(JAW, EX, false)),
        (f(2, 14), Right, N(JAW, EX, false)),
        (f(3, 1), Left, N(EYE, PUPIL, true)),
        (f(3, 2), Right, N(EYE, PUPIL, true)),
        (f(3, 3), Left, N(EYE, PUPIL, false)),
        (f(3, 4), Right, N(EYE, PUPIL, false)),
        (f(3, 5), Left, Place::Pupil),
        (f(3, 6), Right, Place::Pupil),
        // Eye corners as mirror pairs (odd = left, even = right, like every
        // FDP pair): 3.7 / 3.8 outer corners, 3.11 / 3.12 inner corners — the
        // convention the encoder and personalisation use.
        (f(3, 7), Left, N(EYE, EX, false)),
        (f(3, 8), Right, N(EYE, EX, false)),
        (f(3, 11), Left, N(EYE, EN, false)),
        (f(3, 12), Right, N(EYE, EN, false)),
        (f(4, 1), Left, N(BROW_LOW, EN, false)),
        (f(4, 2), Right, N(BROW_LOW, EN, false)),
        (f(4, 3), Left, N(BROW, PUPIL, false)),
        (f(4, 4), Right, N(BROW, PUPIL, false)),
        (f(4, 5), Left, N(BROW_LOW, SIDE1, false)),
        (f(4, 6), Right, N(BROW_LOW, SIDE1, false)),
        (f(5, 1), Left, N(NOSE_LOW, PUPIL, false)),
        (f(5, 2), Right, N(NOSE_LOW, PUPIL, false)),
        (f(5, 3), Left, N(NOSE_MID, EX, false)),
        (f(5, 4), Right, N(NOSE_MID, EX, false)),
        (f(8, 1), Mid, N(UPPER_LIP, MID, false)),
        (f(8, 2), Mid, N(LOWER_LIP, MID, false)),
        (f(8, 3), Left, N(MOUTH, CH, false)),
        (f(8, 4), Right, N(MOUTH, CH, false)),
        (f(8, 9), Right, N(UPPER_LIP, BOW, false)),
        (f(8, 10), Left, N(UPPER_LIP, BOW, false)),
        (f(9, 1), Left, N(NOSE_TIP, EN, false)),
        (f(9, 2), Right, N(NOSE_TIP, EN, false)),
        (f(9, 3), Mid, N(NOSE_TIP, MID, false)),
        (f(9, 4), Right, N(SUBNASALE, NOSE_SIDE, false)),
        (f(9, 5), Left, N(SUBNASALE, NOSE_SIDE, false)),
        (f(9, 12), Mid, N(EYE, MID, false)),
        (f(9, 15), Mid, N(SUBNASALE, MID, false)),
        (f(10, 1), Left, N(BROW_LOW, EAR, false)),
        (f(10, 2), Right, N(BROW_LOW, EAR, false)),
        (f(10, 5), Left, N(PHILTRUM, EAR, false)),
        (f(10, 6), Right, N(PHILTRUM, EAR, false)),
        (f(11, 1), Mid, N(HAIRLINE, MID, false)),
        (f(11, 2), Right, N(FOREHEAD, SIDE2, false)),
        (f(11, 3), Left, N(FOREHEAD, SIDE2, false)),
        (f(11, 4), Mid, N(TOP, MID, false)),
        (FeatureId::Throat, Mid, N(THROAT, MID, false)),
    ]
}

/// Feature points as (id, half-mesh vertex, side); `side` tells whether to
/// take the vertex itself or its mirror image.
pub(crate) fn landmarks(half: &HalfMesh) -> Vec<(FeatureId, u32, Side)> {
    feature_places()
        .into_iter()
        .map(|(id, side, place)| {
            let v = match place {
                Place::Node(r, c, upper) => half.key_vertex(r, c, upper),
                Place::Pupil => half.eye_socket,
            };
            (id, v, side)
        })
        .collect()
}

/// The region of a half-mesh vertex at abscissa `x`.
pub(crate) fn region(v: &VertexInfo, x: f32) -> Region {
    use col::*;
    use row::*;
    let (r, c) = (v.row, v.col);
    let rf = |k: usize| k as f32;
    let cf = |k: usize| k as f32;
    match v.kind {
        VertexKind::EyeSocket => return Region::UpperEyelid,
        VertexKind::MouthBack => return Region::UpperLip,
        VertexKind::Skin => {}
    }
    // The back of the head and neck and the crown.
    if c > cf(EAR) + 0.5 || r > rf(TOP) + 0.5 {
        return Region::Head;
    }
    if r < rf(THROAT) + 0.5 {
        return Region::Throat;
    }
    if c >= cf(SIDE3) && r > rf(JAW) {
        return Region::Side;
    }
    if r < rf(JAW) + 0.5 {
        return if c < cf(CH) {
            Region::Chin
        } else {
            Region::Jaw
        };
    }
    let lower_side_of_mouth = r < rf(MOUTH) || (r == rf(MOUTH) && v.slit_upper == Some(false));
    if lower_side_of_mouth {
        if c < cf(CH) && r >= rf(LOWER_LIP) - 1e-4 {
            return Region::LowerLip;
        }
        return if c < cf(CH) {
            Region::Chin
        } else {
            Region::Jaw
        };
    }
    if r <= rf(PHILTRUM) + 0.5 && x <= CH_X + 1e-4 {
        return Region::UpperLip;
    }
    if r < rf(NOSE_LOW) - 1e-4 && c <= cf(EN) {
        return Region::NoseBottom;
    }
    if r < rf(LOWER_LID) && c <= cf(NOSE_SIDE) {
        return Region::NoseMiddle;
    }
    if r < rf(UPPER_LID) + 0.5 && c < cf(EN) {
        return Region::NoseUpper;
    }
    if (cf(EN)..=cf(EX)).contains(&c) {
        if r >= rf(LOWER_LID) && (r < rf(EYE) || v.slit_upper == Some(false)) {
            return Region::LowerEyelid;
        }
        if r >= rf(EYE) && r <= rf(UPPER_LID) {
            return Region::UpperEyelid;
        }
    }
    if r > rf(UPPER_LID) && r <= rf(BROW) + 0.5 {
        return if c >= cf(EN) - 0.5 && c <= cf(SIDE1) + 0.5 {
            Region::Eyebrow
        } else {
            Region::Forehead
        };
    }
    if r > rf(BROW) {
        return Region::Forehead;
    }
    Region::Cheek
}

/// Jaw weight of a half-mesh vertex at abscissa `x`: 1 moves rigidly with the
/// mandible (lower lip, chin, submental), 0 stays (upper lip and above); the
/// neck, the cheeks beside the mouth and the skin by the ear blend smoothly.
pub(crate) fn jaw_weight(v: &VertexInfo, x: f32) -> f32 {
    use row::*;
    let r = v.row;
    if v.kind == VertexKind::MouthBack {
        return 0.5;
    }
    if v.kind == VertexKind::EyeSocket {
        return 0.0;
    }
    // Vertical profile below the mouth: neck bottom still, submental rigid.
    let below = match r {
        r if r <= NECK as f32 => 0.3 * (r - NECK_BOTTOM as f32),
        r if r <= SUBMENTAL as f32 => 0.3 + 0.6 * (r - NECK as f32) / 2.0,
        r if r <= JAW as f32 => 0.9 + 0.1 * (r - SUBMENTAL as f32),
        _ => 1.0,
    };
    let mouth = MOUTH as f32;
    let lower_side = r < mouth || (r == mouth && v.slit_upper != Some(true));
    // Lateral to the mouth the skin blends from the mandible to the maxilla
    // over the rows around the mouth line (0.5 at the corner's height).
    let lateral = below * (1.0 - smoothstep(mouth - 1.5, mouth + 1.5, r));
    let inner = if lower_side { below } else { 0.0 };
    let c = smoothstep(CH_X - 0.6, CH_X, x);
    let w = inner + (lateral - inner) * c;
    // Near the ear (the condyle) the skin hardly moves, behind it not at all.
    w * (1.0 - 0.85 * smoothstep(0.55, 1.0, v.lateral)) * (1.0 - smoothstep(1.0, 1.3, v.lateral))
}
