//! Texture coordinates for the two-photo texture.
//!
//! - A mask (a face open at the back) is unwrapped cylindrically about a
//!   vertical axis at the back of the mesh: (angle, height).
//! - A complete head is unwrapped *polar*, about its centre: the distance
//!   from the texture's centre grows with the angle from straight up, the
//!   direction is the angle about the vertical axis. The crown is the centre,
//!   the face an upright band below it, the neck's cut the rim; a head open
//!   only at the neck is a disk, so this needs no seam.
//!
//! This module only places texture coordinates; the texels' colours are
//! `texture`'s job.

use crate::face::FaceModel;
use glam::{Vec2, Vec3};

/// How a model's surface was unwrapped: what its azimuth is measured about.
#[derive(Clone, Copy, Debug)]
pub enum Unwrap {
    /// Angle about the vertical axis through `(x, z)` (the midline at the
    /// back of the mesh) mapped to u, height to v.
    Cylindrical { x: f32, z: f32 },
    /// Polar about `centre`.
    Polar { centre: Vec3 },
}

/// The unwrap that suits `model` and one texture coordinate per vertex
/// (origin bottom-left, in [0.02, 0.98]).
pub fn texture_uvs(model: &FaceModel) -> (Vec<Vec2>, Unwrap) {
    if wraps_round(model) {
        polar_uvs(model)
    } else {
        let uvs = cylindrical_uvs(model);
        let axis = Unwrap::Cylindrical {
            x: super::midline_x(model),
            z: model.bounds().0.z,
        };
        (uvs, axis)
    }
}

/// The centre a polar unwrap turns about: the middle of the bounding box in
/// x and z, a little above mid-height.
fn head_centre(model: &FaceModel) -> Vec3 {
    let (lo, hi) = model.bounds();
    Vec3::new(
        super::midline_x(model),
        lo.y + 0.55 * (hi.y - lo.y),
        0.5 * (lo.z + hi.z),
    )
}

/// Whether the surface goes all round a vertical axis at mid-height (a head,
/// not a mask), whatever its region labels: its triangles, sampled inside,
/// reach at least 34 of 36 directions.
pub fn wraps_round(model: &FaceModel) -> bool {
    let c = head_centre(model);
    let (lo, hi) = model.bounds();
    let band = 0.25 * (hi.y - lo.y);
    let mut seen = [false; 36];
    for t in &model.triangles {
        let [a, b, d] = t.map(|v| model.positions[v as usize]);
        for (i, j) in [
            (0, 0),
            (4, 0),
            (0, 4),
            (1, 1),
            (2, 1),
            (1, 2),
            (2, 2),
            (3, 0),
            (0, 3),
        ] {
            let (u, v) = (i as f32 / 4.0, j as f32 / 4.0);
            let p = a + (b - a) * u + (d - a) * v;
            if (p.y - c.y).abs() > band {
                continue;
            }
            let theta = (p.x - c.x).atan2(p.z - c.z);
            let bin = ((theta + std::f32::consts::PI) / std::f32::consts::TAU * 36.0) as usize;
            seen[bin.min(35)] = true;
        }
    }
    seen.iter().filter(|s| **s).count() >= 34
}

/// Polar angle from straight up and azimuth (0 toward the viewer, +π/2 the
/// subject's left) of `p` about `centre`.
fn polar_angles(p: Vec3, centre: Vec3) -> (f32, f32) {
    let d = p - centre;
    let phi = d.x.hypot(d.z).atan2(d.y);
    let theta = d.x.atan2(d.z);
    (phi, theta)
}

/// The polar texture coordinate of the angles `(phi, theta)`.
fn polar_uv(phi: f32, theta: f32, phi_max: f32) -> Vec2 {
    let r = 0.48 * (phi / phi_max).clamp(0.0, 1.0);
    Vec2::new(0.5 + r * theta.sin(), 0.5 - r * theta.cos())
}

/// The polar unwrap of a complete head.
pub fn polar_uvs(model: &FaceModel) -> (Vec<Vec2>, Unwrap) {
    let centre = head_centre(model);
    let angles: Vec<(f32, f32)> = model
        .positions
        .iter()
        .map(|p| polar_angles(*p, centre))
        .collect();
    let phi_max = angles.iter().map(|a| a.0).fold(1e-3, f32::max);
    let uvs = angles
        .iter()
        .map(|&(phi, theta)| polar_uv(phi, theta, phi_max))
        .collect();
    (uvs, Unwrap::Polar { centre })
}

/// The cylindrical unwrap of a mask: per vertex (angle about the vertical
/// axis through the midline at the back of the mesh, height), normalised to
/// [0.02, 0.98].
pub fn cylindrical_uvs(model: &FaceModel) -> Vec<Vec2> {
    let (lo, hi) = model.bounds();
    let cx = super::midline_x(model);
    let cz = lo.z;
    let theta: Vec<f32> = model
        .positions
        .iter()
        .map(|p| (p.x - cx).atan2((p.z - cz).max(1e-6)))
        .collect();
    let (tmin, tmax) = theta
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let (tr, yr) = ((tmax - tmin).max(1e-6), (hi.y - lo.y).max(1e-6));
    model
        .positions
        .iter()
        .zip(&theta)
        .map(|(p, t)| {
            Vec2::new(
                0.02 + 0.96 * (t - tmin) / tr,
                0.02 + 0.96 * (p.y - lo.y) / yr,
            )
        })
        .collect()
}

impl Unwrap {
    /// The azimuth of the surface point `p` as this unwrap measures it
    /// (0 straight ahead, positive toward the subject's left).
    pub fn azimuth(&self, p: Vec3) -> f32 {
        match *self {
            Unwrap::Cylindrical { x, z } => (p.x - x).atan2((p.z - z).max(1e-6)),
            Unwrap::Polar { centre } => polar_angles(p, centre).1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::generic::{builtin, Lod};

    #[test]
    fn the_builtin_head_is_unwrapped_polar_without_folding_the_face() {
        for lod in Lod::ALL {
            assert!(wraps_round(&builtin(lod)), "{lod}");
        }
        let m = builtin(Lod::Base);
        let (uvs, unwrap) = texture_uvs(&m);
        assert!(matches!(unwrap, Unwrap::Polar { .. }));
        assert!(uvs
            .iter()
            .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
        // The face is upright: the nose tip below the pupils' midpoint in v,
        // the left eye (+x) to the right in u.
        let uv = |f: &str| uvs[m.landmarks[&f.parse().unwrap()] as usize];
        assert!(uv("9.3").y < uv("9.12").y);
        assert!(uv("3.5").x > uv("3.6").x);
    }
}
