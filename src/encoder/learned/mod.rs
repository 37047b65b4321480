//! The learned face-landmark runtime, in-process: a face detector and a
//! 468-point face mesh run with tract on the CPU. It finds faces and their
//! landmarks in photo pixels; it does not map them to FDP feature points,
//! judge plausibility or decode images (see the callers in [`super`]).
//!
//! # Models
//! Both are Google's MediaPipe models, embedded in the binary from `models/`
//! (converted unchanged in their weights from TFLite to ONNX; see
//! `models/README.md`). They are **Apache-2.0**, Copyright Google LLC, not
//! Mimic's work: `models/NOTICE` and `models/LICENSE-Apache-2.0.txt` must go
//! with any binary that embeds them.
//! - BlazeFace short range (`face_detection_short_range.onnx`): a 128×128 RGB
//!   input in −1..1, 896 SSD anchors, per anchor a box and six key points.
//! - Face Mesh (`face_landmark.onnx`): a 192×192 RGB crop in 0..1, 468
//!   landmarks (x, y, z) in crop pixels and a face-presence logit.
//!
//! Each is parsed and optimised once per process, on first use or by
//! [`prepare`]; the plans are shared by all threads and each inference runs
//! single-threaded on the calling thread.
//!
//! # Pipeline
//! [`detect_faces`]: the whole photo is letterboxed (centred on a black
//! square) and resized to 128² (Pillow-exact bilinear, `letterbox.rs`);
//! detections with sigmoid score > 0.5 are merged by weighted NMS at IoU 0.3
//! (`detector.rs`). [`face_mesh`]: a rotated square ROI from the detection
//! (eyes level, side 1.5× the larger box side) is bilinearly cropped to 192²
//! from the full-resolution photo (`crop.rs`), the mesh is run and its points
//! projected back; a second pass uses the ROI of the first pass's landmarks
//! (`mesh.rs`). [`refine_mesh`] is one more such pass. This matches
//! `tools/measure/facemesh_reference.py` (Python + onnxruntime);
//! `tests/encoder_learned_reference.rs` checks the agreement.
//!
//! # Coordinates
//! Photo pixels, continuous: x right, y down, the origin at the top-left
//! *corner* of the top-left pixel, so pixel (i, j) has its centre at
//! (i + 0.5, j + 0.5) (subtract 0.5 for a pixel-centre convention). Mesh z is
//! in the same scale as x (MediaPipe: relative depth, smaller is nearer the
//! camera, roughly centred on the face). "Right" and "left" are the
//! subject's: in a frontal photo the subject's right eye is on the image's
//! left. Angles are radians with y down, so a positive roll turns the eye
//! line clockwise on screen.
//!
//! Detection key points: 0 right eye, 1 left eye, 2 nose tip, 3 mouth centre,
//! 4 right ear tragion, 5 left ear tragion. Mesh landmarks follow MediaPipe's
//! canonical face-mesh topology, e.g. 33 / 133 the right eye's outer / inner
//! corner, 263 / 362 the left eye's, 61 / 291 the right / left mouth corner,
//! 1 the nose tip, 152 the chin.

mod crop;
mod detector;
mod letterbox;
mod mesh;
mod runtime;

use image::RgbImage;

/// A detected face, in photo pixels (see the module doc for conventions).
#[derive(Clone, Debug, PartialEq)]
pub struct FaceDetection {
    /// Sigmoid of the detector's logit, 0..1 (only > 0.5 are returned).
    pub score: f32,
    /// Centre of the box.
    pub center: [f32; 2],
    /// Width and height of the box.
    pub size: [f32; 2],
    /// Right eye, left eye, nose tip, mouth, right tragion, left tragion.
    pub keypoints: [[f32; 2]; 6],
}

/// The 468 Face Mesh landmarks of one face.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceMesh {
    /// 468 points (x, y, z) in photo pixels, z in the same scale as x.
    pub points: Vec<[f32; 3]>,
    /// Sigmoid of the face-presence logit, 0..1.
    pub face_score: f32,
    /// Rotation of the eye line (landmark 33 → 263), radians, image y down.
    pub roll: f32,
}

/// Failures of the learned runtime.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LearnedError {
    /// An embedded model could not be parsed or optimised.
    #[error("cannot load the {model} model: {message}")]
    ModelLoad {
        model: &'static str,
        message: String,
    },
    /// Running a model failed.
    #[error("the {model} model failed: {message}")]
    Inference {
        model: &'static str,
        message: String,
    },
    /// A model output had an unexpected size.
    #[error("the {model} model's output {output} has {got} values, expected {expected}")]
    OutputShape {
        model: &'static str,
        output: &'static str,
        expected: usize,
        got: usize,
    },
    /// The photo has no pixels.
    #[error("the photo is empty ({width}×{height})")]
    EmptyPhoto { width: u32, height: u32 },
    /// The face region to crop cannot be formed (wrong point count,
    /// zero-size or non-finite region).
    #[error("no usable face region: {0}")]
    BadRegion(String),
}

fn check_photo(photo: &RgbImage) -> Result<(), LearnedError> {
    let (width, height) = photo.dimensions();
    if width == 0 || height == 0 {
        return Err(LearnedError::EmptyPhoto { width, height });
    }
    Ok(())
}

/// Loads both models now (otherwise they load on first use, some 50 ms).
pub fn prepare() -> Result<(), LearnedError> {
    runtime::prepare(&runtime::DETECTOR)?;
    runtime::prepare(&runtime::MESH)
}

/// Every face in `photo`, best score first, after weighted NMS.
pub fn detect_faces(photo: &RgbImage) -> Result<Vec<FaceDetection>, LearnedError> {
    check_photo(photo)?;
    detector::detect(photo)
}

/// The mesh of a detected face: a pass on the detection's ROI, then one on
/// the ROI of that pass's landmarks.
pub fn face_mesh(photo: &RgbImage, face: &FaceDetection) -> Result<FaceMesh, LearnedError> {
    check_photo(photo)?;
    let first = mesh::pass(photo, &mesh::roi_from_detection(face))?;
    refine_mesh(photo, &first)
}

/// One more pass on the ROI of `previous`'s landmarks (e.g. the next video
/// frame's mesh from this one's).
pub fn refine_mesh(photo: &RgbImage, previous: &FaceMesh) -> Result<FaceMesh, LearnedError> {
    check_photo(photo)?;
    mesh::pass(photo, &mesh::roi_from_points(&previous.points)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    /// A plausible detection in a 640×480 photo.
    fn face() -> FaceDetection {
        FaceDetection {
            score: 0.9,
            center: [320.0, 240.0],
            size: [200.0, 200.0],
            keypoints: [
                [280.0, 210.0],
                [360.0, 210.0],
                [320.0, 250.0],
                [320.0, 290.0],
                [230.0, 230.0],
                [410.0, 230.0],
            ],
        }
    }

    #[test]
    fn models_load_and_a_blank_wall_has_no_face() {
        prepare().unwrap();
        let wall = RgbImage::from_pixel(640, 480, Rgb([128, 128, 128]));
        assert_eq!(detect_faces(&wall).unwrap(), vec![]);
        let mesh = face_mesh(&wall, &face()).unwrap();
        assert_eq!(mesh.points.len(), 468);
        assert!(mesh.points.iter().flatten().all(|v| v.is_finite()));
        assert!(mesh.face_score < 0.5, "{}", mesh.face_score);
        // Refining stays a full mesh.
        assert_eq!(refine_mesh(&wall, &mesh).unwrap().points.len(), 468);
    }

    #[test]
    fn threads_share_the_models_and_agree() {
        let photo = RgbImage::from_fn(300, 200, |x, y| Rgb([(x % 256) as u8, (y % 256) as u8, 90]));
        let runs: Vec<_> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..2)
                .map(|_| s.spawn(|| (detect_faces(&photo), face_mesh(&photo, &face()))))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(runs[0], runs[1]);
        assert!(runs[0].1.is_ok());
    }

    #[test]
    fn empty_photos_and_bad_meshes_are_errors() {
        let empty = RgbImage::new(0, 0);
        assert_eq!(
            detect_faces(&empty),
            Err(LearnedError::EmptyPhoto {
                width: 0,
                height: 0
            })
        );
        let photo = RgbImage::new(64, 64);
        let short = FaceMesh {
            points: vec![[1.0, 2.0, 0.0]; 10],
            face_score: 1.0,
            roll: 0.0,
        };
        assert!(matches!(
            refine_mesh(&photo, &short),
            Err(LearnedError::BadRegion(_))
        ));
        let mut nowhere = face();
        nowhere.size = [0.0, 0.0];
        assert!(matches!(
            face_mesh(&photo, &nowhere),
            Err(LearnedError::BadRegion(_))
        ));
    }
}
