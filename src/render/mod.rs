//! CPU renderer: wireframe, flat, Gouraud and textured frames of a posed face
//! (the thesis' three display modes, §6.1 and fig. 6.1, plus flat shading),
//! with eyes, overlays, and encoders for the frames.
//!
//! # Design
//! - [`Renderer`] owns its colour and depth buffers and every per-frame scratch
//!   vector; after the first frame at a size, rendering the same model does not
//!   allocate. It holds no global state: make one per thread and render many
//!   sessions in parallel.
//! - Filled triangles use our own scanline rasterizer ([`raster`]: pixel-centre
//!   edge rule, epoch-tagged 24-bit depth buffer, attributes set up once per
//!   triangle as fixed-point planes; the per-mode passes are in `fill`, the
//!   span loops in `spans` and `tex_spans`). Textures are mip-mapped with a
//!   level per triangle, filtered bilinearly, and interpolated
//!   perspective-correctly (exact every 16 pixels of a span, the divisions of
//!   16 rows prepared before their pixels are drawn) except where the
//!   triangle's depth varies too little for it to matter (sub-texel error).
//!   Wireframes and overlays use Wu's anti-aliased lines ([`line`]) that can be depth
//!   tested. tiny-skia was considered and not used: it has no depth buffer and
//!   no per-vertex colour, so it cannot do Gouraud or hidden surfaces, its
//!   anti-aliased triangle fills leave seams between neighbours, and it
//!   measured 4–18× slower than a plain rasterizer for this mesh
//!   (render-anchors RESULTS.md §1).
//! - Lighting follows thesis eq. 6.1 ([`light`]) per vertex (Gouraud, and the
//!   light factor the texture is multiplied by) or per triangle (flat). A
//!   textured triangle in full light at all three vertices (every triangle
//!   under [`Lighting::unlit`]) writes the bilinear texel unchanged, without
//!   the per-pixel multiplication.
//! - Faces are drawn two-sided by default: a triangle seen from behind is lit
//!   with its normal reversed, as OpenGL's two-sided lighting. Facing is decided
//!   from the triangle's winding on screen, so a mirrored half-face mesh whose
//!   mirrored half has its winding reversed (as it must, to stay
//!   counter-clockwise from outside) is handled like the original half.
//!
//! - Frames are encoded by [`encode`]; JPEG by this crate's own baseline
//!   encoder ([`jpeg`]), which codes the uniform background of a face frame
//!   without colour conversion or DCT.
//! - [`testface`] (a procedural head) and [`anchor_mesh`] (the render
//!   anchors' mesh and workload) are fixtures for tests and benchmarks.
//!
//! This module does not pose faces (see `pose`) or decode model files.

pub mod anchor_mesh;
pub mod camera;
pub mod encode;
mod eyes;
mod fill;
pub mod font;
pub mod jpeg;
mod jpeg_bits;
mod jpeg_dct;
mod jpeg_tables;
pub mod light;
mod line;
pub mod overlay;
mod raster;
mod raster_math;
mod spans;
pub mod testface;
mod tex_spans;
pub mod texture;
mod wire;

pub use camera::{Camera, Framing, Projection};
pub use encode::{EncodeError, FrameEncoder, ImageFormat};
pub use light::{Light, Lighting, Material};
pub use overlay::{draw_feature_points, OverlayError};
pub use texture::{MipLevel, Texture, TextureError};

use crate::face::FaceModel;
use crate::pose::PosedFace;
use camera::ViewTransform;
use glam::{Vec2, Vec3};
use raster::Target;
use std::str::FromStr;
use std::sync::Arc;

/// The display modes (thesis fig. 6.1, plus flat shading). The command line
/// takes them by their [`RenderMode::name`]s (clap's `ValueEnum`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum RenderMode {
    /// Triangle edges, lit, anti-aliased.
    Wireframe,
    /// One colour per triangle from its face normal.
    Flat,
    /// Per-vertex lighting interpolated across triangles (smooth shading).
    #[default]
    Gouraud,
    /// Texture × per-vertex lighting.
    Textured,
}

impl RenderMode {
    pub const ALL: [RenderMode; 4] = [
        RenderMode::Wireframe,
        RenderMode::Flat,
        RenderMode::Gouraud,
        RenderMode::Textured,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            RenderMode::Wireframe => "wireframe",
            RenderMode::Flat => "flat",
            RenderMode::Gouraud => "gouraud",
            RenderMode::Textured => "textured",
        }
    }
}

impl std::fmt::Display for RenderMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A render mode name that is not one of `wireframe|flat|gouraud|textured`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown render mode {0:?} (expected wireframe, flat, gouraud or textured)")]
pub struct ParseModeError(pub String);

impl FromStr for RenderMode {
    type Err = ParseModeError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RenderMode::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| ParseModeError(s.to_string()))
    }
}

/// Things drawn over the rendered face.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Overlays {
    /// Triangle edges in this colour over the shaded face (hidden lines removed).
    pub wireframe: Option<[u8; 4]>,
    /// Muscle vectors (thesis fig. 5.20).
    pub muscles: bool,
    /// Names beside the muscle vectors.
    pub muscle_labels: bool,
    /// The model's feature vertices with their FDP ids.
    pub landmarks: bool,
    /// The head rotation the pose applied, as (rotation, pivot), so muscle
    /// vectors (defined on the neutral model) follow the head. `None` = no
    /// head rotation. See `pose::rigid::head_rotation` and `Poser::head_pivot`.
    pub head: Option<(glam::Quat, Vec3)>,
}

/// Everything that decides how a frame looks.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub mode: RenderMode,
    pub camera: Camera,
    pub lighting: Lighting,
    pub material: Material,
    /// The textured mode's image; without one it uses the material's colour.
    pub texture: Option<Arc<Texture>>,
    /// Clear colour (RGBA8).
    pub background: [u8; 4],
    /// Skip triangles seen from behind instead of lighting their back side
    /// (always done for a complete head, which no view sees from inside).
    pub cull_back_faces: bool,
    /// Draw the eyeballs (shaded modes).
    pub draw_eyes: bool,
    /// Wireframe mode: hide edges behind the surface.
    pub hidden_lines: bool,
    pub overlays: Overlays,
}

impl Default for RenderOptions {
    /// A frontal, mildly perspective, Gouraud-shaded skin-coloured face under
    /// portrait lighting, on a dark background.
    fn default() -> Self {
        RenderOptions {
            mode: RenderMode::Gouraud,
            camera: Camera::default(),
            lighting: Lighting::portrait(),
            material: Material::skin(),
            texture: None,
            background: [34, 36, 44, 255],
            cull_back_faces: false,
            draw_eyes: true,
            hidden_lines: true,
            overlays: Overlays::default(),
        }
    }
}

impl RenderOptions {
    /// Default options in another mode.
    pub fn with_mode(mode: RenderMode) -> RenderOptions {
        RenderOptions {
            mode,
            ..RenderOptions::default()
        }
    }
}

/// A rendered image: RGBA8, rows top to bottom, opaque.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Frame {
    /// A frame of one colour.
    pub fn new(width: u32, height: u32, colour: [u8; 4]) -> Frame {
        Frame {
            width,
            height,
            rgba: colour.repeat(width as usize * height as usize),
        }
    }

    /// The pixel at (x, y), or `None` outside.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        Some([
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ])
    }

    /// A copy as an `image` buffer (to save or compare).
    pub fn to_image(&self) -> image::RgbaImage {
        image::RgbaImage::from_raw(self.width, self.height, self.rgba.clone())
            .expect("frame buffer matches its size")
    }
}

/// Largest frame side the renderer accepts (larger requests are clamped).
pub const MAX_SIDE: u32 = 8192;

/// One projected, lit vertex.
#[derive(Clone, Copy, Debug, Default)]
struct ScreenVertex {
    x: f32,
    y: f32,
    q: f32,
    w_inv: f32,
    /// Depth moved slightly toward the viewer, for lines on the surface.
    q_line: f32,
    /// Lit colour 0–255 (textured: light factor × 256) for the front side …
    front: [f32; 3],
    /// … and the back side (normal reversed).
    back: [f32; 3],
    view: Vec3,
    /// Whether the vertex normal faces the viewer (wireframe colouring).
    facing: bool,
}

/// Per-model data derived once and reused while the same model is rendered.
#[derive(Default)]
struct ModelCache {
    triangles: Vec<[u32; 3]>,
    neutral: Vec<Vec3>,
    edges: Vec<[u32; 2]>,
    default_uvs: Vec<Vec2>,
    framing: Option<Framing>,
    /// A complete head: its back faces are hidden by its front ones.
    closed_head: bool,
}

impl ModelCache {
    fn update(&mut self, model: &FaceModel) {
        if self.framing.is_some()
            && self.triangles == model.triangles
            && self.neutral == model.positions
        {
            return;
        }
        self.triangles.clone_from(&model.triangles);
        self.neutral.clone_from(&model.positions);
        wire::unique_edges(&model.triangles, &mut self.edges);
        texture::default_uvs(&model.positions, &mut self.default_uvs);
        self.framing = Some(Framing::for_model(model));
        self.closed_head = model.is_complete_head();
    }
}

/// Renders posed faces into a frame it owns. Reuses all buffers between calls.
pub struct Renderer {
    frame: Frame,
    /// Epoch-tagged 24-bit depths (see `raster::Target`).
    depth: Vec<u32>,
    epoch: u32,
    /// Per row, the columns written in the last frame ([min, max)).
    dirty: Vec<[u32; 2]>,
    /// The background the buffer outside the dirty rows holds, if known.
    clean_background: Option<[u8; 4]>,
    verts: Vec<ScreenVertex>,
    normals: Vec<Vec3>,
    eye_mesh: eyes::EyeMesh,
    eye_verts: Vec<ScreenVertex>,
    cache: ModelCache,
    label: String,
}

impl Renderer {
    /// A renderer for frames of this size (each side clamped to 1..=[`MAX_SIDE`]).
    pub fn new(width: u32, height: u32) -> Renderer {
        let mut r = Renderer {
            frame: Frame {
                width: 0,
                height: 0,
                rgba: Vec::new(),
            },
            depth: Vec::new(),
            epoch: 0,
            dirty: Vec::new(),
            clean_background: None,
            verts: Vec::new(),
            normals: Vec::new(),
            eye_mesh: eyes::EyeMesh::default(),
            eye_verts: Vec::new(),
            cache: ModelCache::default(),
            label: String::new(),
        };
        r.resize(width, height);
        r
    }

    /// Changes the frame size (reallocates only when growing).
    pub fn resize(&mut self, width: u32, height: u32) {
        let (w, h) = (width.clamp(1, MAX_SIDE), height.clamp(1, MAX_SIDE));
        self.frame.width = w;
        self.frame.height = h;
        self.frame.rgba.resize(w as usize * h as usize * 4, 0);
        self.depth.resize(w as usize * h as usize, 0);
        self.dirty.resize(h as usize, [u32::MAX, 0]);
        self.clean_background = None;
        self.epoch = 0;
    }

    pub fn width(&self) -> u32 {
        self.frame.width
    }

    pub fn height(&self) -> u32 {
        self.frame.height
    }

    /// The last frame rendered.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Renders `posed` (positions and normals of `model`'s vertices, and its
    /// eyes) and returns the frame. Triangles naming vertices that `posed`
    /// lacks are skipped.
    pub fn render(&mut self, model: &FaceModel, posed: &PosedFace, opts: &RenderOptions) -> &Frame {
        self.cache.update(model);
        let framing = opts
            .camera
            .framing
            .or(self.cache.framing)
            .unwrap_or(Framing {
                center: Vec3::ZERO,
                radius: 1.0,
            });
        let (width, height) = (self.frame.width as usize, self.frame.height as usize);
        let view = ViewTransform::new(&opts.camera, framing, self.frame.width, self.frame.height);
        self.begin_frame(opts.background);

        self.vertex_stage(posed, opts, &view, framing.radius);

        let mut target = Target {
            rgba: &mut self.frame.rgba,
            depth: &mut self.depth,
            dirty: &mut self.dirty,
            epoch: self.epoch << 24,
            width,
            height,
        };
        let verts = &self.verts;
        let cull = opts.cull_back_faces || self.cache.closed_head;
        let tris = &model.triangles[..];
        match opts.mode {
            RenderMode::Wireframe if opts.hidden_lines => {
                fill::depth(&mut target, tris, verts, cull)
            }
            RenderMode::Wireframe => {}
            RenderMode::Flat => fill::flat(
                &mut target,
                tris,
                verts,
                cull,
                &opts.lighting,
                &opts.material,
            ),
            RenderMode::Gouraud => fill::gouraud(&mut target, tris, verts, cull),
            RenderMode::Textured => {
                let fallback;
                let tex: &Texture = match &opts.texture {
                    Some(t) => t,
                    None => {
                        fallback = Texture::solid(rgba8(opts.material.diffuse));
                        &fallback
                    }
                };
                let uvs: &[Vec2] = match &model.uvs {
                    Some(uv) => uv,
                    None => &self.cache.default_uvs,
                };
                fill::textured(&mut target, tris, verts, uvs, cull, tex);
            }
        }

        if opts.draw_eyes && opts.mode != RenderMode::Wireframe && !posed.eyes.is_empty() {
            self.eye_mesh.build(&posed.eyes, &model.eyes);
            let eye_material = Material {
                specular: Vec3::splat(0.5),
                shininess: 40.0,
                ..opts.material
            };
            self.eye_verts.clear();
            for ((p, nrm), colour) in self
                .eye_mesh
                .positions
                .iter()
                .zip(&self.eye_mesh.normals)
                .zip(&self.eye_mesh.colours)
            {
                let v = view.to_view(*p);
                let pr = view.project_view(v);
                let nv = view.rotation * *nrm;
                let c = to_rgb(opts.lighting.shade(nv, &eye_material.with_colour(*colour)));
                self.eye_verts.push(ScreenVertex {
                    x: pr.x,
                    y: pr.y,
                    q: pr.q,
                    w_inv: pr.w_inv,
                    q_line: pr.q,
                    front: c,
                    back: c,
                    view: v,
                    facing: true,
                });
            }
            fill::gouraud(&mut target, &self.eye_mesh.triangles, &self.eye_verts, true);
        }

        let mut canvas = line::Canvas {
            rgba: &mut self.frame.rgba,
            depth: None,
            width,
            height,
        };
        let depth = Some((&self.depth[..], self.epoch << 24));
        let mut drew_lines = false;
        if opts.mode == RenderMode::Wireframe {
            drew_lines = true;
            if opts.hidden_lines {
                canvas.depth = depth;
            }
            wire::draw_edges(&mut canvas, &self.cache.edges, |i| {
                verts.get(i as usize).map(|v| {
                    let lit = if v.facing { v.front } else { v.back };
                    (v.x, v.y, v.q_line, lit)
                })
            });
        } else if let Some(colour) = opts.overlays.wireframe {
            drew_lines = true;
            canvas.depth = depth;
            let rgb = [colour[0] as f32, colour[1] as f32, colour[2] as f32];
            wire::draw_edges(&mut canvas, &self.cache.edges, |i| {
                verts.get(i as usize).map(|v| (v.x, v.y, v.q_line, rgb))
            });
        }
        canvas.depth = None;
        drew_lines |= opts.overlays.muscles || opts.overlays.landmarks;
        if drew_lines {
            // Lines are not tracked row by row: clear everything next frame.
            self.clean_background = None;
        }
        if opts.overlays.muscles {
            overlay::draw_muscles(
                &mut canvas,
                &view,
                &model.muscles,
                |p| match opts.overlays.head {
                    Some((rotation, pivot)) => pivot + rotation * (p - pivot),
                    None => p,
                },
                opts.overlays.muscle_labels,
            );
        }
        if opts.overlays.landmarks {
            let ink = line::Ink::rgba([60, 230, 90, 255]);
            let scale = ((width.min(height) as f32 / 500.0).round() as u32).max(1);
            for (id, &vi) in &model.landmarks {
                if let Some(v) = verts.get(vi as usize) {
                    canvas.disc([v.x, v.y], 2.5 * scale as f32, &ink);
                    self.label.clear();
                    use std::fmt::Write;
                    let _ = write!(self.label, "{id}");
                    overlay::draw_label(
                        &mut canvas,
                        v.x as i32 + 4,
                        v.y as i32 - 10 * scale as i32,
                        &self.label,
                        scale,
                        &ink,
                    );
                }
            }
        }
        &self.frame
    }

    /// Clears what the last frame drew (only its dirty rows when the
    /// background is unchanged) and advances the depth epoch, clearing the
    /// depth buffer when the epoch wraps.
    fn begin_frame(&mut self, background: [u8; 4]) {
        let width = self.frame.width as usize;
        if self.clean_background == Some(background) {
            let rows = self.frame.rgba.chunks_exact_mut(width * 4);
            for (row, dirty) in rows.zip(self.dirty.iter_mut()) {
                let [lo, hi] = *dirty;
                if lo < hi {
                    for px in row[lo as usize * 4..hi as usize * 4].chunks_exact_mut(4) {
                        px.copy_from_slice(&background);
                    }
                }
            }
        } else {
            clear(&mut self.frame.rgba, width, background);
            self.clean_background = Some(background);
        }
        self.dirty.fill([u32::MAX, 0]);
        if self.epoch >= 255 || self.epoch == 0 {
            self.depth.fill(0);
            self.epoch = 1;
        } else {
            self.epoch += 1;
        }
    }

    /// Projects and lights every posed vertex into `self.verts`.
    fn vertex_stage(
        &mut self,
        posed: &PosedFace,
        opts: &RenderOptions,
        view: &ViewTransform,
        radius: f32,
    ) {
        let normals: &[Vec3] = if posed.normals.len() == posed.positions.len() {
            &posed.normals
        } else {
            wire::vertex_normals(&posed.positions, &self.cache.triangles, &mut self.normals);
            &self.normals
        };
        let textured = opts.mode == RenderMode::Textured;
        let white = Material {
            specular: opts.material.specular * 0.5,
            shininess: opts.material.shininess,
            emission: opts.material.emission,
            ..Material::white()
        };
        let material = if textured { &white } else { &opts.material };
        let line_bias = radius * 0.015;
        self.verts.clear();
        for (p, nrm) in posed.positions.iter().zip(normals) {
            let v = view.to_view(*p);
            let pr = view.project_view(v);
            let (front, back) = if opts.mode == RenderMode::Flat {
                ([0.0; 3], [0.0; 3])
            } else {
                let nv = view.rotation * *nrm;
                let (f, b) = opts.lighting.shade_two_sided(nv, material);
                if textured {
                    (light_factor(f), light_factor(b))
                } else {
                    (to_rgb(f), to_rgb(b))
                }
            };
            let q_line = if opts.mode == RenderMode::Wireframe || opts.overlays.wireframe.is_some()
            {
                view.biased_q(v, line_bias)
            } else {
                pr.q
            };
            // For wireframe colouring: which side of the surface faces the viewer.
            let facing = (view.rotation * *nrm).dot(view.to_eye(v)) >= 0.0;
            self.verts.push(ScreenVertex {
                x: pr.x,
                y: pr.y,
                q: pr.q,
                w_inv: pr.w_inv,
                q_line,
                front,
                back,
                view: v,
                facing,
            });
        }
    }
}

/// Fills an RGBA buffer with one colour: the first row pixel by pixel, the
/// other rows copied from it.
fn clear(rgba: &mut [u8], width: usize, colour: [u8; 4]) {
    let row = width * 4;
    if rgba.len() < row || row == 0 {
        return;
    }
    let (first, rest) = rgba.split_at_mut(row);
    for px in first.chunks_exact_mut(4) {
        px.copy_from_slice(&colour);
    }
    for r in rest.chunks_exact_mut(row) {
        r.copy_from_slice(first);
    }
}

/// Linear 0–1 colour → 0–255 floats, clamped.
#[inline]
fn to_rgb(c: Vec3) -> [f32; 3] {
    let c = c.clamp(Vec3::ZERO, Vec3::ONE) * 255.0;
    [c.x, c.y, c.z]
}

#[inline]
fn to_rgb8(c: Vec3) -> [u8; 3] {
    let c = to_rgb(c);
    [c[0] as u8, c[1] as u8, c[2] as u8]
}

fn rgba8(c: Vec3) -> [u8; 4] {
    let c = to_rgb8(c);
    [c[0], c[1], c[2], 255]
}

/// The light factor of full light (1 in every channel): the largest a vertex
/// gets. A textured triangle with it at all three vertices is drawn without
/// the multiplication (the texel unchanged); elsewhere the factor's integer
/// part 255 scales a texel by 255/256.
const LIGHT_FULL: f32 = 255.5;

/// Lighting factor for texture modulation (256 = unchanged texel), at most
/// [`LIGHT_FULL`], so a lit texel never gets brighter than the photo.
#[inline]
fn light_factor(c: Vec3) -> [f32; 3] {
    let c = c.clamp(Vec3::ZERO, Vec3::ONE) * LIGHT_FULL;
    [c.x, c.y, c.z]
}
