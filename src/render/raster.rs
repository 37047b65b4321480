//! The triangle rasterizer: scanline spans over pixel centres with a shared
//! edge rule (a pixel belongs to a triangle when its centre is at or right of
//! the left edge and left of the right edge, rows likewise), so triangles that
//! share an edge neither overlap nor leave cracks. Attributes are plane
//! equations in screen space; depth `q` grows toward the viewer and is tested
//! against an epoch-tagged 24-bit depth buffer.
//!
//! Two entry points share the edge walk:
//! - [`triangle_fixed`] sets up every attribute once per triangle as a
//!   fixed-point plane, so a span costs a few integer multiply-adds. When the
//!   triangle is too thin for the plane to be trusted to stay in the shader's
//!   range at its pixel centres (float error on steep gradients), it falls back
//!   to per-span values clamped at both ends.
//! - [`triangle`] hands `f32` attributes and their x gradient to the span
//!   (the perspective-correct textured path divides per span piece).
//!
//! Spans are written straight into the RGBA byte buffer, row by row, and the
//! shaders themselves live in `spans`. This module knows nothing about faces
//! or lighting.

/// The colour and depth buffers a frame is drawn into.
///
/// Depth values are 24-bit integers (see `camera::DEPTH_MAX`) tagged with the
/// frame's epoch in the top 8 bits, so a value written in an earlier frame
/// always loses to one of this frame: the depth buffer needs clearing only
/// once every 255 frames. `dirty` records, per row, the columns written this
/// frame, so the next frame clears only those.
pub(crate) struct Target<'a> {
    pub rgba: &'a mut [u8],
    pub depth: &'a mut [u32],
    pub dirty: &'a mut [[u32; 2]],
    pub epoch: u32,
    pub width: usize,
    pub height: usize,
}

/// What a span of pixels does with `f32` attributes; `a[0]` is always the
/// depth `q` (0..=2²⁴−1), `da` the change per pixel, `epoch` the tag to OR
/// into stored depths.
pub(crate) trait SpanShader<const N: usize> {
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, a: [f32; N], da: [f32; N]);
}

/// What a span of pixels does with fixed-point attributes: `start` at the
/// first pixel and `step` per pixel, each attribute `k` being its value times
/// `SCALE[k]`. The rasterizer guarantees that the value at every pixel of the
/// span lies within `range()[k]` (lo inclusive, hi exclusive). Attribute 0 is
/// the depth `q`.
pub(crate) trait FixedShader<const N: usize> {
    const SCALE: [f32; N];
    fn range(&self) -> [(f32, f32); N];
    fn span(&self, rgba: &mut [u8], depth: &mut [u32], epoch: u32, start: [i32; N], step: [i32; N]);
}

/// `x.ceil()` without a libm call (the crate builds for baseline x86-64,
/// which has no SSE4.1 rounding instruction); exact for |x| < 2²³.
#[inline(always)]
pub(crate) fn ceil_fast(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// `x.floor()` without a libm call; exact for |x| < 2²³.
#[inline(always)]
pub(crate) fn floor_fast(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `v` rounded to the nearest integer, for |v| < 2³¹, without the checks of a
/// saturating `as` cast (adding 1.5·2⁵² leaves the integer in the low bits
/// of the double). Non-finite input gives an unspecified value, never UB.
#[inline(always)]
pub(crate) fn round_i32(v: f32) -> i32 {
    (v as f64 + 6_755_399_441_055_744.0).to_bits() as i32
}

/// A value clamped to `[lo, hi]`, NaN to `lo`.
#[inline(always)]
pub(crate) fn clamp_or_lo(v: f32, lo: f32, hi: f32) -> f32 {
    if v >= lo {
        if v > hi {
            hi
        } else {
            v
        }
    } else {
        lo
    }
}

/// Signed doubled area in screen space (y down): negative for a triangle that
/// is counter-clockwise as seen by the viewer, i.e. front-facing.
#[inline]
pub(crate) fn screen_area2(p: [[f32; 2]; 3]) -> f32 {
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1])
}

/// Largest |coordinate| in pixels a triangle may have; beyond it the triangle
/// is skipped (it cannot be a sensible face triangle, and the fixed-point
/// edge walk below stays exact within it).
const MAX_COORD: f32 = 32_768.0;

/// One triangle edge walked row by row in 32.32 fixed point. Its start
/// depends only on the edge's endpoints and first row, so two triangles that
/// share the edge compute identical columns: no cracks, no double coverage.
struct Edge {
    /// x − 0.5 at the current row's pixel centre, 32.32.
    x: i64,
    step: i64,
}

impl Edge {
    #[inline(always)]
    fn new(a: [f32; 2], b: [f32; 2], first_row: i32) -> Edge {
        // |coordinates| < MAX_COORD, so only the slope needs a bound.
        let slope = clamp_f64((b[0] - a[0]) as f64 / (b[1] - a[1]) as f64, 1e6);
        let x = a[0] as f64 - 0.5 + (first_row as f64 + 0.5 - a[1] as f64) * slope;
        const ONE: f64 = 4_294_967_296.0;
        Edge {
            x: (clamp_f64(x, 1e6) * ONE) as i64,
            step: (slope * ONE) as i64,
        }
    }

    /// The first column whose centre is at or right of the edge.
    #[inline(always)]
    fn column(&self) -> i64 {
        (self.x + 0xffff_ffff) >> 32
    }
}

/// `v` clamped to ±`m` with plain comparisons (NaN passes; the casts after it
/// turn NaN into 0).
#[inline(always)]
fn clamp_f64(v: f64, m: f64) -> f64 {
    let v = if v < -m { -m } else { v };
    if v > m {
        m
    } else {
        v
    }
}

/// `ceil(v − 0.5)` as an integer: the first pixel row or column whose
/// centre is at or after `v`.
#[inline(always)]
fn first_centre(v: f32) -> i32 {
    ceil_fast(v - 0.5) as i32
}

/// A triangle ready to walk: vertices sorted by y and its rows on screen.
struct Rows {
    top: [f32; 2],
    mid: [f32; 2],
    bot: [f32; 2],
    area2: f32,
    start: i32,
    mid_row: i32,
    end: i32,
}

/// Sorts the triangle and finds its rows; `None` when it covers no row
/// centre, is degenerate or has wild coordinates.
#[inline(always)]
fn rows(p: [[f32; 2]; 3], height: usize) -> Option<Rows> {
    let area2 = screen_area2(p);
    if area2 == 0.0 || !area2.is_finite() {
        return None;
    }
    if p.iter().flatten().any(|c| !(c.abs() < MAX_COORD)) {
        return None;
    }
    let [mut top, mut mid, mut bot] = p;
    if mid[1] < top[1] {
        std::mem::swap(&mut top, &mut mid);
    }
    if bot[1] < mid[1] {
        std::mem::swap(&mut mid, &mut bot);
    }
    if mid[1] < top[1] {
        std::mem::swap(&mut top, &mut mid);
    }
    let height = height as i32;
    let start = first_centre(top[1]).max(0);
    let mid_row = first_centre(mid[1]).clamp(start, height);
    let end = first_centre(bot[1]).min(height);
    (start < end).then_some(Rows {
        top,
        mid,
        bot,
        area2,
        start,
        mid_row,
        end,
    })
}

/// Calls `span(rgba, depth, row, first_column)` for every non-empty span of
/// the triangle within the target, top to bottom, and marks it dirty.
#[inline(always)]
fn walk(t: &mut Target<'_>, r: &Rows, mut span: impl FnMut(&mut [u8], &mut [u32], i32, usize)) {
    let width = t.width as i64;
    let long_slope = (r.bot[0] - r.top[0]) / (r.bot[1] - r.top[1]);
    let mid_left = r.mid[0] < r.top[0] + (r.mid[1] - r.top[1]) * long_slope;
    let mut long = Edge::new(r.top, r.bot, r.start);
    for (a, b, from, to) in [
        (r.top, r.mid, r.start, r.mid_row),
        (r.mid, r.bot, r.mid_row, r.end),
    ] {
        if from >= to {
            continue;
        }
        let mut short = Edge::new(a, b, from);
        for row in from..to {
            let (l, rr) = if mid_left {
                (short.column(), long.column())
            } else {
                (long.column(), short.column())
            };
            let xs = l.clamp(0, width) as usize;
            let xe = rr.clamp(0, width) as usize;
            if xs < xe {
                let y = row as usize;
                let dirty = &mut t.dirty[y];
                dirty[0] = dirty[0].min(xs as u32);
                dirty[1] = dirty[1].max(xe as u32);
                let base = y * t.width;
                span(
                    &mut t.rgba[(base + xs) * 4..(base + xe) * 4],
                    &mut t.depth[base + xs..base + xe],
                    row,
                    xs,
                );
            }
            short.x += short.step;
            long.x += long.step;
        }
    }
}

/// Attribute planes a(x, y) = c + dx·(x − ax) + dy·(y − ay) over integer
/// pixel coordinates (the pixel centre of column x is x + 0.5), anchored at a
/// pixel near the triangle so that values stay small in fixed point.
struct Planes<const N: usize> {
    c: [f32; N],
    dx: [f32; N],
    dy: [f32; N],
    ax: i32,
    ay: i32,
}

#[inline(always)]
fn planes<const N: usize>(p: [[f32; 2]; 3], r: &Rows, attr: &[[f32; N]; 3]) -> Planes<N> {
    let (x0, y0) = (p[0][0], p[0][1]);
    let (e1x, e1y) = (p[1][0] - x0, p[1][1] - y0);
    let (e2x, e2y) = (p[2][0] - x0, p[2][1] - y0);
    let inv = 1.0 / r.area2;
    let (ax, ay) = (r.top[0] as i32, r.start);
    let (ox, oy) = (ax as f32 + 0.5 - x0, ay as f32 + 0.5 - y0);
    let mut pl = Planes {
        c: [0.0; N],
        dx: [0.0; N],
        dy: [0.0; N],
        ax,
        ay,
    };
    for k in 0..N {
        let d1 = attr[1][k] - attr[0][k];
        let d2 = attr[2][k] - attr[0][k];
        pl.dx[k] = (d1 * e2y - d2 * e1y) * inv;
        pl.dy[k] = (d2 * e1x - d1 * e2x) * inv;
        pl.c[k] = attr[0][k] + pl.dx[k] * ox + pl.dy[k] * oy;
    }
    pl
}

/// Rasterizes one triangle with `N` `f32` attributes per vertex.
#[inline]
pub(crate) fn triangle<const N: usize, S: SpanShader<N>>(
    t: &mut Target<'_>,
    p: [[f32; 2]; 3],
    attr: [[f32; N]; 3],
    shader: &S,
) {
    let Some(r) = rows(p, t.height) else {
        return;
    };
    let pl = planes(p, &r, &attr);
    let epoch = t.epoch;
    walk(t, &r, |rgba, depth, row, xs| {
        let (fx, fy) = ((xs as i32 - pl.ax) as f32, (row - pl.ay) as f32);
        let mut a = [0.0f32; N];
        for k in 0..N {
            a[k] = pl.c[k] + pl.dx[k] * fx + pl.dy[k] * fy;
        }
        shader.span(rgba, depth, epoch, a, pl.dx);
    });
}

/// How far (pixels) a drawn pixel centre may be taken to lie outside the
/// exact triangle, for the range check of [`triangle_fixed`]. The edge walk
/// is exact to ~10⁻⁶ px; this leaves a wide margin.
const CENTRE_SLACK: f32 = 1.0 / 64.0;

/// Rasterizes one triangle with `N` attributes stepped in fixed point.
#[inline]
pub(crate) fn triangle_fixed<const N: usize, S: FixedShader<N>>(
    t: &mut Target<'_>,
    p: [[f32; 2]; 3],
    attr: [[f32; N]; 3],
    shader: &S,
) {
    let Some(r) = rows(p, t.height) else {
        return;
    };
    let pl = planes(p, &r, &attr);
    let epoch = t.epoch;
    // Trust the plane when every vertex value, widened by what float error
    // and pixel-centre slack can add, stays inside the shader's range.
    let ext = [r.top, r.mid, r.bot]
        .iter()
        .flat_map(|v| [(v[0] - r.top[0]).abs(), v[1] - r.top[1]])
        .fold(1.0f32, |m, v| if v > m { v } else { m });
    let range = shader.range();
    let mut trusted = true;
    let mut step = [0i32; N];
    let mut base = [0i32; N];
    let mut dyf = [0i32; N];
    for k in 0..N {
        let (lo, hi) = range[k];
        let vs = [attr[0][k], attr[1][k], attr[2][k]];
        let vmin = vs[0].min(vs[1]).min(vs[2]);
        let vmax = vs[0].max(vs[1]).max(vs[2]);
        let spread = vmax - vmin;
        let grad = pl.dx[k].abs() + pl.dy[k].abs();
        // Gradient rounding (relative to the attribute's spread over the
        // triangle's size), pixel-centre slack, and fixed-point stepping.
        let tol = grad * CENTRE_SLACK
            + 4e-6 * spread * ext * ext / r.area2.abs()
            + 4.0 * ext / S::SCALE[k];
        trusted &= vmin - tol >= lo && vmax + tol < hi;
        step[k] = round_i32(pl.dx[k] * S::SCALE[k]);
        base[k] = round_i32(pl.c[k] * S::SCALE[k]);
        dyf[k] = round_i32(pl.dy[k] * S::SCALE[k]);
    }
    if trusted {
        walk(t, &r, |rgba, depth, row, xs| {
            let (fx, fy) = (xs as i32 - pl.ax, row - pl.ay);
            let mut start = [0i32; N];
            for k in 0..N {
                start[k] = base[k]
                    .wrapping_add(step[k].wrapping_mul(fx))
                    .wrapping_add(dyf[k].wrapping_mul(fy));
            }
            shader.span(rgba, depth, epoch, start, step);
        });
    } else {
        // Values clamped at both ends of each span, stepped between them.
        walk(t, &r, |rgba, depth, row, xs| {
            let (fx, fy) = ((xs as i32 - pl.ax) as f32, (row - pl.ay) as f32);
            let last = depth.len().saturating_sub(1) as f32;
            let inv_last = if last > 0.0 { 1.0 / last } else { 0.0 };
            let mut start = [0i32; N];
            let mut step = [0i32; N];
            for k in 0..N {
                let (lo, hi) = range[k];
                // Keep rounding steps inside the half-open range.
                let lo = lo + 2.0 / S::SCALE[k];
                let hi = hi - (hi - lo).max(1.0) * 1e-6 - 2.0 / S::SCALE[k];
                let a = pl.c[k] + pl.dx[k] * fx + pl.dy[k] * fy;
                let s = clamp_or_lo(a, lo, hi);
                let e = clamp_or_lo(a + pl.dx[k] * last, lo, hi);
                // Round the step toward the start so the end is not passed.
                let d = (e - s) * inv_last * S::SCALE[k];
                start[k] = round_i32(s * S::SCALE[k]);
                step[k] = d as i32;
            }
            shader.span(rgba, depth, epoch, start, step);
        });
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::spans::{FlatSpan, GouraudSpan, TexturedSpan};
    use crate::render::texture::Texture;

    fn target(w: usize, h: usize) -> (Vec<u8>, Vec<u32>, Vec<[u32; 2]>) {
        (vec![0; w * h * 4], vec![0; w * h], vec![[u32::MAX, 0]; h])
    }

    #[test]
    fn shared_edges_cover_every_pixel_exactly_once() {
        // A square split into two triangles, with awkward fractional corners,
        // drawn additively through a counting shader.
        struct Count;
        impl SpanShader<1> for Count {
            fn span(&self, rgba: &mut [u8], _: &mut [u32], _: u32, _: [f32; 1], _: [f32; 1]) {
                for px in rgba.chunks_exact_mut(4) {
                    px[0] += 1;
                }
            }
        }
        let (mut rgba, mut depth, mut dirty) = target(16, 16);
        let mut t = Target {
            rgba: &mut rgba,
            depth: &mut depth,
            dirty: &mut dirty,
            epoch: 1 << 24,
            width: 16,
            height: 16,
        };
        let a = [2.3, 1.7];
        let b = [13.6, 2.2];
        let c = [12.9, 14.4];
        let d = [1.1, 13.5];
        triangle(&mut t, [a, b, c], [[0.0]; 3], &Count);
        triangle(&mut t, [a, c, d], [[0.0]; 3], &Count);
        assert!(rgba.chunks_exact(4).all(|p| p[0] <= 1), "overlap");
        let covered = rgba.chunks_exact(4).filter(|p| p[0] == 1).count();
        // Area of the quad by the shoelace formula is about 137 pixels.
        assert!((125..=150).contains(&covered), "{covered}");
        // The quad's middle is covered: no crack along the diagonal.
        for y in 4..12 {
            for x in 4..12 {
                assert_eq!(rgba[(y * 16 + x) * 4], 1, "hole at {x},{y}");
            }
        }
    }

    #[test]
    fn textured_spans_sample_one_texel_textures_and_wild_coordinates() {
        let tex = Texture::solid([200, 100, 50, 255]);
        for uv in [0.5, -1e30, 1e30, f32::NAN] {
            let (mut rgba, mut depth, mut dirty) = target(8, 8);
            let mut t = Target {
                rgba: &mut rgba,
                depth: &mut depth,
                dirty: &mut dirty,
                epoch: 1 << 24,
                width: 8,
                height: 8,
            };
            let tri = [[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]];
            let full = 255.0;
            let a = [[100.0, uv, uv, 1.0, full, full, full]; 3];
            triangle(&mut t, tri, a, &TexturedSpan(&tex.levels()[0]));
            assert_eq!(&rgba[0..4], &[199, 99, 49, 255], "uv {uv}");
        }
    }

    #[test]
    fn nearer_triangle_wins_whatever_the_order() {
        for order in [false, true] {
            let (mut rgba, mut depth, mut dirty) = target(8, 8);
            let mut t = Target {
                rgba: &mut rgba,
                depth: &mut depth,
                dirty: &mut dirty,
                epoch: 1 << 24,
                width: 8,
                height: 8,
            };
            let tri = [[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]];
            let near = FlatSpan([255, 0, 0, 255]);
            let far = FlatSpan([0, 0, 255, 255]);
            if order {
                triangle_fixed(&mut t, tri, [[2.0]; 3], &near);
                triangle_fixed(&mut t, tri, [[1.0]; 3], &far);
            } else {
                triangle_fixed(&mut t, tri, [[1.0]; 3], &far);
                triangle_fixed(&mut t, tri, [[2.0]; 3], &near);
            }
            assert_eq!(&rgba[0..4], &[255, 0, 0, 255]);
        }
    }

    /// Draws one Gouraud triangle into a fresh target and returns the pixels.
    fn gouraud(w: usize, h: usize, p: [[f32; 2]; 3], attr: [[f32; 4]; 3]) -> Vec<u8> {
        let (mut rgba, mut depth, mut dirty) = target(w, h);
        let mut t = Target {
            rgba: &mut rgba,
            depth: &mut depth,
            dirty: &mut dirty,
            epoch: 1 << 24,
            width: w,
            height: h,
        };
        triangle_fixed(&mut t, p, attr, &GouraudSpan);
        rgba
    }

    #[test]
    fn fixed_point_planes_interpolate_colours() {
        // Red rises left to right, green top to bottom; the pixel at column x
        // of a 64-wide triangle has red ≈ 4x.
        let p = [[0.0, 0.0], [64.0, 0.0], [0.0, 64.0]];
        let attr = [
            [1000.0, 0.5, 0.5, 100.5],
            [1000.0, 256.0 - 0.5, 0.5, 100.5],
            [1000.0, 0.5, 255.5, 100.5],
        ];
        let rgba = gouraud(64, 64, p, attr);
        for (x, y) in [(0usize, 0usize), (10, 5), (31, 20), (50, 3), (2, 60)] {
            let px = &rgba[(y * 64 + x) * 4..][..4];
            let (er, eg) = (
                255.0 * (x as f32 + 0.5) / 64.0,
                255.0 * (y as f32 + 0.5) / 64.0,
            );
            assert!((px[0] as f32 - er).abs() <= 1.0, "red at {x},{y}: {px:?}");
            assert!((px[1] as f32 - eg).abs() <= 1.0, "green at {x},{y}: {px:?}");
            assert_eq!((px[2], px[3]), (100, 255));
        }
    }

    #[test]
    fn slivers_with_steep_gradients_stay_in_range() {
        // Nearly degenerate triangles whose colour swings 0 → 255 across a
        // fraction of a pixel: drawn (or not) without channels wrapping.
        for k in 0..200 {
            let f = k as f32 * 0.013;
            let p = [
                [1.0 + f, 0.3],
                [30.0, 17.0 + f * 0.01],
                [1.0 + f + 1e-3, 0.31 + f],
            ];
            let attr = [
                [10.0, 0.5, 255.5, 0.5],
                [2e7, 255.5, 0.5, 0.5],
                [10.0, 0.5, 0.5, 255.5],
            ];
            let rgba = gouraud(32, 32, p, attr);
            for px in rgba.chunks_exact(4).filter(|px| px[3] == 255) {
                // Written pixels are convex mixes of the three colours (sum
                // 255); a channel wrapping past 0 or 255 would move it by 256.
                let sum: u32 = px[..3].iter().map(|&c| c as u32).sum();
                assert!((250..=259).contains(&sum), "pixel {px:?} in sliver {k}");
            }
        }
    }
}
