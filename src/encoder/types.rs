//! Public data types of the encoder: options, errors, per-view points, the
//! alignment between the views and the complete [`Encoding`] (whose JSON form is
//! the `mimic features` output). No computation here.

use std::collections::BTreeMap;

use glam::Vec3;
use mimic_proto::FeatureId;
use serde::{Deserialize, Serialize};

use super::fdp::Fapu;
use super::intake::View;
use super::params::FaceParams;

/// Knobs of the encoder. Every detector parameter is global (never per image).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EncodeOptions {
    /// Refuse images with more pixels than this (checked before decoding).
    pub max_pixels: u64,
    /// Longer side of the internal working image; larger inputs are box-downscaled
    /// by an integer factor.
    pub working_size: u32,
    /// Refinement by snakes and the eye template (off = thesis baseline only).
    pub refine: bool,
    /// How the points are found: the learned landmark model (default) or the
    /// thesis' image analysis alone.
    pub method: EncodeMethod,
    /// Refuse results whose plausibility is below the thresholds (on by default;
    /// off only for measuring what the encoder would have returned).
    pub refuse_implausible: bool,
}

/// The point-finding method of the encoder.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum EncodeMethod {
    /// A learned face-landmark model (MediaPipe Face Mesh, run in-process)
    /// finds the face and its points; hairline, head top and ears come from
    /// image analysis seeded by it.
    #[default]
    Learned,
    /// The thesis' image analysis alone (§4.3): masks, projections, snakes
    /// and the eye template. Kept for comparison and as a fallback.
    Thesis,
}

impl std::fmt::Display for EncodeMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EncodeMethod::Learned => "learned",
            EncodeMethod::Thesis => "thesis",
        })
    }
}

impl Default for EncodeOptions {
    fn default() -> Self {
        EncodeOptions {
            max_pixels: 40_000_000,
            working_size: 700,
            refine: true,
            method: EncodeMethod::Learned,
            refuse_implausible: true,
        }
    }
}

/// Why a photo pair could not be encoded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodeError {
    #[error("{view} photo: not a JPEG, PNG or WebP image")]
    NotAnImage { view: View },
    #[error("{view} photo: the file ends before the image does (truncated)")]
    Truncated { view: View },
    #[error("{view} photo: corrupt image data: {detail}")]
    Corrupt { view: View, detail: String },
    #[error("{view} photo: {width}×{height} is more than the limit of {max_pixels} pixels")]
    TooBig {
        view: View,
        width: u32,
        height: u32,
        max_pixels: u64,
    },
    #[error("{view} photo: decoding would need more memory than allowed")]
    TooBigToDecode { view: View },
    #[error("{view} photo: {width}×{height} is too small (each side must be ≥ {min_side} px)")]
    TooSmall {
        view: View,
        width: u32,
        height: u32,
        min_side: u32,
    },
    #[error("{view} photo: no head found ({reason})")]
    NoFace { view: View, reason: String },
    /// The photos decode, but what they show cannot make a face model (no
    /// face, two faces, a frontal photo given as the profile, two people…).
    /// The server answers 422 with this text.
    #[error("{0}")]
    Refused(Refusal),
    #[error("correction for {view} point {id}: {reason}")]
    BadCorrection {
        view: View,
        id: FeatureId,
        reason: String,
    },
}

/// Why a photo pair was refused: each variant's text says what is wrong in
/// words a user can act on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Refusal {
    #[error("no face found in the {view} photo")]
    NoFace { view: View },
    #[error("{count} faces in the {view} photo: each photo must show one person")]
    SeveralFaces { view: View, count: usize },
    #[error("the face in the {view} photo is too small ({pixels:.0} px between the eyes' outer corners; at least {min:.0} px are needed)")]
    FaceTooSmall { view: View, pixels: f32, min: f32 },
    #[error("the profile photo is not a side view (the head is turned about {degrees:.0}° from the camera; a profile is 90°)")]
    ProfileIsFrontal { degrees: f32 },
    #[error("the frontal photo shows the head turned about {degrees:.0}° to the side: give a photo looking into the camera")]
    FrontalIsProfile { degrees: f32 },
    #[error("the {view} photo is upside down or lying on its side: turn it upright")]
    NotUpright { view: View },
    #[error("the {view} photo is too blurred to measure (sharpness {sharpness:.2}; at least {min:.2} is needed): hold the camera still and focus on the face")]
    Blurred {
        view: View,
        sharpness: f32,
        min: f32,
    },
    #[error("the points found in the {view} photo do not form a plausible face ({detail}); a sharper, well-lit photo may help")]
    Implausible { view: View, detail: String },
    #[error("the two photos do not look like one person ({detail})")]
    NotOnePerson { detail: String },
}

impl Refusal {
    /// The photo the refusal is about, if it is about one.
    pub fn view(&self) -> Option<View> {
        match self {
            Refusal::NoFace { view }
            | Refusal::SeveralFaces { view, .. }
            | Refusal::FaceTooSmall { view, .. }
            | Refusal::NotUpright { view }
            | Refusal::Blurred { view, .. }
            | Refusal::Implausible { view, .. } => Some(*view),
            Refusal::ProfileIsFrontal { .. } => Some(View::Profile),
            Refusal::FrontalIsProfile { .. } => Some(View::Front),
            Refusal::NotOnePerson { .. } => None,
        }
    }
}

/// How plausible one view's result is. `score` is in [0, 1]; below
/// [`PLAUSIBLE`] the encoder refuses.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ViewCheck {
    /// The combined plausibility in [0, 1].
    pub score: f32,
    /// The landmark model's face-presence score in [0, 1] (1 for the thesis
    /// method, which has none).
    pub face_score: f32,
    /// RMS residual of the points after a fit to the statistical shape
    /// model, as a fraction of the view's normaliser (pupil distance
    /// frontally, nasion–chin in profile).
    pub shape_residual: f32,
    /// Sharpness of the face ([`super::sharpness`]; 0 when not measured).
    #[serde(default)]
    pub sharpness: f32,
}

/// The plausibility score under which a view is refused.
pub const PLAUSIBLE: f32 = 0.5;

/// The checks of both views and of the pair.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Plausibility {
    pub front: ViewCheck,
    pub profile: ViewCheck,
    /// RMS disagreement of the feature heights shared by both views after
    /// alignment, as a fraction of the frontal eye–chin height.
    pub height_disagreement: f32,
    /// Distance between the two photos' cheek chromaticity (r and g of
    /// r + g + b, per cent; 0 when not measured).
    #[serde(default)]
    pub skin_tone_difference: f32,
}

/// The points found in one photo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViewPoints {
    /// File name of the photo when known (the CLI fills it in).
    #[serde(default)]
    pub image: String,
    pub width: u32,
    pub height: u32,
    pub view: View,
    /// Input-pixel coordinates, origin top-left, y down.
    pub points: BTreeMap<FeatureId, [f32; 2]>,
    /// Confidence of each point in [0, 1] (1 = measured clearly, ≲ 0.3 = guessed
    /// from proportions; user-fixed points are 1).
    pub confidence: BTreeMap<FeatureId, f32>,
}

impl ViewPoints {
    pub fn new(width: u32, height: u32, view: View) -> ViewPoints {
        ViewPoints {
            image: String::new(),
            width,
            height,
            view,
            points: BTreeMap::new(),
            confidence: BTreeMap::new(),
        }
    }

    pub fn set(&mut self, id: FeatureId, p: [f32; 2], confidence: f32) {
        self.points.insert(id, p);
        self.confidence.insert(id, confidence.clamp(0.0, 1.0));
    }

    pub fn get(&self, id: FeatureId) -> Option<[f32; 2]> {
        self.points.get(&id).copied()
    }

    /// The same points in the horizontally mirrored photo (x' = width − x).
    pub fn mirrored(&self) -> ViewPoints {
        let mut out = self.clone();
        let w = self.width as f32;
        for p in out.points.values_mut() {
            p[0] = w - p[0];
        }
        out
    }

    /// Mean confidence over all points (0 when empty).
    pub fn mean_confidence(&self) -> f32 {
        if self.confidence.is_empty() {
            return 0.0;
        }
        self.confidence.values().sum::<f32>() / self.confidence.len() as f32
    }
}

/// How profile heights map to frontal heights: `y_front = scale · y_profile + offset`
/// (input pixels). Depths (profile x) use the same scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    pub scale: f32,
    pub offset: f32,
    /// Points used for the fit (seen in both photos).
    pub used: Vec<FeatureId>,
    /// Root-mean-square height disagreement after the fit, in frontal pixels.
    pub rms_px: f32,
    /// Points whose height disagreed and were re-estimated, with the view changed.
    pub repaired: Vec<(FeatureId, View)>,
}

/// The complete result for a photo pair (serialises to the `mimic features` JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Encoding {
    pub front: ViewPoints,
    pub profile: ViewPoints,
    pub alignment: Alignment,
    /// 3D FDP points in face units (see [`super::fdp`]): +x subject's left, +y up,
    /// +z toward the viewer; mouth width = 1.572 as the generic model (thesis §5.2).
    pub fdp: BTreeMap<FeatureId, Vec3>,
    pub fapu: Fapu,
    pub params: FaceParams,
    /// The method that found the points.
    #[serde(default = "thesis_method")]
    pub method: EncodeMethod,
    /// Plausibility of each view and of the pair.
    #[serde(default)]
    pub checks: Plausibility,
    /// True when the profile photo faced image-left and was analysed
    /// mirrored, so the face points right. `profile` points are always in
    /// the photo as given; [`Encoding::profile_facing_right`] gives them in
    /// the mirrored photo, the frame the model is built in.
    #[serde(default)]
    pub profile_mirrored: bool,
}

fn thesis_method() -> EncodeMethod {
    EncodeMethod::Thesis
}

impl Encoding {
    /// The profile points of a face looking image-right: mirrored (x' =
    /// width − x, and the photo with them) when [`Encoding::profile_mirrored`].
    pub fn profile_facing_right(&self) -> ViewPoints {
        if self.profile_mirrored {
            self.profile.mirrored()
        } else {
            self.profile.clone()
        }
    }
}
