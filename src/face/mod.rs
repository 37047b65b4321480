//! The face model: neutral mesh, per-vertex regions, named feature vertices,
//! muscles, jaw and eyes — everything a face needs to be posed and rendered.
//!
//! This module holds the data and its invariants ([`FaceModel::validate`]). It
//! does not deform anything (see `muscle` and `pose`) and does not draw (see
//! `render`). Coordinates are right-handed: +x to the subject's left, +y up, +z out
//! of the face toward the viewer.

pub mod external;
pub mod generic;
mod region;
pub mod source;
#[cfg(test)]
pub(crate) mod testing;
pub mod waters;

pub use mimic_proto::FeatureId;
pub use region::Region;

use crate::muscle::{FalloffLaw, Muscle};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A complete animatable face.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FaceModel {
    /// Human-readable name (`builtin`, `waters`, a person's id, …).
    pub name: String,
    /// Neutral vertex positions (model units; see [`FaceModel::units`]).
    pub positions: Vec<Vec3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// One region label per vertex.
    pub regions: Vec<Region>,
    /// Model-provided texture coordinates, one per vertex (origin bottom-left,
    /// as OBJ); `None` means "use the thesis' normalised x, y" default.
    pub uvs: Option<Vec<Vec2>>,
    /// Feature vertices keyed by MPEG-4 FDP id.
    pub landmarks: BTreeMap<FeatureId, u32>,
    /// Muscles in model order: pose vectors index this list.
    pub muscles: Vec<Muscle>,
    /// Which linear-muscle fall-off law this model's muscles use.
    pub falloff: FalloffLaw,
    /// Mandible rotation.
    pub jaw: Jaw,
    /// Eyeballs (usually two: index 0 is the subject's right eye, 1 the left).
    pub eyes: Vec<Eye>,
    /// For each vertex, the vertex that is its mirror image in x (itself on the
    /// midline); `None` for models not built symmetric.
    pub mirror: Option<Vec<u32>>,
    /// Named expressions (neutral and the six universal ones at least), each a
    /// muscle vector in model order plus a jaw value.
    pub expressions: Vec<Expression>,
    /// What one model unit is, e.g. `"cm"` or `"geoface units"`.
    pub units: String,
}

/// A named facial expression: absolute contractions (model muscle order) and jaw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Expression {
    /// Lower-case name: `neutral`, `happiness`, `surprise`, `fear`, `anger`,
    /// `sadness`, `disgust`, or any other a model defines.
    pub name: String,
    /// One contraction per model muscle, in model order.
    pub contractions: Vec<f32>,
    /// Jaw value (thesis units, 0.00–4.00).
    pub jaw: f32,
}

/// Jaw rotation: vertices turn about `axis` through `pivot` by
/// `weight × angle`, with `angle = jaw_value × degrees_per_unit`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Jaw {
    pub pivot: Vec3,
    /// Unit rotation axis; positive rotation opens the mouth.
    pub axis: Vec3,
    /// Degrees of mandible rotation per unit of the thesis' jaw value (0.00–4.00).
    pub degrees_per_unit: f32,
    /// Largest accepted jaw value; larger inputs are clamped.
    pub max_value: f32,
    /// Per-vertex weight in [0, 1]: 1 moves rigidly with the mandible.
    pub weights: Vec<f32>,
}

/// An eyeball drawn as a hemisphere (sclera, iris, pupil) behind the lids.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Eye {
    /// Centre of the eyeball.
    pub center: Vec3,
    /// Eyeball radius.
    pub radius: f32,
    /// Iris radius measured on the sphere surface (as an angle, radians).
    pub iris_angle: f32,
    /// Pupil radius (as an angle, radians).
    pub pupil_angle: f32,
    /// Unit gaze direction in the neutral pose.
    pub forward: Vec3,
}

impl FaceModel {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Neutral position of a feature point, if the model has it.
    pub fn landmark(&self, id: FeatureId) -> Option<Vec3> {
        self.landmarks.get(&id).map(|&v| self.positions[v as usize])
    }

    /// An expression by name (ASCII case-insensitive).
    pub fn expression(&self, name: &str) -> Option<&Expression> {
        self.expressions
            .iter()
            .find(|e| e.name.eq_ignore_ascii_case(name))
    }

    /// Index of a muscle by name (exact match).
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name() == name)
    }

    /// Axis-aligned bounding box (min, max) of the neutral positions.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo, hi)
    }

    /// Bounding box of the face part: every vertex but a complete head's
    /// skull and back ([`Region::Head`]); the whole box for a mask.
    pub fn face_bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for (p, r) in self.positions.iter().zip(&self.regions) {
            if *r != Region::Head {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        if lo.is_finite() && hi.is_finite() {
            (lo, hi)
        } else {
            self.bounds()
        }
    }

    /// Whether this is a complete head (it has [`Region::Head`] vertices).
    pub fn is_complete_head(&self) -> bool {
        self.regions.contains(&Region::Head)
    }

    /// Checks the structural invariants every consumer relies on.
    pub fn validate(&self) -> Result<(), ModelError> {
        let n = self.positions.len();
        if n == 0 {
            return Err(ModelError::Empty);
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(ModelError::NonFinite(i));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if tri.iter().any(|&v| v as usize >= n) {
                return Err(ModelError::TriangleIndex(t));
            }
        }
        let per_vertex = [
            ("regions", self.regions.len()),
            ("jaw weights", self.jaw.weights.len()),
        ];
        for (what, len) in per_vertex {
            if len != n {
                return Err(ModelError::Length {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        if let Some(uv) = &self.uvs {
            if uv.len() != n {
                return Err(ModelError::Length {
                    what: "uvs",
                    expected: n,
                    got: uv.len(),
                });
            }
        }
        if let Some(m) = &self.mirror {
            if m.len() != n {
                return Err(ModelError::Length {
                    what: "mirror",
                    expected: n,
                    got: m.len(),
                });
            }
            if m.iter().any(|&v| v as usize >= n) {
                return Err(ModelError::Mirror);
            }
        }
        for e in &self.expressions {
            if e.contractions.len() != self.muscles.len() {
                return Err(ModelError::Length {
                    what: "expression contractions",
                    expected: self.muscles.len(),
                    got: e.contractions.len(),
                });
            }
        }
        for (index, m) in self.muscles.iter().enumerate() {
            let bad = |message: &str| {
                Err(ModelError::Muscle {
                    index,
                    message: message.to_string(),
                })
            };
            match m {
                Muscle::Linear(l) => {
                    let nums = [l.fall_start, l.fall_end, l.zone_deg, l.spring_k];
                    if !l.head.is_finite()
                        || !l.tail.is_finite()
                        || nums.iter().any(|v| !v.is_finite())
                    {
                        return bad("non-finite parameter");
                    }
                    if !(0.0 <= l.fall_start && l.fall_start <= l.fall_end) {
                        return bad("needs 0 <= fall_start <= fall_end");
                    }
                }
                Muscle::Sphincter(s) => {
                    let [a, b] = s.semi_axes;
                    let ok = s.center.is_finite() && a > 0.0 && b > 0.0 && s.depth > 0.0;
                    if !ok || !(a + b + s.depth).is_finite() {
                        return bad("needs a finite centre and positive semi-axes and depth");
                    }
                }
            }
        }
        let j = &self.jaw;
        let jaw_ok = j.pivot.is_finite()
            && j.axis.is_finite()
            && j.axis.length() > 1e-6
            && j.degrees_per_unit.is_finite()
            && j.max_value.is_finite();
        if !jaw_ok || j.weights.iter().any(|w| !(0.0..=1.0).contains(w)) {
            return Err(ModelError::Jaw);
        }
        for (id, &v) in &self.landmarks {
            if v as usize >= n {
                return Err(ModelError::Landmark(*id));
            }
        }
        Ok(())
    }
}

/// A face model that breaks an invariant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("the model has no vertices")]
    Empty,
    #[error("vertex {0} has a non-finite coordinate")]
    NonFinite(usize),
    #[error("triangle {0} refers to a vertex that does not exist")]
    TriangleIndex(usize),
    #[error("{what}: expected {expected} entries (one per vertex), got {got}")]
    Length {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("mirror map refers to a vertex that does not exist")]
    Mirror,
    #[error("feature point {0} refers to a vertex that does not exist")]
    Landmark(FeatureId),
    #[error("muscle {index}: {message}")]
    Muscle { index: usize, message: String },
    #[error("jaw: needs a finite pivot, a non-zero axis and weights in [0, 1]")]
    Jaw,
}
