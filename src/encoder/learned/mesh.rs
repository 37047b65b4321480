//! Face Mesh passes: the ROI from a detection (eyes level, side 1.5× the
//! larger box side) or from a previous pass's landmarks (rotation from
//! landmark 33 to 263, side 1.5× the larger side of the landmarks' bounding
//! box in that rotated frame), the 192² crop, the model call and the
//! back-projection of the 468 landmarks to photo pixels (z scaled like x).
//! Detection is in `detector.rs`, the crop sampling in `crop.rs`.

use image::RgbImage;

use super::crop::{crop, Roi};
use super::{runtime, FaceDetection, FaceMesh, LearnedError};

/// Side of the landmark model's input square.
pub(super) const INPUT: usize = 192;
/// Number of landmarks.
pub(super) const POINTS: usize = 468;
/// Subject's right eye, outer corner (image left in a frontal photo).
const RIGHT_EYE_OUTER: usize = 33;
/// Subject's left eye, outer corner.
const LEFT_EYE_OUTER: usize = 263;
/// ROI side over the face's extent.
const MARGIN: f64 = 1.5;

/// Rotation of the line from `a` to `b` (image y down).
fn roll(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[1] - a[1]).atan2(b[0] - a[0])
}

/// The ROI of a detection: centred on its box, turned so key points 0 and 1
/// (the eyes) are level, side 1.5× the larger box side.
pub(super) fn roi_from_detection(d: &FaceDetection) -> Roi {
    let f = |p: [f32; 2]| [f64::from(p[0]), f64::from(p[1])];
    Roi {
        center: f(d.center),
        size: f64::from(d.size[0].max(d.size[1])) * MARGIN,
        angle: roll(f(d.keypoints[0]), f(d.keypoints[1])),
    }
}

/// The ROI of a set of landmarks: turned by the 33 → 263 eye line, centred on
/// the middle of their bounding box in that turned frame, side 1.5× its
/// larger side.
pub(super) fn roi_from_points(points: &[[f32; 3]]) -> Result<Roi, LearnedError> {
    if points.len() != POINTS {
        return Err(LearnedError::BadRegion(format!(
            "a mesh of {} points, expected {POINTS}",
            points.len()
        )));
    }
    let xy: Vec<[f64; 2]> = points
        .iter()
        .map(|p| [f64::from(p[0]), f64::from(p[1])])
        .collect();
    let angle = roll(xy[RIGHT_EYE_OUTER], xy[LEFT_EYE_OUTER]);
    let n = xy.len() as f64;
    let mid = [
        xy.iter().map(|p| p[0]).sum::<f64>() / n,
        xy.iter().map(|p| p[1]).sum::<f64>() / n,
    ];
    // Rotate by −angle about the mean into the eye-level frame.
    let (s, c) = (-angle).sin_cos();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &xy {
        let (dx, dy) = (p[0] - mid[0], p[1] - mid[1]);
        let r = [dx * c - dy * s, dx * s + dy * c];
        for k in 0..2 {
            lo[k] = lo[k].min(r[k]);
            hi[k] = hi[k].max(r[k]);
        }
    }
    let m = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let (s, c) = angle.sin_cos();
    let roi = Roi {
        center: [mid[0] + m[0] * c - m[1] * s, mid[1] + m[0] * s + m[1] * c],
        size: (hi[0] - lo[0]).max(hi[1] - lo[1]) * MARGIN,
        angle,
    };
    if roi.is_valid() {
        Ok(roi)
    } else {
        Err(LearnedError::BadRegion(format!(
            "degenerate region {roi:?}"
        )))
    }
}

/// Crop-pixel landmarks (x, y, z) → photo pixels; z is scaled like x and y.
pub(super) fn back_project(raw: &[f32], roi: &Roi) -> Vec<[f32; 3]> {
    let n = INPUT as f64;
    let to_photo = roi.mapping(INPUT);
    raw.chunks_exact(3)
        .map(|p| {
            let q = to_photo([f64::from(p[0]), f64::from(p[1])]);
            let z = f64::from(p[2]) / n * roi.size;
            [q[0] as f32, q[1] as f32, z as f32]
        })
        .collect()
}

/// One Face Mesh pass on `roi`.
pub(super) fn pass(photo: &RgbImage, roi: &Roi) -> Result<FaceMesh, LearnedError> {
    if !roi.is_valid() {
        return Err(LearnedError::BadRegion(format!(
            "degenerate region {roi:?}"
        )));
    }
    let input = crop(photo, roi, INPUT);
    let [raw, logit] = runtime::run(&runtime::MESH, &input)?;
    let points = back_project(&raw, roi);
    let p = |k: usize| [f64::from(points[k][0]), f64::from(points[k][1])];
    let roll = roll(p(RIGHT_EYE_OUTER), p(LEFT_EYE_OUTER)) as f32;
    Ok(FaceMesh {
        points,
        face_score: 1.0 / (1.0 + (-logit[0].clamp(-100.0, 100.0)).exp()),
        roll,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 468 points: a `w`×`h` grid-ish cloud, eye corners at given places.
    fn cloud(w: f32, h: f32, eyes: [[f32; 2]; 2]) -> Vec<[f32; 3]> {
        let mut pts: Vec<[f32; 3]> = (0..POINTS)
            .map(|k| {
                let (i, j) = ((k % 18) as f32 / 17.0, (k / 18) as f32 / 25.0);
                [100.0 + i * w, 50.0 + j * h, 0.0]
            })
            .collect();
        pts[RIGHT_EYE_OUTER] = [eyes[0][0], eyes[0][1], 0.0];
        pts[LEFT_EYE_OUTER] = [eyes[1][0], eyes[1][1], 0.0];
        pts
    }

    #[test]
    fn roi_from_level_points_is_their_box_times_one_and_a_half() {
        let pts = cloud(200.0, 300.0, [[150.0, 150.0], [250.0, 150.0]]);
        let roi = roi_from_points(&pts).unwrap();
        assert!(roi.angle.abs() < 1e-12);
        assert!((roi.size - 450.0).abs() < 1e-4);
        assert!((roi.center[0] - 200.0).abs() < 1e-4);
        assert!((roi.center[1] - 200.0).abs() < 1e-4);
    }

    #[test]
    fn roi_from_points_follows_a_rotated_face() {
        let level = cloud(200.0, 300.0, [[150.0, 150.0], [250.0, 150.0]]);
        let a = 0.4f64;
        let (s, c) = a.sin_cos();
        let turn = |p: &[f32; 3]| {
            let (x, y) = (f64::from(p[0]) - 200.0, f64::from(p[1]) - 200.0);
            [
                (700.0 + x * c - y * s) as f32,
                (500.0 + x * s + y * c) as f32,
                0.0,
            ]
        };
        let turned: Vec<[f32; 3]> = level.iter().map(turn).collect();
        let roi = roi_from_points(&turned).unwrap();
        assert!((roi.angle - a).abs() < 1e-6);
        assert!((roi.size - 450.0).abs() < 1e-3);
        assert!((roi.center[0] - 700.0).abs() < 1e-3 && (roi.center[1] - 500.0).abs() < 1e-3);
    }

    #[test]
    fn roi_from_detection_levels_the_eyes() {
        let d = FaceDetection {
            score: 0.9,
            center: [400.0, 300.0],
            size: [200.0, 180.0],
            keypoints: [
                [350.0, 280.0],
                [450.0, 380.0],
                [400.0, 320.0],
                [400.0, 350.0],
                [300.0, 300.0],
                [500.0, 300.0],
            ],
        };
        let roi = roi_from_detection(&d);
        assert!((roi.angle - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
        assert_eq!(roi.size, 300.0);
        assert_eq!(roi.center, [400.0, 300.0]);
    }

    #[test]
    fn back_projection_inverts_the_crop_mapping() {
        let roi = Roi {
            center: [640.0, 512.0],
            size: 384.0,
            angle: -0.2,
        };
        let raw = [96.0, 96.0, 19.2, 0.5, 191.5, -9.6, 40.25, 10.0, 0.0];
        let back = back_project(&raw, &roi);
        assert!((back[0][0] - 640.0).abs() < 1e-3 && (back[0][1] - 512.0).abs() < 1e-3);
        // z: 19.2 of 192 crop px is a tenth of the side.
        assert!((back[0][2] - 38.4).abs() < 1e-4);
        assert!((back[1][2] + 19.2).abs() < 1e-4);
        for (p, q) in raw.chunks_exact(3).zip(&back) {
            let c = roi.to_crop([f64::from(q[0]), f64::from(q[1])], INPUT);
            assert!((c[0] - f64::from(p[0])).abs() < 1e-3, "{c:?} {p:?}");
            assert!((c[1] - f64::from(p[1])).abs() < 1e-3, "{c:?} {p:?}");
        }
    }

    #[test]
    fn bad_meshes_are_refused() {
        assert!(matches!(
            roi_from_points(&[[0.0; 3]; 10]),
            Err(LearnedError::BadRegion(_))
        ));
        let flat = vec![[5.0, 5.0, 0.0]; POINTS];
        assert!(roi_from_points(&flat).is_err());
    }
}
