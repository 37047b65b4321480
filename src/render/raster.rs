//! The triangle rasterizer: scanline spans over pixel centres with a shared
//! edge rule (a pixel belongs to a triangle when its centre is at or right of
//! the left edge and left of the right edge, rows likewise), so triangles that
//! share an edge neither overlap nor leave cracks. Attributes are plane
//! equations in screen space; depth `q` grows toward the viewer and is tested
//! against an epoch-tagged 24-bit depth buffer.
//!
//! [`triangle_fixed`] sets up every attribute once per triangle as a
//! fixed-point plane, so a span costs a few integer multiply-adds. When the
//! triangle is too thin for the plane to be trusted to stay in the shader's
//! range at its pixel centres (float error on steep gradients), it falls back
//! to per-span values clamped at both ends. [`triangle_mixed`] adds `f32`
//! planes handed to the span as start and x gradient, unclamped (the
//! perspective-correct textured span divides them per span piece).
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

/// A [`FixedShader`] that also takes `M` `f32` attributes: their values at
/// the span's first pixel and their change per pixel, as the plane gives
/// them (not range-checked: the shader clamps what it derives from them).
///
/// A span's work that depends only on its length and its `f32` attributes
/// (such as perspective divisions) goes in [`MixedShader::prepare`]: the
/// rasterizer prepares a batch of rows before drawing them, so the CPU
/// overlaps those independent computations instead of waiting for each
/// before its row's pixels.
pub(crate) trait MixedShader<const N: usize, const M: usize> {
    const SCALE: [f32; N];
    /// What `prepare` hands to `span`.
    type Prep: Copy + Default;
    fn range(&self) -> [(f32, f32); N];
    /// The set-up of a span of `n` pixels whose `f32` attributes start at
    /// `f` and change by `df` per pixel.
    fn prepare(&self, n: usize, f: [f32; M], df: [f32; M]) -> Self::Prep;
    #[allow(clippy::too_many_arguments)]
    fn span(
        &self,
        rgba: &mut [u8],
        depth: &mut [u32],
        epoch: u32,
        start: [i32; N],
        step: [i32; N],
        prep: Self::Prep,
        f: [f32; M],
        df: [f32; M],
    );
}

/// A [`FixedShader`] as a [`MixedShader`] without `f32` attributes.
struct NoFloats<'s, S>(&'s S);

impl<const N: usize, S: FixedShader<N>> MixedShader<N, 0> for NoFloats<'_, S> {
    const SCALE: [f32; N] = S::SCALE;
    type Prep = ();

    #[inline(always)]
    fn range(&self) -> [(f32, f32); N] {
        self.0.range()
    }

    #[inline(always)]
    fn prepare(&self, _: usize, _: [f32; 0], _: [f32; 0]) {}

    #[inline(always)]
    fn span(
        &self,
        rgba: &mut [u8],
        depth: &mut [u32],
        e: u32,
        s: [i32; N],
        d: [i32; N],
        _: (),
        _: [f32; 0],
        _: [f32; 0],
    ) {
        self.0.span(rgba, depth, e, s, d)
    }
}

pub(crate) use super::raster_math::{ceil_fast, clamp_or_lo, floor_fast, round_i32};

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
    if p.iter()
        .flatten()
        .any(|c| c.is_nan() || c.abs() >= MAX_COORD)
    {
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
    // (max/min, not clamp: `start` passes `height` for a triangle wholly
    // below the frame, which the check below then drops)
    let mid_row = first_centre(mid[1]).max(start).min(height);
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

impl Target<'_> {
    /// The colour and depth pixels of row `row`, columns `xs..xe` (within the
    /// target), marked dirty.
    #[inline(always)]
    fn span_mut(&mut self, row: i32, xs: usize, xe: usize) -> (&mut [u8], &mut [u32]) {
        let y = row as usize;
        let dirty = &mut self.dirty[y];
        dirty[0] = dirty[0].min(xs as u32);
        dirty[1] = dirty[1].max(xe as u32);
        let base = y * self.width;
        (
            &mut self.rgba[(base + xs) * 4..(base + xe) * 4],
            &mut self.depth[base + xs..base + xe],
        )
    }
}

/// Calls `span(row, first_column, end_column)` for every non-empty span of
/// the triangle within `width` columns, top to bottom.
#[inline(always)]
fn extents(r: &Rows, width: usize, mut span: impl FnMut(i32, usize, usize)) {
    let width = width as i64;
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
            // (max/min rather than clamp: no min ≤ max assertion per span)
            let xs = l.max(0).min(width) as usize;
            let xe = rr.max(0).min(width) as usize;
            if xs < xe {
                span(row, xs, xe);
            }
            short.x += short.step;
            long.x += long.step;
        }
    }
}

/// Calls `span(rgba, depth, row, first_column)` for every non-empty span of
/// the triangle within the target, top to bottom, and marks it dirty.
#[inline(always)]
fn walk(t: &mut Target<'_>, r: &Rows, mut span: impl FnMut(&mut [u8], &mut [u32], i32, usize)) {
    extents(r, t.width, |row, xs, xe| {
        let (rgba, depth) = t.span_mut(row, xs, xe);
        span(rgba, depth, row, xs);
    });
}

/// Rows whose [`MixedShader::prepare`] runs before any of them is drawn.
const BATCH: usize = 16;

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

// Attribute k indexes several arrays in lockstep.
#[allow(clippy::needless_range_loop)]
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
    triangle_mixed(t, p, attr, [[]; 3], &NoFloats(shader));
}

/// Rasterizes one triangle with `N` attributes stepped in fixed point and
/// `M` more in `f32`.
#[allow(clippy::needless_range_loop)]
#[inline]
pub(crate) fn triangle_mixed<const N: usize, const M: usize, S: MixedShader<N, M>>(
    t: &mut Target<'_>,
    p: [[f32; 2]; 3],
    attr: [[f32; N]; 3],
    floats: [[f32; M]; 3],
    shader: &S,
) {
    let Some(r) = rows(p, t.height) else {
        return;
    };
    let pl = planes(p, &r, &attr);
    let fl = planes(p, &r, &floats);
    // The f32 attributes at the span's first pixel.
    let at = |fx: f32, fy: f32| {
        let mut f = [0.0f32; M];
        for k in 0..M {
            f[k] = fl.c[k] + fl.dx[k] * fx + fl.dy[k] * fy;
        }
        f
    };
    let epoch = t.epoch;
    // Trust the plane when every vertex value, widened by what float error
    // and pixel-centre slack can add, stays inside the shader's range.
    let ext = [r.top, r.mid, r.bot]
        .iter()
        .flat_map(|v| [(v[0] - r.top[0]).abs(), v[1] - r.top[1]])
        .fold(1.0f32, |m, v| if v > m { v } else { m });
    // Error of the plane from rounding its gradients, per unit of spread.
    let fuzz = 4e-6 * ext * ext / r.area2.abs();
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
        let tol = grad * CENTRE_SLACK + spread * fuzz + 4.0 * ext / S::SCALE[k];
        trusted &= vmin - tol >= lo && vmax + tol < hi;
        step[k] = round_i32(pl.dx[k] * S::SCALE[k]);
        base[k] = round_i32(pl.c[k] * S::SCALE[k]);
        dyf[k] = round_i32(pl.dy[k] * S::SCALE[k]);
    }
    let start_at = |fx: i32, fy: i32| {
        let mut start = [0i32; N];
        for k in 0..N {
            start[k] = base[k]
                .wrapping_add(step[k].wrapping_mul(fx))
                .wrapping_add(dyf[k].wrapping_mul(fy));
        }
        start
    };
    if trusted && M == 0 {
        walk(t, &r, |rgba, depth, row, xs| {
            let (fx, fy) = (xs as i32 - pl.ax, row - pl.ay);
            let f = at(fx as f32, fy as f32);
            let prep = shader.prepare(depth.len(), f, fl.dx);
            shader.span(rgba, depth, epoch, start_at(fx, fy), step, prep, f, fl.dx);
        });
    } else if trusted {
        // Up to BATCH rows: extents first, then every row's preparation,
        // then every row's pixels.
        let mut rows = [(0i32, 0usize, 0usize); BATCH];
        let mut count = 0;
        let draw = |t: &mut Target<'_>, rows: &[(i32, usize, usize)]| {
            let mut preps = [(S::Prep::default(), [0.0f32; M]); BATCH];
            for (p, &(row, xs, xe)) in preps.iter_mut().zip(rows) {
                let f = at((xs as i32 - pl.ax) as f32, (row - pl.ay) as f32);
                *p = (shader.prepare(xe - xs, f, fl.dx), f);
            }
            for (&(prep, f), &(row, xs, xe)) in preps.iter().zip(rows) {
                let start = start_at(xs as i32 - pl.ax, row - pl.ay);
                let (rgba, depth) = t.span_mut(row, xs, xe);
                shader.span(rgba, depth, epoch, start, step, prep, f, fl.dx);
            }
        };
        extents(&r, t.width, |row, xs, xe| {
            rows[count] = (row, xs, xe);
            count += 1;
            if count == BATCH {
                draw(t, &rows);
                count = 0;
            }
        });
        draw(t, &rows[..count]);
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
            let f = at(fx, fy);
            let prep = shader.prepare(depth.len(), f, fl.dx);
            shader.span(rgba, depth, epoch, start, step, prep, f, fl.dx);
        });
    }
}
#[cfg(test)]
#[path = "raster_tests.rs"]
mod tests;
