//! A procedural test head for tests, benchmarks and demos that must not
//! depend on model files: a front half-ellipsoid mask with a nose, brows and
//! chin shaped by Gaussian bumps, holes for the eyes with eyeballs behind
//! them, two linear muscles and a sphincter, and a few feature points.
//!
//! Its default grid (22 × 20 quads, 880 triangles) matches the size of the
//! ~880-triangle face used for the render anchors. It is not a face model for
//! users: `face::generic` provides that.

use crate::face::{Eye, FaceModel, FeatureId, Jaw, Region};
use crate::muscle::{FalloffLaw, LinearMuscle, Muscle, SphincterMuscle};
use crate::pose::{EyePose, PosedFace};
use glam::Vec3;
use std::collections::BTreeMap;

/// Half-axes of the head ellipsoid (cm): width, height, depth.
const AXES: Vec3 = Vec3::new(7.0, 10.0, 7.5);
/// Eye centres in x and y (the right eye has negative x).
const EYE_X: f32 = 2.7;
const EYE_Y: f32 = 1.8;

fn surface(lon: f32, lat: f32) -> Vec3 {
    let mut p = Vec3::new(
        AXES.x * lon.sin() * lat.cos(),
        AXES.y * lat.sin(),
        AXES.z * lon.cos() * lat.cos(),
    );
    let g = |dx: f32, dy: f32, sx: f32, sy: f32| (-(dx * dx) / sx - (dy * dy) / sy).exp();
    // Nose ridge and tip, brows, chin; eye sockets pushed in.
    p.z += 2.4 * g(p.x, p.y + 0.6, 0.9, 5.0) + 0.9 * g(p.x, p.y + 2.4, 0.6, 0.5);
    p.z += 0.6 * (g(p.x - EYE_X, p.y - 3.4, 2.0, 0.3) + g(p.x + EYE_X, p.y - 3.4, 2.0, 0.3));
    p.z -= 0.7 * (g(p.x - EYE_X, p.y - EYE_Y, 1.5, 1.0) + g(p.x + EYE_X, p.y - EYE_Y, 1.5, 1.0));
    p.z += 0.8 * g(p.x, p.y + 8.0, 4.0, 1.5);
    p
}

fn in_eye_hole(p: Vec3) -> bool {
    [-EYE_X, EYE_X].iter().any(|&ex| {
        let dx = (p.x - ex) / 1.25;
        let dy = (p.y - EYE_Y) / 0.65;
        dx * dx + dy * dy < 1.0
    })
}

/// The test head with `cols × rows` grid quads (two triangles each, minus the
/// eye holes) and its neutral pose (positions, smooth normals, eyes).
pub fn test_head(cols: u32, rows: u32) -> (FaceModel, PosedFace) {
    let (cols, rows) = (cols.clamp(2, 400), rows.clamp(2, 400));
    let mut positions = Vec::new();
    for j in 0..=rows {
        let lat = (-62.0 + 142.0 * j as f32 / rows as f32).to_radians();
        for i in 0..=cols {
            let lon = (-95.0 + 190.0 * i as f32 / cols as f32).to_radians();
            positions.push(surface(lon, lat));
        }
    }
    let at = |i: u32, j: u32| j * (cols + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..rows {
        for i in 0..cols {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            let centre = (positions[a as usize] + positions[c as usize]) * 0.5;
            if in_eye_hole(centre) {
                continue;
            }
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let n = positions.len();
    let eye_at = |x: f32| {
        let z = AXES.z * (1.0 - (x / AXES.x).powi(2) - (EYE_Y / AXES.y).powi(2)).sqrt();
        Eye {
            center: Vec3::new(x, EYE_Y, z - 1.5),
            radius: 1.3,
            iris_angle: 0.45,
            pupil_angle: 0.18,
            forward: Vec3::Z,
        }
    };
    let eyes = vec![eye_at(-EYE_X), eye_at(EYE_X)];
    let nearest = |target: Vec3| {
        positions
            .iter()
            .enumerate()
            .min_by(|a, b| {
                a.1.distance_squared(target)
                    .total_cmp(&b.1.distance_squared(target))
            })
            .map(|(i, _)| i as u32)
            .unwrap_or(0)
    };
    let mut landmarks = BTreeMap::new();
    landmarks.insert(FeatureId::of(9, 3), nearest(Vec3::new(0.0, -1.6, 10.0)));
    landmarks.insert(FeatureId::of(2, 1), nearest(Vec3::new(0.0, -9.5, 4.0)));
    landmarks.insert(FeatureId::of(8, 3), nearest(Vec3::new(-2.2, -4.6, 7.0)));
    landmarks.insert(FeatureId::of(8, 4), nearest(Vec3::new(2.2, -4.6, 7.0)));
    let zygomatic = |side: f32, name: &str| {
        Muscle::Linear(LinearMuscle {
            name: name.to_string(),
            head: Vec3::new(2.2 * side, -4.4, 6.6),
            tail: Vec3::new(5.0 * side, -0.6, 5.0),
            fall_start: 2.0,
            fall_end: 4.5,
            zone_deg: 30.0,
            spring_k: 1.0,
        })
    };
    let muscles = vec![
        zygomatic(-1.0, "right zygomatic major"),
        zygomatic(1.0, "left zygomatic major"),
        Muscle::Sphincter(SphincterMuscle {
            name: "orbicularis oris".to_string(),
            center: Vec3::new(0.0, -4.6, 7.0),
            semi_axes: [2.4, 1.2],
            depth: 2.0,
        }),
    ];
    let model = FaceModel {
        name: "test head".to_string(),
        positions,
        triangles,
        regions: vec![Region::Other; n],
        uvs: None,
        landmarks,
        muscles,
        falloff: FalloffLaw::Geoface,
        jaw: Jaw {
            pivot: Vec3::new(0.0, -2.0, 0.0),
            axis: Vec3::X,
            degrees_per_unit: 5.5,
            max_value: 4.0,
            weights: vec![0.0; n],
        },
        eyes,
        mirror: None,
        expressions: Vec::new(),
        units: "cm".to_string(),
    };
    let posed = neutral_pose(&model);
    (model, posed)
}

/// A 512² stand-in for a photo of skin, for benchmarks and demos: skin
/// tones with per-texel grain and a faint 32-texel checker, so that every
/// texel differs from its neighbours as in a real photo.
pub fn grain_texture() -> super::Texture {
    super::Texture::from_rgba(512, 512, &grain_rgba()).expect("a valid texture size")
}

/// The texels of [`grain_texture`] as raw RGBA rows, top first.
pub fn grain_rgba() -> Vec<u8> {
    let mut rgba = Vec::with_capacity(512 * 512 * 4);
    let mut seed = 0x1234_5678u32;
    for y in 0..512u32 {
        for x in 0..512u32 {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let grain = (seed >> 27) as u8;
            let band = if (x / 32 + y / 32) % 2 == 0 { 20 } else { 0 };
            rgba.extend_from_slice(&[200 + grain / 2 + band, 150 + grain, 120 + grain, 255]);
        }
    }
    rgba
}

/// The neutral pose of any model: its positions, smooth normals and eyes.
pub fn neutral_pose(model: &FaceModel) -> PosedFace {
    let mut normals = Vec::new();
    super::wire::vertex_normals(&model.positions, &model.triangles, &mut normals);
    PosedFace {
        positions: model.positions.clone(),
        normals,
        eyes: model
            .eyes
            .iter()
            .map(|e| EyePose {
                center: e.center,
                radius: e.radius,
                forward: e.forward,
                up: Vec3::Y,
            })
            .collect(),
    }
}
