//! Region deformation (thesis §5.2): the mesh is deformed one region at a
//! time in the thesis' order — upper lip, lower lip, nose bottom, middle and
//! upper, eyelids (and brows, which the thesis translates with the upper
//! lid), chin, throat, forehead — and then the cheeks, jaw and sides fill the
//! gaps between the deformed regions.
//!
//! Each region gets its own displacement field, a radial-basis spline
//! (see `rbf`) that interpolates exactly the feature points of the region and
//! those within the blend band around it, and only softly the remote ones (so
//! the upper lip is not dragged by the chin). Fill regions also interpolate
//! the displacements already given to their border by the regions before
//! them. Across region borders the fields are blended with weights that fall
//! smoothly to zero over a band measured along the surface (geodesic), a
//! partition of unity, so the result is continuous and every feature vertex
//! still lands exactly on its target. Everything is found from region labels
//! and feature vertices, never vertex numbers.

use super::mesh::{adjacency, geodesic_from};
use super::rbf::{Constraint, Kernel, VectorRbf};
use crate::face::{FaceModel, FeatureId, Region};
use glam::Vec3;
use std::collections::BTreeMap;

/// The thesis' order of regions that carry their own feature points.
pub const FEATURE_STAGES: &[Region] = &[
    Region::UpperLip,
    Region::LowerLip,
    Region::NoseBottom,
    Region::NoseMiddle,
    Region::NoseUpper,
    Region::UpperEyelid,
    Region::LowerEyelid,
    Region::Eyebrow,
    Region::Chin,
    Region::Throat,
    Region::Forehead,
];

/// Regions that fill the gaps afterwards, in order.
pub const FILL_STAGES: &[Region] = &[Region::Cheek, Region::Jaw, Region::Side, Region::Other];

/// A feature target on the model: vertex, wanted position, which components
/// are known.
#[derive(Clone, Copy, Debug)]
pub struct VertexTarget {
    pub vertex: u32,
    pub target: Vec3,
    pub mask: [bool; 3],
}

/// Tuning of the region deformation.
#[derive(Clone, Copy, Debug)]
pub struct DeformSettings {
    /// Blend band width across region borders (model units).
    pub band: f32,
    /// Diagonal smoothing for remote feature points (model units).
    pub remote_softness: f32,
    /// At most this many border samples constrain a fill region.
    pub max_border_samples: usize,
    /// The radial function of every field.
    pub kernel: Kernel,
}

fn smooth_weight(dist: f32, band: f32) -> f32 {
    if dist >= band {
        return 0.0;
    }
    let t = 1.0 - dist / band;
    t * t * (3.0 - 2.0 * t)
}

/// Displacement fields per stage plus the per-vertex blend, ready to apply.
pub struct RegionDeformation {
    /// One deformed position per vertex.
    pub positions: Vec<Vec3>,
    /// The displacement field of all feature points together, for points off
    /// the surface (jaw pivot, eye centres).
    pub global: VectorRbf,
}

/// Deforms `model`'s neutral mesh so each target's vertex reaches its target.
pub fn deform_regions(
    model: &FaceModel,
    targets: &[VertexTarget],
    settings: DeformSettings,
) -> RegionDeformation {
    let pos = &model.positions;
    let n = pos.len();
    let adj = adjacency(n, &model.triangles);
    let band = settings.band.max(1e-6);

    let controls: Vec<Constraint> = targets
        .iter()
        .map(|t| {
            let p0 = pos[t.vertex as usize];
            Constraint {
                pos: p0,
                disp: t.target - p0,
                mask: t.mask,
                softness: 0.0,
            }
        })
        .collect();
    let global = VectorRbf::fit(&controls, settings.kernel);

    let stage_of = |r: Region| -> usize {
        FEATURE_STAGES
            .iter()
            .chain(FILL_STAGES)
            .position(|&s| s == r)
            .unwrap_or(FEATURE_STAGES.len() + FILL_STAGES.len() - 1)
    };
    let stage_count = FEATURE_STAGES.len() + FILL_STAGES.len();
    // The head's own parts take no stage: they follow the face's edge.
    let vertex_stage: Vec<usize> = model
        .regions
        .iter()
        .map(|&r| {
            if r == Region::Head {
                NO_STAGE
            } else {
                stage_of(r)
            }
        })
        .collect();

    // Geodesic distance from each stage's vertices (within the band).
    let mut dists: Vec<Option<Vec<f32>>> = Vec::with_capacity(stage_count);
    for s in 0..stage_count {
        let members = (0..n as u32).filter(|&v| vertex_stage[v as usize] == s);
        let members: Vec<u32> = members.collect();
        if members.is_empty() {
            dists.push(None);
        } else {
            dists.push(Some(geodesic_from(pos, &adj, members, band)));
        }
    }

    let mut fields: Vec<Option<VectorRbf>> = vec![None; stage_count];
    for s in 0..stage_count {
        let Some(d) = &dists[s] else { continue };
        let mut cons: Vec<Constraint> = targets
            .iter()
            .zip(&controls)
            .map(|(t, c)| {
                // Own feature points are exact; those of neighbouring
                // regions within the band nearly so, so that where two
                // coincide (closed lips: 2.2 on 2.3) the region's own wins.
                let own = vertex_stage[t.vertex as usize] == s;
                let softness = if own {
                    0.0
                } else if d[t.vertex as usize] < band {
                    1e-6 * settings.remote_softness
                } else {
                    settings.remote_softness
                };
                Constraint { softness, ..*c }
            })
            .collect();
        if s >= FEATURE_STAGES.len() {
            cons.extend(border_samples(
                s,
                d,
                &vertex_stage,
                &adj,
                &dists,
                &fields,
                pos,
                band,
                &settings,
            ));
        }
        fields[s] = Some(VectorRbf::fit(&cons, settings.kernel));
    }

    let mut out = pos.clone();
    for v in 0..n {
        if vertex_stage[v] == NO_STAGE {
            continue;
        }
        let mut sum = Vec3::ZERO;
        let mut wsum = 0.0;
        for s in 0..stage_count {
            let (Some(d), Some(f)) = (&dists[s], &fields[s]) else {
                continue;
            };
            let w = smooth_weight(d[v], band);
            if w > 0.0 {
                sum += f.eval(pos[v]) * w;
                wsum += w;
            }
        }
        let disp = if wsum > 0.0 {
            sum / wsum
        } else {
            global.eval(pos[v])
        };
        out[v] = pos[v] + disp;
    }
    carry_head(&mut out, pos, &adj, &vertex_stage, &settings);
    RegionDeformation {
        positions: out,
        global,
    }
}

/// Stage of the vertices that take part in no stage ([`Region::Head`]).
const NO_STAGE: usize = usize::MAX;

/// Moves the vertices of no stage (the skull and the back of the head) by a
/// field that interpolates the final displacements of the face vertices
/// round them (farthest-point subsampled): smooth across that edge, affine
/// far from it, and never blended back into the face.
fn carry_head(
    out: &mut [Vec3],
    pos: &[Vec3],
    adj: &[Vec<u32>],
    vertex_stage: &[usize],
    settings: &DeformSettings,
) {
    let rim: Vec<u32> = (0..pos.len() as u32)
        .filter(|&v| {
            vertex_stage[v as usize] != NO_STAGE
                && adj[v as usize]
                    .iter()
                    .any(|&u| vertex_stage[u as usize] == NO_STAGE)
        })
        .collect();
    if rim.is_empty() {
        return;
    }
    let cons: Vec<Constraint> = farthest_point_sample(&rim, pos, 2 * settings.max_border_samples)
        .into_iter()
        .map(|v| Constraint {
            pos: pos[v as usize],
            disp: out[v as usize] - pos[v as usize],
            mask: [true; 3],
            softness: 0.0,
        })
        .collect();
    let field = VectorRbf::fit(&cons, settings.kernel);
    for (v, p) in out.iter_mut().enumerate() {
        if vertex_stage[v] == NO_STAGE {
            *p = pos[v] + field.eval(pos[v]);
        }
    }
}

/// Border constraints of fill stage `s`: its vertices next to a vertex of an
/// earlier stage, with the displacement the earlier stages give them
/// (farthest-point subsampled to a bounded count).
#[allow(clippy::too_many_arguments)]
fn border_samples(
    s: usize,
    _d: &[f32],
    vertex_stage: &[usize],
    adj: &[Vec<u32>],
    dists: &[Option<Vec<f32>>],
    fields: &[Option<VectorRbf>],
    pos: &[Vec3],
    band: f32,
    settings: &DeformSettings,
) -> Vec<Constraint> {
    let border: Vec<u32> = (0..pos.len() as u32)
        .filter(|&v| {
            vertex_stage[v as usize] == s
                && adj[v as usize]
                    .iter()
                    .any(|&u| vertex_stage[u as usize] < s)
        })
        .collect();
    let picked = farthest_point_sample(&border, pos, settings.max_border_samples);
    picked
        .into_iter()
        .filter_map(|v| {
            let mut sum = Vec3::ZERO;
            let mut wsum = 0.0;
            for e in 0..s {
                let (Some(d), Some(f)) = (&dists[e], &fields[e]) else {
                    continue;
                };
                let w = smooth_weight(d[v as usize], band);
                if w > 0.0 {
                    sum += f.eval(pos[v as usize]) * w;
                    wsum += w;
                }
            }
            (wsum > 0.0).then(|| Constraint {
                pos: pos[v as usize],
                disp: sum / wsum,
                mask: [true; 3],
                softness: 0.0,
            })
        })
        .collect()
}

/// Up to `k` vertices of `set`, each the farthest from those already chosen.
pub fn farthest_point_sample(set: &[u32], pos: &[Vec3], k: usize) -> Vec<u32> {
    if set.len() <= k {
        return set.to_vec();
    }
    let mut chosen = vec![set[0]];
    let mut best: Vec<f32> = set
        .iter()
        .map(|&v| pos[v as usize].distance(pos[set[0] as usize]))
        .collect();
    while chosen.len() < k {
        let (i, _) = best
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("non-empty");
        let v = set[i];
        chosen.push(v);
        for (j, &u) in set.iter().enumerate() {
            best[j] = best[j].min(pos[u as usize].distance(pos[v as usize]));
        }
    }
    chosen
}

/// Feature targets → vertex targets, skipping ids the model does not name.
pub fn vertex_targets(
    model: &FaceModel,
    points: &BTreeMap<FeatureId, Vec3>,
    z_known: &dyn Fn(FeatureId) -> bool,
) -> Vec<VertexTarget> {
    points
        .iter()
        .filter_map(|(id, &p)| {
            let &v = model.landmarks.get(id)?;
            Some(VertexTarget {
                vertex: v,
                target: p,
                mask: [true, true, z_known(*id)],
            })
        })
        .collect()
}
