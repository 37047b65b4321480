//! Personalisation (thesis ch. 5): deforms a generic face model to a person's
//! 3D feature points, region by region, so that every feature vertex lands on
//! its target; muscles, jaw and eyes follow, so the result is still a full,
//! animatable [`FaceModel`]. Also the face texture from the two photos
//! ([`texture`]) and export to OBJ and glTF ([`export`]).
//!
//! It works on named feature vertices (`model.landmarks`) and region labels
//! (`model.regions`), never on vertex numbers, so the same code personalises
//! the built-in model at every level of detail and any external model. It
//! does not find feature points in photos (that is `encoder`).
//!
//! Steps of [`personalize`]: align the targets to the model (similarity),
//! mirror the halves ([`Symmetry`]), clamp proportions outside the adult range
//! ([`params`]) and overlong moves, deform the regions in the thesis' order
//! ([`deform`]), snap the feature vertices, move muscles, jaw and eyes
//! ([`follow`]), and check the triangles ([`mesh::check_triangles`]).

pub mod build;
pub mod deform;
pub mod export;
pub mod follow;
pub mod head_shape;
pub mod mesh;
pub mod params;
pub mod photo_regions;
pub mod preview;
pub mod pyramid;
pub mod rbf;
pub mod symmetry;
pub mod texture;
pub mod unwrap;
pub mod views;
mod warnings;

use crate::face::{FaceModel, FeatureId};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

pub use params::MeasureReport;
pub use symmetry::Similarity;
pub use warnings::{PersonalizeError, PersonalizeWarning};

/// A person's feature points in the face coordinate system (+x the subject's
/// left, +y up, +z toward the viewer), any units and position: they are
/// aligned to the model by a similarity transform first.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FeatureTargets {
    pub points: BTreeMap<FeatureId, Vec3>,
    /// Points whose z was not observed (seen only in the frontal photo): they
    /// constrain x and y only.
    #[serde(default)]
    pub xy_only: BTreeSet<FeatureId>,
}

impl FeatureTargets {
    pub fn from_points(points: BTreeMap<FeatureId, Vec3>) -> FeatureTargets {
        FeatureTargets {
            points,
            xy_only: BTreeSet::new(),
        }
    }
}

/// How the two halves of the face are obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Symmetry {
    /// Thesis §5.2: one half, mirrored (pairs averaged). The result is exactly
    /// symmetric when the model has a mirror map.
    #[default]
    Mirror,
    /// Each half from its own side of the frontal photo (when both are trusted).
    BothSides,
}

/// Options of [`personalize`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PersonalizeOptions {
    pub symmetry: Symmetry,
    /// Proportions beyond this many adult standard deviations are clamped.
    pub clamp_sd: f32,
    /// No feature point moves more than this fraction of the face height
    /// from its generic place (after alignment); longer moves are clamped.
    pub max_feature_move: f32,
    /// The same limit for peripheral points whose place depends on hair,
    /// posture or the annotator's guess (ears 10.x, hairline and head top
    /// 11.x, jaw corners 2.13/2.14, throat); they also do not take part in the
    /// alignment.
    pub max_peripheral_move: f32,
    /// Width of the blend band across region borders, fraction of face height.
    pub blend_band: f32,
    /// Also solve a rotation when aligning the targets (head tilt in photos).
    pub align_rotation: bool,
    /// Support radius of the interpolating kernel, fraction of face height:
    /// beyond it from every feature point the deformation is affine.
    pub support: f32,
}

impl Default for PersonalizeOptions {
    fn default() -> Self {
        PersonalizeOptions {
            symmetry: Symmetry::Mirror,
            clamp_sd: 3.0,
            max_feature_move: 0.1,
            max_peripheral_move: 0.08,
            blend_band: 0.08,
            align_rotation: true,
            support: 0.35,
        }
    }
}

/// A personalised face and how it was made.
#[derive(Clone, Debug)]
pub struct Personalized {
    pub model: FaceModel,
    pub warnings: Vec<PersonalizeWarning>,
    /// Maps the input targets into the model's frame.
    pub alignment: Similarity,
    /// The final targets in the model frame (aligned, mirrored, clamped):
    /// the feature vertices sit exactly here.
    pub targets: BTreeMap<FeatureId, Vec3>,
    /// Targets whose z was not observed: their z in `targets` is where the
    /// deformation put them.
    pub xy_only: BTreeSet<FeatureId>,
    /// The proportions measured on the aligned targets, before clamping.
    pub measures: Vec<MeasureReport>,
}

/// Whether a feature point is peripheral (see
/// [`PersonalizeOptions::max_peripheral_move`]).
pub fn is_peripheral(id: FeatureId) -> bool {
    match id {
        FeatureId::Throat => true,
        FeatureId::Fdp { group, index } => {
            group == 10 || group == 11 || (group == 2 && (index == 13 || index == 14))
        }
    }
}

/// The height used for tolerances: the vertical extent of the neutral mesh
/// without the skull and back of a complete head ([`Region::Head`]), so a
/// head and its face alone are personalised alike.
pub fn face_height(model: &FaceModel) -> f32 {
    let (lo, hi) = model.face_bounds();
    (hi.y - lo.y).max(1e-6)
}

/// The x of the model's midline: mean x of midline feature points, else of the bounds.
pub fn midline_x(model: &FaceModel) -> f32 {
    let xs: Vec<f32> = model
        .landmarks
        .keys()
        .filter(|id| symmetry::partner(**id).is_none())
        .filter_map(|id| model.landmark(*id))
        .map(|p| p.x)
        .collect();
    if xs.is_empty() {
        let (lo, hi) = model.bounds();
        0.5 * (lo.x + hi.x)
    } else {
        xs.iter().sum::<f32>() / xs.len() as f32
    }
}

/// The x of a target set's midline: mean x of its midline points (else of all).
fn target_midline_x(points: &BTreeMap<FeatureId, Vec3>) -> f32 {
    let mid: Vec<f32> = points
        .iter()
        .filter(|(id, _)| symmetry::partner(**id).is_none())
        .map(|(_, p)| p.x)
        .collect();
    let xs = if mid.is_empty() {
        points.values().map(|p| p.x).collect()
    } else {
        mid
    };
    xs.iter().sum::<f32>() / xs.len().max(1) as f32
}

/// Deforms `generic` to the person's `targets` (see the module docs).
pub fn personalize(
    generic: &FaceModel,
    targets: &FeatureTargets,
    opts: &PersonalizeOptions,
) -> Result<Personalized, PersonalizeError> {
    generic.validate()?;
    let mut warnings = Vec::new();
    for (id, p) in &targets.points {
        if !p.is_finite() {
            return Err(PersonalizeError::NonFinite(*id));
        }
        if !generic.landmarks.contains_key(id) {
            warnings.push(PersonalizeWarning::FeatureNotInModel { feature: *id });
        }
    }
    let height = face_height(generic);
    let generic_pts: BTreeMap<FeatureId, Vec3> = generic
        .landmarks
        .keys()
        .filter_map(|id| Some((*id, generic.landmark(*id)?)))
        .collect();
    let mut z_known_set: BTreeSet<FeatureId> = targets
        .points
        .keys()
        .filter(|id| !targets.xy_only.contains(id))
        .copied()
        .collect();

    // Mirror partners as the model's own mirror map has them.
    let model_pairs = symmetry::model_partners(generic);
    let partner_of = |id: FeatureId| -> Option<FeatureId> {
        match &model_pairs {
            Some(p) if generic.landmarks.contains_key(&id) => p.get(&id).copied(),
            _ => symmetry::partner(id),
        }
    };
    // The standard's "left/right corner of the right eye" (3.8/3.12, and 3.7/3.11)
    // is read both ways (outer/inner, or inner/outer). Where the targets and
    // the model disagree, take the targets' points in the model's sense.
    let mut input = targets.clone();
    for (a, b) in [
        (FeatureId::of(3, 7), FeatureId::of(3, 11)),
        (FeatureId::of(3, 8), FeatureId::of(3, 12)),
    ] {
        let (Some(ga), Some(gb), Some(ta), Some(tb)) = (
            generic.landmark(a),
            generic.landmark(b),
            input.points.get(&a).copied(),
            input.points.get(&b).copied(),
        ) else {
            continue;
        };
        let x0 = midline_x(generic);
        let tx0 = target_midline_x(&input.points);
        let model_a_outer = (ga.x - x0).abs() > (gb.x - x0).abs();
        let target_a_outer = (ta.x - tx0).abs() > (tb.x - tx0).abs();
        if model_a_outer != target_a_outer {
            input.points.insert(a, tb);
            input.points.insert(b, ta);
            let (za, zb) = (input.xy_only.remove(&a), input.xy_only.remove(&b));
            if za {
                input.xy_only.insert(b);
            }
            if zb {
                input.xy_only.insert(a);
            }
            warnings.push(PersonalizeWarning::CornerConventionSwapped { a, b });
        }
    }
    let targets = &input;
    z_known_set.retain(|id| !targets.xy_only.contains(id));
    for id in targets.points.keys() {
        if !targets.xy_only.contains(id) {
            z_known_set.insert(*id);
        }
    }

    // Align: prefer fully observed points; use x, y-only ones too if needed.
    let shared: Vec<FeatureId> = targets
        .points
        .keys()
        .filter(|id| generic_pts.contains_key(id))
        .copied()
        .collect();
    let core: Vec<FeatureId> = shared
        .iter()
        .filter(|id| !is_peripheral(**id))
        .copied()
        .collect();
    let core = if core.len() >= 4 {
        core
    } else {
        shared.clone()
    };
    let full: Vec<FeatureId> = core
        .iter()
        .filter(|id| z_known_set.contains(id))
        .copied()
        .collect();
    let basis = if full.len() >= 4 { &full } else { &core };
    let from: Vec<Vec3> = basis.iter().map(|id| targets.points[id]).collect();
    let to: Vec<Vec3> = basis.iter().map(|id| generic_pts[id]).collect();
    let alignment = Similarity::fit(&from, &to, opts.align_rotation && full.len() >= 4)
        .ok_or(PersonalizeError::TooFewFeatures { got: shared.len() })?;
    let mut pts: BTreeMap<FeatureId, Vec3> = shared
        .iter()
        .map(|id| {
            let mut input = targets.points[id];
            if !z_known_set.contains(id) {
                // An unobserved z must not leak into x and y through the
                // rotation: take the z the generic point has in the input frame.
                input.z = alignment.invert(generic_pts[id]).z;
            }
            let mut p = alignment.apply(input);
            if !z_known_set.contains(id) {
                p.z = generic_pts[id].z;
            }
            (*id, p)
        })
        .collect();

    if opts.symmetry == Symmetry::Mirror {
        let x0 = midline_x(generic);
        let before: BTreeSet<FeatureId> = pts.keys().copied().collect();
        symmetry::symmetrize(&mut pts, x0, true, &partner_of);
        for id in pts.keys() {
            if !before.contains(id) && generic_pts.contains_key(id) {
                if let Some(p) = partner_of(*id) {
                    if z_known_set.contains(&p) {
                        z_known_set.insert(*id);
                    }
                }
            }
        }
        pts.retain(|id, _| generic_pts.contains_key(id));
    }

    let z_known = |id: FeatureId| z_known_set.contains(&id);
    let (measures, clamped) = params::clamp_measures(
        &params::measures_for_model(generic),
        &mut pts,
        &generic_pts,
        &z_known,
        opts.clamp_sd,
        1e-3 * height,
    );
    for (parameter, z) in clamped {
        warnings.push(PersonalizeWarning::ParameterClamped {
            parameter,
            z,
            limit: opts.clamp_sd,
        });
    }
    for (upper, lower) in params::enforce_order(&mut pts, &generic_pts) {
        warnings.push(PersonalizeWarning::FeatureOrderFixed { upper, lower });
    }
    for (id, p) in pts.iter_mut() {
        let limit = height
            * if is_peripheral(*id) {
                opts.max_peripheral_move
            } else {
                opts.max_feature_move
            };
        let g = generic_pts[id];
        let mut d = *p - g;
        if !z_known(*id) {
            d.z = 0.0;
        }
        let len = d.length();
        if len > limit {
            let z = p.z;
            *p = g + d * (limit / len);
            if !z_known(*id) {
                p.z = z;
            }
            warnings.push(PersonalizeWarning::FeatureMoveClamped {
                feature: *id,
                distance: len / height,
                limit: limit / height,
            });
        }
    }

    let vt = deform::vertex_targets(generic, &pts, &z_known);
    let settings = deform::DeformSettings {
        band: opts.blend_band * height,
        remote_softness: 2.0 * height,
        max_border_samples: 120,
        kernel: rbf::Kernel::Wendland {
            radius: opts.support * height,
        },
    };
    let result = deform::deform_regions(generic, &vt, settings);
    let mut model = generic.clone();
    model.positions = result.positions;
    if opts.symmetry == Symmetry::Mirror {
        enforce_mirror(&mut model, midline_x(generic));
    }
    for t in &vt {
        let p = &mut model.positions[t.vertex as usize];
        p.x = t.target.x;
        p.y = t.target.y;
        if t.mask[2] {
            p.z = t.target.z;
        }
    }
    let xy_only: BTreeSet<FeatureId> = pts.keys().filter(|id| !z_known(**id)).copied().collect();
    for id in &xy_only {
        if let (Some(t), Some(&v)) = (pts.get_mut(id), generic.landmarks.get(id)) {
            t.z = model.positions[v as usize].z;
        }
    }

    untangle(generic, &mut model.positions, &vt, height);

    let radius = 0.12 * height;
    follow::follow_muscles(generic, &mut model, radius);
    follow::follow_jaw(generic, &mut model, &result.global);
    for (eye, distance) in follow::follow_eyes(generic, &mut model, &result.global, radius)
        .into_iter()
        .enumerate()
    {
        if distance > 1e-4 * height {
            warnings.push(PersonalizeWarning::EyePushedBack { eye, distance });
        }
    }
    let report = mesh::check_triangles(
        &generic.positions,
        &model.positions,
        &model.triangles,
        height,
    );
    if !report.is_clean() {
        warnings.push(PersonalizeWarning::BadTriangles {
            flipped: report.flipped.len(),
            degenerate: report.degenerate.len(),
        });
    }
    for w in &warnings {
        tracing::debug!("personalise: {w}");
    }
    Ok(Personalized {
        model,
        warnings,
        alignment,
        targets: pts,
        xy_only,
        measures,
    })
}

/// Averages each vertex with its mirror partner's mirror image (models with
/// a mirror map only); midline vertices get `x = x0` exactly.
fn enforce_mirror(model: &mut FaceModel, x0: f32) {
    let Some(mirror) = &model.mirror else { return };
    let old = model.positions.clone();
    for (v, &m) in mirror.iter().enumerate() {
        let q = old[m as usize];
        let mirrored = Vec3::new(2.0 * x0 - q.x, q.y, q.z);
        model.positions[v] = if m as usize == v {
            Vec3::new(x0, old[v].y, old[v].z)
        } else {
            (old[v] + mirrored) * 0.5
        };
    }
}

/// Repairs flipped or degenerate triangles, should the deformation leave any:
/// the displacements of their vertices (and one ring around), feature
/// vertices excepted, are relaxed toward their neighbours' mean, ring by
/// ring wider, until the triangles are clean or 30 rounds have passed.
fn untangle(
    generic: &FaceModel,
    positions: &mut [Vec3],
    fixed: &[deform::VertexTarget],
    height: f32,
) {
    let tris = &generic.triangles;
    let mut report = mesh::check_triangles(&generic.positions, positions, tris, height);
    if report.is_clean() {
        return;
    }
    let adj = mesh::adjacency(positions.len(), tris);
    let is_fixed: BTreeSet<u32> = fixed.iter().map(|t| t.vertex).collect();
    let mut zone: BTreeSet<u32> = BTreeSet::new();
    for round in 0..30 {
        for &t in report.flipped.iter().chain(&report.degenerate) {
            zone.extend(tris[t]);
        }
        if round % 3 == 0 {
            let ring: Vec<u32> = zone
                .iter()
                .flat_map(|&v| adj[v as usize].iter().copied())
                .collect();
            zone.extend(ring);
        }
        for _ in 0..5 {
            for &v in &zone {
                if is_fixed.contains(&v) || adj[v as usize].is_empty() {
                    continue;
                }
                let nb = &adj[v as usize];
                let mean = nb
                    .iter()
                    .map(|&u| positions[u as usize] - generic.positions[u as usize])
                    .sum::<Vec3>()
                    / nb.len() as f32;
                positions[v as usize] = generic.positions[v as usize] + mean;
            }
        }
        report = mesh::check_triangles(&generic.positions, positions, tris, height);
        if report.is_clean() {
            return;
        }
    }
}
