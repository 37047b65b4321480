//! The render anchors' workload (`shared/tools/render-anchors`) for
//! like-for-like benchmarks beside their llvmpipe program: their mesh and
//! texture files (`face.mesh`, `texture.rgba`, written by their `gen_mesh`),
//! their per-frame deformation and moving light, and a camera fill that
//! makes our frame cover the share of the frame theirs does.
//!
//! `face.mesh` is text: a `counts V T E` line, `v x y z nx ny nz u v` lines
//! (texture coordinates with GL's origin: the first texture row is v = 0),
//! `t a b c` and `e a b` lines; `texture.rgba` is 512 × 512 raw RGBA8.
//! This is a benchmark fixture, not a model format for users: it has no
//! muscles, regions or feature points.

use super::{Camera, Light, Lighting, Material, RenderMode, RenderOptions, Renderer, Texture};
use crate::face::{FaceModel, Jaw, Region};
use crate::files::LimitedReadError;
use crate::muscle::FalloffLaw;
use crate::pose::PosedFace;
use glam::{Vec2, Vec3};
use std::path::Path;
use std::sync::Arc;

/// Largest `face.mesh` read, bytes (theirs is about 64 KB).
pub const MAX_MESH_BYTES: u64 = 8 << 20;
/// Side of the anchors' texture, texels.
pub const TEXTURE_SIDE: u32 = 512;
/// The share of the frame llvmpipe's frame 0 covers (60.1 % at 512²; their
/// README gives 59.2 % by their own rasterizer at 256²).
pub const COVERAGE: f64 = 0.60;

/// Why the anchors' files could not be used.
#[derive(Debug, thiserror::Error)]
pub enum AnchorMeshError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path} is larger than {MAX_MESH_BYTES} bytes")]
    TooBig { path: String },
    #[error("face.mesh line {line}: {what}")]
    Line { line: usize, what: String },
    #[error("face.mesh has no vertices or no triangles")]
    Empty,
    #[error("texture.rgba: {0}")]
    Texture(#[from] super::texture::TextureError),
}

/// The anchors' face ready to render: model, pose, texture, and the
/// neutral positions each frame deforms.
pub struct AnchorScene {
    pub model: FaceModel,
    pub posed: PosedFace,
    pub texture: Arc<Texture>,
    base: Vec<Vec3>,
}

fn read_limited(path: &Path) -> Result<Vec<u8>, AnchorMeshError> {
    let name = path.display().to_string();
    let io = |source| AnchorMeshError::Io {
        path: name.clone(),
        source,
    };
    match crate::files::read_limited(path, MAX_MESH_BYTES) {
        Ok(bytes) => Ok(bytes),
        Err(LimitedReadError::Io(e)) => Err(io(e)),
        Err(LimitedReadError::TooLarge { .. }) => Err(AnchorMeshError::TooBig { path: name }),
    }
}

/// Positions, normals, texture coordinates (ours: origin top row flipped
/// to bottom-left) and triangles of a `face.mesh` text.
type MeshParts = (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<[u32; 3]>);

/// Parses a `face.mesh` text.
pub fn parse_mesh(text: &str) -> Result<MeshParts, AnchorMeshError> {
    let (mut positions, mut normals, mut uvs, mut triangles) = (vec![], vec![], vec![], vec![]);
    for (n, line) in text.lines().enumerate() {
        let bad = |what: &str| AnchorMeshError::Line {
            line: n + 1,
            what: what.to_string(),
        };
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let v: Vec<f32> = words.map(|w| w.parse().unwrap_or(f32::NAN)).collect();
                if v.len() != 8 || !v.iter().all(|x| x.is_finite()) {
                    return Err(bad("a vertex needs 8 finite numbers"));
                }
                positions.push(Vec3::new(v[0], v[1], v[2]));
                normals.push(Vec3::new(v[3], v[4], v[5]).normalize_or(Vec3::Z));
                // GL's first texture row is its v = 0; ours is the top (v = 1).
                uvs.push(Vec2::new(v[6], 1.0 - v[7]));
            }
            Some("t") => {
                let t: Vec<u32> = words.filter_map(|w| w.parse().ok()).collect();
                if t.len() != 3 {
                    return Err(bad("a triangle needs 3 vertex indices"));
                }
                triangles.push([t[0], t[1], t[2]]);
            }
            _ => {}
        }
    }
    if positions.is_empty() || triangles.is_empty() {
        return Err(AnchorMeshError::Empty);
    }
    let n = positions.len() as u32;
    if let Some(k) = triangles.iter().position(|t| t.iter().any(|&i| i >= n)) {
        return Err(AnchorMeshError::Line {
            line: 0,
            what: format!("triangle {k} names a vertex beyond the {n} given"),
        });
    }
    Ok((positions, normals, uvs, triangles))
}

impl AnchorScene {
    /// Loads `face.mesh` and `texture.rgba` from `dir`.
    pub fn load(dir: &Path) -> Result<AnchorScene, AnchorMeshError> {
        let text = read_limited(&dir.join("face.mesh"))?;
        let (positions, normals, uvs, triangles) = parse_mesh(&String::from_utf8_lossy(&text))?;
        let rgba = read_limited(&dir.join("texture.rgba"))?;
        let texture = Texture::from_rgba(TEXTURE_SIDE, TEXTURE_SIDE, &rgba)?;
        let n = positions.len();
        let model = FaceModel {
            name: "render anchors' face".to_string(),
            positions: positions.clone(),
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
        // Their normals are fixed; so are ours here (no per-frame update).
        let posed = PosedFace {
            positions: positions.clone(),
            normals,
            eyes: Vec::new(),
        };
        Ok(AnchorScene {
            model,
            posed,
            texture: Arc::new(texture),
            base: positions,
        })
    }

    /// Render options with their shading (albedo × (0.25 ambient + 0.75
    /// diffuse), one light, no specular), background and texture, and our
    /// default camera at `fill`.
    pub fn options(&self, mode: RenderMode, fill: f32) -> RenderOptions {
        let albedo = Vec3::new(0.87, 0.68, 0.58);
        let mut opts = RenderOptions::with_mode(mode);
        opts.texture = Some(self.texture.clone());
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

    /// Moves the vertices and the light to frame `frame`, as their program
    /// does before each draw.
    pub fn animate(&mut self, frame: u32, opts: &mut RenderOptions) {
        deform(&self.base, frame, &mut self.posed.positions);
        if let Some(light) = opts.lighting.lights.first_mut() {
            light.direction = light_dir(frame);
        }
    }

    /// The share of a `size`² frame 0 not left as background at `fill`.
    pub fn coverage(&self, renderer: &mut Renderer, fill: f32) -> f64 {
        let opts = self.options(RenderMode::Gouraud, fill);
        let frame = renderer.render(&self.model, &self.posed, &opts);
        let px = frame.rgba.chunks_exact(4);
        let total = px.len().max(1);
        let covered = px.filter(|p| *p != opts.background).count();
        covered as f64 / total as f64
    }

    /// The camera fill at which a `size`² frame covers `share` of the frame
    /// (bisection), with the share it reaches.
    pub fn fill_for_coverage(&self, size: u32, share: f64) -> (f32, f64) {
        let mut renderer = Renderer::new(size, size);
        let (mut lo, mut hi) = (0.1f32, 4.0f32);
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if self.coverage(&mut renderer, mid) < share {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (hi, self.coverage(&mut renderer, hi))
    }
}

/// Their per-frame deformation (jaw, sway, bulge; `deform` in their
/// `src/lib.rs` and `gl/bench_gl.c`).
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

/// Their moving light direction (`light_dir`).
fn light_dir(frame: u32) -> Vec3 {
    let t = frame as f32 * 0.05;
    Vec3::new(0.3 + 0.2 * t.sin(), 0.4, 1.0).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = "# a square\ncounts 4 2 5\n\
        v 0 0 0 0 0 1 0 0\nv 1 0 0 0 0 1 1 0\nv 1 1 0 0 0 1 1 1\nv 0 1 0 0 0 1 0 1\n\
        t 0 1 2\nt 0 2 3\ne 0 1\n";

    #[test]
    fn parses_vertices_triangles_and_flips_v() {
        let (p, n, uv, t) = parse_mesh(SQUARE).unwrap();
        assert_eq!((p.len(), n.len(), t), (4, 4, vec![[0, 1, 2], [0, 2, 3]]));
        assert_eq!(uv[0], Vec2::new(0.0, 1.0));
        assert_eq!(uv[2], Vec2::new(1.0, 0.0));
    }

    #[test]
    fn bad_lines_are_named() {
        let short = SQUARE.replace("v 1 0 0 0 0 1 1 0", "v 1 0 0");
        let err = parse_mesh(&short).unwrap_err().to_string();
        assert!(err.contains("line 4"), "{err}");
        let nan = SQUARE.replace("v 1 1 0", "v NaN 1 0");
        assert!(parse_mesh(&nan).is_err());
        let beyond = SQUARE.replace("t 0 2 3", "t 0 2 9");
        let err = parse_mesh(&beyond).unwrap_err().to_string();
        assert!(err.contains("beyond"), "{err}");
        assert!(matches!(
            parse_mesh("counts 0 0 0\n"),
            Err(AnchorMeshError::Empty)
        ));
        assert!(parse_mesh("v 0 0 0 0 0 1 0 0\nt 0 0\n").is_err());
    }

    #[test]
    fn the_deformation_moves_every_vertex_and_the_light_turns() {
        let base = [Vec3::new(0.2, -0.5, 0.1), Vec3::new(-0.3, 0.4, 0.0)];
        let mut out = base;
        deform(&base, 7, &mut out);
        assert!(out.iter().zip(&base).all(|(a, b)| a.distance(*b) > 1e-4));
        assert!((light_dir(0) - light_dir(10)).length() > 0.01);
        assert!((light_dir(3).length() - 1.0).abs() < 1e-6);
    }
}
