//! The profile view by the learned method: the detector finds the one face
//! and tells which way it looks (a left-facing profile is mirrored, never
//! refused) and whether it is a profile at all; the thesis' silhouette
//! analysis ([`super::profile`]) then runs in a window around the detected
//! face, set upright and at the size of a London studio photo, so framing,
//! photo size and tilt do not change what it sees. Its nose tip is checked
//! against the detector's. It does not look at the frontal photo (the pair's
//! heights are compared in [`super::checks`]).

use std::borrow::Cow;

use image::RgbImage;

use super::find_face::{self, find_face, NOSE, RIGHT_EAR};
use super::intake::View;
use super::learned::FaceDetection;
use super::profile;
use super::segment::{self, Mask};
use super::types::{EncodeError, EncodeOptions, Refusal, ViewPoints};
use super::window::{column_median, Window, WorkMap};

/// A profile photo whose head is turned less than this
/// ([`find_face::yaw_of`]) is refused (London profiles: ≥ 0.73; three-quarter
/// views ≤ 0.61).
const MIN_YAW: f32 = 0.65;
/// Mean angle (degrees, image y down) of the line from the visible ear's
/// tragion to the nose tip in the 6 profile-tuning people (the first six of
/// `london_frll`; the other six are only measured on); its spread there is
/// 5.5°.
const EAR_NOSE_ANGLE: f32 = 6.3;
/// A tilt of the ear–nose line this far (degrees) from its mean is taken
/// for a tilted photo and set upright; within it, people's own head pitch
/// varies and the photo is used as it is.
const TILT_DEADZONE: f32 = 12.0;
/// Window framing: side over the detector box side, and the window centre's
/// offset from the box centre in box sides (the London studio framing, mean
/// of the six profile-tuning people).
const WINDOW_SIDE: f32 = 3.07;
const WINDOW_OFFSET: [f32; 2] = [-0.365, -0.116];
/// A window reaching past the photo's side by more than this fraction of
/// its side is a tightly framed head (London studio photos: under 2 %).
const TIGHT_FRAME: f32 = 0.05;
/// The silhouette's nose tip must lie within this many box sides of the
/// detector's nose point.
const NOSE_GATE: f32 = 0.25;

/// What the learned method found in a profile photo.
pub struct ProfileView {
    /// Points in the right-facing photo (the mirrored one when `mirrored`).
    pub points: ViewPoints,
    pub mirrored: bool,
    pub sharpness: f32,
    /// Cheek chromaticity (r, g per cent) between eye, ear and mouth.
    pub skin: Option<[f32; 2]>,
    /// The head mask in the window, and the window, for later snapping of
    /// outline points.
    pub fg: Mask,
    pub map: WorkMap,
    pub detection: FaceDetection,
}

/// Finds the profile points, or refuses the photo.
pub fn analyse(photo: &RgbImage, opts: &EncodeOptions) -> Result<ProfileView, EncodeError> {
    let face = find_face(photo, View::Profile)?;
    let yaw = find_face::yaw_of(&face);
    if yaw.abs() < MIN_YAW {
        return Err(EncodeError::Refused(Refusal::ProfileIsFrontal {
            degrees: find_face::yaw_degrees(yaw),
        }));
    }
    let sharpness = super::sharpness::check(photo, &face, View::Profile)?;
    let mirrored = yaw < 0.0;
    let (img, face) = if mirrored {
        (
            Cow::Owned(image::imageops::flip_horizontal(photo)),
            find_face::mirrored(&face, photo.width()),
        )
    } else {
        (Cow::Borrowed(photo), face)
    };
    let win = window(&face, opts);
    // A tightly framed head (the window reaches well past the photo's left
    // or right edge): in front of a right-facing profile is background, and
    // its colour fills the window beside the photo. With the usual margin
    // the photo's edge is repeated, as a wider shot would go on.
    let reach = 0.5 * win.side - (win.center[0].min(img.width() as f32 - win.center[0]));
    let background = (reach > TIGHT_FRAME * win.side).then(|| column_median(&img, img.width() - 1));
    let work = win.work_image_with(&img, background);
    let bg = segment::background(&work.rgb, 0.95);
    let fg = segment::foreground(&bg);
    let skin = segment::skin(&work.rgb, &fg);
    let found = profile::locate(&work.gray, &fg, &skin, opts.refine).map_err(|reason| {
        EncodeError::NoFace {
            view: View::Profile,
            reason,
        }
    })?;
    let mut points = ViewPoints::new(img.width(), img.height(), View::Profile);
    for (id, (p, c)) in found {
        points.set(id, win.to_photo(p), c);
    }
    check_nose(&points, &face)?;
    let k = &face.keypoints;
    let cheek = [
        (k[0][0] + k[RIGHT_EAR][0] + k[3][0]) / 3.0,
        (k[0][1] + k[RIGHT_EAR][1] + k[3][1]) / 3.0,
    ];
    let skin = super::sharpness::chroma(&img, &[cheek], 0.05 * face.size[0].max(face.size[1]));
    Ok(ProfileView {
        points,
        mirrored,
        sharpness,
        skin,
        fg,
        map: WorkMap::Window(win),
        detection: face,
    })
}

/// The analysis window around a right-facing detected profile.
fn window(face: &FaceDetection, opts: &EncodeOptions) -> Window {
    let side = face.size[0].max(face.size[1]);
    let k = &face.keypoints;
    let tilt = (k[NOSE][1] - k[RIGHT_EAR][1])
        .atan2(k[NOSE][0] - k[RIGHT_EAR][0])
        .to_degrees()
        - EAR_NOSE_ANGLE;
    let angle = if tilt.abs() > TILT_DEADZONE {
        tilt.to_radians()
    } else {
        0.0
    };
    let (c, s) = (angle.cos(), angle.sin());
    let (ox, oy) = (WINDOW_OFFSET[0] * side, WINDOW_OFFSET[1] * side);
    Window {
        center: [
            face.center[0] + c * ox - s * oy,
            face.center[1] + s * ox + c * oy,
        ],
        side: WINDOW_SIDE * side,
        angle,
        size: (opts.working_size as f32 * 675.0 / 700.0).round().max(64.0) as u32,
    }
}

/// Refuses a silhouette analysis whose nose tip is far from the detector's.
fn check_nose(points: &ViewPoints, face: &FaceDetection) -> Result<(), EncodeError> {
    let side = face.size[0].max(face.size[1]);
    let nose = face.keypoints[NOSE];
    match points.get(mimic_proto::FeatureId::of(9, 3)) {
        Some(p) if (p[0] - nose[0]).hypot(p[1] - nose[1]) <= NOSE_GATE * side => Ok(()),
        _ => Err(EncodeError::Refused(Refusal::Implausible {
            view: View::Profile,
            detail: "the face's outline was not found where the face is".into(),
        })),
    }
}
