//! Criterion benchmark of the renderer on the render anchors' own workload,
//! for a like-for-like comparison with their llvmpipe program
//! (`../shared/tools/render-anchors`, `gl/bench_gl_egl`): the same
//! 483-vertex / 872-triangle mesh and 512² texture (`data/face.mesh`,
//! `data/texture.rgba`, written by the anchors' `gen_mesh`), the same
//! per-frame deformation and moving light, and the same share of the frame
//! covered (60 %, what llvmpipe's frame 0 covers at 512²; their README says
//! 59.2 % by their own rasterizer): our camera's fill is searched until our
//! frame covers it.
//!
//! Differences, all of them more work for us: our Gouraud lights each vertex
//! by eq. 6.1 (one light here, as theirs, plus ambient), and our textured
//! mode multiplies the bilinear texel by the vertex light and picks a mip
//! level, where theirs writes the texel alone from level 0.
//!
//! With `MIMIC_ANCHOR_PNG=DIR`, frame 0 of each case is saved there as PNG.
//! The data directory is `MIMIC_ANCHOR_DATA`, else
//! `../shared/tools/render-anchors/data` (where their `gen_mesh` writes it;
//! see BENCHMARKS.md for generating it without building their whole crate);
//! without it the bench prints
//! `skipped: anchor data not found` and measures nothing. It does not run
//! the GL program itself.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::{Vec2, Vec3};
use mimic::face::{FaceModel, Jaw, Region};
use mimic::muscle::FalloffLaw;
use mimic::pose::PosedFace;
use mimic::render::{
    Camera, Light, Lighting, Material, RenderMode, RenderOptions, Renderer, Texture,
};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

/// The share of the frame llvmpipe's frame 0 covers (60.1 % at 512²).
const COVERAGE: f64 = 0.60;

struct AnchorMesh {
    model: FaceModel,
    normals: Vec<Vec3>,
    texture: Arc<Texture>,
}

fn data_dir() -> PathBuf {
    std::env::var_os("MIMIC_ANCHOR_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/tools/render-anchors/data"))
}

/// Parses `face.mesh`: `v x y z nx ny nz u v` and `t a b c` lines (others,
/// such as edges, are skipped).
fn load() -> Result<AnchorMesh, String> {
    let dir = data_dir();
    let text = std::fs::read_to_string(dir.join("face.mesh"))
        .map_err(|e| format!("{}: {e}", dir.join("face.mesh").display()))?;
    let (mut positions, mut normals, mut uvs, mut triangles) = (vec![], vec![], vec![], vec![]);
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let kind = words.next();
        let nums: Vec<f32> = words.map(|w| w.parse().unwrap_or(f32::NAN)).collect();
        let bad = || format!("face.mesh line {}: {line:?}", n + 1);
        match kind {
            Some("v") if nums.len() == 8 && nums.iter().all(|v| v.is_finite()) => {
                positions.push(Vec3::new(nums[0], nums[1], nums[2]));
                normals.push(Vec3::new(nums[3], nums[4], nums[5]));
                // GL's first texture row is its bottom; ours is the top.
                uvs.push(Vec2::new(nums[6], 1.0 - nums[7]));
            }
            Some("t") if nums.len() == 3 && nums.iter().all(|v| *v >= 0.0) => {
                triangles.push([nums[0] as u32, nums[1] as u32, nums[2] as u32]);
            }
            Some("v") | Some("t") => return Err(bad()),
            _ => {}
        }
    }
    let n = positions.len();
    if triangles.iter().flatten().any(|&i| i as usize >= n) || n == 0 {
        return Err("face.mesh: no vertices or an index out of range".into());
    }
    let rgba = std::fs::read(dir.join("texture.rgba")).map_err(|e| format!("texture.rgba: {e}"))?;
    let texture = Texture::from_rgba(512, 512, &rgba).map_err(|e| e.to_string())?;
    let model = FaceModel {
        name: "render anchors' face".to_string(),
        positions,
        triangles,
        regions: vec![Region::Other; n],
        uvs: Some(uvs),
        landmarks: Default::default(),
        muscles: Vec::new(),
        falloff: FalloffLaw::Geoface,
        jaw: Jaw {
            pivot: Vec3::ZERO,
            axis: Vec3::X,
            degrees_per_unit: 0.0,
            max_value: 0.0,
            weights: vec![0.0; n],
        },
        eyes: Vec::new(),
        mirror: None,
        expressions: Vec::new(),
        units: "anchor units".to_string(),
    };
    Ok(AnchorMesh {
        model,
        normals,
        texture: Arc::new(texture),
    })
}

/// The anchors' per-frame deformation (jaw, sway, bulge; their `deform`).
fn deform(base: &[Vec3], frame: u32, out: &mut [Vec3]) {
    let t = frame as f32 * 0.05;
    let jaw_open = 0.5 + 0.5 * (2.0 * t).sin();
    for (o, p) in out.iter_mut().zip(base) {
        let jaw = if p.y < -0.25 {
            (-0.25 - p.y) * 0.10 * jaw_open
        } else {
            0.0
        };
        *o = Vec3::new(
            p.x + 0.01 * (t + 3.0 * p.y).sin(),
            p.y - jaw + 0.01 * (1.3 * t + 2.0 * p.x).cos(),
            p.z + 0.02 * (0.7 * t + 4.0 * p.x).sin() * (1.0 - p.x * p.x),
        );
    }
}

/// The anchors' moving light direction (their `light_dir`).
fn light_dir(frame: u32) -> Vec3 {
    let t = frame as f32 * 0.05;
    Vec3::new(0.3 + 0.2 * t.sin(), 0.4, 1.0).normalize()
}

/// Their shading: albedo × (0.25 ambient + 0.75 diffuse).
fn options(mode: RenderMode, texture: &Arc<Texture>, fill: f32) -> RenderOptions {
    let albedo = Vec3::new(0.87, 0.68, 0.58);
    let mut opts = RenderOptions::with_mode(mode);
    opts.texture = Some(texture.clone());
    opts.background = [32, 32, 40, 255];
    opts.lighting = Lighting {
        global_ambient: Vec3::splat(0.25),
        lights: vec![Light::white(light_dir(0), 0.75, 0.0)],
    };
    opts.material = Material {
        emission: Vec3::ZERO,
        ambient: albedo,
        diffuse: albedo,
        specular: Vec3::ZERO,
        shininess: 0.0,
    };
    opts.camera = Camera {
        fill,
        ..Camera::default()
    };
    opts
}

/// The share of the frame not left as background.
fn coverage(renderer: &mut Renderer, mesh: &AnchorMesh, posed: &PosedFace, fill: f32) -> f64 {
    let opts = options(RenderMode::Gouraud, &mesh.texture, fill);
    let frame = renderer.render(&mesh.model, posed, &opts);
    let px = frame.rgba.chunks_exact(4);
    let total = px.len();
    let covered = px.filter(|p| *p != opts.background).count();
    covered as f64 / total as f64
}

/// The camera fill at which the frame covers [`COVERAGE`] (bisection).
fn fill_for_coverage(size: u32, mesh: &AnchorMesh, posed: &PosedFace) -> (f32, f64) {
    let mut renderer = Renderer::new(size, size);
    let (mut lo, mut hi) = (0.3f32, 3.0f32);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if coverage(&mut renderer, mesh, posed, mid) < COVERAGE {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (hi, coverage(&mut renderer, mesh, posed, hi))
}

fn bench_anchor(c: &mut Criterion) {
    let mesh = match load() {
        Ok(mesh) => mesh,
        Err(e) => {
            println!("skipped: anchor data not found ({e}); run the render anchors' gen_mesh and set MIMIC_ANCHOR_DATA");
            return;
        }
    };
    let base = mesh.model.positions.clone();
    let mut posed = PosedFace {
        positions: base.clone(),
        normals: mesh.normals.clone(),
        eyes: Vec::new(),
    };
    let mut group = c.benchmark_group("render_anchor");
    for size in [256u32, 512] {
        let (fill, covered) = fill_for_coverage(size, &mesh, &posed);
        println!(
            "anchor mesh at {size}²: camera fill {fill:.3} covers {:.1} % of the frame",
            covered * 100.0
        );
        for mode in [RenderMode::Gouraud, RenderMode::Textured] {
            let mut opts = options(mode, &mesh.texture, fill);
            let mut renderer = Renderer::new(size, size);
            if let Some(dir) = std::env::var_os("MIMIC_ANCHOR_PNG") {
                // A look at what is measured: frame 0 of each case.
                let path = PathBuf::from(dir).join(format!("anchor-{}-{size}.png", mode.name()));
                let image = renderer.render(&mesh.model, &posed, &opts).to_image();
                image.save(&path).expect("writes the PNG");
            }
            let mut frame = 0u32;
            group.bench_function(BenchmarkId::new(mode.name(), size), |b| {
                b.iter(|| {
                    frame = frame.wrapping_add(1);
                    deform(&base, frame, &mut posed.positions);
                    opts.lighting.lights[0].direction = light_dir(frame);
                    black_box(renderer.render(&mesh.model, &posed, &opts).rgba[0])
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_anchor);
criterion_main!(benches);
