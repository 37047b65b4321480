//! Per-vertex face regions (thesis §5.2): personalisation deforms the face one
//! region at a time, and the jaw and FAP mapping use them to choose vertices.

use serde::{Deserialize, Serialize};

/// The region a vertex belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    UpperLip,
    LowerLip,
    NoseBottom,
    NoseMiddle,
    NoseUpper,
    UpperEyelid,
    LowerEyelid,
    Eyebrow,
    Forehead,
    Chin,
    Throat,
    Cheek,
    Jaw,
    /// Behind the ears / sides of the head, kept rigid.
    Side,
    /// Anything not otherwise labelled.
    Other,
    /// The skull, the back of the head and the back of the neck of a
    /// complete head: no feature points; personalisation carries them
    /// along with the face's edge.
    Head,
}

impl Region {
    /// Every region, in a stable order.
    pub const ALL: [Region; 16] = [
        Region::UpperLip,
        Region::LowerLip,
        Region::NoseBottom,
        Region::NoseMiddle,
        Region::NoseUpper,
        Region::UpperEyelid,
        Region::LowerEyelid,
        Region::Eyebrow,
        Region::Forehead,
        Region::Chin,
        Region::Throat,
        Region::Cheek,
        Region::Jaw,
        Region::Side,
        Region::Other,
        Region::Head,
    ];
}
