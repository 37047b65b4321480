//! Shapes the skull, the back of the head and the hair over them to the
//! person's silhouettes: the profile photo's outline sets their depth and
//! height, the frontal photo's outline their width (hair included, as a
//! simple shell).
//!
//! Only the parts of a complete head that the feature points do not reach
//! move: vertices behind the ears and above the top of the forehead, with
//! weights that fade to nothing toward the face and the neck. Each direction
//! of the profile (about a centre above the ear) and each height of the
//! frontal view is scaled by how far the person's outline lies from the
//! model's, within [`MIN_SCALE`, `MAX_SCALE`]. This module finds no feature
//! points and makes no texture.

use super::photo_regions::PhotoRegions;
use super::texture::{fit_view, Affine2, Photo, TextureError};
use crate::face::generic::curve::smoothstep;
use crate::face::{FaceModel, FeatureId};
use glam::{Vec2, Vec3};

/// Limits of the scale any direction or height may take.
pub const MIN_SCALE: f32 = 0.85;
pub const MAX_SCALE: f32 = 1.2;
/// Directions of the profile fit (5° each).
const DIRECTIONS: usize = 72;
/// Height bands of the frontal fit (model units, cm).
const BAND: f32 = 0.5;

/// What the fit did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeadFit {
    /// Vertices that moved.
    pub moved: usize,
    /// The smallest and largest profile scale applied.
    pub profile_scale: (f32, f32),
    /// The smallest and largest width scale applied.
    pub width_scale: (f32, f32),
}

/// Where the head's own parts are on the personalised model.
struct HeadFrame {
    /// Depth of the ears' attachment (FDP 10.1/10.2).
    ear_z: f32,
    /// Heights of the ears' top and of their lowest point (10.5/10.6).
    ear_top_y: f32,
    ear_low_y: f32,
    /// Height of the forehead's top edge on the midline (11.4).
    top_y: f32,
    mid_x: f32,
}

impl HeadFrame {
    fn of(model: &FaceModel) -> Option<HeadFrame> {
        let mean = |a: (u8, u8), b: (u8, u8)| -> Option<Vec3> {
            let p = model.landmark(FeatureId::of(a.0, a.1))?;
            let q = model.landmark(FeatureId::of(b.0, b.1))?;
            Some(0.5 * (p + q))
        };
        let ear_top = mean((10, 1), (10, 2))?;
        let ear_low = mean((10, 5), (10, 6))?;
        let top = model.landmark(FeatureId::of(11, 4))?;
        Some(HeadFrame {
            ear_z: ear_top.z,
            ear_top_y: ear_top.y,
            ear_low_y: ear_low.y,
            top_y: top.y,
            mid_x: super::midline_x(model),
        })
    }

    /// How much the vertex at `p` belongs to the skull and hair (0 face or
    /// neck … 1 back of the head or crown).
    fn weight(&self, p: Vec3) -> f32 {
        let behind = smoothstep(self.ear_z - 0.5, self.ear_z - 3.5, p.z);
        let above = smoothstep(self.top_y, self.top_y + 1.5, p.y);
        behind.max(above) * smoothstep(self.ear_low_y - 3.0, self.ear_low_y, p.y)
    }

    /// The profile fit's centre in (z, y): the middle of the cranium, a
    /// little behind and at the height of the ears' top.
    fn centre(&self) -> Vec2 {
        Vec2::new(self.ear_z - 1.5, self.ear_top_y)
    }
}

/// Fits the skull and hair of a complete head ([`FaceModel::is_complete_head`])
/// to both silhouettes; a mask (or a model without ear and head-top points)
/// is left as it is.
pub fn fit_head(
    model: &mut FaceModel,
    front: Photo,
    profile: Photo,
    regions: [&PhotoRegions; 2],
) -> Result<HeadFit, TextureError> {
    let Some(frame) = HeadFrame::of(model).filter(|_| model.is_complete_head()) else {
        return Ok(HeadFit::default());
    };
    let fmap = fit_view(model, front.points, |p| Vec2::new(p.x, p.y), "frontal")?;
    let pmap = fit_view(model, profile.points, |p| Vec2::new(p.z, p.y), "profile")?;
    let weights: Vec<f32> = model.positions.iter().map(|p| frame.weight(*p)).collect();
    let profile_scale = fit_profile(model, &weights, &frame, &pmap, regions[1]);
    let width_scale = fit_width(model, &weights, &frame, &fmap, regions[0]);
    Ok(HeadFit {
        moved: weights.iter().filter(|w| **w > 0.0).count(),
        profile_scale,
        width_scale,
    })
}

/// Direction bin of `d` in the profile plane.
fn bin_of(d: Vec2) -> usize {
    (direction_of(d) as usize).min(DIRECTIONS - 1)
}

/// How far from `from` along `dir` (model units) the person's outline lies
/// in a photo, searching `[start, end]`: the last person step before the
/// first step off the person.
fn outline_distance(
    from: Vec2,
    dir: Vec2,
    (start, end): (f32, f32),
    map: &Affine2,
    regions: &PhotoRegions,
) -> Option<f32> {
    let step = 0.05;
    let mut t = start;
    let mut last = None;
    while t <= end {
        if regions.at(map.apply(from + dir * t)).is_person() {
            last = Some(t);
        } else if last.is_some() {
            break;
        }
        t += step;
    }
    last
}

/// Three passes of a [1 2 1] / 4 smoothing, wrapping round if `circular`
/// (else the ends repeat).
fn smooth(v: &mut [f32], circular: bool) {
    let n = v.len();
    for _ in 0..3 {
        let src = v.to_vec();
        for i in 0..n {
            let (prev, next) = if circular {
                ((i + n - 1) % n, (i + 1) % n)
            } else {
                (i.saturating_sub(1), (i + 1).min(n - 1))
            };
            v[i] = 0.25 * src[prev] + 0.5 * src[i] + 0.25 * src[next];
        }
    }
}

/// `v` sampled at fractional index `at` (bin centres at i + 0.5), linearly.
fn interpolate(v: &[f32], at: f32, circular: bool) -> f32 {
    let n = v.len() as isize;
    let x = at - 0.5;
    let i0 = x.floor() as isize;
    let t = x - i0 as f32;
    let idx = |i: isize| {
        if circular {
            i.rem_euclid(n) as usize
        } else {
            i.clamp(0, n - 1) as usize
        }
    };
    v[idx(i0)] * (1.0 - t) + v[idx(i0 + 1)] * t
}

/// Fractional direction index of `d` in the profile plane.
fn direction_of(d: Vec2) -> f32 {
    (d.y.atan2(d.x) + std::f32::consts::PI) / std::f32::consts::TAU * DIRECTIONS as f32
}

/// Scales the head's (z, y) about the profile centre, direction by
/// direction, to the profile outline. Returns the scales' range.
fn fit_profile(
    model: &mut FaceModel,
    weights: &[f32],
    frame: &HeadFrame,
    pmap: &Affine2,
    regions: &PhotoRegions,
) -> (f32, f32) {
    let c = frame.centre();
    let zy = |p: Vec3| Vec2::new(p.z, p.y);
    let mut radius = [0.0f32; DIRECTIONS];
    for (p, w) in model.positions.iter().zip(weights) {
        if *w > 0.5 {
            let d = zy(*p) - c;
            let b = bin_of(d);
            radius[b] = radius[b].max(d.length());
        }
    }
    let mut scale = [1.0f32; DIRECTIONS];
    for (b, s) in scale.iter_mut().enumerate() {
        let r = radius[b];
        if r <= 0.0 {
            continue;
        }
        let a = (b as f32 + 0.5) / DIRECTIONS as f32 * std::f32::consts::TAU - std::f32::consts::PI;
        let dir = Vec2::new(a.cos(), a.sin());
        if let Some(found) = outline_distance(c, dir, (0.4 * r, 1.5 * r), pmap, regions) {
            *s = (found / r).clamp(MIN_SCALE, MAX_SCALE);
        }
    }
    smooth(&mut scale, true);
    for (p, w) in model.positions.iter_mut().zip(weights) {
        if *w <= 0.0 {
            continue;
        }
        let d = zy(*p) - c;
        let s = 1.0 + (interpolate(&scale, direction_of(d), true) - 1.0) * w;
        let q = c + d * s;
        (p.z, p.y) = (q.x, q.y);
    }
    range(&scale)
}

/// Scales the head's x about the midline, height by height, to the frontal
/// outline's half-width. Returns the scales' range.
fn fit_width(
    model: &mut FaceModel,
    weights: &[f32],
    frame: &HeadFrame,
    fmap: &Affine2,
    regions: &PhotoRegions,
) -> (f32, f32) {
    let (lo, hi) = model.bounds();
    let bands = (((hi.y - lo.y) / BAND).ceil() as usize).max(1);
    let band_of = |y: f32| (((y - lo.y) / BAND) as usize).min(bands - 1);
    let mut half = vec![0.0f32; bands];
    let mut head = vec![false; bands];
    for (p, w) in model.positions.iter().zip(weights) {
        let b = band_of(p.y);
        half[b] = half[b].max((p.x - frame.mid_x).abs());
        head[b] |= *w > 0.5;
    }
    let mut scale = vec![1.0f32; bands];
    for b in 0..bands {
        if !head[b] || half[b] <= 0.0 {
            continue;
        }
        let y = lo.y + (b as f32 + 0.5) * BAND;
        let from = Vec2::new(frame.mid_x, y);
        let span = (0.3 * half[b], 1.5 * half[b]);
        let sides: Vec<f32> = [Vec2::X, -Vec2::X]
            .iter()
            .filter_map(|dir| outline_distance(from, *dir, span, fmap, regions))
            .collect();
        if sides.len() == 2 {
            scale[b] = (0.5 * (sides[0] + sides[1]) / half[b]).clamp(MIN_SCALE, MAX_SCALE);
        }
    }
    smooth(&mut scale, false);
    for (p, w) in model.positions.iter_mut().zip(weights) {
        if *w <= 0.0 {
            continue;
        }
        let s = 1.0 + (interpolate(&scale, (p.y - lo.y) / BAND, false) - 1.0) * w;
        p.x = frame.mid_x + (p.x - frame.mid_x) * s;
    }
    range(&scale)
}

fn range(v: &[f32]) -> (f32, f32) {
    v.iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), s| {
            (a.min(*s), b.max(*s))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::generic::{builtin, Lod};
    use image::{Rgba, RgbaImage};
    use std::collections::BTreeMap;

    const SCALE: f32 = 20.0;

    /// A backdrop with a skin-coloured ellipse of semi-axes `axes` (cm) round
    /// the model point `centre`, at SCALE pixels a centimetre about (400, 400).
    fn photo(centre: Vec2, axes: Vec2) -> RgbaImage {
        RgbaImage::from_fn(800, 800, |x, y| {
            let m = Vec2::new((x as f32 - 400.0) / SCALE, (400.0 - y as f32) / SCALE);
            let d = (m - centre) / axes;
            if d.length_squared() < 1.0 {
                Rgba([205, 150, 125, 255])
            } else {
                Rgba([120, 125, 130, 255])
            }
        })
    }

    fn points(model: &FaceModel, key: impl Fn(Vec3) -> Vec2) -> BTreeMap<FeatureId, Vec2> {
        model
            .landmarks
            .keys()
            .map(|id| {
                let k = key(model.landmark(*id).unwrap());
                (*id, Vec2::new(400.0 + SCALE * k.x, 400.0 - SCALE * k.y))
            })
            .collect()
    }

    /// Fits the built-in head to outlines `grow`× its own size.
    fn fitted(grow: f32) -> (FaceModel, FaceModel, HeadFit) {
        let generic = builtin(Lod::Base);
        let mut model = generic.clone();
        let front_img = photo(Vec2::new(0.0, -1.0), Vec2::new(7.6, 13.4) * grow);
        let profile_img = photo(Vec2::new(0.0, -1.0), Vec2::new(10.6, 13.4) * grow);
        let fp = points(&model, |p| Vec2::new(p.x, p.y));
        let pp = points(&model, |p| Vec2::new(p.z, p.y));
        let front = Photo {
            image: &front_img,
            points: &fp,
        };
        let profile = Photo {
            image: &profile_img,
            points: &pp,
        };
        let regions = super::super::texture::classify_photos(front, profile);
        let fit = fit_head(&mut model, front, profile, [&regions[0], &regions[1]]).unwrap();
        (generic, model, fit)
    }

    #[test]
    fn the_skull_follows_the_outlines_and_the_face_stays() {
        let (generic, big, fit) = fitted(1.12);
        assert!(fit.moved > 100 && fit.profile_scale.1 > 1.0, "{fit:?}");
        let (glo, ghi) = generic.bounds();
        let (lo, hi) = big.bounds();
        assert!(
            hi.y > ghi.y + 0.3 && lo.z < glo.z - 0.3,
            "{ghi} {hi} {glo} {lo}"
        );
        for id in ["9.3", "2.1", "3.5", "8.3"] {
            let id: FeatureId = id.parse().unwrap();
            assert_eq!(generic.landmark(id), big.landmark(id), "{id}");
        }
        let (_, small, _) = fitted(0.9);
        let (_, shi) = small.bounds();
        assert!(shi.y < ghi.y - 0.3, "{shi} {ghi}");
        // Still the exact mirror of itself.
        let mirror = small.mirror.as_ref().unwrap();
        for (v, &w) in mirror.iter().enumerate() {
            let (p, q) = (small.positions[v], small.positions[w as usize]);
            assert!(
                (p.x + q.x).abs() < 1e-4 && (p.y - q.y).abs() < 1e-4,
                "vertex {v}"
            );
        }
    }
}
