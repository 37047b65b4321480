//! Frame encoders for the network and for files: raw RGBA, PNG and JPEG,
//! reusing one output buffer per encoder so steady-state encoding does not
//! grow memory.
//!
//! Choices (measured in render-anchors RESULTS.md §2 and again in this
//! project's `benches/render.rs`, see BENCHMARKS.md): PNG through the `png`
//! crate with `Compression::Fast` (fdeflate; 30× faster than the default
//! level for ~1.5× the bytes), JPEG through this crate's own baseline 4:2:0
//! encoder (`render::jpeg`), which codes the uniform background of a face
//! frame without colour conversion or DCT. It replaced the pure-Rust
//! `jpeg-encoder` crate (4:2:0, `simd` feature; itself 2× faster than the
//! `image` crate's encoder), which the render benchmark still measures beside
//! it; libjpeg-turbo would need a C dependency.

use super::jpeg::JpegEncoder;
use super::Frame;
use std::str::FromStr;

/// How a frame is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// The RGBA8 bytes as they are, rows top first.
    Raw,
    /// PNG, RGBA8, fast compression.
    Png,
    /// Baseline JPEG, 4:2:0, quality 1–100.
    Jpeg { quality: u8 },
}

impl ImageFormat {
    /// The format a file name's extension asks for (`.png`, `.jpg`/`.jpeg`
    /// at quality 90, `.rgba`/`.raw`).
    pub fn from_extension(path: &std::path::Path) -> Option<ImageFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(ImageFormat::Png),
            "jpg" | "jpeg" => Some(ImageFormat::Jpeg { quality: 90 }),
            "rgba" | "raw" => Some(ImageFormat::Raw),
            _ => None,
        }
    }

    /// MIME type of the encoded bytes.
    pub fn mime(&self) -> &'static str {
        match self {
            ImageFormat::Raw => "application/octet-stream",
            ImageFormat::Png => "image/png",
            ImageFormat::Jpeg { .. } => "image/jpeg",
        }
    }
}

/// `raw`, `png`, `jpeg`/`jpg` (quality 80) or `jpeg:Q`.
impl FromStr for ImageFormat {
    type Err = EncodeError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        let (name, quality) = match lower.split_once(':') {
            Some((n, q)) => (n, Some(q)),
            None => (lower.as_str(), None),
        };
        match (name, quality) {
            ("raw" | "rgba", None) => Ok(ImageFormat::Raw),
            ("png", None) => Ok(ImageFormat::Png),
            ("jpeg" | "jpg", None) => Ok(ImageFormat::Jpeg { quality: 80 }),
            ("jpeg" | "jpg", Some(q)) => match q.parse::<u8>() {
                Ok(q) if (1..=100).contains(&q) => Ok(ImageFormat::Jpeg { quality: q }),
                _ => Err(EncodeError::Quality(q.to_string())),
            },
            _ => Err(EncodeError::UnknownFormat(s.to_string())),
        }
    }
}

/// Why a frame could not be encoded.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error("unknown image format {0:?} (expected raw, png, jpeg or jpeg:QUALITY)")]
    UnknownFormat(String),
    #[error("JPEG quality {0:?} is not a number from 1 to 100")]
    Quality(String),
    #[error("frame is {width}x{height} but holds {got} bytes (expected {expected})")]
    FrameSize {
        width: u32,
        height: u32,
        expected: usize,
        got: usize,
    },
    #[error("frame {width}x{height} is too large for {format}")]
    TooLarge {
        width: u32,
        height: u32,
        format: &'static str,
    },
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
    #[error(transparent)]
    Jpeg(#[from] super::jpeg::JpegError),
}

/// Encodes frames into a buffer it keeps between calls.
#[derive(Debug, Default)]
pub struct FrameEncoder {
    out: Vec<u8>,
    jpeg: JpegEncoder,
}

impl FrameEncoder {
    pub fn new() -> FrameEncoder {
        FrameEncoder::default()
    }

    /// Encodes `frame`; the bytes stay valid until the next call. Their length
    /// is the encoded size.
    pub fn encode(&mut self, frame: &Frame, format: ImageFormat) -> Result<&[u8], EncodeError> {
        let expected = frame.width as usize * frame.height as usize * 4;
        if frame.rgba.len() != expected {
            return Err(EncodeError::FrameSize {
                width: frame.width,
                height: frame.height,
                expected,
                got: frame.rgba.len(),
            });
        }
        self.out.clear();
        match format {
            ImageFormat::Raw => self.out.extend_from_slice(&frame.rgba),
            ImageFormat::Png => {
                let mut enc = png::Encoder::new(&mut self.out, frame.width, frame.height);
                enc.set_color(png::ColorType::Rgba);
                enc.set_depth(png::BitDepth::Eight);
                enc.set_compression(png::Compression::Fast);
                let mut writer = enc.write_header()?;
                writer.write_image_data(&frame.rgba)?;
                writer.finish()?;
            }
            ImageFormat::Jpeg { quality } => {
                let (w, h) = match (u16::try_from(frame.width), u16::try_from(frame.height)) {
                    (Ok(w), Ok(h)) if w > 0 && h > 0 => (w, h),
                    _ => {
                        return Err(EncodeError::TooLarge {
                            width: frame.width,
                            height: frame.height,
                            format: "JPEG",
                        })
                    }
                };
                self.jpeg
                    .encode(&frame.rgba, w, h, quality.clamp(1, 100), &mut self.out)?;
            }
        }
        Ok(&self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32) -> Frame {
        let mut rgba = Vec::new();
        for y in 0..h {
            for x in 0..w {
                rgba.extend_from_slice(&[(x * 4) as u8, (y * 4) as u8, 128, 255]);
            }
        }
        Frame {
            width: w,
            height: h,
            rgba,
        }
    }

    #[test]
    fn png_and_jpeg_decode_back_to_the_frame() {
        let f = gradient(40, 24);
        let mut enc = FrameEncoder::new();
        let png = enc.encode(&f, ImageFormat::Png).unwrap().to_vec();
        let back = image::load_from_memory(&png).unwrap().to_rgba8();
        assert_eq!(back.as_raw(), &f.rgba);
        let jpg = enc
            .encode(&f, ImageFormat::Jpeg { quality: 95 })
            .unwrap()
            .to_vec();
        let back = image::load_from_memory(&jpg).unwrap().to_rgba8();
        assert_eq!((back.width(), back.height()), (40, 24));
        let err: f64 = back
            .as_raw()
            .iter()
            .zip(&f.rgba)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum::<f64>()
            / f.rgba.len() as f64;
        assert!(err < 3.0, "mean error {err}");
        assert_eq!(enc.encode(&f, ImageFormat::Raw).unwrap(), &f.rgba[..]);
    }

    #[test]
    fn bad_frames_and_formats_are_errors() {
        let mut f = gradient(4, 4);
        f.rgba.pop();
        assert!(matches!(
            FrameEncoder::new().encode(&f, ImageFormat::Png),
            Err(EncodeError::FrameSize { .. })
        ));
        assert_eq!(
            "jpeg:70".parse::<ImageFormat>().unwrap(),
            ImageFormat::Jpeg { quality: 70 }
        );
        assert!("jpeg:0".parse::<ImageFormat>().is_err());
        assert!("gif".parse::<ImageFormat>().is_err());
        let big = Frame {
            width: 70_000,
            height: 1,
            rgba: vec![0; 280_000],
        };
        assert!(matches!(
            FrameEncoder::new().encode(&big, ImageFormat::Jpeg { quality: 80 }),
            Err(EncodeError::TooLarge { .. })
        ));
    }
}
