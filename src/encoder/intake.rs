//! Image intake: decodes JPEG / PNG / WebP bytes with hard size limits, applies the
//! EXIF orientation and turns the picture into the working colour planes the
//! detectors use (box-downscaled by an integer factor so the longer side is at most
//! [`EncodeOptions::working_size`](super::EncodeOptions)).
//!
//! The pixel limit is checked from the header *before* any pixel is decoded, so a
//! decompression bomb (a tiny file claiming a huge image) is refused without
//! allocating. This file does not find any features.

use std::io::Cursor;

use image::{ImageDecoder, ImageFormat, ImageReader, Limits};

use super::raster::{Plane, Rgb};
use super::EncodeError;

/// Smallest accepted side in pixels: below this no face detail survives.
pub const MIN_SIDE: u32 = 64;

/// Which photo of the pair (used in error messages and JSON).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum View {
    Front,
    Profile,
}

impl std::fmt::Display for View {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            View::Front => "front",
            View::Profile => "profile",
        })
    }
}

/// A decoded, oriented photo reduced to working resolution.
#[derive(Clone, Debug)]
pub struct WorkImage {
    /// Width and height of the oriented input image (what the output coordinates use).
    pub input_width: u32,
    pub input_height: u32,
    /// Input pixels per working pixel (integer box factor, ≥ 1).
    pub factor: u32,
    /// Colour planes at working resolution, values 0..=255.
    pub rgb: Rgb,
    /// Grayscale by thesis eq. 4.7 at working resolution.
    pub gray: Plane,
}

impl WorkImage {
    /// Working-pixel coordinates → input-pixel coordinates (pixel centres).
    pub fn to_input(&self, p: [f32; 2]) -> [f32; 2] {
        let f = self.factor as f32;
        [(p[0] + 0.5) * f - 0.5, (p[1] + 0.5) * f - 0.5]
    }

    /// Input-pixel coordinates → working-pixel coordinates.
    pub fn to_work(&self, p: [f32; 2]) -> [f32; 2] {
        let f = self.factor as f32;
        [(p[0] + 0.5) / f - 0.5, (p[1] + 0.5) / f - 0.5]
    }
}

/// Decodes `bytes` (JPEG, PNG or WebP), refusing anything over `max_pixels`
/// before decoding, and reduces it so its longer side is ≤ `working_size`.
pub fn decode(
    bytes: &[u8],
    view: View,
    max_pixels: u64,
    working_size: u32,
) -> Result<WorkImage, EncodeError> {
    let rgb8 = decode_oriented(bytes, view, max_pixels)?;
    Ok(from_rgb8(&rgb8, working_size))
}

/// Decodes `bytes` (JPEG, PNG or WebP) at full resolution with the EXIF
/// orientation applied: the pixel frame every point of the encoder refers
/// to. Refuses anything over `max_pixels` before decoding, and images with a
/// side under [`MIN_SIDE`].
pub fn decode_oriented(
    bytes: &[u8],
    view: View,
    max_pixels: u64,
) -> Result<image::RgbImage, EncodeError> {
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|_| EncodeError::NotAnImage { view })?;
    match reader.format() {
        Some(ImageFormat::Jpeg | ImageFormat::Png | ImageFormat::WebP) => {}
        _ => return Err(EncodeError::NotAnImage { view }),
    }
    let mut reader = reader;
    let mut limits = Limits::default();
    // Hard cap on decoder allocations: 4 bytes/pixel of the pixel limit plus slack.
    limits.max_alloc = Some(max_pixels.saturating_mul(4).saturating_add(64 << 20));
    reader.limits(limits);
    let mut decoder = reader.into_decoder().map_err(|e| classify(e, view))?;
    let (w, h) = decoder.dimensions();
    check_size(view, w, h, max_pixels)?;
    let orientation = decoder
        .orientation()
        .unwrap_or(image::metadata::Orientation::NoTransforms);
    let mut img = image::DynamicImage::from_decoder(decoder).map_err(|e| classify(e, view))?;
    img.apply_orientation(orientation);
    Ok(img.into_rgb8())
}

/// Refuses images over `max_pixels` or with a side under [`MIN_SIDE`].
fn check_size(view: View, w: u32, h: u32, max_pixels: u64) -> Result<(), EncodeError> {
    if u64::from(w) * u64::from(h) > max_pixels {
        return Err(EncodeError::TooBig {
            view,
            width: w,
            height: h,
            max_pixels,
        });
    }
    if w < MIN_SIDE || h < MIN_SIDE {
        return Err(EncodeError::TooSmall {
            view,
            width: w,
            height: h,
            min_side: MIN_SIDE,
        });
    }
    Ok(())
}

/// The integer reduction that brings the longer side to ≤ `working_size`.
fn reduction(w: u32, h: u32, working_size: u32) -> u32 {
    w.max(h).max(1).div_ceil(working_size.max(16)).max(1)
}

/// Builds the working planes from an already decoded RGB image (also used by tests).
pub fn from_rgb8(rgb8: &image::RgbImage, working_size: u32) -> WorkImage {
    let (w, h) = rgb8.dimensions();
    from_rgb8_prescaled(rgb8, 1, reduction(w, h, working_size), (w, h))
}

/// Working planes from an image that is already `pre`× smaller than the input
/// (`input` = the input's oriented size), box-reduced by a further `boxf`.
fn from_rgb8_prescaled(
    rgb8: &image::RgbImage,
    pre: u32,
    boxf: u32,
    input: (u32, u32),
) -> WorkImage {
    let (w, h) = rgb8.dimensions();
    let f = boxf.max(1) as usize;
    let ww = (w as usize / f).max(1);
    let wh = (h as usize / f).max(1);
    let mut rgb = Rgb::new(ww, wh);
    let norm = 1.0 / (f * f) as f32;
    let raw = rgb8.as_raw();
    let stride = w as usize * 3;
    if f == 2 {
        // The common case (inputs up to twice the working size): 2×2 blocks.
        for y in 0..wh {
            let top = &raw[2 * y * stride..2 * y * stride + ww * 6];
            let bottom = &raw[(2 * y + 1) * stride..(2 * y + 1) * stride + ww * 6];
            let j0 = y * ww;
            for (x, (t, b)) in top.chunks_exact(6).zip(bottom.chunks_exact(6)).enumerate() {
                let sum = |c: usize| {
                    (u32::from(t[c]) + u32::from(t[c + 3]) + u32::from(b[c]) + u32::from(b[c + 3]))
                        as f32
                        * norm
                };
                rgb.r.data[j0 + x] = sum(0);
                rgb.g.data[j0 + x] = sum(1);
                rgb.b.data[j0 + x] = sum(2);
            }
        }
        let gray = rgb.luminance();
        return WorkImage {
            input_width: input.0,
            input_height: input.1,
            factor: pre.max(1) * 2,
            rgb,
            gray,
        };
    }
    // Sum `f` input rows into one row of per-column channel sums, then sum
    // groups of `f` columns.
    let mut acc = vec![0u32; ww * f * 3];
    for y in 0..wh {
        acc.iter_mut().for_each(|a| *a = 0);
        for dy in 0..f {
            let start = ((y * f + dy).min(h as usize - 1)) * stride;
            let row = &raw[start..start + (ww * f * 3).min(stride)];
            for (a, &v) in acc.iter_mut().zip(row) {
                *a += u32::from(v);
            }
        }
        for x in 0..ww {
            let mut s = [0u32; 3];
            for k in acc[x * f * 3..(x + 1) * f * 3].chunks_exact(3) {
                s[0] += k[0];
                s[1] += k[1];
                s[2] += k[2];
            }
            let j = y * ww + x;
            rgb.r.data[j] = s[0] as f32 * norm;
            rgb.g.data[j] = s[1] as f32 * norm;
            rgb.b.data[j] = s[2] as f32 * norm;
        }
    }
    let gray = rgb.luminance();
    WorkImage {
        input_width: input.0,
        input_height: input.1,
        factor: pre.max(1) * f as u32,
        rgb,
        gray,
    }
}

fn classify(e: image::ImageError, view: View) -> EncodeError {
    match e {
        image::ImageError::Limits(_) => EncodeError::TooBigToDecode { view },
        image::ImageError::Unsupported(_) => EncodeError::NotAnImage { view },
        image::ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            EncodeError::Truncated { view }
        }
        other => {
            let text = other.to_string();
            if text.contains("end of file")
                || text.contains("EOF")
                || text.contains("unexpected end")
            {
                EncodeError::Truncated { view }
            } else {
                EncodeError::Corrupt { view, detail: text }
            }
        }
    }
}
