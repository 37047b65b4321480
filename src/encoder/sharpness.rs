//! How sharp a face is, and its skin tone: the mean luminance gradient inside the detected
//! face box, at the photo's own resolution, over the spread of luminance
//! there (so lighting and contrast cancel out). A heavily blurred photo
//! makes a smeared texture and unreliable points, so it is refused
//! ([`super::learned_front`], [`super::learned_profile`]); small but sharp
//! faces are not. Also samples the skin's chroma, which the pair check
//! compares between the photos ([`super::checks`]). It judges nothing.

use image::RgbImage;

use super::learned::FaceDetection;
use super::numeric::median;

/// Below this the photo is refused as blurred, frontal and profile (set on
/// the 12 tuning people's photos and blurred copies: studio frontals score
/// 0.26–0.47 and 0.16–0.22 blurred by σ = 2 px, 0.08–0.11 by σ = 12 px;
/// profiles, with more smooth background in the box, 0.22–0.43, 0.10–0.14
/// and 0.06–0.08).
pub const MIN_SHARPNESS: [f32; 2] = [0.12, 0.06];

/// The photo's sharpness, or the refusal for a blurred one.
pub fn check(
    photo: &RgbImage,
    face: &FaceDetection,
    view: super::intake::View,
) -> Result<f32, super::EncodeError> {
    let s = sharpness(photo, face);
    let min = MIN_SHARPNESS[usize::from(view == super::intake::View::Profile)];
    if s < min {
        return Err(super::EncodeError::Refused(super::Refusal::Blurred {
            view,
            sharpness: s,
            min,
        }));
    }
    Ok(s)
}

/// Gradient-over-spread ratio of the face box (larger is sharper).
pub fn sharpness(photo: &RgbImage, face: &FaceDetection) -> f32 {
    let (w, h) = (photo.width() as i64, photo.height() as i64);
    let half = 0.4 * face.size[0].max(face.size[1]);
    let x0 = ((face.center[0] - half).floor() as i64).clamp(1, w - 2);
    let x1 = ((face.center[0] + half).ceil() as i64).clamp(1, w - 2);
    let y0 = ((face.center[1] - half).floor() as i64).clamp(1, h - 2);
    let y1 = ((face.center[1] + half).ceil() as i64).clamp(1, h - 2);
    if x1 <= x0 || y1 <= y0 {
        return 0.0;
    }
    let luma = |x: i64, y: i64| {
        let p = photo.get_pixel(x as u32, y as u32).0;
        0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])
    };
    let (mut grad, mut sum, mut sum2, mut n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for y in y0..y1 {
        for x in x0..x1 {
            let v = f64::from(luma(x, y));
            let gx = f64::from(luma(x + 1, y) - luma(x - 1, y));
            let gy = f64::from(luma(x, y + 1) - luma(x, y - 1));
            grad += gx.abs() + gy.abs();
            sum += v;
            sum2 += v * v;
            n += 1.0;
        }
    }
    let var = (sum2 / n - (sum / n).powi(2)).max(1e-6);
    (grad / n / var.sqrt()) as f32
}

/// Median chromaticity (r and g of r + g + b, in per cent) of the squares of
/// half side `r` around `centres`: a skin-tone sample that the light's
/// brightness leaves unchanged. `None` when most of the pixels are clipped
/// (over- or under-exposed skin has no reliable ratio).
pub fn chroma(photo: &RgbImage, centres: &[[f32; 2]], r: f32) -> Option<[f32; 2]> {
    let (w, h) = (photo.width() as i64, photo.height() as i64);
    let (mut cb, mut cr) = (Vec::new(), Vec::new());
    let mut seen = 0usize;
    for c in centres {
        let x0 = ((c[0] - r) as i64).clamp(0, w - 1);
        let x1 = ((c[0] + r) as i64).clamp(0, w - 1);
        let y0 = ((c[1] - r) as i64).clamp(0, h - 1);
        let y1 = ((c[1] + r) as i64).clamp(0, h - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let [r8, g8, b8] = photo.get_pixel(x as u32, y as u32).0;
                seen += 1;
                if r8.max(g8).max(b8) >= 250 || r8.min(g8).min(b8) <= 5 {
                    continue; // clipped: its ratios are not the skin's
                }
                let (r, g, b) = (f32::from(r8), f32::from(g8), f32::from(b8));
                let sum = (r + g + b).max(1.0);
                cb.push(100.0 * r / sum);
                cr.push(100.0 * g / sum);
            }
        }
    }
    if cb.len() * 2 < seen || cb.is_empty() {
        return None;
    }
    Some([median(&mut cb), median(&mut cr)])
}
