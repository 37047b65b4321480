//! The textured span shaders: depth test, bilinear texel, times the light
//! factor, along one row of a triangle.
//!
//! Two kinds of span share one pixel loop:
//! - [`AffineSpan`] for triangles whose depth varies so little that texture
//!   coordinates linear in screen space are within a fraction of a texel of
//!   perspective-correct (the caller checks): texel positions are fixed-point
//!   planes like every other attribute.
//! - [`PerspectiveSpan`] divides the `f32` planes of x/w, y/w and 1/w at the
//!   ends of every piece of at most [`TEX_PIECE`] pixels and steps linearly
//!   between them (a span is one triangle's row, so the error is far below a
//!   texel), which keeps divisions and float conversions out of the pixel loop.
//!
//! Each comes with a grey light (one factor for all channels, the usual case
//! with white lights) or a light per channel. Light factors are 16.16 values
//! below 256 (256 = texel unchanged), interpolated linearly in screen space
//! as Gouraud colours are. This module does not choose mip levels or paths.

use super::raster::{clamp_or_lo, round_i32, FixedShader, MixedShader};
use super::spans::{tagged, DEPTH_RANGE, DEPTH_SCALE, FIX};
use super::texture::{filtered, MipLevel, Texels};

/// A light factor in 16.16: 0 (black) up to 256 (texel unchanged).
const LIGHT_RANGE: (f32, f32) = (0.0, 256.0);

/// How a texel is sampled and lit by `L` light factors.
pub(crate) trait Light<const L: usize> {
    /// The bilinear texel at padded position (`x`, `y`) (16.16, see
    /// `Texels::sample`) times the light factors (16.16, below 256): red,
    /// green and blue.
    fn texel(texels: Texels<'_>, x: u32, y: u32, l: [i32; L]) -> [u8; 3];
}

/// No light factor: the texel as it is (a triangle lit at full strength at
/// its three vertices, such as every triangle under `Lighting::unlit`).
pub(crate) struct Decal;

/// One light factor for all channels.
pub(crate) struct Grey;

/// A light factor per channel (red, green, blue).
pub(crate) struct Rgb;

/// The bytes of a weighted sum whose lanes hold channel × 256: straight out
/// of the lanes (the byte below each is the dropped fraction, no mask).
#[inline(always)]
fn lane_bytes(sum: u64) -> [u8; 3] {
    [(sum >> 8) as u8, (sum >> 24) as u8, (sum >> 40) as u8]
}

impl Light<0> for Decal {
    #[inline(always)]
    fn texel(texels: Texels<'_>, x: u32, y: u32, _: [i32; 0]) -> [u8; 3] {
        lane_bytes(texels.sample_sum(x, y))
    }
}

impl Light<1> for Grey {
    /// The light folded into the bilinear weights (`Texels::sample_lit`):
    /// no multiplication after filtering.
    #[inline(always)]
    fn texel(texels: Texels<'_>, x: u32, y: u32, l: [i32; 1]) -> [u8; 3] {
        lane_bytes(texels.sample_lit(x, y, (l[0] as u32 >> 16) as u64))
    }
}

impl Light<3> for Rgb {
    #[inline(always)]
    fn texel(texels: Texels<'_>, x: u32, y: u32, l: [i32; 3]) -> [u8; 3] {
        let c = filtered(texels.sample_sum(x, y)) as usize;
        let mr = (c & 0xff) * (l[0] as u32 >> 16) as usize;
        let mg = ((c >> 16) & 0xff) * (l[1] as u32 >> 16) as usize;
        let mb = ((c >> 32) & 0xff) * (l[2] as u32 >> 16) as usize;
        [(mr >> 8) as u8, (mg >> 8) as u8, (mb >> 8) as u8]
    }
}

/// The stepped state of a textured span: depth 24.7, padded texel position
/// 16.16 (1.0 = first texel centre, see `Texels::sample`), light factors 16.16.
#[derive(Clone, Copy)]
struct Walk<const L: usize> {
    q: i32,
    x: i32,
    y: i32,
    l: [i32; L],
}

impl<const L: usize> Walk<L> {
    /// From an affine span's attributes: q, texel x, texel y, lights.
    #[inline(always)]
    fn affine(a: &[i32]) -> Walk<L> {
        Walk {
            q: a[0],
            x: a[1],
            y: a[2],
            l: std::array::from_fn(|k| a[3 + k]),
        }
    }

    /// From a perspective span's fixed-point attributes (q, lights); the
    /// texel position is set per piece.
    #[inline(always)]
    fn planes(a: &[i32]) -> Walk<L> {
        Walk {
            q: a[0],
            x: 0,
            y: 0,
            l: std::array::from_fn(|k| a[1 + k]),
        }
    }
}

/// Draws the pixels of `rgba`/`depth` from `w` stepped by `d`, and leaves
/// `w` at the pixel after the last. The padded texel position must stay from
/// 0 up to but excluding the level's width and height plus one.
#[inline(always)]
fn pixels<const L: usize, K: Light<L>>(
    tex: &MipLevel,
    rgba: &mut [u8],
    depth: &mut [u32],
    epoch: u32,
    w: &mut Walk<L>,
    d: &Walk<L>,
) {
    let texels = tex.texels();
    let n = depth.len();
    let rgba = &mut rgba[..4 * n];
    for i in 0..n {
        let z = tagged(w.q, epoch);
        if z > depth[i] {
            depth[i] = z;
            let [r, g, b] = K::texel(texels, w.x as u32, w.y as u32, w.l);
            rgba[4 * i..4 * i + 4].copy_from_slice(&[r, g, b, 255]);
        }
        w.q = w.q.wrapping_add(d.q);
        w.x = w.x.wrapping_add(d.x);
        w.y = w.y.wrapping_add(d.y);
        for k in 0..L {
            w.l[k] = w.l[k].wrapping_add(d.l[k]);
        }
    }
}

/// Texture × light with screen-linear texture coordinates. Attributes: q,
/// padded texel x and y on this mip level (1 = first texel centre, y down),
/// then the light factors.
pub(crate) struct AffineSpan<'t, K>(pub &'t MipLevel, pub K);

/// Padded texel positions from the padding texel before the first to the
/// padding texel after the last (see `Texels::sample`).
fn texel_ranges(tex: &MipLevel) -> [(f32, f32); 2] {
    let (w, h) = (tex.width() as f32, tex.height() as f32);
    [(0.0, w + 1.0), (0.0, h + 1.0)]
}

/// Texture × light, perspective-correct. Fixed-point attributes: q, then the
/// light factors; `f32` attributes: texel x/w, texel y/w (padded texel
/// positions on this mip level as for [`AffineSpan`]) and 1/w.
pub(crate) struct PerspectiveSpan<'t, K>(pub &'t MipLevel, pub K);

/// Pixels between exact (perspective-divided) texture coordinates.
pub(crate) const TEX_PIECE: usize = 16;

/// `1 / n` for the step counts of a piece (0 for 0).
const INV_STEPS: [f32; TEX_PIECE + 1] = {
    let mut t = [0.0f32; TEX_PIECE + 1];
    let mut n = 1;
    while n <= TEX_PIECE {
        t[n] = 1.0 / n as f32;
        n += 1;
    }
    t
};

/// The texel position (16.16) of the pixel `k` steps into a span whose x/w,
/// y/w, 1/w start at `f` and change by `df` per pixel, clamped to the texel
/// centres; stepping between two such positions stays within a fraction of
/// a texel of them, inside the padding.
#[inline(always)]
fn texel_at(tex: &MipLevel, (f, df): ([f32; 3], [f32; 3]), k: usize) -> (i32, i32) {
    let (max_x, max_y) = (tex.width() as f32, tex.height() as f32);
    let k = k as f32;
    let inv_w = 1.0 / (f[2] + df[2] * k);
    let x = clamp_or_lo((f[0] + df[0] * k) * inv_w, 1.0, max_x);
    let y = clamp_or_lo((f[1] + df[1] * k) * inv_w, 1.0, max_y);
    (round_i32(x * FIX), round_i32(y * FIX))
}

/// The texel position and its step per pixel for a piece of `steps` steps
/// from `start`.
#[inline(always)]
fn piece(start: (i32, i32), end: (i32, i32), steps: usize) -> PieceSetup {
    let inv = INV_STEPS[steps];
    PieceSetup {
        x: start.0,
        y: start.1,
        dx: round_i32((end.0 - start.0) as f32 * inv),
        dy: round_i32((end.1 - start.1) as f32 * inv),
        end_x: end.0,
        end_y: end.1,
    }
}

/// A perspective span's texel start and step over its first piece (all of
/// it when it has at most [`TEX_PIECE`] pixels), prepared before the row is
/// drawn.
#[derive(Clone, Copy, Default)]
pub(crate) struct PieceSetup {
    x: i32,
    y: i32,
    dx: i32,
    dy: i32,
    /// The exact texel position the piece steps toward (the next piece's
    /// start).
    end_x: i32,
    end_y: i32,
}

/// The steps of the piece of a span of `n` pixels that starts `k0` pixels in:
/// to the next piece's first pixel, or to the span's last.
#[inline(always)]
fn piece_steps(n: usize, k0: usize) -> usize {
    if k0 + TEX_PIECE < n {
        TEX_PIECE
    } else {
        n - 1 - k0
    }
}

/// The [`PieceSetup`] of a span of `n` (≥ 1) pixels.
#[inline(always)]
fn prepare(tex: &MipLevel, n: usize, fs: ([f32; 3], [f32; 3])) -> PieceSetup {
    let steps = piece_steps(n.max(1), 0);
    let start = texel_at(tex, fs, 0);
    let end = if steps == 0 {
        start
    } else {
        texel_at(tex, fs, steps)
    };
    piece(start, end, steps)
}

/// Draws a perspective-correct span from its starting state `w` (texel
/// position to be set per piece), steps `d`, its prepared first piece, and
/// the `f32` attributes (x/w, y/w, 1/w) at its first pixel with their change
/// per pixel.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn perspective<const L: usize, K: Light<L>>(
    tex: &MipLevel,
    rgba: &mut [u8],
    depth: &mut [u32],
    epoch: u32,
    mut w: Walk<L>,
    mut d: Walk<L>,
    first: PieceSetup,
    fs: ([f32; 3], [f32; 3]),
) {
    let n = depth.len();
    let set = |w: &mut Walk<L>, d: &mut Walk<L>, p: PieceSetup| {
        (w.x, w.y, d.x, d.y) = (p.x, p.y, p.dx, p.dy);
    };
    set(&mut w, &mut d, first);
    if n <= TEX_PIECE {
        // One piece (most spans).
        pixels::<L, K>(tex, rgba, depth, epoch, &mut w, &d);
        return;
    }
    // Each next piece's end is divided out before this piece's pixels, so
    // the division overlaps them.
    let mut end = (first.end_x, first.end_y);
    let mut k0 = 0;
    let pieces = rgba
        .chunks_mut(4 * TEX_PIECE)
        .zip(depth.chunks_mut(TEX_PIECE));
    for (rgba, depth) in pieces {
        let next = k0 + depth.len();
        let next_piece = (next < n).then(|| {
            let steps = piece_steps(n, next);
            piece(end, texel_at(tex, fs, next + steps), steps)
        });
        pixels::<L, K>(tex, rgba, depth, epoch, &mut w, &d);
        if let Some(p) = next_piece {
            set(&mut w, &mut d, p);
            end = (p.end_x, p.end_y);
        }
        k0 = next;
    }
}

/// Fixed-point scales of a textured span: depth first, 16.16 for the rest.
const fn depth_then_fixed<const N: usize>() -> [f32; N] {
    let mut s = [FIX; N];
    s[0] = DEPTH_SCALE;
    s
}

/// The affine and perspective shaders of light kind `$k` with `$l` light
/// factors: `$a` = 3 + `$l` attributes for the affine span (q, texel x, y,
/// lights), `$p` = 1 + `$l` fixed-point ones for the perspective span.
macro_rules! light_shaders {
    ($k:ty, $l:literal, $a:literal, $p:literal) => {
        impl FixedShader<$a> for AffineSpan<'_, $k> {
            const SCALE: [f32; $a] = depth_then_fixed();

            fn range(&self) -> [(f32, f32); $a] {
                let [x, y] = texel_ranges(self.0);
                let mut r = [LIGHT_RANGE; $a];
                (r[0], r[1], r[2]) = (DEPTH_RANGE, x, y);
                r
            }

            #[inline(always)]
            fn span(
                &self,
                rgba: &mut [u8],
                depth: &mut [u32],
                epoch: u32,
                s: [i32; $a],
                d: [i32; $a],
            ) {
                let (mut w, d) = (Walk::affine(&s), Walk::affine(&d));
                pixels::<$l, $k>(self.0, rgba, depth, epoch, &mut w, &d);
            }
        }

        impl MixedShader<$p, 3> for PerspectiveSpan<'_, $k> {
            const SCALE: [f32; $p] = depth_then_fixed();
            type Prep = PieceSetup;

            fn range(&self) -> [(f32, f32); $p] {
                let mut r = [LIGHT_RANGE; $p];
                r[0] = DEPTH_RANGE;
                r
            }

            #[inline(always)]
            fn prepare(&self, n: usize, f: [f32; 3], df: [f32; 3]) -> PieceSetup {
                prepare(self.0, n, (f, df))
            }

            #[inline(always)]
            fn span(
                &self,
                rgba: &mut [u8],
                depth: &mut [u32],
                epoch: u32,
                s: [i32; $p],
                d: [i32; $p],
                prep: PieceSetup,
                f: [f32; 3],
                df: [f32; 3],
            ) {
                let (w, d) = (Walk::planes(&s), Walk::planes(&d));
                perspective::<$l, $k>(self.0, rgba, depth, epoch, w, d, prep, (f, df));
            }
        }
    };
}

light_shaders!(Decal, 0, 3, 1);
light_shaders!(Grey, 1, 4, 2);
light_shaders!(Rgb, 3, 6, 4);
