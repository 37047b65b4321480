//! MPEG-4 FDP points from the 468 Face Mesh landmarks: each point is a fixed
//! affine combination of a few landmarks (`mesh_fdp_table.rs`, fitted on the
//! 12 tuning people only by `tools/measure/fit_fdp_map.py`; docs/encoder.md has
//! the table in words). Affine weights sum to 1, so the mapping follows the
//! face through any shift, scale or rotation of the photo.
//!
//! Also mirrors a landmark set (for averaging a photo's result with its
//! mirror image's). It does not run the model (see [`super::learned`]) and
//! does not find hairline or ears in the image (see [`super::learned_front`]).

use std::collections::BTreeMap;

use mimic_proto::FeatureId;

use super::mesh_fdp_table::{FDP_FROM_MESH, MIRROR};

/// Number of Face Mesh landmarks.
pub const LANDMARKS: usize = 468;

/// The FDP points the table gives, in the landmarks' pixel frame.
pub fn fdp_points(mesh: &[[f32; 3]]) -> BTreeMap<FeatureId, [f32; 2]> {
    let mut out = BTreeMap::new();
    if mesh.len() < LANDMARKS {
        return out;
    }
    for &(group, index, terms) in FDP_FROM_MESH {
        let mut p = [0.0f32; 2];
        for &(k, w) in terms {
            let q = mesh[usize::from(k)];
            p[0] += w * q[0];
            p[1] += w * q[1];
        }
        out.insert(FeatureId::of(group, index), p);
    }
    out
}

/// Landmarks found in a horizontally mirrored photo of width `width`, put
/// back into the original photo: x → width − x, and each landmark swapped
/// with its mirror partner (the subject's left eye of the mirror image is the
/// right eye of the photo).
pub fn unmirror(mesh: &[[f32; 3]], width: u32) -> Vec<[f32; 3]> {
    let w = width as f32;
    (0..mesh.len().min(LANDMARKS))
        .map(|i| {
            let q = mesh[usize::from(MIRROR[i])];
            [w - q[0], q[1], q[2]]
        })
        .collect()
}

/// The mean of two landmark sets of the same face.
pub fn average(a: &[[f32; 3]], b: &[[f32; 3]]) -> Vec<[f32; 3]> {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            [
                0.5 * (p[0] + q[0]),
                0.5 * (p[1] + q[1]),
                0.5 * (p[2] + q[2]),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_is_an_involution_and_weights_are_affine() {
        for i in 0..LANDMARKS {
            assert_eq!(usize::from(MIRROR[usize::from(MIRROR[i])]), i);
        }
        for &(g, i, terms) in FDP_FROM_MESH {
            let s: f32 = terms.iter().map(|t| t.1).sum();
            assert!((s - 1.0).abs() < 1e-3, "{g}.{i} weights sum to {s}");
            assert!(terms.iter().all(|t| usize::from(t.0) < LANDMARKS));
        }
    }

    #[test]
    fn points_follow_a_similarity_transform() {
        let mesh: Vec<[f32; 3]> = (0..LANDMARKS)
            .map(|i| [(i % 23) as f32 * 3.0, (i / 23) as f32 * 2.0, 0.0])
            .collect();
        let (c, s) = (0.3f32.cos(), 0.3f32.sin());
        let moved: Vec<[f32; 3]> = mesh
            .iter()
            .map(|p| {
                [
                    2.0 * (c * p[0] - s * p[1]) + 10.0,
                    2.0 * (s * p[0] + c * p[1]) - 5.0,
                    0.0,
                ]
            })
            .collect();
        let (a, b) = (fdp_points(&mesh), fdp_points(&moved));
        assert_eq!(a.len(), FDP_FROM_MESH.len());
        for (id, p) in &a {
            let q = b[id];
            let e = [
                2.0 * (c * p[0] - s * p[1]) + 10.0,
                2.0 * (s * p[0] + c * p[1]) - 5.0,
            ];
            assert!(
                (q[0] - e[0]).abs() < 1e-2 && (q[1] - e[1]).abs() < 1e-2,
                "{id}"
            );
        }
    }

    #[test]
    fn unmirroring_a_mirrored_set_gives_it_back() {
        let mesh: Vec<[f32; 3]> = (0..LANDMARKS)
            .map(|i| [i as f32, (i * 7 % 13) as f32, 1.0])
            .collect();
        let twice = unmirror(&unmirror(&mesh, 500), 500);
        assert_eq!(twice, mesh);
    }
}
