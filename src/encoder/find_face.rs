//! Finding the one face of a photo with the learned detector, and the
//! refusals that come before any point is placed: no face, several faces,
//! a photo lying on its side or upside down, a face too small to measure.
//!
//! Small faces: when the whole photo shows none, the detector is run again
//! on overlapping tiles (2 × 2, then 3 × 3), so a face covering a sixth of a
//! large photo is still found. It also measures how far the head is turned
//! from the detector's key points ([`yaw_of`]). It places no feature point.

use image::RgbImage;

use super::intake::View;
use super::learned::{self, FaceDetection};
use super::types::{EncodeError, Refusal};

/// A second face at least this large (relative to the first's box side)
/// counts as another person in the photo.
const OTHER_FACE_SIZE: f32 = 0.5;
/// … and with at least this detector score.
const OTHER_FACE_SCORE: f32 = 0.6;

/// Detector key points (BlazeFace): the subject's right eye, left eye, nose
/// tip, mouth, right ear tragion, left ear tragion.
pub const RIGHT_EYE: usize = 0;
pub const LEFT_EYE: usize = 1;
pub const NOSE: usize = 2;
pub const RIGHT_EAR: usize = 4;
pub const LEFT_EAR: usize = 5;

fn refused(r: Refusal) -> EncodeError {
    EncodeError::Refused(r)
}

/// A failure of the model itself, as the view's no-face error with its cause.
pub fn model_error(view: View, e: learned::LearnedError) -> EncodeError {
    EncodeError::NoFace {
        view,
        reason: format!("the face model failed: {e}"),
    }
}

/// The photo's one face, or the refusal that says why there is none.
pub fn find_face(photo: &RgbImage, view: View) -> Result<FaceDetection, EncodeError> {
    let faces = detect_any_scale(photo).map_err(|e| model_error(view, e))?;
    let Some(best) = faces.first().cloned() else {
        return Err(refused(
            if lies_rotated(photo).map_err(|e| model_error(view, e))? {
                Refusal::NotUpright { view }
            } else {
                Refusal::NoFace { view }
            },
        ));
    };
    let side = best.size[0].max(best.size[1]);
    let others = faces[1..]
        .iter()
        .filter(|f| {
            f.score >= OTHER_FACE_SCORE && f.size[0].max(f.size[1]) >= OTHER_FACE_SIZE * side
        })
        .count();
    if best.score >= OTHER_FACE_SCORE && others > 0 {
        return Err(refused(Refusal::SeveralFaces {
            view,
            count: others + 1,
        }));
    }
    refined(photo, best).map_err(|e| model_error(view, e))
}

/// A face this small (box side over the photo's longer side) is detected
/// again in a crop around it, where it fills the detector's input better
/// and its key points come out sharper.
const SMALL_FACE: f32 = 0.3;

fn refined(photo: &RgbImage, face: FaceDetection) -> Result<FaceDetection, learned::LearnedError> {
    let (w, h) = photo.dimensions();
    let side = face.size[0].max(face.size[1]);
    if side >= SMALL_FACE * w.max(h) as f32 {
        return Ok(face);
    }
    let crop_side = (side / SMALL_FACE).round() as u32;
    let x0 = ((face.center[0] - crop_side as f32 / 2.0).round().max(0.0) as u32).min(w - 1);
    let y0 = ((face.center[1] - crop_side as f32 / 2.0).round().max(0.0) as u32).min(h - 1);
    let (cw, ch) = (crop_side.min(w - x0), crop_side.min(h - y0));
    let crop = image::imageops::crop_imm(photo, x0, y0, cw, ch).to_image();
    let again = learned::detect_faces(&crop)?.into_iter().map(|mut f| {
        shift(&mut f, x0 as f32, y0 as f32);
        f
    });
    let near = again
        .filter(|f| (f.center[0] - face.center[0]).hypot(f.center[1] - face.center[1]) < 0.5 * side)
        .max_by(|a, b| a.score.total_cmp(&b.score));
    Ok(near.unwrap_or(face))
}

/// Detections on the whole photo, else on 2 × 2, else on 3 × 3 overlapping
/// tiles, merged (a face found in two tiles counts once).
fn detect_any_scale(photo: &RgbImage) -> Result<Vec<FaceDetection>, learned::LearnedError> {
    let faces = learned::detect_faces(photo)?;
    if !faces.is_empty() {
        return Ok(faces);
    }
    for (n, frac) in [(2u32, 0.6f32), (3, 0.42)] {
        let (w, h) = photo.dimensions();
        let side = ((w.max(h) as f32) * frac).round() as u32;
        let (tw, th) = (side.min(w), side.min(h));
        let mut found: Vec<FaceDetection> = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let x0 = ((w - tw) as f32 * i as f32 / (n - 1) as f32).round() as u32;
                let y0 = ((h - th) as f32 * j as f32 / (n - 1) as f32).round() as u32;
                let tile = image::imageops::crop_imm(photo, x0, y0, tw, th).to_image();
                for mut f in learned::detect_faces(&tile)? {
                    shift(&mut f, x0 as f32, y0 as f32);
                    merge(&mut found, f);
                }
            }
        }
        if !found.is_empty() {
            found.sort_by(|a, b| b.score.total_cmp(&a.score));
            return Ok(found);
        }
    }
    Ok(Vec::new())
}

fn shift(f: &mut FaceDetection, dx: f32, dy: f32) {
    f.center[0] += dx;
    f.center[1] += dy;
    for k in &mut f.keypoints {
        k[0] += dx;
        k[1] += dy;
    }
}

/// Adds `f` unless a detection of the same face (centres closer than half a
/// box) is already there; keeps the better-scored one.
fn merge(found: &mut Vec<FaceDetection>, f: FaceDetection) {
    let side = f.size[0].max(f.size[1]);
    if let Some(g) = found
        .iter_mut()
        .find(|g| (g.center[0] - f.center[0]).hypot(g.center[1] - f.center[1]) < 0.5 * side)
    {
        if f.score > g.score {
            *g = f;
        }
    } else {
        found.push(f);
    }
}

/// True when the photo turned by 90°, 180° or 270° shows a face.
fn lies_rotated(photo: &RgbImage) -> Result<bool, learned::LearnedError> {
    for turned in [
        image::imageops::rotate90(photo),
        image::imageops::rotate180(photo),
        image::imageops::rotate270(photo),
    ] {
        if !learned::detect_faces(&turned)?.is_empty() {
            return Ok(true);
        }
    }
    Ok(false)
}

/// How far the head is turned, from the detector's key points: the nose's
/// offset from the midpoint of the two ear points, over the box side. About
/// 0 for a frontal view (London set: |yaw| ≤ 0.13), 0.4–0.6 for a
/// three-quarter view and 0.7–0.9 for a profile; positive when the face
/// points to the image's right.
pub fn yaw_of(face: &FaceDetection) -> f32 {
    let k = &face.keypoints;
    let mid = 0.5 * (k[RIGHT_EAR][0] + k[LEFT_EAR][0]);
    (k[NOSE][0] - mid) / face.size[0].max(face.size[1]).max(1.0)
}

/// [`yaw_of`] as an approximate angle in degrees (a profile, 0.82, is 90°).
pub fn yaw_degrees(yaw: f32) -> f32 {
    (yaw.abs() / 0.82).min(1.0).asin().to_degrees()
}

/// The tilt of the eye line in degrees (image y down; 0 = level).
pub fn eye_roll_degrees(face: &FaceDetection) -> f32 {
    let k = &face.keypoints;
    (k[LEFT_EYE][1] - k[RIGHT_EYE][1])
        .atan2(k[LEFT_EYE][0] - k[RIGHT_EYE][0])
        .to_degrees()
}

/// The detection of the same face in the horizontally mirrored photo.
pub fn mirrored(face: &FaceDetection, width: u32) -> FaceDetection {
    let w = width as f32;
    let mut out = face.clone();
    out.center[0] = w - face.center[0];
    for (k, src) in [(0, 1), (1, 0), (2, 2), (3, 3), (4, 5), (5, 4)] {
        out.keypoints[k] = [w - face.keypoints[src][0], face.keypoints[src][1]];
    }
    out
}
