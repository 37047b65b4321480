//! The learned runtime (`mimic::encoder::learned`) on the London set
//! (`../shared/reference/faces/london_frll`): in every frontal photo one face
//! is found and its mesh's eye and mouth corners are near the truth; and on
//! two photos the Rust pipeline agrees with the Python/onnxruntime reference
//! (`tools/measure/facemesh_reference.py`; its output in
//! `tests/golden/facemesh_reference.json`, made by `facemesh_golden.py` from
//! the pixels the Rust decoder gives, see there). On the same pixels the two
//! agree to the golden's 0.01 px rounding; the bound is 0.1 px.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use mimic::encoder::learned::{self, FaceDetection, FaceMesh};

#[derive(serde::Deserialize)]
struct Truth {
    points: BTreeMap<String, [f32; 2]>,
}

#[derive(serde::Deserialize)]
struct GoldenDetection {
    score: f32,
    center: [f32; 2],
    size: [f32; 2],
    keypoints: [[f32; 2]; 6],
}

#[derive(serde::Deserialize)]
struct Golden {
    detections: Vec<GoldenDetection>,
    face_score: f32,
    points: Vec<[f32; 2]>,
}

fn photo(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .into_rgb8()
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn mid(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
}

fn xy(m: &FaceMesh, k: usize) -> [f32; 2] {
    [m.points[k][0], m.points[k][1]]
}

/// The one face of a photo and its 2-pass mesh.
fn face_and_mesh(img: &image::RgbImage, name: &str) -> (Vec<FaceDetection>, FaceMesh) {
    let faces = learned::detect_faces(img).unwrap();
    assert!(!faces.is_empty(), "{name}: no face");
    let mesh = learned::face_mesh(img, &faces[0]).unwrap();
    assert_eq!(mesh.points.len(), 468, "{name}");
    (faces, mesh)
}

#[test]
fn london_frontal_meshes_match_the_truth() {
    let Some(dir) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let mut people: Vec<String> = std::fs::read_dir(dir.join("truth"))
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.strip_suffix("_front.json").map(str::to_string)
        })
        .collect();
    people.sort();
    assert!(people.len() >= 10, "{people:?}");
    for person in &people {
        let truth: Truth = serde_json::from_slice(
            &std::fs::read(dir.join(format!("truth/{person}_front.json"))).unwrap(),
        )
        .unwrap();
        let t = |k: &str| truth.points[k];
        let img = photo(&dir.join(format!("{person}_03.jpg")));
        let (faces, mesh) = face_and_mesh(&img, person);
        assert_eq!(faces.len(), 1, "{person}: {faces:?}");
        assert!(faces[0].score > 0.7, "{person}: score {}", faces[0].score);
        assert!(mesh.face_score > 0.9, "{person}: face {}", mesh.face_score);
        assert!(mesh.roll.abs() < 0.2, "{person}: roll {}", mesh.roll);
        let ipd = dist(t("3.5"), t("3.6"));
        let pairs = [
            (
                "right eye",
                mid(xy(&mesh, 33), xy(&mesh, 133)),
                mid(t("3.8"), t("3.12")),
            ),
            (
                "left eye",
                mid(xy(&mesh, 263), xy(&mesh, 362)),
                mid(t("3.7"), t("3.11")),
            ),
            ("right mouth corner", xy(&mesh, 61), t("8.4")),
            ("left mouth corner", xy(&mesh, 291), t("8.3")),
        ];
        for (what, found, want) in pairs {
            let err = dist(found, want) / ipd;
            println!("{person} {what}: {err:.3} of the pupil distance");
            assert!(
                err < 0.05,
                "{person} {what}: {found:?} vs {want:?} ({err:.3})"
            );
        }
    }
}

#[test]
fn rust_and_python_reference_agree() {
    let Some(dir) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let golden: BTreeMap<String, Golden> =
        serde_json::from_str(include_str!("golden/facemesh_reference.json")).unwrap();
    assert_eq!(golden.len(), 2);
    for (name, want) in &golden {
        let img = photo(&dir.join(name));
        let (faces, mesh) = face_and_mesh(&img, name);
        assert_eq!(faces.len(), want.detections.len(), "{name}");
        let mut det_err = 0f32;
        for (f, g) in faces.iter().zip(&want.detections) {
            assert!(
                (f.score - g.score).abs() < 1e-3,
                "{name}: {} vs {}",
                f.score,
                g.score
            );
            det_err = det_err
                .max(dist(f.center, g.center))
                .max((f.size[0] - g.size[0]).abs())
                .max((f.size[1] - g.size[1]).abs());
            for (a, b) in f.keypoints.iter().zip(&g.keypoints) {
                det_err = det_err.max(dist(*a, *b));
            }
        }
        let mesh_err = mesh
            .points
            .iter()
            .zip(&want.points)
            .map(|(p, q)| dist([p[0], p[1]], *q))
            .fold(0f32, f32::max);
        println!("{name}: detection max {det_err:.3} px, mesh max {mesh_err:.3} px");
        assert!(det_err < 0.1, "{name}: detections differ by {det_err} px");
        assert!(mesh_err < 0.1, "{name}: landmarks differ by {mesh_err} px");
        assert!((mesh.face_score - want.face_score).abs() < 1e-3, "{name}");
    }
}
