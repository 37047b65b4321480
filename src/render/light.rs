//! Lighting after thesis eq. 6.1 (the OpenGL fixed-function model the thesis
//! used): `vertex colour = emission + ambient_global × ambient_material +
//! Σ lights (ambient + diffuse + specular)`, per primary colour, with
//! Lambert diffuse and Blinn-Phong specular terms.
//!
//! Lights are directional and given in view space (they stay fixed relative to
//! the camera, so an orbited view is lit the same way). The viewer is at
//! infinity along +z for the specular half-vector, as OpenGL's default
//! `GL_LIGHT_MODEL_LOCAL_VIEWER = false`. This module computes colours only; the
//! rasterizer decides where they go.

use glam::Vec3;

/// Surface reflectance (linear RGB, 0–1 per channel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Light the surface emits by itself (eq. 6.1 *emission*).
    pub emission: Vec3,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Blinn-Phong exponent.
    pub shininess: f32,
}

impl Material {
    /// A matte light skin tone with a faint sheen.
    pub fn skin() -> Material {
        let diffuse = Vec3::new(0.86, 0.66, 0.55);
        Material {
            emission: Vec3::ZERO,
            ambient: diffuse,
            diffuse,
            specular: Vec3::splat(0.12),
            shininess: 18.0,
        }
    }

    /// White diffuse and ambient: the lighting factor a texture is multiplied by.
    pub fn white() -> Material {
        Material {
            emission: Vec3::ZERO,
            ambient: Vec3::ONE,
            diffuse: Vec3::ONE,
            specular: Vec3::splat(0.06),
            shininess: 18.0,
        }
    }

    /// The same material with another diffuse/ambient colour (eyes, lips …).
    pub fn with_colour(mut self, colour: Vec3) -> Material {
        self.ambient = colour;
        self.diffuse = colour;
        self
    }
}

impl Default for Material {
    fn default() -> Self {
        Material::skin()
    }
}

/// A directional light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Unit direction from the surface toward the light, in view space
    /// (+x right, +y up, +z toward the viewer).
    pub direction: Vec3,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
}

impl Light {
    /// A white light from `direction` with this diffuse and specular strength.
    pub fn white(direction: Vec3, diffuse: f32, specular: f32) -> Light {
        Light {
            direction: direction.normalize_or(Vec3::Z),
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(diffuse),
            specular: Vec3::splat(specular),
        }
    }
}

/// The light environment: eq. 6.1's global ambient term and the light sources.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    pub global_ambient: Vec3,
    /// At most [`Lighting::MAX_LIGHTS`] are used.
    pub lights: Vec<Light>,
}

impl Lighting {
    /// As OpenGL's fixed pipeline, eight light sources at most.
    pub const MAX_LIGHTS: usize = 8;

    /// A key light from the upper left front, a weaker fill from the right and
    /// a soft ambient: a portrait setup.
    pub fn portrait() -> Lighting {
        Lighting {
            global_ambient: Vec3::splat(0.22),
            lights: vec![
                Light::white(Vec3::new(-0.45, 0.5, 0.75), 0.72, 0.5),
                Light::white(Vec3::new(0.7, 0.05, 0.6), 0.25, 0.0),
            ],
        }
    }

    /// No light sources and a white global ambient: every surface gets full
    /// light. In the textured mode this shows the texture as it is (a photo
    /// texture already holds the person's own shading), and the renderer
    /// then skips the per-pixel multiplication.
    pub fn unlit() -> Lighting {
        Lighting {
            global_ambient: Vec3::ONE,
            lights: Vec::new(),
        }
    }

    /// Eq. 6.1 for one surface point with unit normal `n` (view space),
    /// linear RGB, not clamped.
    #[inline]
    pub fn shade(&self, n: Vec3, m: &Material) -> Vec3 {
        let mut c = m.emission + self.global_ambient * m.ambient;
        for l in self.lights.iter().take(Self::MAX_LIGHTS) {
            c += l.ambient * m.ambient;
            let ndl = n.dot(l.direction);
            if ndl > 0.0 {
                c += l.diffuse * m.diffuse * ndl;
                if m.shininess > 0.0 && l.specular != Vec3::ZERO {
                    let h = (l.direction + Vec3::Z).normalize_or(Vec3::Z);
                    let ndh = n.dot(h);
                    if ndh > 0.0 {
                        c += l.specular * m.specular * pow_shininess(ndh, m.shininess);
                    }
                }
            }
        }
        c
    }
}

impl Lighting {
    /// [`Lighting::shade`] for the normal `n` and for `-n` (the back side
    /// of a two-sided surface) in one pass over the lights.
    #[inline]
    pub fn shade_two_sided(&self, n: Vec3, m: &Material) -> (Vec3, Vec3) {
        let base = m.emission + self.global_ambient * m.ambient;
        let (mut front, mut back) = (base, base);
        for l in self.lights.iter().take(Self::MAX_LIGHTS) {
            let ambient = l.ambient * m.ambient;
            front += ambient;
            back += ambient;
            let ndl = n.dot(l.direction);
            // Only the side facing the light gets its diffuse and specular terms.
            let (lit, sign) = if ndl > 0.0 {
                (&mut front, 1.0)
            } else {
                (&mut back, -1.0)
            };
            let ndl = ndl * sign;
            if ndl > 0.0 {
                *lit += l.diffuse * m.diffuse * ndl;
                if m.shininess > 0.0 && l.specular != Vec3::ZERO {
                    let h = (l.direction + Vec3::Z).normalize_or(Vec3::Z);
                    let ndh = sign * n.dot(h);
                    if ndh > 0.0 {
                        *lit += l.specular * m.specular * pow_shininess(ndh, m.shininess);
                    }
                }
            }
        }
        (front, back)
    }
}

/// `x^s` for the specular term: integer exponents by multiplication (no libm
/// call), others through `powf`.
#[inline]
fn pow_shininess(x: f32, s: f32) -> f32 {
    if s.fract() == 0.0 && (1.0..=256.0).contains(&s) {
        let mut e = s as u32;
        let (mut base, mut acc) = (x, 1.0f32);
        while e > 0 {
            if e & 1 == 1 {
                acc *= base;
            }
            base *= base;
            e >>= 1;
        }
        acc
    } else {
        x.powf(s)
    }
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting::portrait()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_6_1_terms_add_up() {
        let m = Material {
            emission: Vec3::new(0.1, 0.0, 0.0),
            ambient: Vec3::splat(0.5),
            diffuse: Vec3::splat(1.0),
            specular: Vec3::ZERO,
            shininess: 0.0,
        };
        let l = Lighting {
            global_ambient: Vec3::splat(0.2),
            lights: vec![Light::white(Vec3::Z, 0.5, 0.0)],
        };
        // Facing the light: emission + 0.2·0.5 + 0.5·1.
        let c = l.shade(Vec3::Z, &m);
        assert!((c - Vec3::new(0.7, 0.6, 0.6)).length() < 1e-5, "{c}");
        // Facing away: no diffuse.
        let c = l.shade(-Vec3::Z, &m);
        assert!((c - Vec3::new(0.2, 0.1, 0.1)).length() < 1e-5, "{c}");
    }

    #[test]
    fn two_sided_shading_matches_two_one_sided_calls() {
        let lighting = Lighting::portrait();
        let m = Material::skin();
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(0.6, -0.3, 0.2).normalize(),
            Vec3::X,
        ] {
            let (f, b) = lighting.shade_two_sided(n, &m);
            assert!((f - lighting.shade(n, &m)).length() < 1e-6, "{n}");
            assert!((b - lighting.shade(-n, &m)).length() < 1e-6, "{n}");
        }
    }

    #[test]
    fn specular_peaks_at_the_half_vector() {
        let m = Material::skin();
        let l = Lighting {
            global_ambient: Vec3::ZERO,
            lights: vec![Light::white(Vec3::new(1.0, 0.0, 1.0), 0.0, 1.0)],
        };
        let h = (Vec3::new(1.0, 0.0, 1.0).normalize() + Vec3::Z).normalize();
        let at_h = l.shade(h, &m).x;
        let off = l.shade(Vec3::Z, &m).x;
        assert!(at_h > off * 2.0 && (at_h - m.specular.x).abs() < 1e-4);
    }
}
