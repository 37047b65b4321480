//! The filled passes of a frame: per mode, which triangles are drawn, with
//! which attributes and span shader (depth only for hidden lines, flat,
//! Gouraud, textured with a mip level per triangle).
//!
//! Facing is decided from the winding on screen (see the module doc of
//! `render`); back faces are lit with the reversed normal unless culled. This
//! module does not project or light vertices.

use super::light::{Lighting, Material};
use super::raster::{self, screen_area2, FixedShader, MixedShader, Target};
use super::spans::{DepthSpan, FlatSpan, GouraudSpan};
use super::tex_spans::{AffineSpan, Decal, Grey, PerspectiveSpan, Rgb, LINEAR_TEXEL_ERROR};
use super::texture::{MipLevel, Texture};
use super::{ScreenVertex, LIGHT_FULL};
use glam::{Vec2, Vec3};

/// The three screen vertices of a triangle, if all its indices are below `n`.
#[inline]
pub(super) fn fetch<'a>(
    verts: &'a [ScreenVertex],
    n: usize,
    tri: &[u32; 3],
) -> Option<[&'a ScreenVertex; 3]> {
    let [i, j, k] = tri.map(|i| i as usize);
    if i < n && j < n && k < n {
        Some([&verts[i], &verts[j], &verts[k]])
    } else {
        None
    }
}

/// A triangle that passed the index and facing checks.
struct Drawn<'a> {
    tri: &'a [u32; 3],
    v: [&'a ScreenVertex; 3],
    /// Screen positions of the three vertices.
    p: [[f32; 2]; 3],
    /// Twice the signed screen area; negative for front faces.
    area2: f32,
}

impl Drawn<'_> {
    fn front(&self) -> bool {
        self.area2 < 0.0
    }

    /// The lit colour (or light factor) of `v` for the side on screen.
    fn light(&self, v: &ScreenVertex) -> [f32; 3] {
        if self.front() {
            v.front
        } else {
            v.back
        }
    }
}

/// The triangles to draw: indices below `n` (`verts.len()` or fewer), back
/// faces dropped when `cull` — the one place the facing rule lives.
fn drawn<'a>(
    tris: &'a [[u32; 3]],
    verts: &'a [ScreenVertex],
    n: usize,
    cull: bool,
) -> impl Iterator<Item = Drawn<'a>> {
    tris.iter().filter_map(move |tri| {
        let v = fetch(verts, n, tri)?;
        let p = v.map(|s| [s.x, s.y]);
        let d = Drawn {
            tri,
            v,
            p,
            area2: screen_area2(p),
        };
        (!cull || d.front()).then_some(d)
    })
}

/// Depth only, for the wireframe mode's hidden lines.
pub(super) fn depth(t: &mut Target<'_>, tris: &[[u32; 3]], verts: &[ScreenVertex], cull: bool) {
    for d in drawn(tris, verts, verts.len(), cull) {
        raster::triangle_fixed(t, d.p, d.v.map(|v| [v.q]), &DepthSpan);
    }
}

/// One colour per triangle from its face normal.
pub(super) fn flat(
    t: &mut Target<'_>,
    tris: &[[u32; 3]],
    verts: &[ScreenVertex],
    cull: bool,
    lighting: &Lighting,
    material: &Material,
) {
    for d in drawn(tris, verts, verts.len(), cull) {
        let [a, b, c] = d.v;
        let nrm = (b.view - a.view)
            .cross(c.view - a.view)
            .normalize_or(Vec3::Z);
        let nrm = if d.front() { nrm } else { -nrm };
        let c3 = super::to_rgb8(lighting.shade(nrm, material));
        let shader = FlatSpan([c3[0], c3[1], c3[2], 255]);
        raster::triangle_fixed(t, d.p, d.v.map(|v| [v.q]), &shader);
    }
}

/// Per-vertex colours interpolated (the vertices' lit colours, 0–255).
pub(super) fn gouraud(t: &mut Target<'_>, tris: &[[u32; 3]], verts: &[ScreenVertex], cull: bool) {
    for d in drawn(tris, verts, verts.len(), cull) {
        let attr = d.v.map(|v| {
            let c = d.light(v);
            // +½ so that the span's truncation rounds.
            [v.q, c[0] + 0.5, c[1] + 0.5, c[2] + 0.5]
        });
        raster::triangle_fixed(t, d.p, attr, &GouraudSpan);
    }
}

/// The square of the scale factor ρ of OpenGL's level of detail (GL 4.6
/// §8.14.1, eq. 8.7): the longer of a pixel's footprint in level-0 texels
/// along screen x and along screen y, from the triangle's affine texel
/// gradients (`area2` its doubled signed screen area). Taking the longer
/// axis (rather than the square root of the area ratio) keeps a stretched
/// footprint from aliasing along its long axis.
fn footprint2(p: [[f32; 2]; 3], texel: [Vec2; 3], area2: f32) -> f32 {
    let (e1, e2) = (texel[1] - texel[0], texel[2] - texel[0]);
    let (s1x, s1y) = (p[1][0] - p[0][0], p[1][1] - p[0][1]);
    let (s2x, s2y) = (p[2][0] - p[0][0], p[2][1] - p[0][1]);
    let inv = 1.0 / area2;
    // d(texel)/dx and d(texel)/dy of the plane through the three vertices.
    let ddx = (e1 * s2y - e2 * s1y) * inv;
    let ddy = (e2 * s1x - e1 * s2x) * inv;
    ddx.length_squared().max(ddy.length_squared())
}

/// An upper bound, in texels, on how far screen-linear texture coordinates
/// stray from perspective-correct ones anywhere in a triangle with these
/// vertex texel positions and 1/w values (`w`, all positive). A triangle
/// whose bound is within [`LINEAR_TEXEL_ERROR`] is drawn affine.
///
/// At screen barycentrics μ, the perspective-correct texel coordinate is
/// Σμᵢwᵢaᵢ / W (wᵢ = 1/w of vertex i, W = Σμᵢwᵢ) and the affine one Σμᵢaᵢ;
/// their difference is the μ-weighted covariance of a and w over W, and
/// cov = Σ_{i<j} μᵢμⱼ(aᵢ − aⱼ)(wᵢ − wⱼ). So the error is at most
/// (range of a)(range of w)/4 / min w (a covariance is at most the product
/// of the half-ranges), and at most max over edges |Δa||Δw| / 3 / min w
/// (Σ_{i<j} μᵢμⱼ ≤ ⅓); the second is tighter when a and w change along
/// different edges. This is the smaller of the two.
fn affine_error_bound(texel: [[f32; 2]; 3], w: [f32; 3]) -> f32 {
    let w_lo = w[0].min(w[1]).min(w[2]);
    let w_hi = w[0].max(w[1]).max(w[2]);
    // An edge's larger texel change, along x or y.
    let edge = |i: usize, j: usize| {
        let (dx, dy) = (
            (texel[i][0] - texel[j][0]).abs(),
            (texel[i][1] - texel[j][1]).abs(),
        );
        (if dx > dy { dx } else { dy }, (w[i] - w[j]).abs())
    };
    let (e01, e12, e20) = (edge(0, 1), edge(1, 2), edge(2, 0));
    let max3 = |a: f32, b: f32, c: f32| {
        let m = if a > b { a } else { b };
        if m > c {
            m
        } else {
            c
        }
    };
    let extent = max3(e01.0, e12.0, e20.0);
    let per_edge = max3(e01.0 * e01.1, e12.0 * e12.1, e20.0 * e20.1);
    (extent * (w_hi - w_lo) * 0.25).min(per_edge * (1.0 / 3.0)) / w_lo
}

/// Texture × per-vertex light factors (0–256 per channel), perspective-correct
/// where it matters, on the mip level each triangle's texel-to-pixel ratio
/// asks for.
pub(super) fn textured(
    t: &mut Target<'_>,
    tris: &[[u32; 3]],
    verts: &[ScreenVertex],
    uvs: &[Vec2],
    cull: bool,
    tex: &Texture,
) {
    let n = verts.len().min(uvs.len());
    let (tw0, th0) = (tex.width() as f32, tex.height() as f32);
    for d in drawn(tris, verts, n, cull) {
        let (p, vs) = (d.p, d.v);
        let uv = d.tri.map(|i| uvs[i as usize]);
        let rho2 = footprint2(p, uv.map(|t| Vec2::new(t.x * tw0, t.y * th0)), d.area2);
        let level = &tex.levels()[tex.level_for(rho2)];
        let (tw, th) = (level.width() as f32, level.height() as f32);
        // Padded texel positions on this level (1 = first texel centre, y
        // down; see `Texels::sample`).
        let texel = uv.map(|t| [t.x * tw + 0.5, (1.0 - t.y) * th + 0.5]);
        let w = vs.map(|v| v.w_inv);
        let lights = vs.map(|v| d.light(v));
        let affine = affine_error_bound(texel, w) <= LINEAR_TEXEL_ERROR;
        let tri = TexturedTriangle {
            p,
            level,
            q: vs.map(|v| v.q),
            texel,
            w,
            lights,
            affine,
        };
        // The cheapest span shader the vertex lights allow.
        if lights.iter().all(|l| *l == [LIGHT_FULL; 3]) {
            tri.draw::<3, 1, _>(t, Decal);
        } else if lights.iter().all(|l| l[0] == l[1] && l[1] == l[2]) {
            tri.draw::<4, 2, _>(t, Grey);
        } else {
            tri.draw::<6, 4, _>(t, Rgb);
        }
    }
}

/// One textured triangle ready for its span shader.
struct TexturedTriangle<'a> {
    p: [[f32; 2]; 3],
    level: &'a MipLevel,
    q: [f32; 3],
    /// Padded texel positions on the level.
    texel: [[f32; 2]; 3],
    /// 1/w per vertex.
    w: [f32; 3],
    /// Light factors per vertex (red, green, blue).
    lights: [[f32; 3]; 3],
    /// Screen-linear texture coordinates are close enough.
    affine: bool,
}

impl<'a> TexturedTriangle<'a> {
    /// Draws with light kind `K`, whose spans take `A` fixed-point attributes
    /// when affine (q, texel x and y, lights) and `P` when perspective (q,
    /// lights): the first `P − 1` light factors of each vertex.
    fn draw<const A: usize, const P: usize, K>(&self, t: &mut Target<'_>, kind: K)
    where
        AffineSpan<'a, K>: FixedShader<A>,
        PerspectiveSpan<'a, K>: MixedShader<P, 3>,
    {
        let light = |k: usize| &self.lights[k][..P - 1];
        if self.affine {
            let attr = std::array::from_fn(|k| {
                let mut a = [0.0; A];
                a[..3].copy_from_slice(&[self.q[k], self.texel[k][0], self.texel[k][1]]);
                a[3..].copy_from_slice(light(k));
                a
            });
            raster::triangle_fixed(t, self.p, attr, &AffineSpan(self.level, kind));
        } else {
            let attr = std::array::from_fn(|k| {
                let mut a = [0.0; P];
                a[0] = self.q[k];
                a[1..].copy_from_slice(light(k));
                a
            });
            // Texel positions over w, and 1/w: linear in screen space.
            let (tx, w) = (self.texel, self.w);
            let persp = [0, 1, 2].map(|k| [tx[k][0] * w[k], tx[k][1] * w[k], w[k]]);
            let span = PerspectiveSpan(self.level, kind);
            raster::triangle_mixed(t, self.p, attr, persp, &span);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{affine_error_bound, footprint2};
    use glam::Vec2;

    /// The largest gap between affine and perspective-correct texel
    /// coordinates over a fine grid of screen barycentrics.
    // (`c` picks the coordinate inside the per-vertex sums.)
    #[allow(clippy::needless_range_loop)]
    fn measured_affine_error(texel: [[f32; 2]; 3], w: [f32; 3]) -> f32 {
        let mut worst = 0.0f32;
        let n = 64;
        for i in 0..=n {
            for j in 0..=n - i {
                let m = [
                    i as f32 / n as f32,
                    j as f32 / n as f32,
                    (n - i - j) as f32 / n as f32,
                ];
                let big_w: f32 = (0..3).map(|k| m[k] * w[k]).sum();
                for c in 0..2 {
                    let exact: f32 = (0..3).map(|k| m[k] * w[k] * texel[k][c]).sum::<f32>() / big_w;
                    let affine: f32 = (0..3).map(|k| m[k] * texel[k][c]).sum();
                    worst = worst.max((exact - affine).abs());
                }
            }
        }
        worst
    }

    #[test]
    fn the_affine_error_bound_holds_and_is_not_loose() {
        let mut next = crate::render::raster_math::test_uniform(0x2545_f491);
        for _ in 0..300 {
            let texel = [0; 3].map(|_| [next(0.0, 300.0), next(0.0, 300.0)]);
            let w = [0; 3].map(|_| next(0.5, 2.0));
            let (bound, seen) = (
                affine_error_bound(texel, w),
                measured_affine_error(texel, w),
            );
            assert!(
                seen <= bound * 1.001 + 1e-3,
                "{texel:?} {w:?}: {seen} > {bound}"
            );
        }
        // Texels and depth changing along the same edge: the bound is within
        // a third of the worst error (which sits at that edge's middle).
        let texel = [[0.0, 0.0], [40.0, 0.0], [0.0, 0.0]];
        let w = [1.0, 1.1, 1.0];
        let (bound, seen) = (
            affine_error_bound(texel, w),
            measured_affine_error(texel, w),
        );
        assert!(bound <= seen * 1.34, "{bound} vs {seen}");
        // The third vertex halfway in texels and deeper: its two edges'
        // terms cancel in part, and the per-edge bound (2/3) beats the
        // range bound (1).
        let texel = [[0.0, 0.0], [40.0, 0.0], [20.0, 0.0]];
        let w = [1.0, 1.0, 1.1];
        let (bound, seen) = (
            affine_error_bound(texel, w),
            measured_affine_error(texel, w),
        );
        assert!(bound < 0.7 && seen <= bound, "{bound} vs {seen}");
    }

    #[test]
    fn the_footprint_is_the_longer_screen_axis_in_texels() {
        // A pixel spans 3 texels along screen x and 1 along screen y: ρ = 3
        // (the area ratio alone would say √3).
        let p = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let texel = [Vec2::ZERO, Vec2::new(30.0, 0.0), Vec2::new(0.0, 10.0)];
        let area2 = super::screen_area2(p);
        assert!((footprint2(p, texel, area2) - 9.0).abs() < 1e-4);
        // Rotating the texture under the triangle does not change it.
        let rot = |v: Vec2| Vec2::new(v.y, -v.x);
        assert!((footprint2(p, texel.map(rot), area2) - 9.0).abs() < 1e-4);
        // Mirrored (back-facing) winding gives the same footprint.
        let q = [p[0], p[2], p[1]];
        let flipped = [texel[0], texel[2], texel[1]];
        assert!((footprint2(q, flipped, super::screen_area2(q)) - 9.0).abs() < 1e-4);
    }
}
