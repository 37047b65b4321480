//! The span shaders: what each fill mode does along one row of a triangle
//! (depth test, then colour, texture × light, or nothing). Attributes arrive
//! in fixed point from `raster::triangle_fixed` (depth 24.7, colours and light
//! factors 16.16, texel positions 16.16), already guaranteed to stay in range,
//! so the loops carry no clamps; the perspective-correct textured span takes
//! `f32` attributes and divides once per piece of [`TEX_PIECE`] pixels.
//!
//! This module does not decide which triangles are drawn or how they are lit.

use super::camera::DEPTH_MAX;
use super::raster::{clamp_or_lo, round_i32, FixedShader, SpanShader};
use super::texture::{narrow, MipLevel};

/// Fractional bits of the fixed-point depth.
const DEPTH_FRAC: i32 = 7;
const DEPTH_SCALE: f32 = (1 << DEPTH_FRAC) as f32;
const DEPTH_RANGE: (f32, f32) = (0.0, DEPTH_MAX);

/// 16.16 fixed point for colours, light factors and texel positions.
const FIX: f32 = 65536.0;

/// A colour channel 0–255 plus ½ (so truncation rounds), as 16.16.
const CHANNEL_RANGE: (f32, f32) = (0.0, 256.0);

/// A fixed-point depth as the epoch-tagged value stored in the buffer.
#[inline(always)]
fn tagged(q: i32, epoch: u32) -> u32 {
    (q >> DEPTH_FRAC) as u32 | epoch
}

/// A 16.16 channel as a byte (in range by construction).
#[inline(always)]
fn channel(v: i32) -> u32 {
    (v >> 16) as u32 & 0xff
}

/// Per-vertex colour interpolated: Gouraud shading. Attributes: q, then red,
/// green, blue as 0.5–255.5 (the colour plus ½).
pub(crate) struct GouraudSpan;

impl FixedShader<4> for GouraudSpan {
    const SCALE: [f32; 4] = [DEPTH_SCALE, FIX, FIX, FIX];

    fn range(&self) -> [(f32, f32); 4] {
        [DEPTH_RANGE, CHANNEL_RANGE, CHANNEL_RANGE, CHANNEL_RANGE]
    }

    #[inline(always)]
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, s: [i32; 4], d: [i32; 4]) {
        let [mut q, mut r, mut g, mut b] = s;
        for (px, z_old) in rgba.chunks_exact_mut(4).zip(depth.iter_mut()) {
            let z = tagged(q, epoch);
            if z > *z_old {
                *z_old = z;
                let c = channel(r) | channel(g) << 8 | channel(b) << 16 | 0xff00_0000;
                px.copy_from_slice(&c.to_le_bytes());
            }
            q = q.wrapping_add(d[0]);
            r = r.wrapping_add(d[1]);
            g = g.wrapping_add(d[2]);
            b = b.wrapping_add(d[3]);
        }
    }
}

/// One colour for the whole triangle: flat shading.
pub(crate) struct FlatSpan(pub [u8; 4]);

impl FixedShader<1> for FlatSpan {
    const SCALE: [f32; 1] = [DEPTH_SCALE];

    fn range(&self) -> [(f32, f32); 1] {
        [DEPTH_RANGE]
    }

    #[inline(always)]
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, s: [i32; 1], d: [i32; 1]) {
        let mut q = s[0];
        for (px, z_old) in rgba.chunks_exact_mut(4).zip(depth.iter_mut()) {
            let z = tagged(q, epoch);
            if z > *z_old {
                *z_old = z;
                px.copy_from_slice(&self.0);
            }
            q = q.wrapping_add(d[0]);
        }
    }
}

/// Depth only (hidden-line pass of the wireframe mode).
pub(crate) struct DepthSpan;

impl FixedShader<1> for DepthSpan {
    const SCALE: [f32; 1] = [DEPTH_SCALE];

    fn range(&self) -> [(f32, f32); 1] {
        [DEPTH_RANGE]
    }

    #[inline(always)]
    fn span(&self, _rgba: &mut [u8], depth: &mut [u32], epoch: u32, s: [i32; 1], d: [i32; 1]) {
        let mut q = s[0];
        for z_old in depth.iter_mut() {
            let z = tagged(q, epoch);
            if z > *z_old {
                *z_old = z;
            }
            q = q.wrapping_add(d[0]);
        }
    }
}

/// A texel in 16-bit lanes (see `MipLevel::sample_wide`) times per-channel
/// light factors given as 16.16 values below 256 (256 = unchanged), as an
/// opaque packed RGBA pixel.
#[inline(always)]
fn modulate(c: u64, lr: i32, lg: i32, lb: i32) -> u32 {
    let c = c as usize;
    let mr = ((c & 0xff) * (lr as usize >> 16)) >> 8;
    let mg = (((c >> 16) & 0xff) * (lg as usize >> 16)) >> 8;
    let mb = (((c >> 32) & 0xff) * (lb as usize >> 16)) >> 8;
    (mr | mg << 8 | mb << 16) as u32 | 0xff00_0000
}

/// As [`modulate`] for a grey light (one factor for all channels): one
/// multiplication for the four lanes (each stays below 255·255 < 2¹⁶).
#[inline(always)]
fn modulate_grey(c: u64, l: i32) -> u32 {
    let m = (c * (l as u64 >> 16)) >> 8;
    narrow(m & 0x00ff_00ff_00ff_00ff) | 0xff00_0000
}

/// [`AffineTexturedSpan`] for a grey light, the usual case (white lights
/// on the white material the textured mode uses). Attributes: q, texel x
/// and y, light factor (0–256).
pub(crate) struct AffineGreySpan<'t>(pub &'t MipLevel);

impl FixedShader<4> for AffineGreySpan<'_> {
    const SCALE: [f32; 4] = [DEPTH_SCALE, FIX, FIX, FIX];

    fn range(&self) -> [(f32, f32); 4] {
        let (w, h) = (self.0.width() as f32, self.0.height() as f32);
        [DEPTH_RANGE, (-1.0, w), (-1.0, h), LIGHT_RANGE]
    }

    #[inline(always)]
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, s: [i32; 4], d: [i32; 4]) {
        let tex = self.0;
        let [mut q, mut u, mut v, mut l] = s;
        for (px, z_old) in rgba.chunks_exact_mut(4).zip(depth.iter_mut()) {
            let z = tagged(q, epoch);
            if z > *z_old {
                *z_old = z;
                let c = tex.sample_wide(u >> 8, v >> 8);
                px.copy_from_slice(&modulate_grey(c, l).to_le_bytes());
            }
            q = q.wrapping_add(d[0]);
            u = u.wrapping_add(d[1]);
            v = v.wrapping_add(d[2]);
            l = l.wrapping_add(d[3]);
        }
    }
}

/// Texture × lighting with texture coordinates interpolated linearly in
/// screen space, for triangles whose depth varies so little that this is
/// within a fraction of a texel of perspective-correct (the caller checks).
/// Attributes: q, texel x and y on this mip level (0 = first texel centre),
/// light factor per channel (0–256).
pub(crate) struct AffineTexturedSpan<'t>(pub &'t MipLevel);

const LIGHT_RANGE: (f32, f32) = (0.0, 256.0);

impl FixedShader<6> for AffineTexturedSpan<'_> {
    const SCALE: [f32; 6] = [DEPTH_SCALE, FIX, FIX, FIX, FIX, FIX];

    /// Texel positions from the padding texel before the first to the
    /// padding texel after the last (see [`MipLevel::sample_fixed`]).
    fn range(&self) -> [(f32, f32); 6] {
        let (w, h) = (self.0.width() as f32, self.0.height() as f32);
        [
            DEPTH_RANGE,
            (-1.0, w),
            (-1.0, h),
            LIGHT_RANGE,
            LIGHT_RANGE,
            LIGHT_RANGE,
        ]
    }

    #[inline(always)]
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, s: [i32; 6], d: [i32; 6]) {
        let tex = self.0;
        let [mut q, mut u, mut v, mut lr, mut lg, mut lb] = s;
        for (px, z_old) in rgba.chunks_exact_mut(4).zip(depth.iter_mut()) {
            let z = tagged(q, epoch);
            if z > *z_old {
                *z_old = z;
                let c = tex.sample_wide(u >> 8, v >> 8);
                px.copy_from_slice(&modulate(c, lr, lg, lb).to_le_bytes());
            }
            q = q.wrapping_add(d[0]);
            u = u.wrapping_add(d[1]);
            v = v.wrapping_add(d[2]);
            lr = lr.wrapping_add(d[3]);
            lg = lg.wrapping_add(d[4]);
            lb = lb.wrapping_add(d[5]);
        }
    }
}

/// Texture × lighting, perspective-correct. Attributes: q, u/w, v/w, 1/w, and
/// the light factor per channel (0–256). Texture coordinates are exact at the
/// ends of every piece of at most [`TEX_PIECE`] pixels and stepped linearly
/// in texel fixed point between them (a span is one triangle's row, so the
/// error is far below a texel), which keeps divisions and float-to-int
/// conversions out of the per-pixel loop.
pub(crate) struct TexturedSpan<'t>(pub &'t MipLevel);

/// Pixels between exact (perspective-divided) texture coordinates.
pub(crate) const TEX_PIECE: usize = 16;

impl SpanShader<7> for TexturedSpan<'_> {
    #[inline]
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, a: [f32; 7], da: [f32; 7]) {
        let last = depth.len().saturating_sub(1) as f32;
        let inv = if last > 0.0 { 1.0 / last } else { 0.0 };
        // Start and step of one attribute, both ends clamped into range.
        let fixed = |k: usize, lo: f32, hi: f32, scale: f32| {
            let s = clamp_or_lo(a[k], lo, hi);
            let e = clamp_or_lo(a[k] + da[k] * last, lo, hi);
            (round_i32(s * scale), ((e - s) * inv * scale) as i32)
        };
        let (mut q, dq) = fixed(0, 1.0, DEPTH_MAX - 16.0, DEPTH_SCALE);
        let [(mut lr, dlr), (mut lg, dlg), (mut lb, dlb)] =
            [4, 5, 6].map(|k| fixed(k, 0.0, 255.9, FIX));
        let tex = self.0;
        let (max_x, max_y) = tex.max_fixed();
        // A margin inside the texture for the rounding of the steps (less in
        // a texture only a texel or two wide, where the range is tiny).
        let (max_x, max_y) = (max_x as f32, max_y as f32);
        let margin_x = (2.0 * TEX_PIECE as f32).min(0.5 * max_x);
        let margin_y = (2.0 * TEX_PIECE as f32).min(0.5 * max_y);
        let (hi_x, hi_y) = (max_x - margin_x, max_y - margin_y);
        let (tw, th) = (tex.width() as f32 * 256.0, tex.height() as f32 * 256.0);
        // Texel position (24.8, as f32) of the pixel `k` steps into the span.
        let texel_at = |k: f32| {
            let w = 1.0 / (a[3] + da[3] * k);
            let u = (a[1] + da[1] * k) * w;
            let v = (a[2] + da[2] * k) * w;
            (
                clamp_or_lo(u * tw - 128.0, margin_x, hi_x),
                clamp_or_lo((1.0 - v) * th - 128.0, margin_y, hi_y),
            )
        };
        let pieces = rgba
            .chunks_mut(4 * TEX_PIECE)
            .zip(depth.chunks_mut(TEX_PIECE));
        let mut k0 = 0.0f32;
        let mut start = texel_at(0.0);
        for (rgba, depth) in pieces {
            let m = depth.len() as f32;
            let end = texel_at(k0 + m - 1.0);
            let inv_m = if m > 1.0 { 1.0 / (m - 1.0) } else { 0.0 };
            let (mut ix, mut iy) = (round_i32(start.0), round_i32(start.1));
            let dix = round_i32((end.0 - start.0) * inv_m);
            let diy = round_i32((end.1 - start.1) * inv_m);
            for (px, z_old) in rgba.chunks_exact_mut(4).zip(depth.iter_mut()) {
                let z = tagged(q, epoch);
                if z > *z_old {
                    *z_old = z;
                    let c = tex.sample_wide(ix, iy);
                    px.copy_from_slice(&modulate(c, lr, lg, lb).to_le_bytes());
                }
                q = q.wrapping_add(dq);
                ix = ix.wrapping_add(dix);
                iy = iy.wrapping_add(diy);
                lr = lr.wrapping_add(dlr);
                lg = lg.wrapping_add(dlg);
                lb = lb.wrapping_add(dlb);
            }
            k0 += m;
            start = texel_at(k0);
        }
    }
}
