//! The frontal view by the learned method: the detector finds the one face
//! (or the photo is refused, see [`super::find_face`]), Face Mesh places 468
//! landmarks — averaged with those of the mirrored photo, which cancels the
//! model's left/right bias — and [`super::mesh_fdp`] turns them into FDP
//! points. The hairline, skull top and ears, which the mesh does not reach,
//! are measured in the image by the thesis' own analysis seeded with the
//! mesh's pupils ([`super::frontal::head_outline`]) and checked against the
//! mesh's estimate of them. It does not handle the profile.

use std::collections::BTreeMap;

use image::RgbImage;
use mimic_proto::FeatureId;

use super::find_face::{self, find_face};
use super::intake::View;
use super::learned::{self, FaceDetection};
use super::mesh_fdp;
use super::segment;
use super::types::{EncodeError, EncodeOptions, Refusal, ViewPoints};
use super::window::Window;

/// A frontal photo whose head is turned more than this ([`find_face::yaw_of`])
/// is refused (London frontals: ≤ 0.13; three-quarter views: ≥ 0.41).
const MAX_YAW: f32 = 0.3;
/// A frontal photo whose eye line tilts more than this (degrees) is lying
/// on its side.
const MAX_ROLL: f32 = 50.0;
/// Below this face-presence score the mesh is not on a face.
pub const MIN_FACE_SCORE: f32 = 0.5;
/// Smallest distance between the outer eye corners, in photo pixels.
pub const MIN_EYE_SPAN: f32 = 40.0;
/// An image measurement of a hairline, skull-top or ear point farther than
/// this from the mesh's estimate (pupil distances) is taken for a failure.
const OUTLINE_GATE: f32 = 0.15;

/// The points the mesh reaches only by extrapolation: placed with low
/// confidence.
const OUTLINE: [FeatureId; 8] = [
    FeatureId::of(11, 1),
    FeatureId::of(11, 2),
    FeatureId::of(11, 3),
    FeatureId::of(11, 4),
    FeatureId::of(10, 1),
    FeatureId::of(10, 2),
    FeatureId::of(10, 5),
    FeatureId::of(10, 6),
];

/// The outline points also measured in the image (ears on the skin
/// outline, skull top on the head's silhouette): on the tuning set the
/// average of measurement and mesh beats the mesh alone for these, while for
/// the hairline (11.1–11.3) the mesh alone is better (BENCHMARKS.md).
const MEASURED: [FeatureId; 5] = [
    FeatureId::of(11, 4),
    FeatureId::of(10, 1),
    FeatureId::of(10, 2),
    FeatureId::of(10, 5),
    FeatureId::of(10, 6),
];

/// Points on the face's soft outline (jaw, cheeks): placed by the mesh with
/// less certainty than eyes, brows, nose and lips.
const SOFT: [FeatureId; 6] = [
    FeatureId::of(2, 11),
    FeatureId::of(2, 12),
    FeatureId::of(2, 13),
    FeatureId::of(2, 14),
    FeatureId::of(5, 3),
    FeatureId::of(5, 4),
];

/// What the learned method found in a frontal photo.
pub struct FrontView {
    pub points: ViewPoints,
    /// The landmarks (photo pixels, pixel centres at whole numbers like every
    /// point of the encoder), mirror-averaged.
    pub mesh: Vec<[f32; 3]>,
    /// The lower of the two passes' face-presence scores.
    pub face_score: f32,
    pub sharpness: f32,
    /// Cheek chromaticity (r, g per cent).
    pub skin: Option<[f32; 2]>,
    pub detection: FaceDetection,
}

/// Finds the frontal points, or refuses the photo.
pub fn analyse(photo: &RgbImage, opts: &EncodeOptions) -> Result<FrontView, EncodeError> {
    let face = find_face(photo, View::Front)?;
    let yaw = find_face::yaw_of(&face);
    if yaw.abs() > MAX_YAW {
        return Err(EncodeError::Refused(Refusal::FrontalIsProfile {
            degrees: find_face::yaw_degrees(yaw),
        }));
    }
    if find_face::eye_roll_degrees(&face).abs() > MAX_ROLL {
        return Err(EncodeError::Refused(Refusal::NotUpright {
            view: View::Front,
        }));
    }
    let sharpness = super::sharpness::check(photo, &face, View::Front)?;
    let (mesh, face_score) = mirror_averaged_mesh(photo, &face)?;
    if face_score < MIN_FACE_SCORE {
        return Err(EncodeError::Refused(Refusal::NoFace { view: View::Front }));
    }
    // The detector can label an upside-down face's key points as if it were
    // upright; the mesh's forehead-to-chin axis tells.
    if tilt_degrees(&mesh).abs() > MAX_ROLL {
        return Err(EncodeError::Refused(Refusal::NotUpright {
            view: View::Front,
        }));
    }
    let span = dist(mesh[33], mesh[263]);
    if span < MIN_EYE_SPAN {
        return Err(EncodeError::Refused(Refusal::FaceTooSmall {
            view: View::Front,
            pixels: span,
            min: MIN_EYE_SPAN,
        }));
    }
    let mut points = ViewPoints::new(photo.width(), photo.height(), View::Front);
    let found = mesh_fdp::fdp_points(&mesh);
    for (id, p) in &found {
        let c = if OUTLINE.contains(id) {
            0.4
        } else if SOFT.contains(id) {
            0.6
        } else {
            0.9
        };
        points.set(*id, *p, c * face_score);
    }
    measure_outline(photo, opts, &found, &mut points);
    if looks_upside_down(photo, &face, &points)? {
        return Err(EncodeError::Refused(Refusal::NotUpright {
            view: View::Front,
        }));
    }
    let cheeks = [[mesh[50][0], mesh[50][1]], [mesh[280][0], mesh[280][1]]];
    let skin = super::sharpness::chroma(photo, &cheeks, 0.08 * span);
    Ok(FrontView {
        points,
        mesh,
        face_score,
        sharpness,
        skin,
        detection: face,
    })
}

/// An upside-down face can be found, and meshed, as if it were upright, but
/// its points then fit no face shape: for such a result, a face found with
/// a better score in the photo turned by 180° tells.
fn looks_upside_down(
    photo: &RgbImage,
    face: &FaceDetection,
    points: &ViewPoints,
) -> Result<bool, EncodeError> {
    let residual = super::shape_check::residual(View::Front, &points.points);
    if residual.is_none_or(|r| r < super::checks::RESIDUAL_OK[0]) {
        return Ok(false);
    }
    let turned = image::imageops::rotate180(photo);
    let best = learned::detect_faces(&turned)
        .map_err(|e| find_face::model_error(View::Front, e))?
        .first()
        .map_or(0.0, |f| f.score);
    Ok(best > face.score)
}

/// The angle (degrees) between the mesh's forehead-to-chin axis (landmarks
/// 10 → 152) and the photo's downward direction.
fn tilt_degrees(mesh: &[[f32; 3]]) -> f32 {
    let (dx, dy) = (mesh[152][0] - mesh[10][0], mesh[152][1] - mesh[10][1]);
    dx.atan2(dy).to_degrees()
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Face Mesh on the photo and on its mirror image, averaged.
fn mirror_averaged_mesh(
    photo: &RgbImage,
    face: &FaceDetection,
) -> Result<(Vec<[f32; 3]>, f32), EncodeError> {
    let direct =
        learned::face_mesh(photo, face).map_err(|e| find_face::model_error(View::Front, e))?;
    let flipped = image::imageops::flip_horizontal(photo);
    let mirror = learned::face_mesh(&flipped, &find_face::mirrored(face, photo.width()))
        .map_err(|e| find_face::model_error(View::Front, e))?;
    let back = mesh_fdp::unmirror(&mirror.points, photo.width());
    // The models' coordinates put pixel i's centre at i + 0.5; the encoder's
    // points put it at i.
    let mesh = mesh_fdp::average(&direct.points, &back)
        .into_iter()
        .map(|p| [p[0] - 0.5, p[1] - 0.5, p[2]])
        .collect();
    Ok((mesh, direct.face_score.min(mirror.face_score)))
}

/// The window the head's outline is measured in: the face at the size and
/// place of a London studio photo reduced to 675 px (pupil distance ≈ 105
/// working pixels), so the thesis analysis sees what it was made for.
fn outline_window(pupils: ([f32; 2], [f32; 2]), opts: &EncodeOptions) -> Window {
    let (a, b) = pupils;
    let ipd = (b[0] - a[0]).hypot(b[1] - a[1]);
    Window {
        center: [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]) + 0.2 * ipd],
        side: 6.43 * ipd,
        angle: 0.0,
        size: (opts.working_size as f32 * 675.0 / 700.0).round().max(64.0) as u32,
    }
}

/// Hairline, skull top and ears: the image measurement where it agrees with
/// the mesh's estimate (averaged with it), else the mesh's estimate.
fn measure_outline(
    photo: &RgbImage,
    opts: &EncodeOptions,
    from_mesh: &BTreeMap<FeatureId, [f32; 2]>,
    points: &mut ViewPoints,
) {
    let (Some(&pr), Some(&pl)) = (
        from_mesh.get(&FeatureId::of(3, 5)),
        from_mesh.get(&FeatureId::of(3, 6)),
    ) else {
        return;
    };
    let ipd = (pr[0] - pl[0]).hypot(pr[1] - pl[1]);
    let win = outline_window((pl, pr), opts);
    let work = win.work_image(photo);
    let bg = segment::background(&work.rgb, 0.6);
    let fg = segment::foreground(&bg);
    let skin = segment::skin(&work.rgb, &fg);
    let measured = super::frontal::head_outline(
        &work.gray,
        &work.rgb,
        &fg,
        &skin,
        win.to_work(pl),
        win.to_work(pr),
    );
    for id in MEASURED {
        let (Some(&(q, conf)), Some(&prior)) = (measured.get(&id), from_mesh.get(&id)) else {
            continue;
        };
        let q = win.to_photo(q);
        if conf >= 0.35 && (q[0] - prior[0]).hypot(q[1] - prior[1]) < OUTLINE_GATE * ipd {
            let c = points.confidence.get(&id).copied().unwrap_or(0.4);
            points.set(
                id,
                [0.5 * (q[0] + prior[0]), 0.5 * (q[1] + prior[1])],
                (c * 1.5).min(0.7),
            );
        }
    }
}
