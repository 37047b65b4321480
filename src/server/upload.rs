//! Photo uploads: the multipart form of `POST /v1/encode` and `POST
//! /v1/models` (fields `front`, `profile`, `name`, `method`, `texture_size`)
//! read under the body limit, and each photo validated before any work is
//! queued: a known image format (sniffed from the bytes), a pixel count read
//! from the header within the limit, and a JPEG that is not cut off. The
//! photos are not decoded here — the build pipeline decodes each once.

use super::problem::Problem;
use super::requests::ApiResult;
use super::AppState;
use crate::encoder::EncodeMethod;
use axum::extract::{FromRequest, Multipart, Request};
use axum::http::StatusCode;
use bytes::Bytes;
use clap::ValueEnum;
use std::io::Cursor;
use std::sync::Arc;

/// Largest texture side a request may ask for.
pub const MAX_TEXTURE_SIZE: u32 = 2048;

/// A validated photo-pair upload.
pub struct Upload {
    pub front: Bytes,
    pub profile: Bytes,
    pub name: Option<String>,
    /// `method` field, when given.
    pub method: Option<EncodeMethod>,
    /// `texture_size` field, when given.
    pub texture_size: Option<u32>,
}

/// Validates an uploaded photo: a known image format, at most `max_pixels`
/// (read from the header, before any pixel is decoded), and for a JPEG an
/// end-of-image marker.
pub fn check_photo(field: &str, bytes: &[u8], max_pixels: u64) -> ApiResult<()> {
    let reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Problem::unprocessable(format!("{field}: {e}")))?;
    if reader.format() == Some(image::ImageFormat::Jpeg) && !has_jpeg_end(bytes) {
        // Decoders pad a cut-off JPEG with grey; refuse it instead (ITU T.81 B.2.1: EOI ends the file).
        return Err(Problem::unprocessable(format!(
            "{field}: truncated JPEG (no end-of-image marker)"
        )));
    }
    if reader.format().is_none() {
        return Err(Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "not-an-image",
            format!("{field}: not a PNG, JPEG or WebP image"),
        ));
    }
    // PNG declares its size in the first chunk (IHDR, ISO/IEC 15948 §11.2.2):
    // check it before the decoder looks for pixel data.
    let (w, h) = match png_ihdr_size(bytes) {
        Some(size) => size,
        None => reader.into_dimensions().map_err(|e| {
            Problem::unprocessable(format!("{field}: unreadable image header: {e}"))
        })?,
    };
    let pixels = u64::from(w) * u64::from(h);
    if pixels > max_pixels {
        return Err(Problem::too_large(format!(
            "{field}: {w}×{h} = {pixels} pixels exceeds the limit of {max_pixels}"
        )));
    }
    Ok(())
}

/// Width and height from a PNG's IHDR chunk, if `bytes` starts like a PNG.
fn png_ihdr_size(bytes: &[u8]) -> Option<(u32, u32)> {
    if bytes.len() < 24 || &bytes[..8] != b"\x89PNG\r\n\x1a\n" || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let w = u32::from_be_bytes(bytes[16..20].try_into().ok()?);
    let h = u32::from_be_bytes(bytes[20..24].try_into().ok()?);
    Some((w, h))
}

/// Whether a JPEG file ends with the EOI marker `FF D9` (trailing padding allowed).
fn has_jpeg_end(bytes: &[u8]) -> bool {
    let tail = &bytes[bytes.len().saturating_sub(4096)..];
    let trimmed_len = tail
        .iter()
        .rposition(|&b| b != 0 && b != b'\n' && b != b'\r')
        .map_or(0, |i| i + 1);
    tail[..trimmed_len].ends_with(&[0xff, 0xd9])
}

/// A `method` form value (`400` naming the allowed values otherwise).
pub fn parse_method(text: &str) -> ApiResult<EncodeMethod> {
    EncodeMethod::from_str(text.trim(), true).map_err(|_| {
        let allowed: Vec<String> = EncodeMethod::value_variants()
            .iter()
            .map(|m| m.to_string())
            .collect();
        Problem::bad_request(format!(
            "method {text:?}: expected one of {}",
            allowed.join(", ")
        ))
    })
}

/// A `texture_size` form value: 16 to [`MAX_TEXTURE_SIZE`] texels.
fn parse_texture_size(text: &str) -> ApiResult<u32> {
    text.trim()
        .parse::<u32>()
        .ok()
        .filter(|s| (16..=MAX_TEXTURE_SIZE).contains(s))
        .ok_or_else(|| {
            Problem::bad_request(format!(
                "texture_size {text:?}: expected a whole number from 16 to {MAX_TEXTURE_SIZE}"
            ))
        })
}

fn text(data: &[u8], limit: usize) -> String {
    String::from_utf8_lossy(data).chars().take(limit).collect()
}

/// The form fields of a multipart body, read under the body limit.
async fn read_fields(state: &Arc<AppState>, req: Request) -> ApiResult<Vec<(String, Bytes)>> {
    let mut mp = Multipart::from_request(req, state)
        .await
        .map_err(|e| Problem::bad_request(format!("multipart body: {e}")))?;
    let mut fields = Vec::new();
    while let Some(field) = mp.next_field().await.map_err(multipart_problem)? {
        let name = field.name().unwrap_or("").to_owned();
        fields.push((name, field.bytes().await.map_err(multipart_problem)?));
    }
    Ok(fields)
}

/// The photo-pair upload of a multipart body, validated.
pub async fn read_upload(state: &Arc<AppState>, req: Request) -> ApiResult<Upload> {
    let (mut front, mut profile) = (None, None);
    let mut up = Upload {
        front: Bytes::new(),
        profile: Bytes::new(),
        name: None,
        method: None,
        texture_size: None,
    };
    for (name, data) in read_fields(state, req).await? {
        match name.as_str() {
            "front" => front = Some(data),
            "profile" => profile = Some(data),
            "name" => up.name = Some(text(&data, 200)),
            "method" => up.method = Some(parse_method(&text(&data, 64))?),
            "texture_size" => up.texture_size = Some(parse_texture_size(&text(&data, 16))?),
            _ => {}
        }
    }
    up.front = front.ok_or_else(|| {
        Problem::unprocessable("multipart field `front` (frontal photo) is missing")
    })?;
    up.profile = profile.ok_or_else(|| {
        Problem::unprocessable("multipart field `profile` (profile photo) is missing")
    })?;
    let max = state.config.max_pixels;
    check_photo("front", &up.front, max)?;
    check_photo("profile", &up.profile, max)?;
    Ok(up)
}

fn multipart_problem(e: axum::extract::multipart::MultipartError) -> Problem {
    if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
        Problem::too_large(format!("upload too large: {}", e.body_text()))
    } else {
        Problem::bad_request(format!("multipart body: {}", e.body_text()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_parse_and_an_unknown_one_names_the_allowed_values() {
        assert_eq!(parse_method("thesis").unwrap(), EncodeMethod::Thesis);
        assert_eq!(parse_method(" Learned ").unwrap(), EncodeMethod::Learned);
        let p = parse_method("magic").unwrap_err();
        assert_eq!(p.status, 400);
        assert!(p.detail.contains("learned, thesis"), "{}", p.detail);
    }

    #[test]
    fn texture_sizes_outside_the_range_are_refused() {
        assert_eq!(parse_texture_size("256").unwrap(), 256);
        for bad in ["8", "4096", "big", "-1"] {
            assert_eq!(parse_texture_size(bad).unwrap_err().status, 400, "{bad}");
        }
    }
}
