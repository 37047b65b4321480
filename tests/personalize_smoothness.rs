//! A personalised head has no dents, folds or flipped triangles in any pose
//! (issue #17, item 4): for every person of both London sets, built from their
//! photos by the one build pipeline, no triangle's normal differs by more than
//! 45° from the same triangle's on the generic head in the same pose — every
//! expression at full intensity, the jaw fully open, the head turned ±90°.
//! Reads `../shared` (skipped without it).
//!
//! **Not met yet**, so ignored in the suite: run it with
//! `cargo test --release --test personalize_smoothness -- --ignored --nocapture`.
//! On 2026-12-24 the worst triangles turned 46–127° (throat and chin with the
//! jaw fully open, forehead in `sadness`; BENCHMARKS.md, "Likeness: the
//! complete head").

mod common;

use glam::Vec3;
use mimic::face::generic::{builtin, Lod};
use mimic::face::FaceModel;
use mimic::personalize::build::{build, BuildOptions};
use mimic::pose::{FaceState, Poser};

const MAX_DEGREES: f32 = 45.0;

fn triangle_normals(model: &FaceModel, positions: &[Vec3]) -> Vec<Vec3> {
    model
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect()
}

/// Every pose the test holds the model to, with a name.
fn poses(model: &FaceModel) -> Vec<(String, FaceState)> {
    let mut out: Vec<(String, FaceState)> = model
        .expressions
        .iter()
        .map(|e| {
            let state = FaceState {
                contractions: e.contractions.clone(),
                jaw: e.jaw,
                ..FaceState::default()
            };
            (e.name.clone(), state)
        })
        .collect();
    let jaw = FaceState {
        jaw: model.jaw.max_value,
        ..FaceState::default()
    };
    out.push(("jaw fully open".into(), jaw.clone()));
    for yaw in [-90.0, 90.0] {
        let mut s = jaw.clone();
        s.head = Vec3::new(0.0, yaw, 0.0);
        out.push((format!("jaw open, head {yaw}°"), s));
    }
    out
}

/// The largest normal difference (degrees) over all poses, and where.
fn worst_angle(generic: &FaceModel, person: &FaceModel) -> (f32, String) {
    let mut g = Poser::new(generic);
    let mut p = Poser::new(person);
    let mut worst = (0.0f32, String::new());
    for (name, state) in poses(generic) {
        let gn = triangle_normals(generic, &g.pose(generic, &state).positions);
        let pn = triangle_normals(person, &p.pose(person, &state).positions);
        for (t, (a, b)) in gn.iter().zip(&pn).enumerate() {
            let deg = a.dot(*b).clamp(-1.0, 1.0).acos().to_degrees();
            if deg > worst.0 {
                let region = generic.regions[generic.triangles[t][0] as usize];
                worst = (deg, format!("{name}, triangle {t} ({region:?})"));
            }
        }
    }
    worst
}

fn check_set(sub: &str) {
    let Some(dir) = common::reference(sub) else {
        return;
    };
    let generic = builtin(Lod::Base);
    let opts = BuildOptions {
        texture_size: 64,
        ..BuildOptions::default()
    };
    let mut ids: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let n = e.ok()?.file_name().into_string().ok()?;
            n.strip_suffix("_03.jpg").map(str::to_string)
        })
        .collect();
    ids.sort();
    assert!(!ids.is_empty(), "no photos in {}", dir.display());
    let mut failures = Vec::new();
    for id in &ids {
        let front = std::fs::read(dir.join(format!("{id}_03.jpg"))).unwrap();
        let profile = std::fs::read(dir.join(format!("{id}_05.jpg"))).unwrap();
        let built = match build(&generic, &front, &profile, None, &opts, &mut |_| {}) {
            Ok(b) => b,
            Err(e) => panic!("{sub} {id}: the build failed: {e}"),
        };
        let (deg, at) = worst_angle(&generic, &built.personalized.model);
        eprintln!("{sub} {id}: worst {deg:.1}° at {at}");
        if deg > MAX_DEGREES {
            failures.push(format!("{id}: {deg:.1}° at {at}"));
        }
    }
    assert!(failures.is_empty(), "{sub}: {failures:#?}");
}

#[test]
#[ignore = "issue #17 item 4 is not met yet: see the module comment"]
fn tuning_people_stay_smooth_in_every_pose() {
    check_set("reference/faces/london_frll");
}

#[test]
#[ignore = "issue #17 item 4 is not met yet: see the module comment"]
fn unseen_people_stay_smooth_in_every_pose() {
    check_set("reference/faces/london_frll_dev");
}
