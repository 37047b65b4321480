//! Refusal, never a monster: photo pairs that cannot make a face model are
//! refused with words that say what is wrong, and clean pairs are not.
//! Built from the London reference photos (`../shared/reference/faces`).

mod common;

use common::photos::{self, Affine};
use mimic::encoder::{self, EncodeError, EncodeOptions, Refusal, View};

fn read(dir: &std::path::Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

fn london() -> Option<std::path::PathBuf> {
    common::reference("reference/faces/london_frll")
}

fn refusal(front: &[u8], profile: &[u8]) -> Refusal {
    match encoder::encode_pair(front, profile, &EncodeOptions::default()) {
        Err(EncodeError::Refused(r)) => {
            println!("refused: {r}");
            r
        }
        Err(e) => panic!("expected a refusal, got the error {e}"),
        Ok(e) => panic!(
            "expected a refusal, got an encoding (checks {:?})",
            e.checks
        ),
    }
}

/// A deterministic noisy gradient: no face anywhere.
fn no_face_photo() -> Vec<u8> {
    let mut state = 12345u32;
    let img = image::RgbImage::from_fn(900, 900, |x, y| {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let n = (state >> 24) as u8 / 4;
        image::Rgb([(x / 4) as u8 / 2 + n, (y / 4) as u8 / 2 + n, 120 + n])
    });
    photos::png(&img)
}

#[test]
fn a_photo_without_a_face_is_refused() {
    let Some(dir) = london() else { return };
    let (front, profile) = (read(&dir, "001_03.jpg"), read(&dir, "001_05.jpg"));
    assert_eq!(
        refusal(&no_face_photo(), &profile),
        Refusal::NoFace { view: View::Front }
    );
    assert_eq!(
        refusal(&front, &no_face_photo()),
        Refusal::NoFace {
            view: View::Profile
        }
    );
}

#[test]
fn swapped_photos_are_refused() {
    let Some(dir) = london() else { return };
    let (front, profile) = (read(&dir, "002_03.jpg"), read(&dir, "002_05.jpg"));
    let r = refusal(&profile, &front);
    assert!(matches!(r, Refusal::FrontalIsProfile { .. }), "{r:?}");
    // The frontal photo in both places: the profile is refused.
    let r = refusal(&front, &front);
    assert!(matches!(r, Refusal::ProfileIsFrontal { .. }), "{r:?}");
    assert!(r.to_string().contains("not a side view"));
}

#[test]
fn a_three_quarter_view_is_not_a_profile() {
    let Some(dir) = london() else { return };
    let r = refusal(&read(&dir, "004_03.jpg"), &read(&dir, "004_04.jpg"));
    assert!(matches!(r, Refusal::ProfileIsFrontal { .. }), "{r:?}");
}

#[test]
fn an_upside_down_photo_is_refused() {
    let Some(dir) = london() else { return };
    let front = photos::decode(&read(&dir, "005_03.jpg"));
    let turned = photos::jpeg(&image::imageops::rotate180(&front), 90);
    let r = refusal(&turned, &read(&dir, "005_05.jpg"));
    assert_eq!(r, Refusal::NotUpright { view: View::Front });
    assert!(r.to_string().contains("upside down"));
}

#[test]
fn two_faces_are_refused() {
    let Some(dir) = london() else { return };
    let a = photos::decode(&read(&dir, "006_03.jpg"));
    let b = photos::decode(&read(&dir, "008_03.jpg"));
    let both = photos::jpeg(&photos::side_by_side(&a, &b), 90);
    let r = refusal(&both, &read(&dir, "006_05.jpg"));
    assert!(
        matches!(
            r,
            Refusal::SeveralFaces {
                view: View::Front,
                count: 2
            }
        ),
        "{r:?}"
    );
}

#[test]
fn a_tiny_face_is_refused() {
    let Some(dir) = london() else { return };
    let front = photos::decode(&read(&dir, "010_03.jpg"));
    let bg = photos::background(&front);
    // The whole photo shrunk to a tenth, in the middle of a canvas of its size.
    let map = Affine::similarity([675.0, 675.0], 0.1, 0.0, [0.0, 0.0]);
    let tiny = photos::jpeg(&photos::warp(&front, map, 1350, 1350, Some(bg)), 90);
    let r = refusal(&tiny, &read(&dir, "010_05.jpg"));
    assert!(
        matches!(
            r,
            Refusal::FaceTooSmall {
                view: View::Front,
                ..
            } | Refusal::NoFace { view: View::Front }
        ),
        "{r:?}"
    );
}

#[test]
fn a_heavily_blurred_photo_is_refused() {
    let Some(dir) = london() else { return };
    let front = photos::decode(&read(&dir, "012_03.jpg"));
    let blurred = photos::jpeg(&image::imageops::blur(&front, 12.0), 90);
    let r = refusal(&blurred, &read(&dir, "012_05.jpg"));
    assert!(
        matches!(
            r,
            Refusal::Blurred {
                view: View::Front,
                ..
            }
        ),
        "{r:?}"
    );
}

#[test]
fn a_frontal_and_a_profile_of_two_people_are_refused() {
    let Some(dir) = london() else { return };
    let r = refusal(&read(&dir, "006_03.jpg"), &read(&dir, "002_05.jpg"));
    assert!(matches!(r, Refusal::NotOnePerson { .. }), "{r:?}");
    assert!(r.to_string().contains("do not look like one person"));
}

#[test]
fn a_left_facing_profile_is_mirrored_not_refused() {
    let Some(dir) = london() else { return };
    let front = read(&dir, "030_03.jpg");
    let profile = photos::decode(&read(&dir, "030_05.jpg"));
    let left = photos::png(&image::imageops::flip_horizontal(&profile));
    let opts = EncodeOptions::default();
    let right = encoder::encode_pair(&front, &photos::png(&profile), &opts).unwrap();
    let mirrored = encoder::encode_pair(&front, &left, &opts).unwrap();
    assert!(!right.profile_mirrored);
    assert!(mirrored.profile_mirrored);
    // In the photo as given, the points are the right-facing ones mirrored.
    let given = mirrored.profile.clone();
    let w = profile.width() as f32;
    // (The detector is not exactly mirror-symmetric, so the analysis window
    // moves by a pixel or two.)
    let d: Vec<f32> = right
        .profile
        .points
        .iter()
        .map(|(id, p)| {
            let q = given.get(*id).unwrap();
            (w - p[0] - q[0]).hypot(p[1] - q[1])
        })
        .collect();
    let mean = d.iter().sum::<f32>() / d.len() as f32;
    let worst = d.iter().fold(0.0f32, |a, &b| a.max(b));
    assert!(
        mean < 3.0 && worst < 10.0,
        "mirrored profile points differ by {mean} px on average, {worst} px at most"
    );
    // The 3D points (depths come from the profile) are the same.
    let nose = mimic_proto::FeatureId::of(9, 3);
    let (a, b) = (right.fdp[&nose], mirrored.fdp[&nose]);
    assert!((a - b).length() < 0.02, "nose tip {a} vs {b}");
}
