//! Mimic's own built-in generic face (never Waters' data): a complete head —
//! face, ears, skull with a thin hair shell, back of the head and neck down
//! to the base of the neck — with eye openings,
//! a mouth whose lips part when the jaw opens, two eyeballs behind the lids,
//! and the 18 linear muscles of thesis §3.3.1 in Waters' order and names.
//!
//! The shape comes from anatomical profile and cross-section curves
//! (`shape`), sampled on a feature-aligned grid (`grid`) at three levels of
//! detail that share every landmark, region and muscle. One half is built and
//! mirrored, sharing the midline (thesis §3.3). Units are centimetres.
//!
//! This module only builds the neutral model; posing is `pose`'s job.

pub(crate) mod curve;
mod grid;
mod labels;
mod muscles;
mod shape;

use crate::face::{Eye, FaceModel, Jaw, Region};
use crate::muscle::FalloffLaw;
use glam::Vec3;
use labels::Side;
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// Level of detail of the built-in face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Lod {
    /// About 850 vertices (the face alone, as in Waters' model's 478, is
    /// about 500 of them).
    #[default]
    Base,
    /// About 3 200 vertices.
    Medium,
    /// About 12 500 vertices.
    High,
}

impl Lod {
    /// Every level, coarsest first.
    pub const ALL: [Lod; 3] = [Lod::Base, Lod::Medium, Lod::High];

    /// Grid subdivisions per key interval.
    fn subdivisions(self) -> usize {
        match self {
            Lod::Base => 1,
            Lod::Medium => 2,
            Lod::High => 4,
        }
    }
}

impl fmt::Display for Lod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Lod::Base => "base",
            Lod::Medium => "medium",
            Lod::High => "high",
        })
    }
}

/// A level-of-detail name that is not `base|500|medium|2k|high|8k`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown level of detail {0:?}: expected base|500|medium|2k|high|8k")]
pub struct ParseLodError(pub String);

impl FromStr for Lod {
    type Err = ParseLodError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "base" | "500" => Ok(Lod::Base),
            "medium" | "2k" => Ok(Lod::Medium),
            "high" | "8k" => Ok(Lod::High),
            _ => Err(ParseLodError(s.to_string())),
        }
    }
}

/// Jaw pivot: on the line through both condyles, just in front of the ears.
const JAW_PIVOT: Vec3 = Vec3::new(0.0, -1.9, 1.3);
/// Mandible rotation per jaw unit: 4.0 (fully open, thesis range 0.00–4.00)
/// turns it 22°, within the 20–25° of a wide-open mouth.
const JAW_DEGREES_PER_UNIT: f32 = 5.5;

/// Builds the built-in generic face at level of detail `lod`.
pub fn builtin(lod: Lod) -> FaceModel {
    let half = grid::build_half(lod.subdivisions());
    let n_half = half.positions.len();

    // Full mesh: the half, then mirror copies of its off-midline vertices.
    let mut positions = half.positions.clone();
    let mut mirror_of_half = vec![0u32; n_half];
    for (v, p) in half.positions.iter().enumerate() {
        if half.on_midline[v] {
            mirror_of_half[v] = v as u32;
        } else {
            mirror_of_half[v] = positions.len() as u32;
            positions.push(Vec3::new(-p.x, p.y, p.z));
        }
    }
    let n = positions.len();
    let mut mirror = vec![0u32; n];
    for v in 0..n_half {
        let m = mirror_of_half[v] as usize;
        mirror[v] = m as u32;
        mirror[m] = v as u32;
    }
    let mut triangles = half.triangles.clone();
    for t in &half.triangles {
        let [a, b, c] = t.map(|v| mirror_of_half[v as usize]);
        // Mirroring reverses orientation: swap two corners to stay CCW.
        triangles.push([b, a, c]);
    }

    // Per-vertex labels, copied to the mirror images.
    let mut regions = vec![Region::Other; n];
    let mut weights = vec![0.0f32; n];
    for v in 0..n_half {
        let x = half.positions[v].x;
        let m = mirror_of_half[v] as usize;
        regions[v] = labels::region(&half.info[v], x);
        regions[m] = regions[v];
        weights[v] = labels::jaw_weight(&half.info[v], x);
        weights[m] = weights[v];
    }

    let mut landmarks = BTreeMap::new();
    for (id, v, side) in labels::landmarks(&half) {
        let v = match side {
            Side::Left | Side::Mid => v,
            Side::Right => mirror_of_half[v as usize],
        };
        landmarks.insert(id, v);
    }

    let eye_at = |sign: f32| Eye {
        center: shape::EYE_CENTER * Vec3::new(sign, 1.0, 1.0),
        radius: shape::EYE_RADIUS,
        // Iris radius ≈ 0.6 cm: the neutral lids are tangent to it (MPEG-4
        // neutral face); pupil diameter one third of the iris.
        iris_angle: (0.6 / shape::EYE_RADIUS).asin(),
        pupil_angle: (0.2 / shape::EYE_RADIUS).asin(),
        forward: Vec3::Z,
    };

    FaceModel {
        name: "builtin".to_string(),
        positions,
        triangles,
        regions,
        uvs: None,
        landmarks,
        muscles: muscles::muscles(),
        falloff: FalloffLaw::Geoface,
        jaw: Jaw {
            pivot: JAW_PIVOT,
            axis: Vec3::X,
            degrees_per_unit: JAW_DEGREES_PER_UNIT,
            max_value: 4.0,
            weights,
        },
        eyes: vec![eye_at(-1.0), eye_at(1.0)],
        mirror: Some(mirror),
        expressions: muscles::expressions(),
        units: "cm".to_string(),
    }
}
