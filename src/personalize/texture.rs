//! Face textures from the photos.
//!
//! - [`thesis_texture`] — the thesis' method (§6.1): the frontal photo cropped
//!   to the face, texture coordinates the vertices' x and y normalised over the
//!   mesh's bounding box.
//! - [`blended_texture`] — the method §6.1.1 describes and leaves as future
//!   work (after Lee & Magnenat-Thalmann): frontal photo for the centre,
//!   profile photo for the sides (mirrored for the left side), joined with the
//!   Burt–Adelson multiresolution spline ([`super::pyramid`]). The profile is
//!   warped onto the frontal one through the personalised mesh: each texel is
//!   a point of the surface, projected orthographically onto both photo
//!   planes, so the two photos' feature lines meet wherever the mesh's feature
//!   vertices do. Texture coordinates come from [`super::unwrap`]: polar for
//!   a complete head, cylindrical for a mask. Background and clothing are
//!   kept out ([`super::photo_regions`]); what no photo shows is filled from
//!   what it does.
//!
//! Photo ↔ model maps are least-squares affine fits of the model's feature
//! vertices to the photos' feature points (pixels, origin top-left). This
//! module does not find feature points (see `encoder`).

use super::photo_regions::PhotoRegions;
use super::pyramid::{fill_from_valid, multiresolution_blend, Plane};
use super::unwrap::texture_uvs;
use crate::face::{FaceModel, FeatureId};
use glam::{Vec2, Vec3};
use image::RgbaImage;
use std::collections::BTreeMap;

/// Default texture side (texels).
pub const DEFAULT_SIZE: u32 = 1024;
/// Largest texture side accepted.
pub const MAX_SIZE: u32 = 8192;

/// A texture image and the model's texture coordinates (one per vertex,
/// origin bottom-left as OBJ).
#[derive(Clone, Debug)]
pub struct FaceTexture {
    pub image: RgbaImage,
    pub uvs: Vec<Vec2>,
}

/// A photo and its feature points in pixels.
#[derive(Clone, Copy)]
pub struct Photo<'a> {
    pub image: &'a RgbaImage,
    pub points: &'a BTreeMap<FeatureId, Vec2>,
}

/// Why a texture could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextureError {
    #[error("the {view} photo shares only {got} feature points with the model; 3 are needed")]
    TooFewPoints { view: &'static str, got: usize },
    #[error("the {view} photo's feature points are collinear; no projection can be fitted")]
    Degenerate { view: &'static str },
    #[error("texture size {0} is not in 16..={MAX_SIZE}")]
    Size(u32),
}

/// `p ↦ (a·p + b)`: a 2D affine map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine2 {
    pub rows: [[f32; 3]; 2],
}

impl Affine2 {
    pub fn apply(&self, p: Vec2) -> Vec2 {
        let [r0, r1] = self.rows;
        Vec2::new(
            r0[0] * p.x + r0[1] * p.y + r0[2],
            r1[0] * p.x + r1[1] * p.y + r1[2],
        )
    }

    /// Least-squares fit of `from[i] ↦ to[i]`.
    pub fn fit(from: &[Vec2], to: &[Vec2]) -> Option<Affine2> {
        let mut ata = [[0.0f64; 3]; 3];
        let mut atb = [[0.0f64; 2]; 3];
        for (f, t) in from.iter().zip(to) {
            let r = [f.x as f64, f.y as f64, 1.0];
            for i in 0..3 {
                for j in 0..3 {
                    ata[i][j] += r[i] * r[j];
                }
                atb[i][0] += r[i] * t.x as f64;
                atb[i][1] += r[i] * t.y as f64;
            }
        }
        let inv = invert3(ata)?;
        let mut rows = [[0.0f32; 3]; 2];
        for (k, row) in rows.iter_mut().enumerate() {
            for (i, cell) in row.iter_mut().enumerate() {
                *cell = (0..3).map(|j| inv[i][j] * atb[j][k]).sum::<f64>() as f32;
            }
        }
        Some(Affine2 { rows })
    }
}

fn invert3(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let scale: f64 = m
        .iter()
        .flatten()
        .map(|v| v.abs())
        .fold(0.0, f64::max)
        .powi(3);
    if det.abs() <= 1e-12 * scale.max(1e-300) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            let (c, d) = ((i + 1) % 3, (i + 2) % 3);
            *cell = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
        }
    }
    Some(inv)
}

/// Fits the map from model coordinates (picked by `key`) to photo pixels.
pub fn fit_view(
    model: &FaceModel,
    photo_points: &BTreeMap<FeatureId, Vec2>,
    key: impl Fn(Vec3) -> Vec2,
    view: &'static str,
) -> Result<Affine2, TextureError> {
    let (from, to): (Vec<Vec2>, Vec<Vec2>) = photo_points
        .iter()
        .filter_map(|(id, px)| Some((key(model.landmark(*id)?), *px)))
        .unzip();
    if from.len() < 3 {
        return Err(TextureError::TooFewPoints {
            view,
            got: from.len(),
        });
    }
    Affine2::fit(&from, &to).ok_or(TextureError::Degenerate { view })
}

/// Bilinear sample (clamped to the edge), RGB 0–1.
pub fn sample(img: &RgbaImage, px: Vec2) -> [f32; 3] {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let x = (px.x - 0.5).clamp(0.0, (w - 1) as f32);
    let y = (px.y - 0.5).clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (x.floor() as i64, y.floor() as i64);
    let (tx, ty) = (x - x0 as f32, y - y0 as f32);
    let at = |xx: i64, yy: i64| img.get_pixel(xx.min(w - 1) as u32, yy.min(h - 1) as u32).0;
    let (a, b, c, d) = (
        at(x0, y0),
        at(x0 + 1, y0),
        at(x0, y0 + 1),
        at(x0 + 1, y0 + 1),
    );
    let mut out = [0.0; 3];
    for k in 0..3 {
        let top = a[k] as f32 + (b[k] as f32 - a[k] as f32) * tx;
        let bot = c[k] as f32 + (d[k] as f32 - c[k] as f32) * tx;
        out[k] = (top + (bot - top) * ty) / 255.0;
    }
    out
}

fn to_image(p: &Plane) -> RgbaImage {
    let mut img = RgbaImage::new(p.width as u32, p.height as u32);
    for (px, c) in img.pixels_mut().zip(&p.data) {
        let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        px.0 = [q(c[0]), q(c[1]), q(c[2]), 255];
    }
    img
}

fn check_size(size: u32) -> Result<usize, TextureError> {
    if (16..=MAX_SIZE).contains(&size) {
        Ok(size as usize)
    } else {
        Err(TextureError::Size(size))
    }
}

/// The thesis' texture (§6.1): UV = normalised (x, y); the texture is the
/// frontal photo region the mesh's bounding box covers.
pub fn thesis_texture(
    model: &FaceModel,
    front: Photo,
    size: u32,
) -> Result<FaceTexture, TextureError> {
    let n = check_size(size)?;
    let map = fit_view(model, front.points, |p| Vec2::new(p.x, p.y), "frontal")?;
    let (lo, hi) = model.bounds();
    let ext = (hi - lo).max(Vec3::splat(1e-6));
    let uvs = model
        .positions
        .iter()
        .map(|p| Vec2::new((p.x - lo.x) / ext.x, (p.y - lo.y) / ext.y))
        .collect();
    let mut plane = Plane::new(n, n);
    for row in 0..n {
        let v = 1.0 - (row as f32 + 0.5) / n as f32;
        for col in 0..n {
            let u = (col as f32 + 0.5) / n as f32;
            let m = Vec2::new(lo.x + u * ext.x, lo.y + v * ext.y);
            plane.data[row * n + col] = sample(front.image, map.apply(m));
        }
    }
    Ok(FaceTexture {
        image: to_image(&plane),
        uvs,
    })
}

/// Rasterises the mesh into UV space: the surface point under each texel
/// (`None` where no triangle covers it).
fn surface_points(model: &FaceModel, uvs: &[Vec2], n: usize) -> Vec<Option<Vec3>> {
    let mut out = vec![None; n * n];
    let to_px = |uv: Vec2| Vec2::new(uv.x * n as f32, (1.0 - uv.y) * n as f32);
    for t in &model.triangles {
        let [a, b, c] = t.map(|v| to_px(uvs[v as usize]));
        let [pa, pb, pc] = t.map(|v| model.positions[v as usize]);
        let area = (b - a).perp_dot(c - a);
        if area.abs() < 1e-12 {
            continue;
        }
        let lo = a.min(b).min(c).floor().max(Vec2::ZERO);
        let hi = a.max(b).max(c).ceil().min(Vec2::splat(n as f32));
        for y in lo.y as usize..hi.y as usize {
            for x in lo.x as usize..hi.x as usize {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w0 = (b - p).perp_dot(c - p) / area;
                let w1 = (c - p).perp_dot(a - p) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 >= -1e-4 && w1 >= -1e-4 && w2 >= -1e-4 {
                    out[y * n + x] = Some(pa * w0 + pb * w1 + pc * w2);
                }
            }
        }
    }
    out
}

/// The chin's height in a photo's pixels (origin top-left), from its
/// feature points: FDP 2.1, else the lowest point.
fn chin_y(points: &BTreeMap<FeatureId, Vec2>) -> f32 {
    points
        .get(&FeatureId::of(2, 1))
        .map(|p| p.y)
        .unwrap_or_else(|| points.values().map(|p| p.y).fold(0.0, f32::max))
}

/// The two-photo texture (§6.1.1): frontal centre, profile sides (and, on
/// a complete head, the back and the crown), joined with the multiresolution
/// spline. The seam is at the angle of the outer eye corners (the thesis:
/// the profile serves "the part that is to the left of the eyes and mouth").
/// Only the person reaches the texture: texels whose photo pixel is
/// background or clothing ([`PhotoRegions`]), and texels no photo covers,
/// are filled from the texels round them (push–pull), so the hair's colour
/// spreads over the skull and the skin's over the neck.
pub fn blended_texture(
    model: &FaceModel,
    front: Photo,
    profile: Photo,
    size: u32,
) -> Result<FaceTexture, TextureError> {
    let regions = classify_photos(front, profile);
    blended_texture_in(model, front, profile, [&regions[0], &regions[1]], size)
}

/// What each photo shows (frontal, then profile facing image-right).
pub fn classify_photos(front: Photo, profile: Photo) -> [PhotoRegions; 2] {
    [
        PhotoRegions::classify(front.image, chin_y(front.points), 0.6),
        PhotoRegions::classify(profile.image, chin_y(profile.points), 0.95),
    ]
}

/// [`blended_texture`] with the photos already classified.
pub fn blended_texture_in(
    model: &FaceModel,
    front: Photo,
    profile: Photo,
    [front_regions, profile_regions]: [&PhotoRegions; 2],
    size: u32,
) -> Result<FaceTexture, TextureError> {
    let n = check_size(size)?;
    let fmap = fit_view(model, front.points, |p| Vec2::new(p.x, p.y), "frontal")?;
    let pmap = fit_view(model, profile.points, |p| Vec2::new(p.z, p.y), "profile")?;
    let (uvs, unwrap) = texture_uvs(model);
    let seam = [FeatureId::of(3, 7), FeatureId::of(3, 8)]
        .iter()
        .filter_map(|id| model.landmark(*id))
        .map(|p| unwrap.azimuth(p).abs())
        .fold(None, |m: Option<f32>, t| Some(m.map_or(t, |m| m.max(t))))
        .unwrap_or(0.6);
    let points = surface_points(model, &uvs, n);
    let mut valid_f = vec![false; n * n];
    let mut valid_p = vec![false; n * n];
    let (mut fp, mut pp, mut mask) = (Plane::new(n, n), Plane::new(n, n), Plane::new(n, n));
    for (i, p) in points.iter().enumerate() {
        let Some(p) = p else { continue };
        mask.data[i] = [if unwrap.azimuth(*p).abs() <= seam {
            1.0
        } else {
            0.0
        }; 3];
        let fpx = fmap.apply(Vec2::new(p.x, p.y));
        if front_regions.at(fpx).is_person() {
            fp.data[i] = sample(front.image, fpx);
            valid_f[i] = true;
        }
        let ppx = pmap.apply(Vec2::new(p.z, p.y));
        if profile_regions.at(ppx).is_person() {
            pp.data[i] = sample(profile.image, ppx);
            valid_p[i] = true;
        }
    }
    fill_from_valid(&mut fp, &valid_f);
    fill_from_valid(&mut pp, &valid_p);
    let blended = multiresolution_blend(&fp, &pp, &mask, 7);
    Ok(FaceTexture {
        image: to_image(&blended),
        uvs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn affine_fit_recovers_a_map() {
        let truth = Affine2 {
            rows: [[2.0, 0.5, 10.0], [-0.3, -3.0, 400.0]],
        };
        let from = [Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::new(2.0, 5.0)];
        let to: Vec<Vec2> = from.iter().map(|p| truth.apply(*p)).collect();
        let fit = Affine2::fit(&from, &to).unwrap();
        assert!(
            fit.apply(Vec2::new(-1.0, 3.0))
                .distance(truth.apply(Vec2::new(-1.0, 3.0)))
                < 1e-3
        );
        assert!(Affine2::fit(&[Vec2::ZERO, Vec2::X, Vec2::X * 2.0], &[Vec2::ZERO; 3]).is_none());
    }
}
