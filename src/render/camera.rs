//! Cameras that frame a face: orthographic or perspective projection, an orbit
//! (yaw, pitch) about the face's centre, and the mapping from model space to
//! pixels with a depth value the rasterizer compares.
//!
//! The head rotation of a [`crate::pose::FaceState`] is already applied by the
//! pose engine to the positions it returns, so it comes *before* projection;
//! the orbit here is the viewer's position (front, 3/4, side views). This module
//! does not light or rasterize anything.

use crate::face::FaceModel;
use glam::{Mat3, Vec3};

/// How view space is projected onto the image plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Parallel projection (the thesis' OpenGL display of the mask).
    Orthographic,
    /// Pin-hole perspective with this vertical field of view, degrees.
    Perspective { fov_y_deg: f32 },
}

/// Where the face sits in model space: the sphere the camera frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    pub center: Vec3,
    pub radius: f32,
}

impl Framing {
    /// The sphere around an axis-aligned box (min, max): centred on it, with a
    /// radius of half its largest side (faces are wider and taller than deep,
    /// so this keeps front and side views the same size).
    pub fn from_bounds(lo: Vec3, hi: Vec3) -> Framing {
        let ext = hi - lo;
        let radius = 0.5 * ext.max_element();
        Framing {
            center: 0.5 * (lo + hi),
            radius: if radius.is_finite() && radius > 0.0 {
                radius
            } else {
                1.0
            },
        }
    }
}

impl Framing {
    /// The sphere a model's renders frame: its bounding box; for a complete
    /// head ([`Region::Head`] vertices), the head from just under the chin up,
    /// so the face is as large as a mask's and the lower neck is left out.
    pub fn for_model(model: &FaceModel) -> Framing {
        let (lo, hi) = model.bounds();
        if !model.is_complete_head() {
            return Framing::from_bounds(lo, hi);
        }
        let (face_lo, face_hi) = model.face_bounds();
        let floor = face_lo.y + 0.15 * (face_hi.y - face_lo.y);
        let (mut blo, mut bhi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in model.positions.iter().filter(|p| p.y >= floor) {
            blo = blo.min(*p);
            bhi = bhi.max(*p);
        }
        if blo.is_finite() && bhi.is_finite() {
            Framing::from_bounds(blo, bhi)
        } else {
            Framing::from_bounds(lo, hi)
        }
    }
}

/// A camera looking at the face from in front (+z), optionally orbited.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub projection: Projection,
    /// Orbit about the vertical axis, degrees: positive moves the viewer toward
    /// the subject's left (+x), 90 is a left profile.
    pub yaw_deg: f32,
    /// Orbit about the horizontal axis, degrees: positive looks from above.
    pub pitch_deg: f32,
    /// Fraction of the smaller image side that the framing sphere's diameter fills.
    pub fill: f32,
    /// What to frame; `None` frames the model's neutral bounding box.
    pub framing: Option<Framing>,
}

impl Default for Camera {
    /// A frontal view with mild perspective (like a portrait lens).
    fn default() -> Self {
        Camera {
            projection: Projection::Perspective { fov_y_deg: 20.0 },
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            fill: 0.92,
            framing: None,
        }
    }
}

impl Camera {
    /// A frontal orthographic camera.
    pub fn orthographic() -> Camera {
        Camera {
            projection: Projection::Orthographic,
            ..Camera::default()
        }
    }

    /// The same camera orbited to `yaw_deg` (0 front, 35 three-quarter, 90 side).
    pub fn with_yaw(mut self, yaw_deg: f32) -> Camera {
        self.yaw_deg = yaw_deg;
        self
    }
}

/// A camera resolved for one image size and framing: maps model-space points to
/// pixels (x right, y down, pixel centres at +0.5) and a depth `q` that grows
/// toward the viewer and is affine in screen space (view z for orthographic,
/// 1/distance for perspective, mapped so that the framing sphere's depth
/// range ±2 radii covers 0..=[`DEPTH_MAX`] and clamped to it), plus `w_inv` (1/distance, or 1) for
/// perspective-correct interpolation.
#[derive(Clone, Copy, Debug)]
pub struct ViewTransform {
    /// Model → view rotation (the orbit).
    pub rotation: Mat3,
    pub center: Vec3,
    pub radius: f32,
    half_w: f32,
    half_h: f32,
    /// Pixels per view unit (orthographic) or focal length in pixels (perspective).
    scale: f32,
    /// Distance from the eye to the framing centre (perspective only).
    distance: f32,
    perspective: bool,
    /// Raw depth at the far end of the depth range, and depth units per raw unit.
    depth_lo: f32,
    depth_scale: f32,
}

/// Largest depth value: depths are 24-bit integers held in `f32` (exact).
pub const DEPTH_MAX: f32 = 16_777_215.0;

/// A projected point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected {
    pub x: f32,
    pub y: f32,
    /// Depth, larger is nearer.
    pub q: f32,
    /// 1 / distance from the eye (perspective), 1 (orthographic).
    pub w_inv: f32,
}

impl ViewTransform {
    pub fn new(camera: &Camera, framing: Framing, width: u32, height: u32) -> ViewTransform {
        let rotation = Mat3::from_rotation_x(camera.pitch_deg.to_radians())
            * Mat3::from_rotation_y(-camera.yaw_deg.to_radians());
        let half_w = width as f32 * 0.5;
        let half_h = height as f32 * 0.5;
        let half_min = half_w.min(half_h);
        let fill = if camera.fill > 0.0 { camera.fill } else { 0.92 };
        let radius = framing.radius;
        match camera.projection {
            Projection::Orthographic => ViewTransform {
                rotation,
                center: framing.center,
                radius,
                half_w,
                half_h,
                scale: half_min * fill / radius,
                distance: 0.0,
                perspective: false,
                depth_lo: -2.0 * radius,
                depth_scale: DEPTH_MAX / (4.0 * radius),
            },
            Projection::Perspective { fov_y_deg } => {
                let tan_half = (fov_y_deg.clamp(1.0, 120.0).to_radians() * 0.5).tan();
                let focal = half_min / tan_half;
                // The sphere's apparent radius r·f/D should be half_min·fill.
                let distance = (radius / (tan_half * fill)).max(radius * 1.05);
                let far = 1.0 / (distance + 2.0 * radius);
                let near = 1.0 / (distance - 2.0 * radius).max(radius * 0.05);
                ViewTransform {
                    rotation,
                    center: framing.center,
                    radius,
                    half_w,
                    half_h,
                    scale: focal,
                    distance,
                    perspective: true,
                    depth_lo: far,
                    depth_scale: DEPTH_MAX / (near - far),
                }
            }
        }
    }

    /// Model point → view space (centre at the origin, +z toward the viewer).
    #[inline]
    pub fn to_view(&self, p: Vec3) -> Vec3 {
        self.rotation * (p - self.center)
    }

    /// View-space point → pixel coordinates and depth.
    #[inline]
    pub fn project_view(&self, v: Vec3) -> Projected {
        if self.perspective {
            // Keep points behind the eye finite; the face never gets there.
            let dz = (self.distance - v.z).max(self.radius * 1e-3);
            let w_inv = 1.0 / dz;
            Projected {
                x: self.half_w + v.x * self.scale * w_inv,
                y: self.half_h - v.y * self.scale * w_inv,
                q: self.depth(w_inv),
                w_inv,
            }
        } else {
            Projected {
                x: self.half_w + v.x * self.scale,
                y: self.half_h - v.y * self.scale,
                q: self.depth(v.z),
                w_inv: 1.0,
            }
        }
    }

    #[inline]
    fn depth(&self, raw: f32) -> f32 {
        ((raw - self.depth_lo) * self.depth_scale).clamp(0.0, DEPTH_MAX)
    }

    /// Model point → pixels and depth.
    #[inline]
    pub fn project(&self, p: Vec3) -> Projected {
        self.project_view(self.to_view(p))
    }

    /// Depth of a view-space point moved `toward` units toward the viewer: the
    /// biased depth that lets lines drawn on a surface pass the depth test.
    #[inline]
    pub fn biased_q(&self, v: Vec3, toward: f32) -> f32 {
        self.project_view(v + Vec3::new(0.0, 0.0, toward)).q
    }

    /// Unit direction from a view-space point toward the eye.
    #[inline]
    pub fn to_eye(&self, v: Vec3) -> Vec3 {
        if self.perspective {
            (Vec3::new(0.0, 0.0, self.distance) - v).normalize_or(Vec3::Z)
        } else {
            Vec3::Z
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_head_is_framed_from_under_the_chin_to_its_crown() {
        use crate::face::generic::{builtin, Lod};
        let head = builtin(Lod::Base);
        let f = Framing::for_model(&head);
        let chin = head.landmark("2.1".parse().unwrap()).unwrap();
        let (lo, hi) = head.bounds();
        // The crown is in the sphere, the neck's cut below it is not.
        assert!(f.center.y + f.radius >= hi.y - 1e-3);
        assert!(f.center.y - f.radius < chin.y && f.center.y - f.radius > lo.y);
        // A model without head parts is framed by its bounds.
        let mut mask = head.clone();
        mask.regions.fill(crate::face::Region::Other);
        assert_eq!(Framing::for_model(&mask), Framing::from_bounds(lo, hi));
    }

    use super::*;

    #[test]
    fn centre_projects_to_image_centre_and_nearer_is_larger_depth() {
        for cam in [Camera::default(), Camera::orthographic()] {
            let f = Framing {
                center: Vec3::new(1.0, 2.0, 3.0),
                radius: 2.0,
            };
            let t = ViewTransform::new(&cam, f, 200, 100);
            let c = t.project(f.center);
            assert!((c.x - 100.0).abs() < 1e-4 && (c.y - 50.0).abs() < 1e-4);
            let near = t.project(f.center + Vec3::Z);
            assert!(near.q > c.q);
            // +y up in the model is up (smaller row) in the image.
            assert!(t.project(f.center + Vec3::Y).y < c.y);
            // The framing sphere fills `fill` of the smaller side.
            let edge = t.project(f.center + Vec3::X * 2.0);
            let frac = (edge.x - c.x) / 50.0;
            assert!((frac - cam.fill).abs() < 0.03, "{frac}");
        }
    }

    #[test]
    fn yaw_90_shows_the_subjects_left_side() {
        let cam = Camera::orthographic().with_yaw(90.0);
        let f = Framing {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        let t = ViewTransform::new(&cam, f, 100, 100);
        // A point on the subject's left (+x) comes toward the viewer.
        assert!(t.to_view(Vec3::X).z > 0.99);
        // The nose (+z) points to image left... i.e. toward -x in view space.
        assert!(t.to_view(Vec3::Z).x < -0.99);
    }
}
