//! The textured span shaders: depth test, bilinear texel, times the light
//! factor, along one row of a triangle.
//!
//! Two kinds of span share one pixel loop:
//! - [`AffineSpan`] for triangles whose depth varies so little that texture
//!   coordinates linear in screen space are within a fraction of a texel of
//!   perspective-correct (the caller checks): texel positions are fixed-point
//!   planes like every other attribute.
//! - [`PerspectiveSpan`] divides the `f32` planes of x/w, y/w and 1/w at the
//!   ends of the span and steps linearly between them when that provably
//!   stays within [`LINEAR_TEXEL_ERROR`] of perspective-correct (short spans,
//!   mild perspective), else at the ends of every piece of [`TEX_PIECE`]
//!   pixels. This keeps divisions and float conversions out of the pixel loop.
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

/// Pixels between exact (perspective-divided) texture coordinates in a
/// span that one piece would not draw closely enough.
pub(crate) const TEX_PIECE: usize = 16;

/// The largest error, in texels, that stepping texture coordinates linearly
/// in screen space may add to perspective-correct ones: over a whole
/// triangle (the affine spans, decided by the caller) or over a whole span
/// (a perspective span drawn in one piece, see [`one_piece_suffices`]).
pub(crate) const LINEAR_TEXEL_ERROR: f32 = 1.0 / 16.0;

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
fn piece(start: (i32, i32), end: (i32, i32), steps: usize, whole: bool) -> PieceSetup {
    let inv = if steps <= TEX_PIECE {
        INV_STEPS[steps]
    } else {
        1.0 / steps as f32
    };
    PieceSetup {
        whole,
        x: start.0,
        y: start.1,
        dx: round_i32((end.0 - start.0) as f32 * inv),
        dy: round_i32((end.1 - start.1) as f32 * inv),
        end_x: end.0,
        end_y: end.1,
    }
}

/// A perspective span's texel start and step over its first piece (or all
/// of it, see [`prepare`]), prepared before the row is drawn.
#[derive(Clone, Copy, Default)]
pub(crate) struct PieceSetup {
    /// The piece is the whole span.
    whole: bool,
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

/// Whether texel positions stepped linearly from the exact one at a span's
/// first pixel (`start`) to the exact one at its pixel `last` (`end`, both
/// 16.16) stay within [`LINEAR_TEXEL_ERROR`] of perspective-correct ones.
///
/// Along a row, a texel coordinate is A/W with A (= a·W) and W (= 1/w)
/// linear in screen space. At the fraction μ of the way from one end to the
/// other, it differs from the straight line between the ends by
/// μ(1 − μ)·Δa·ΔW / W(μ) (Δ: end minus start), which is at most
/// |Δa|·|ΔW| / (4·min W). Non-finite or negative W answers no (clipping
/// keeps W above 0).
#[inline(always)]
fn one_piece_suffices(
    start: (i32, i32),
    end: (i32, i32),
    (f, df): ([f32; 3], [f32; 3]),
    last: usize,
) -> bool {
    let (w0, w1) = (f[2], f[2] + df[2] * last as f32);
    let da = (end.0 - start.0).abs().max((end.1 - start.1).abs()) as f32 / FIX;
    0.25 * da * (w1 - w0).abs() <= LINEAR_TEXEL_ERROR * w0.min(w1)
}

/// The [`PieceSetup`] of a span of `n` (≥ 1) pixels: the whole span in one
/// piece when it has at most [`TEX_PIECE`] + 1 pixels or one piece is close
/// enough, else its first piece of [`TEX_PIECE`] steps.
#[inline(always)]
fn prepare(tex: &MipLevel, n: usize, fs: ([f32; 3], [f32; 3])) -> PieceSetup {
    let last = n.max(1) - 1;
    let start = texel_at(tex, fs, 0);
    if last == 0 {
        return piece(start, start, 0, true);
    }
    let end = texel_at(tex, fs, last);
    if last <= TEX_PIECE || one_piece_suffices(start, end, fs, last) {
        piece(start, end, last, true)
    } else {
        piece(start, texel_at(tex, fs, TEX_PIECE), TEX_PIECE, false)
    }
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
    if first.whole {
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
            piece(end, texel_at(tex, fs, next + steps), steps, false)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::raster_math::test_uniform;

    /// A span's exact texel x at pixel `k` (x/w over 1/w), in texels.
    fn exact_x((f, df): ([f32; 3], [f32; 3]), k: f32) -> f32 {
        (f[0] + df[0] * k) / (f[2] + df[2] * k)
    }

    #[test]
    fn one_piece_spans_stay_within_the_linear_texel_error() {
        // Random long spans inside a 512² level (texel x and 1/w both
        // varying), against perspective division at every pixel: whenever
        // one piece is accepted, the straight line between the exact ends
        // stays within the tolerance (plus 16.16 rounding).
        let tex =
            crate::render::texture::Texture::from_rgba(512, 512, &vec![0; 512 * 512 * 4]).unwrap();
        let level = &tex.levels()[0];
        let mut rng = test_uniform(11);
        let (mut accepted, mut refused) = (0, 0);
        for _ in 0..20_000 {
            let n = rng(17.0, 400.0) as usize;
            let last = (n - 1) as f32;
            let (w0, w1) = (rng(0.2, 1.0), rng(0.2, 1.0));
            let w1 = w0 + (w1 - w0) * rng(0.0, 0.05);
            let (a0, a1) = (rng(2.0, 500.0), rng(2.0, 500.0));
            // x/w linear from a0·w0 to a1·w1; y constant.
            let f = [a0 * w0, 100.0 * w0, w0];
            let df = [
                (a1 * w1 - a0 * w0) / last,
                100.0 * (w1 - w0) / last,
                (w1 - w0) / last,
            ];
            let fs = (f, df);
            let (start, end) = (texel_at(level, fs, 0), texel_at(level, fs, n - 1));
            if !one_piece_suffices(start, end, fs, n - 1) {
                refused += 1;
                continue;
            }
            accepted += 1;
            let (s, e) = (start.0 as f32 / FIX, end.0 as f32 / FIX);
            for k in 0..n {
                let linear = s + (e - s) * k as f32 / last;
                let err = (linear - exact_x(fs, k as f32)).abs();
                assert!(err <= LINEAR_TEXEL_ERROR + 1e-3, "span {n}: {err} at {k}");
            }
        }
        assert!(
            accepted > 1000 && refused > 1000,
            "{accepted} accepted, {refused} refused"
        );
    }
}
