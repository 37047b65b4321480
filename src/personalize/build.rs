//! The whole photo-pair → personalised-face pipeline, the one that `mimic
//! build`, `POST /v1/models` and `PUT /v1/models/{id}/features` all run:
//! decode each photo once (full resolution, EXIF orientation applied), find
//! (or take) the feature points on those pixels, combine the views into 3D
//! targets, personalise the generic model, and make the texture from the
//! same pixels the points were measured on. Rendering previews, writing
//! files and storing models are left to the caller (see [`super::preview`]
//! and [`super::export`]); upload checks are the server's.

use super::head_shape::fit_head;
use super::texture::{blended_texture_in, classify_photos, thesis_texture, Photo, TextureError};
use super::views::{targets_from_views, ViewAlignment, ViewsError};
use super::{personalize, PersonalizeError, PersonalizeOptions, PersonalizeWarning, Personalized};
use crate::encoder::intake::decode_oriented;
use crate::encoder::{encode_photos, Corrections, EncodeError, EncodeOptions, Encoding, View};
use crate::face::{FaceModel, FeatureId};
use glam::Vec2;
use image::{DynamicImage, RgbImage, RgbaImage};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which texture method to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum TextureMethod {
    /// Thesis §6.1: the frontal photo, UVs from normalised x, y.
    Thesis,
    /// §6.1.1: frontal centre + profile sides, Burt–Adelson blend.
    #[default]
    Blended,
}

/// Options of [`build`].
#[derive(Clone, Debug)]
pub struct BuildOptions {
    pub personalize: PersonalizeOptions,
    pub encode: EncodeOptions,
    pub texture: TextureMethod,
    pub texture_size: u32,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            personalize: PersonalizeOptions::default(),
            encode: EncodeOptions::default(),
            texture: TextureMethod::Blended,
            texture_size: super::texture::DEFAULT_SIZE,
        }
    }
}

/// Points per view in photo pixels (of the oriented photo), as `mimic
/// features` writes them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ViewFeatures {
    pub front: BTreeMap<FeatureId, Vec2>,
    pub profile: BTreeMap<FeatureId, Vec2>,
}

impl ViewFeatures {
    /// Whether both views are complete enough to skip the encoder
    /// (≥ 20 frontal and 8 profile points).
    pub fn is_complete(&self) -> bool {
        self.front.len() >= 20 && self.profile.len() >= 8
    }

    /// The points as encoder corrections (points the encoder must keep).
    pub fn to_corrections(&self) -> Corrections {
        let raw =
            |m: &BTreeMap<FeatureId, Vec2>| m.iter().map(|(k, v)| (*k, v.to_array())).collect();
        Corrections {
            front: raw(&self.front),
            profile: raw(&self.profile),
        }
    }

    /// Encoder corrections as points.
    pub fn from_corrections(c: &Corrections) -> ViewFeatures {
        ViewFeatures {
            front: to_vec2(&c.front),
            profile: to_vec2(&c.profile),
        }
    }

    /// The points of an encoder result.
    pub fn from_encoding(enc: &Encoding) -> ViewFeatures {
        ViewFeatures {
            front: to_vec2(&enc.front.points),
            profile: to_vec2(&enc.profile.points),
        }
    }
}

fn to_vec2(points: &BTreeMap<FeatureId, [f32; 2]>) -> BTreeMap<FeatureId, Vec2> {
    points.iter().map(|(k, p)| (*k, Vec2::from(*p))).collect()
}

/// A personalised face with everything needed to rebuild or inspect it.
pub struct Built {
    pub personalized: Personalized,
    pub texture: RgbaImage,
    pub features: ViewFeatures,
    pub view_alignment: ViewAlignment,
    /// The encoder's result when it ran.
    pub encoding: Option<Encoding>,
    /// The decoded, oriented photos as given: the pixels `features` refer
    /// to (the texture used the profile mirrored when the encoder mirrored it).
    pub front_photo: RgbaImage,
    pub profile_photo: RgbaImage,
}

/// Why a build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A photo could not be decoded, or what it shows was refused.
    #[error(transparent)]
    Encode(#[from] EncodeError),
    #[error("combining the views: {0}")]
    Views(#[from] ViewsError),
    #[error(transparent)]
    Personalize(#[from] PersonalizeError),
    #[error("texture: {0}")]
    Texture(#[from] TextureError),
}

/// Decodes both photos once: full resolution, EXIF orientation applied,
/// sizes checked before decoding (the encoder's pixel frame).
pub fn decode_pair(
    front: &[u8],
    profile: &[u8],
    max_pixels: u64,
) -> Result<(RgbImage, RgbImage), EncodeError> {
    Ok((
        decode_oriented(front, View::Front, max_pixels)?,
        decode_oriented(profile, View::Profile, max_pixels)?,
    ))
}

/// Runs the pipeline on photo files. `features`, when given, are the
/// (corrected) points of both views: complete sets (see
/// [`ViewFeatures::is_complete`]) are used as they are, smaller ones are
/// fixed points for the encoder, which finds the rest. `progress` receives
/// one line per step.
pub fn build(
    generic: &FaceModel,
    front: &[u8],
    profile: &[u8],
    features: Option<&ViewFeatures>,
    opts: &BuildOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Built, BuildError> {
    progress("decoding the photos");
    let (front, profile) = decode_pair(front, profile, opts.encode.max_pixels)?;
    build_decoded(generic, front, profile, features, opts, progress)
}

/// [`build`] on photos already decoded by [`decode_pair`].
pub fn build_decoded(
    generic: &FaceModel,
    front: RgbImage,
    profile: RgbImage,
    features: Option<&ViewFeatures>,
    opts: &BuildOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Built, BuildError> {
    let (points, encoding) = match features.filter(|f| f.is_complete()) {
        Some(f) => {
            progress("using the given feature points");
            (f.clone(), None)
        }
        None => {
            progress(&format!(
                "finding feature points (encoder, {} method)",
                opts.encode.method
            ));
            let fixed = features
                .map(ViewFeatures::to_corrections)
                .unwrap_or_default();
            let enc = encode_photos(&front, &profile, &opts.encode, &fixed)?;
            (ViewFeatures::from_encoding(&enc), Some(enc))
        }
    };
    // The model is built from a profile looking image-right: a mirrored
    // profile's points and pixels are mirrored for it.
    let mirrored = encoding.as_ref().is_some_and(|e| e.profile_mirrored);
    let facing_right = match &encoding {
        Some(e) if mirrored => ViewFeatures {
            front: points.front.clone(),
            profile: to_vec2(&e.profile_facing_right().points),
        },
        _ => points.clone(),
    };
    progress("combining the views into 3D feature points");
    let (targets, view_alignment) = targets_from_views(&facing_right.front, &facing_right.profile)?;
    progress("deforming the generic face (regions, muscles, jaw, eyes)");
    let mut personalized = personalize(generic, &targets, &opts.personalize)?;
    let front_photo = DynamicImage::ImageRgb8(front).into_rgba8();
    let profile_photo = DynamicImage::ImageRgb8(profile).into_rgba8();
    let texture = if mirrored {
        let right = image::imageops::flip_horizontal(&profile_photo);
        fit_to_photos(
            &mut personalized,
            [&front_photo, &right],
            &facing_right,
            opts,
            progress,
        )?
    } else {
        fit_to_photos(
            &mut personalized,
            [&front_photo, &profile_photo],
            &points,
            opts,
            progress,
        )?
    };
    Ok(Built {
        personalized,
        texture,
        features: points,
        view_alignment,
        encoding,
        front_photo,
        profile_photo,
    })
}

/// The steps that read the photos' pixels once the face is personalised:
/// classifies both photos, shapes the skull and hair to their outlines, makes
/// the texture and sets the model's texture coordinates.
fn fit_to_photos(
    personalized: &mut Personalized,
    [front, profile]: [&RgbaImage; 2],
    points: &ViewFeatures,
    opts: &BuildOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<RgbaImage, TextureError> {
    let points = in_model_reading(points, &personalized.warnings);
    let fphoto = Photo {
        image: front,
        points: &points.front,
    };
    let pphoto = Photo {
        image: profile,
        points: &points.profile,
    };
    let regions = classify_photos(fphoto, pphoto);
    let regions = [&regions[0], &regions[1]];
    progress("shaping the skull and hair to the photos' outlines");
    let fit = fit_head(&mut personalized.model, fphoto, pphoto, regions)?;
    tracing::debug!(?fit, "head fitted to the silhouettes");
    progress(match opts.texture {
        TextureMethod::Thesis => "texturing (thesis: frontal photo)",
        TextureMethod::Blended => "texturing (frontal + profile, multiresolution blend)",
    });
    let model = &personalized.model;
    let tex = match opts.texture {
        TextureMethod::Thesis => thesis_texture(model, fphoto, opts.texture_size)?,
        TextureMethod::Blended => {
            blended_texture_in(model, fphoto, pphoto, regions, opts.texture_size)?
        }
    };
    personalized.model.uvs = Some(tex.uvs);
    Ok(tex.image)
}

/// The photo points in the model's reading of the eye corners: where
/// personalisation swapped a pair ([`PersonalizeWarning::CornerConventionSwapped`]),
/// the photo points are swapped the same way so the texture fits.
fn in_model_reading(points: &ViewFeatures, warnings: &[PersonalizeWarning]) -> ViewFeatures {
    let mut out = points.clone();
    for w in warnings {
        if let PersonalizeWarning::CornerConventionSwapped { a, b } = w {
            for m in [&mut out.front, &mut out.profile] {
                let (pa, pb) = (m.remove(a), m.remove(b));
                if let Some(p) = pa {
                    m.insert(*b, p);
                }
                if let Some(p) = pb {
                    m.insert(*a, p);
                }
            }
        }
    }
    out
}
