//! Encoder: feature points from a frontal and a profile photo, FDP 3D points,
//! FAPUs and thesis §5.2 parameters.
//!
//! Pipeline (thesis §4.3, extended): [`intake`] decodes and bounds the photos;
//! [`raster`] has the grayscale (eq. 4.7), Sobel (eq. 4.9–4.10), median and
//! histogram thresholds; [`segment`] separates head from background and skin from
//! the rest; [`frontal`] and [`profile`] locate the points of each view, refined by
//! the greedy snake ([`snake`], §4.2.1) and the deformable eye template
//! ([`eye_template`], §4.2.2); [`align`] solves the scale/offset between the views
//! and repairs points that disagree; [`fdp`] builds the 3D points and FAPUs and
//! [`params`] the §5.2 parameters; [`correct`] re-estimates around user-fixed
//! points. [`debug`] draws the intermediate images.
//!
//! The default method ([`EncodeMethod::Learned`]) finds the face and its
//! points with a learned model instead: [`learned`] runs MediaPipe's face
//! detector and Face Mesh in-process (tract, pure Rust), [`find_face`] finds
//! the one face and refuses what is not a usable photo, [`mesh_fdp`] maps the
//! 468 landmarks to FDP points, [`learned_front`] adds the hairline and ears by
//! the image analysis above seeded with the mesh, and [`learned_profile`] runs
//! the silhouette analysis in an upright, right-facing [`window`] around the
//! detected profile. [`shape_check`] and [`checks`] score how plausible each
//! view and the pair are and refuse implausible results. This module only
//! holds the public types and entry points.

pub mod align;
pub mod checks;
pub mod correct;
pub mod debug;
pub mod eye_corners;
pub mod eye_template;
pub mod fdp;
pub mod find_face;
pub mod frontal;
mod frontal_brows;
mod frontal_eyes;
mod frontal_lower;
mod frontal_mouth;
pub mod intake;
pub mod learned;
pub mod learned_front;
pub mod learned_profile;
pub mod mesh_fdp;
mod mesh_fdp_table;
pub mod numeric;
pub mod params;
pub mod profile;
mod profile_ear;
mod profile_interior;
mod profile_outline;
pub mod raster;
pub mod segment;
pub mod shape_check;
pub mod sharpness;
pub mod snake;
pub mod types;
pub mod window;

pub use intake::View;
pub use types::{
    Alignment, EncodeError, EncodeMethod, EncodeOptions, Encoding, Plausibility, Refusal,
    ViewCheck, ViewPoints, PLAUSIBLE,
};

pub use correct::{encode_photos, encode_with_corrections};

use mimic_proto::FeatureId;
use std::collections::BTreeMap;

/// Points the user fixed by hand, per view, in input pixel coordinates.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Corrections {
    #[serde(default)]
    pub front: BTreeMap<FeatureId, [f32; 2]>,
    #[serde(default)]
    pub profile: BTreeMap<FeatureId, [f32; 2]>,
}

/// Encodes a photo pair: a frontal photo and a profile facing image-right.
///
/// Returns every frontal and profile point with a confidence, the solved
/// alignment, 3D FDP points, FAPUs and §5.2 parameters. Errors are typed: bad
/// or oversized images, or photos in which no head can be found.
pub fn encode_pair(
    front: &[u8],
    profile: &[u8],
    opts: &EncodeOptions,
) -> Result<Encoding, EncodeError> {
    encode_with_corrections(front, profile, opts, &Corrections::default())
}
