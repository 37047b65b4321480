//! Textures for the textured mode: an RGBA image sampled with bilinear
//! filtering and clamp-to-edge addressing, and the thesis' default texture
//! coordinates (§6.1: normalised x and y over the mesh's bounding box).
//!
//! Texture coordinates have their origin at the bottom-left of the image, as
//! OBJ and OpenGL: `v = 0` is the bottom row, `v = 1` the top. This module does
//! not decode images beyond handing a file to the `image` crate.

use glam::{Vec2, Vec3};
use std::path::Path;

/// Largest accepted texture side, in texels.
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// An RGBA8 texture with its mip-map chain: level 0 is the image, each next
/// level half the size (rounded up) by 2×2 box filtering, down to 1×1.
///
/// The textured mode picks a level per triangle from how many texels a
/// pixel spans (see [`Texture::level_for`]): a 512² photo drawn over a face
/// 120 pixels wide otherwise samples texels scattered over the whole image,
/// which both aliases and misses the cache.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    levels: Vec<MipLevel>,
}

/// One level of a texture: RGBA8 texels, rows top to bottom, one `u64` per
/// texel with each channel in a 16-bit lane (`r | g<<16 | b<<32 | a<<48`),
/// so that bilinear filtering is four multiplications for all channels.
///
/// Stored with one extra texel on every side repeating the edge, so the
/// bilinear sampler reads its neighbours without clamping and positions up
/// to a texel outside the image sample the edge (clamp-to-edge).
#[derive(Clone, Debug, PartialEq)]
pub struct MipLevel {
    width: u32,
    height: u32,
    /// `width + 2`.
    stride: usize,
    /// `(width + 2) × (height + 2)` texels, channels in 16-bit lanes.
    texels: Vec<u64>,
}

/// Why a texture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    #[error("texture size {width}x{height} is empty or larger than {MAX_TEXTURE_SIDE} per side")]
    Size { width: u32, height: u32 },
    #[error("texture data has {got} bytes, expected {expected} (width × height × 4)")]
    Length { expected: usize, got: usize },
    #[error("cannot read texture image: {0}")]
    Image(#[from] image::ImageError),
}

impl MipLevel {
    /// A level from packed texels (`width × height`, rows top first).
    fn from_texels(width: u32, height: u32, texels: &[u32]) -> MipLevel {
        let (w, h) = (width as usize, height as usize);
        let stride = w + 2;
        let mut padded = Vec::with_capacity(stride * (h + 2));
        for y in 0..h + 2 {
            let row = &texels[y.saturating_sub(1).min(h - 1) * w..][..w];
            padded.push(widen(row[0]));
            padded.extend(row.iter().map(|&t| widen(t)));
            padded.push(widen(row[w - 1]));
        }
        MipLevel {
            width,
            height,
            stride,
            texels: padded,
        }
    }

    /// The next level: half the size (rounded up), each texel the rounded
    /// mean of a 2×2 block (the edge texel repeated where a side is odd).
    fn half(&self) -> MipLevel {
        let (w, h) = (self.width.div_ceil(2), self.height.div_ceil(2));
        let mut out = Vec::with_capacity(w as usize * h as usize);
        let at = |x: u32, y: u32| {
            let (x, y) = (x.min(self.width - 1), y.min(self.height - 1));
            narrow(self.texels[(y as usize + 1) * self.stride + x as usize + 1])
        };
        for y in 0..h {
            for x in 0..w {
                let q = [
                    at(2 * x, 2 * y),
                    at(2 * x + 1, 2 * y),
                    at(2 * x, 2 * y + 1),
                    at(2 * x + 1, 2 * y + 1),
                ];
                let mut texel = 0u32;
                for shift in [0, 8, 16, 24] {
                    let sum: u32 = q.iter().map(|t| (t >> shift) & 0xff).sum();
                    texel |= ((sum + 2) / 4) << shift;
                }
                out.push(texel);
            }
        }
        MipLevel::from_texels(w, h, &out)
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Largest texel position in 24.8 fixed point (the last texel centre), x and y.
    #[inline]
    pub(crate) fn max_fixed(&self) -> (i32, i32) {
        ((self.width as i32 - 1) << 8, (self.height as i32 - 1) << 8)
    }

    /// Bilinear sample at a texel position in 24.8 fixed point (0 = centre
    /// of the first texel), from −256 (the padding texel before the first)
    /// up to but excluding `width << 8` (and `height << 8`); packed RGBA.
    #[inline(always)]
    pub(crate) fn sample_fixed(&self, ix: i32, iy: i32) -> u32 {
        narrow(self.sample_wide(ix, iy))
    }

    /// As [`MipLevel::sample_fixed`], with the channels in 16-bit lanes.
    ///
    /// The four weights are 8-bit and sum to 256, so each lane of the
    /// weighted sum stays below 255·256 < 2¹⁶ and one `u64` multiplication
    /// weights all four channels of a texel.
    #[inline(always)]
    pub(crate) fn sample_wide(&self, ix: i32, iy: i32) -> u64 {
        self.texels()
            .sample(((ix + 256) << 8) as u32, ((iy + 256) << 8) as u32)
    }

    /// The level's texels as a [`Texels`] view for sampling in a loop.
    #[inline(always)]
    pub(crate) fn texels(&self) -> Texels<'_> {
        Texels {
            texels: &self.texels,
            stride: self.stride as u32,
        }
    }
}

/// A borrowed view of a level's padded texels: what a span's pixel loop
/// keeps in registers.
#[derive(Clone, Copy)]
pub(crate) struct Texels<'t> {
    texels: &'t [u64],
    /// Fits in `u32` (sides are at most `MAX_TEXTURE_SIDE`); as a `u32`, the
    /// index arithmetic below cannot overflow and needs one bounds check.
    stride: u32,
}

impl Texels<'_> {
    /// As [`MipLevel::sample_wide`], at a *padded* texel position in 16.16
    /// fixed point: 0 is the centre of the padding texel before the first,
    /// 1.0 the first texel's centre; from 0 up to but excluding the width
    /// (height) plus one.
    #[inline(always)]
    pub(crate) fn sample(self, px: u32, py: u32) -> u64 {
        filtered(self.sample_sum(px, py))
    }

    /// The weighted sum behind [`Texels::sample`]: each 16-bit lane holds
    /// its channel times 256 (below 2¹⁶), fraction bits not yet dropped, so a
    /// caller that only takes bytes out of it can skip the mask.
    #[inline(always)]
    pub(crate) fn sample_sum(self, px: u32, py: u32) -> u64 {
        let (ax, ay) = ((px >> 8 & 255) as u64, (py >> 8 & 255) as u64);
        let w11 = (ax * ay + 128) >> 8;
        let (w01, w10) = (ax - w11, ay - w11);
        let w00 = 256 + w11 - ax - ay;
        self.weighted(px, py, [w00, w01, w10, w11])
    }

    /// As [`Texels::sample_sum`] with the light factor `light` (0–255, the
    /// integer part of a 16.16 factor) folded into the weights: each lane is
    /// the channel times `light` (the lit channel times 256). The factor
    /// scales the vertical weights, which then split horizontally, so the
    /// four weights still sum to exactly `light` and one multiplication per
    /// texel both filters and lights all channels.
    #[inline(always)]
    pub(crate) fn sample_lit(self, px: u32, py: u32, light: u64) -> u64 {
        let (ax, ay) = ((px >> 8 & 255) as u64, (py >> 8 & 255) as u64);
        let bottom = (ay * light) >> 8;
        let top = light - bottom;
        let (w01, w11) = ((ax * top) >> 8, (ax * bottom) >> 8);
        self.weighted(px, py, [top - w01, w01, bottom - w11, w11])
    }

    /// The 2×2 block at the integer part of the padded position, weighted
    /// (top-left, top-right, bottom-left, bottom-right; at most 256 in all).
    #[inline(always)]
    fn weighted(self, px: u32, py: u32, [w00, w01, w10, w11]: [u64; 4]) -> u64 {
        let s = self.stride as usize;
        let i0 = (py >> 16) as usize * s + (px >> 16) as usize;
        // One bounds check for the 2×2 block.
        let block = &self.texels[i0..i0 + s + 2];
        let top = block[0] * w00 + block[1] * w01;
        let bottom = block[s] * w10 + block[s + 1] * w11;
        top + bottom
    }
}

/// A [`Texels::sample_sum`] as the filtered texel, a byte per 16-bit lane.
#[inline(always)]
pub(crate) fn filtered(sum: u64) -> u64 {
    (sum >> 8) & LANES
}

/// The low byte of each 16-bit lane.
const LANES: u64 = 0x00ff_00ff_00ff_00ff;

/// A packed RGBA texel with each channel moved into a 16-bit lane.
#[inline(always)]
pub(crate) fn widen(t: u32) -> u64 {
    let t = t as u64;
    (t & 0xff) | (t & 0xff00) << 8 | (t & 0xff_0000) << 16 | (t & 0xff00_0000) << 24
}

/// The inverse of [`widen`] (lanes must hold bytes).
#[inline(always)]
pub(crate) fn narrow(t: u64) -> u32 {
    ((t & 0xff) | (t >> 8) & 0xff00 | (t >> 16) & 0xff_0000 | (t >> 24) & 0xff00_0000) as u32
}

impl Texture {
    /// A texture from tightly packed RGBA8 rows, top row first.
    pub fn from_rgba(width: u32, height: u32, rgba: &[u8]) -> Result<Texture, TextureError> {
        if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
            return Err(TextureError::Size { width, height });
        }
        let expected = width as usize * height as usize * 4;
        if rgba.len() != expected {
            return Err(TextureError::Length {
                expected,
                got: rgba.len(),
            });
        }
        let texels: Vec<u32> = rgba
            .chunks_exact(4)
            .map(|p| u32::from_le_bytes([p[0], p[1], p[2], p[3]]))
            .collect();
        let mut levels = vec![MipLevel::from_texels(width, height, &texels)];
        loop {
            let last = &levels[levels.len() - 1];
            if last.width == 1 && last.height == 1 {
                break;
            }
            let next = last.half();
            levels.push(next);
        }
        Ok(Texture { levels })
    }

    /// One texel of one colour.
    pub fn solid(rgba: [u8; 4]) -> Texture {
        Texture {
            levels: vec![MipLevel::from_texels(1, 1, &[u32::from_le_bytes(rgba)])],
        }
    }

    /// Decodes an image (PNG, JPEG, WebP).
    pub fn load(path: impl AsRef<Path>) -> Result<Texture, TextureError> {
        let img = image::open(path)?;
        Texture::from_image(&img.to_rgba8())
    }

    pub fn from_image(img: &image::RgbaImage) -> Result<Texture, TextureError> {
        Texture::from_rgba(img.width(), img.height(), img.as_raw())
    }

    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// The mip-map chain, level 0 (the image) first.
    pub fn levels(&self) -> &[MipLevel] {
        &self.levels
    }

    /// The mip level for pixels whose footprint is ρ texels of level 0 long
    /// (`rho2` = ρ², see the textured pass for how ρ is found): the level
    /// nearest to λ = log₂ ρ, as OpenGL's nearest-mipmap selection (GL 4.6
    /// §8.14.1), so each pixel spans about one texel of it. Non-finite or
    /// zero ρ² picks level 0 or the last level, never panics.
    pub fn level_for(&self, rho2: f32) -> usize {
        let mut level = 0;
        // ρ ≥ √2·2^L  ⇔  ρ² ≥ 2·4^L.
        let mut threshold = 2.0f32;
        while level + 1 < self.levels.len() && rho2 >= threshold {
            level += 1;
            threshold *= 4.0;
        }
        level
    }

    /// Bilinear sample of level 0 at (u, v) (origin bottom-left), clamped to
    /// the edges; returns the packed RGBA texel.
    #[inline]
    pub fn sample_bilinear(&self, u: f32, v: f32) -> u32 {
        let base = &self.levels[0];
        // Texel centres sit at +0.5; 8 bits of fraction for the weights.
        let fx = u * base.width as f32 - 0.5;
        let fy = (1.0 - v) * base.height as f32 - 0.5;
        let (max_x, max_y) = base.max_fixed();
        base.sample_fixed(fixed8(fx).clamp(0, max_x), fixed8(fy).clamp(0, max_y))
    }
}

/// `v` in 24.8 fixed point, rounded; for |v| < 2²³ (texture coordinates far
/// outside that are clamped by the caller anyway, and NaN gives some value in
/// range after the clamp).
#[inline(always)]
fn fixed8(v: f32) -> i32 {
    let v = v * 256.0;
    let v = if v > 1.0e9 { 1.0e9 } else { v };
    let v = if v < -1.0e9 { -1.0e9 } else { v };
    (v as f64 + 6_755_399_441_055_744.0).to_bits() as i32
}

/// The thesis' default texture coordinates (§6.1): each vertex's x and y
/// normalised over the bounding box of `positions`. Written into `out`.
pub fn default_uvs(positions: &[Vec3], out: &mut Vec<Vec2>) {
    out.clear();
    let mut lo = Vec2::splat(f32::INFINITY);
    let mut hi = Vec2::splat(f32::NEG_INFINITY);
    for p in positions {
        lo = lo.min(p.truncate());
        hi = hi.max(p.truncate());
    }
    let span = (hi - lo).max(Vec2::splat(f32::MIN_POSITIVE));
    out.extend(positions.iter().map(|p| (p.truncate() - lo) / span));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_sampling_blends_neighbours_and_v_points_up() {
        // 2×2: top row red, green; bottom row blue, white.
        let rgba = [
            255, 0, 0, 255, 0, 255, 0, 255, //
            0, 0, 255, 255, 255, 255, 255, 255,
        ];
        let t = Texture::from_rgba(2, 2, &rgba).unwrap();
        let px = |u, v| t.sample_bilinear(u, v).to_le_bytes();
        assert_eq!(px(0.25, 0.75), [255, 0, 0, 255]); // top-left texel centre
        assert_eq!(px(0.25, 0.25), [0, 0, 255, 255]); // bottom-left
        assert_eq!(px(0.0, 1.0), [255, 0, 0, 255]); // clamped corner
        let mid = px(0.5, 0.75); // halfway red → green
        assert!((mid[0] as i32 - 127).abs() <= 1 && (mid[1] as i32 - 127).abs() <= 1);
    }

    #[test]
    fn mip_levels_halve_down_to_one_texel_and_average() {
        // 5×3, odd sides: levels 5×3, 3×2, 2×1, 1×1.
        let mut rgba = Vec::new();
        for i in 0..15u8 {
            rgba.extend_from_slice(&[i * 10, 100, 255 - i * 10, 255]);
        }
        let t = Texture::from_rgba(5, 3, &rgba).unwrap();
        let sizes: Vec<_> = t.levels().iter().map(|l| (l.width(), l.height())).collect();
        assert_eq!(sizes, vec![(5, 3), (3, 2), (2, 1), (1, 1)]);
        // Level 1, texel (0, 0) = mean of texels 0, 1, 5, 6 → red (0+10+50+60)/4.
        let c = t.levels()[1].sample_fixed(0, 0).to_le_bytes();
        assert_eq!(c, [30, 100, 225, 255]);
        // The last level is the whole image's colour, roughly.
        let c = t.levels()[3].sample_fixed(0, 0).to_le_bytes();
        assert!((60..=100).contains(&c[0]) && c[1] == 100, "{c:?}");
    }

    #[test]
    fn level_selection_follows_the_texel_to_pixel_ratio() {
        let t = Texture::from_rgba(512, 512, &[128; 512 * 512 * 4]).unwrap();
        assert_eq!(t.levels().len(), 10);
        assert_eq!(t.level_for(1.0), 0); // 1 texel per pixel
        assert_eq!(t.level_for(1.9), 0); // ρ ≈ 1.38
        assert_eq!(t.level_for(4.0), 1); // ρ = 2
        assert_eq!(t.level_for(16.0), 2); // ρ = 4
        assert_eq!(t.level_for(1.0e12), 9); // clamped to the last
        assert_eq!(t.level_for(f32::INFINITY), 9);
        assert_eq!(t.level_for(f32::NAN), 0);
        assert_eq!(Texture::solid([1, 2, 3, 4]).level_for(1e6), 0);
    }

    #[test]
    fn samples_just_outside_the_image_repeat_the_edge() {
        let rgba = [10, 0, 0, 255, 200, 0, 0, 255];
        let t = Texture::from_rgba(2, 1, &rgba).unwrap();
        let l = &t.levels()[0];
        assert_eq!(l.sample_fixed(-256, -256).to_le_bytes()[0], 10);
        assert_eq!(l.sample_fixed(-128, 0).to_le_bytes()[0], 10);
        assert_eq!(l.sample_fixed(256 + 255, 255).to_le_bytes()[0], 200);
        assert_eq!(l.sample_fixed(128, 0).to_le_bytes()[0], 105);
    }

    #[test]
    fn bilinear_weights_sum_to_one_on_every_fraction() {
        // A flat texture must come back unchanged at every sub-texel position.
        let t = Texture::from_rgba(3, 3, &[255, 7, 128, 255].repeat(9)).unwrap();
        let l = &t.levels()[0];
        for iy in (0..512).step_by(7) {
            for ix in (0..512).step_by(5) {
                assert_eq!(l.sample_fixed(ix, iy).to_le_bytes(), [255, 7, 128, 255]);
            }
        }
        assert_eq!(narrow(widen(0x8040_20ff)), 0x8040_20ff);
    }

    #[test]
    fn rejects_bad_sizes() {
        assert!(Texture::from_rgba(0, 4, &[]).is_err());
        assert!(Texture::from_rgba(2, 2, &[0; 15]).is_err());
        assert!(Texture::from_rgba(MAX_TEXTURE_SIDE + 1, 1, &[]).is_err());
    }

    #[test]
    fn default_uvs_span_the_unit_square() {
        let p = [
            Vec3::new(-1.0, -2.0, 5.0),
            Vec3::new(3.0, 2.0, 0.0),
            Vec3::new(1.0, 0.0, 1.0),
        ];
        let mut uv = Vec::new();
        default_uvs(&p, &mut uv);
        assert_eq!(uv, vec![Vec2::ZERO, Vec2::ONE, Vec2::new(0.5, 0.5)]);
    }
}
