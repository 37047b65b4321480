//! The span shaders of the untextured modes: what each does along one row of
//! a triangle (depth test, then colour or nothing). Attributes arrive in
//! fixed point from `raster::triangle_fixed` (depth 24.7, colours 16.16),
//! already guaranteed to stay in range, so the loops carry no clamps. The
//! textured spans are in `tex_spans`.
//!
//! This module does not decide which triangles are drawn or how they are lit.

use super::camera::DEPTH_MAX;
use super::raster::FixedShader;

/// Fractional bits of the fixed-point depth.
pub(super) const DEPTH_FRAC: i32 = 7;
pub(super) const DEPTH_SCALE: f32 = (1 << DEPTH_FRAC) as f32;
pub(super) const DEPTH_RANGE: (f32, f32) = (0.0, DEPTH_MAX);

/// 16.16 fixed point for colours, light factors and texel positions.
pub(super) const FIX: f32 = 65536.0;

/// A colour channel 0–255 plus ½ (so truncation rounds), as 16.16.
const CHANNEL_RANGE: (f32, f32) = (0.0, 256.0);

/// A fixed-point depth as the epoch-tagged value stored in the buffer.
#[inline(always)]
pub(super) fn tagged(q: i32, epoch: u32) -> u32 {
    (q >> DEPTH_FRAC) as u32 | epoch
}

/// A 16.16 channel as a byte (in range by construction).
#[inline(always)]
fn channel(v: i32) -> u8 {
    (v >> 16) as u8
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
        let n = depth.len();
        let rgba = &mut rgba[..4 * n];
        for i in 0..n {
            let z = tagged(q, epoch);
            if z > depth[i] {
                depth[i] = z;
                let c = [channel(r), channel(g), channel(b), 255];
                rgba[4 * i..4 * i + 4].copy_from_slice(&c);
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
