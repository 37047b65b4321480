//! Tests of the rasterizer: shared edges, depth order, fixed-point planes,
//! slivers, and textured spans on tiny textures.

use super::*;
use crate::render::raster_math::test_uniform;
use crate::render::spans::{FlatSpan, GouraudSpan};
use crate::render::tex_spans::{Decal, Grey, Light, PerspectiveSpan, Rgb};
use crate::render::texture::Texture;

/// A cleared `w × h` frame's buffers.
struct Buffers {
    rgba: Vec<u8>,
    depth: Vec<u32>,
    dirty: Vec<[u32; 2]>,
    width: usize,
    height: usize,
}

impl Buffers {
    fn new(width: usize, height: usize) -> Buffers {
        Buffers {
            rgba: vec![0; width * height * 4],
            depth: vec![0; width * height],
            dirty: vec![[u32::MAX, 0]; height],
            width,
            height,
        }
    }

    fn target(&mut self) -> Target<'_> {
        Target {
            rgba: &mut self.rgba,
            depth: &mut self.depth,
            dirty: &mut self.dirty,
            epoch: 1 << 24,
            width: self.width,
            height: self.height,
        }
    }
}

#[test]
fn shared_edges_cover_every_pixel_exactly_once() {
    // A square split into two triangles, with awkward fractional corners,
    // drawn additively through a counting shader.
    struct Count;
    impl FixedShader<1> for Count {
        const SCALE: [f32; 1] = [1.0];
        fn range(&self) -> [(f32, f32); 1] {
            [(-1.0, 1.0)]
        }
        fn span(&self, rgba: &mut [u8], _: &mut [u32], _: u32, _: [i32; 1], _: [i32; 1]) {
            for px in rgba.chunks_exact_mut(4) {
                px[0] += 1;
            }
        }
    }
    let mut bufs = Buffers::new(16, 16);
    let mut t = bufs.target();
    let a = [2.3, 1.7];
    let b = [13.6, 2.2];
    let c = [12.9, 14.4];
    let d = [1.1, 13.5];
    triangle_fixed(&mut t, [a, b, c], [[0.0]; 3], &Count);
    triangle_fixed(&mut t, [a, c, d], [[0.0]; 3], &Count);
    assert!(bufs.rgba.chunks_exact(4).all(|p| p[0] <= 1), "overlap");
    let covered = bufs.rgba.chunks_exact(4).filter(|p| p[0] == 1).count();
    // Area of the quad by the shoelace formula is about 137 pixels.
    assert!((125..=150).contains(&covered), "{covered}");
    // The quad's middle is covered: no crack along the diagonal.
    for y in 4..12 {
        for x in 4..12 {
            assert_eq!(bufs.rgba[(y * 16 + x) * 4], 1, "hole at {x},{y}");
        }
    }
}

#[test]
fn textured_spans_sample_one_texel_textures_and_wild_coordinates() {
    let tex = Texture::solid([200, 100, 50, 255]);
    for uv in [0.5, -1e30, 1e30, f32::NAN] {
        let mut bufs = Buffers::new(8, 8);
        let mut t = bufs.target();
        let tri = [[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]];
        let full = 255.0;
        let a = [[100.0, full, full, full]; 3];
        let persp = [[uv, uv, 1.0]; 3];
        triangle_mixed(
            &mut t,
            tri,
            a,
            persp,
            &PerspectiveSpan(&tex.levels()[0], Rgb),
        );
        assert_eq!(&bufs.rgba[0..4], &[199, 99, 49, 255], "uv {uv}");
    }
}

#[test]
fn decal_and_lit_texels_match_exact_bilinear_filtering() {
    // Random texels (the worst case: neighbours far apart) at random
    // positions, against bilinear filtering in floating point: the decal
    // texel and the grey-lit texel (light folded into the weights) stay
    // within a few levels of exact, and within rounding of it on average.
    let mut rng = test_uniform(7);
    let n = 16usize;
    let rgba: Vec<u8> = (0..n * n * 4).map(|_| rng(0.0, 255.99) as u8).collect();
    let tex = Texture::from_rgba(n as u32, n as u32, &rgba).unwrap();
    let texels = tex.levels()[0].texels();
    // Padded texel (col, row), 0 = the padding before the first: clamped.
    let at = |col: usize, row: usize, c: usize| {
        let (x, y) = (col.clamp(1, n) - 1, row.clamp(1, n) - 1);
        rgba[(y * n + x) * 4 + c] as f32
    };
    let (mut worst, mut total) = ([0f32; 2], [0f64; 2]);
    let samples = 20_000;
    for _ in 0..samples {
        let (x, y) = (rng(0.0, 16.99), rng(0.0, 16.99));
        let (px, py) = ((x * 65536.0) as u32, (y * 65536.0) as u32);
        let (fx, fy) = (
            (px >> 8 & 255) as f32 / 256.0,
            (py >> 8 & 255) as f32 / 256.0,
        );
        let (cx, cy) = ((px >> 16) as usize, (py >> 16) as usize);
        let light = rng(0.0, 255.99) as i32;
        let decal = Decal::texel(texels, px, py, []);
        let lit = Grey::texel(texels, px, py, [light << 16]);
        for c in 0..3 {
            let exact = (1.0 - fy) * ((1.0 - fx) * at(cx, cy, c) + fx * at(cx + 1, cy, c))
                + fy * ((1.0 - fx) * at(cx, cy + 1, c) + fx * at(cx + 1, cy + 1, c));
            let errors = [
                decal[c] as f32 - exact,
                lit[c] as f32 - exact * light as f32 / 256.0,
            ];
            for k in 0..2 {
                worst[k] = worst[k].max(errors[k].abs());
                total[k] += errors[k].abs() as f64;
            }
        }
    }
    let mean = total.map(|t| t / (3 * samples) as f64);
    assert!(
        worst[0] <= 2.0 && mean[0] < 0.55,
        "decal: worst {} mean {}",
        worst[0],
        mean[0]
    );
    assert!(
        worst[1] <= 3.0 && mean[1] < 0.6,
        "lit: worst {} mean {}",
        worst[1],
        mean[1]
    );
}

#[test]
fn triangles_partly_or_wholly_off_the_frame_are_clipped() {
    let mut bufs = Buffers::new(8, 8);
    let red = FlatSpan([255, 0, 0, 255]);
    let off = [
        [[0.0, 20.0], [8.0, 20.0], [0.0, 30.0]],    // wholly below
        [[0.0, -30.0], [8.0, -30.0], [0.0, -20.0]], // wholly above
        [[20.0, 0.0], [30.0, 0.0], [20.0, 8.0]],    // wholly right
        [[-30.0, 0.0], [-20.0, 0.0], [-30.0, 8.0]], // wholly left
    ];
    for tri in off {
        triangle_fixed(&mut bufs.target(), tri, [[1.0]; 3], &red);
    }
    assert!(bufs.rgba.iter().all(|&b| b == 0), "nothing drawn");
    // Half of it below the frame: only the rows inside are drawn.
    triangle_fixed(
        &mut bufs.target(),
        [[0.0, 4.0], [8.0, 4.0], [0.0, 40.0]],
        [[1.0]; 3],
        &red,
    );
    let rows: Vec<bool> = (0..8).map(|y| bufs.rgba[y * 32] == 255).collect();
    assert_eq!(rows, [false, false, false, false, true, true, true, true]);
}

#[test]
fn nearer_triangle_wins_whatever_the_order() {
    for order in [false, true] {
        let mut bufs = Buffers::new(8, 8);
        let mut t = bufs.target();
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
        assert_eq!(&bufs.rgba[0..4], &[255, 0, 0, 255]);
    }
}

/// Draws one Gouraud triangle into a fresh target and returns the pixels.
fn gouraud(w: usize, h: usize, p: [[f32; 2]; 3], attr: [[f32; 4]; 3]) -> Vec<u8> {
    let mut bufs = Buffers::new(w, h);
    let mut t = bufs.target();
    triangle_fixed(&mut t, p, attr, &GouraudSpan);
    bufs.rgba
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

#[test]
fn random_triangles_anywhere_on_or_off_the_frame_never_panic() {
    // Coordinates from far off every side to inside, every shader kind,
    // including the batched perspective one with wild texture coordinates.
    let mut next = crate::render::raster_math::test_uniform(0x9e37_79b9);
    let tex = Texture::from_rgba(4, 4, &[90; 64]).unwrap();
    let mut bufs = Buffers::new(24, 16);
    for _ in 0..3000 {
        let mut p = [[0.0f32; 2]; 3];
        for v in &mut p {
            *v = [next(-60.0, 84.0), next(-40.0, 56.0)];
        }
        let q = [next(0.0, 3.0), next(0.0, 3.0), next(0.0, 3.0)];
        let mut t = bufs.target();
        triangle_fixed(&mut t, p, q.map(|q| [q]), &FlatSpan([1, 2, 3, 255]));
        let c = q.map(|q| [q, next(0.0, 255.0), next(0.0, 255.0), next(0.0, 255.0)]);
        triangle_fixed(&mut t, p, c, &GouraudSpan);
        let w = [next(0.1, 2.0), next(0.1, 2.0), next(0.1, 2.0)];
        let persp = [0, 1, 2].map(|k| [next(-9.0, 9.0) * w[k], next(-9.0, 9.0) * w[k], w[k]]);
        let l = q.map(|q| [q, 255.0, 128.0, 10.0]);
        triangle_mixed(&mut t, p, l, persp, &PerspectiveSpan(&tex.levels()[0], Rgb));
    }
    // Something inside was drawn, and every dirty range lies in the frame.
    assert!(bufs.rgba.iter().any(|&b| b != 0));
    assert!(bufs.dirty.iter().all(|d| d[0] == u32::MAX || d[1] <= 24));
}
