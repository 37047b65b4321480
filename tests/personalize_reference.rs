//! Personalisation on reference data in `../shared/reference/faces`:
//! - the London-set people (ground-truth frontal and profile points) each
//!   personalise the built-in face with every feature vertex on target, no
//!   flipped or degenerate triangle, and eyes that stay behind the lids in a
//!   render (depth check: drawing the eyes changes only pixels seen through
//!   the eye openings);
//! - fidelity on the Surrey Face Model (non-commercial, tests only): random
//!   identities, their landmarks projected to a frontal and a right-profile
//!   plane, personalised from those points, then landmark error and mean
//!   surface distance after a similarity alignment, against the generic face
//!   alone as the baseline (numbers in BENCHMARKS.md).

mod common;
mod personalize_support;
#[path = "personalize_reference/sfm.rs"]
mod sfm;

use glam::{Vec2, Vec3};
use mimic::face::generic::{builtin, Lod};
use mimic::face::{FaceModel, FeatureId};
use mimic::personalize::symmetry::partner;
use mimic::personalize::views::targets_from_views;
use mimic::personalize::{
    face_height, mesh, personalize, FeatureTargets, PersonalizeOptions, Similarity,
};
use mimic::pose::{FaceState, Poser};
use mimic::render::camera::ViewTransform;
use mimic::render::{Camera, Framing, RenderOptions, Renderer};
use personalize_support::Rng;
use std::collections::BTreeMap;
use std::path::Path;

const PEOPLE: [&str; 12] = [
    "001", "002", "004", "005", "006", "008", "010", "012", "017", "025", "030", "042",
];

fn load_view(path: &Path) -> BTreeMap<FeatureId, Vec2> {
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    doc["points"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| {
            let id: FeatureId = k.parse().unwrap();
            (
                id,
                Vec2::new(v[0].as_f64().unwrap() as f32, v[1].as_f64().unwrap() as f32),
            )
        })
        .collect()
}

/// Pixels that drawing the eyes changes (`changed`), and how many of them lie
/// outside the eye openings (`outside`): the diamond through each eye's
/// corners and lid midpoints, enlarged by 40% and 2 px to cover the almond
/// shape of the opening. An eye that pokes through the lids or the skin
/// around them shows outside.
fn eye_pixels_outside_openings(model: &FaceModel, yaw: f32) -> (usize, usize) {
    let mut poser = Poser::new(model);
    let posed = poser.pose(model, &FaceState::default()).clone();
    let (w, h) = (256u32, 256u32);
    let mut r = Renderer::new(w, h);
    let mut opts = RenderOptions {
        camera: Camera::orthographic().with_yaw(yaw),
        background: [255, 0, 255, 255],
        ..RenderOptions::default()
    };
    let view = ViewTransform::new(&opts.camera, Framing::for_model(model), w, h);
    let f = FeatureId::of;
    let openings: Vec<Vec<Vec2>> = [
        [f(3, 7), f(3, 1), f(3, 11), f(3, 3)],
        [f(3, 8), f(3, 2), f(3, 12), f(3, 4)],
    ]
    .iter()
    .map(|ids| {
        let pts: Vec<Vec2> = ids
            .iter()
            .map(|id| {
                let q = view.project(model.landmark(*id).unwrap());
                Vec2::new(q.x, q.y)
            })
            .collect();
        let c = pts.iter().sum::<Vec2>() / pts.len() as f32;
        pts.iter()
            .map(|p| c + (*p - c) * 1.4 + (*p - c).normalize_or_zero() * 2.0)
            .collect()
    })
    .collect();
    let inside = |p: Vec2| {
        openings.iter().any(|poly| {
            let signs: Vec<f32> = (0..poly.len())
                .map(|i| (poly[(i + 1) % poly.len()] - poly[i]).perp_dot(p - poly[i]))
                .collect();
            signs.iter().all(|s| *s >= 0.0) || signs.iter().all(|s| *s <= 0.0)
        })
    };
    opts.draw_eyes = false;
    let without = r.render(model, &posed, &opts).clone();
    opts.draw_eyes = true;
    let with = r.render(model, &posed, &opts).clone();
    let (mut changed, mut outside) = (0, 0);
    for (i, (a, b)) in without
        .rgba
        .chunks_exact(4)
        .zip(with.rgba.chunks_exact(4))
        .enumerate()
    {
        if a != b {
            changed += 1;
            let p = Vec2::new((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
            if !inside(p) {
                outside += 1;
            }
        }
    }
    (changed, outside)
}

#[test]
fn london_people_personalise_cleanly_and_their_eyes_stay_behind_the_lids() {
    let Some(dir) = common::reference("reference/faces/london_frll/truth") else {
        return;
    };
    let g = builtin(Lod::Base);
    let (generic_changed, generic_outside) = eye_pixels_outside_openings(&g, 0.0);
    assert!(generic_changed > 0);
    assert!(
        generic_outside * 50 <= generic_changed,
        "generic: {generic_outside} of {generic_changed} outside"
    );
    for id in PEOPLE {
        let front = load_view(&dir.join(format!("{id}_front.json")));
        let profile = load_view(&dir.join(format!("{id}_profile.json")));
        let (targets, _) = targets_from_views(&front, &profile).unwrap();
        let r = personalize(&g, &targets, &PersonalizeOptions::default()).unwrap();
        let tol = 1e-3 * face_height(&g);
        for (fid, t) in &r.targets {
            let p = r.model.landmark(*fid).unwrap();
            assert!(p.distance(*t) <= tol, "{id} {fid}");
        }
        let report = mesh::check_triangles(
            &g.positions,
            &r.model.positions,
            &g.triangles,
            face_height(&g),
        );
        for &t in report.flipped.iter().chain(&report.degenerate) {
            for v in g.triangles[t] {
                let v = v as usize;
                eprintln!(
                    "bad {t} {:?} {} -> {}",
                    g.regions[v], g.positions[v], r.model.positions[v]
                );
            }
        }
        assert!(report.is_clean(), "{id}: {report:?} {:?}", r.warnings);
        for yaw in [0.0, 35.0] {
            let (changed, outside) = eye_pixels_outside_openings(&r.model, yaw);
            assert!(changed > 0, "{id}: eyes visible");
            assert!(
                outside * 50 <= changed,
                "{id} yaw {yaw}: {outside} of {changed} eye pixels cover skin"
            );
        }
    }
}

/// FDP points on the Surrey Face Model: vertex lists averaged (iBUG mapping
/// comments in `ibug_to_sfm.txt`). No pupils: the SFM has no eyeballs, and a
/// point on the lids' surface is not what 3.5/3.6 mean.
fn sfm_landmarks() -> Vec<(FeatureId, Vec<u32>)> {
    let f = FeatureId::of;
    vec![
        (f(2, 1), vec![33]),
        (f(2, 2), vec![423]),
        (f(2, 3), vec![442]),
        (f(3, 1), vec![624, 605]),
        (f(3, 2), vec![172, 191]),
        (f(3, 3), vec![607, 606]),
        (f(3, 4), vec![173, 174]),
        (f(3, 7), vec![610]),
        (f(3, 8), vec![177]),
        (f(3, 11), vec![614]),
        (f(3, 12), vec![181]),
        (f(4, 1), vec![590]),
        (f(4, 2), vec![157]),
        (f(4, 3), vec![666]),
        (f(4, 4), vec![233]),
        (f(4, 5), vec![658]),
        (f(4, 6), vec![225]),
        (f(8, 1), vec![329]),
        (f(8, 2), vec![411]),
        (f(8, 3), vec![812]),
        (f(8, 4), vec![398]),
        (f(8, 9), vec![413]),
        (f(8, 10), vec![825]),
        (f(9, 3), vec![114]),
        (f(9, 4), vec![100]),
        (f(9, 5), vec![537]),
        (f(9, 12), vec![2842]),
        (f(9, 15), vec![270]),
    ]
}

struct Fidelity {
    landmark: f32,
    surface: f32,
}

/// Landmark error and mean surface distance (true vertices to the model's
/// surface) after the similarity that best aligns the model's landmarks to
/// the true ones, both as fractions of the true face height (9.12 to 2.1).
fn fidelity(
    model: &FaceModel,
    truth: &[Vec3],
    tris_true: &[[u32; 3]],
    marks: &BTreeMap<FeatureId, Vec3>,
) -> Fidelity {
    // The truth reads 3.8/3.12 as outer/inner; relabel it to the model's reading.
    let mut marks = marks.clone();
    let x0 = mimic::personalize::midline_x(model);
    for (o, i) in [
        (FeatureId::of(3, 7), FeatureId::of(3, 11)),
        (FeatureId::of(3, 8), FeatureId::of(3, 12)),
    ] {
        if (model.landmark(o).unwrap().x - x0).abs() < (model.landmark(i).unwrap().x - x0).abs() {
            let (a, b) = (marks[&o], marks[&i]);
            marks.insert(o, b);
            marks.insert(i, a);
        }
    }
    let marks = &marks;
    let ids: Vec<FeatureId> = marks
        .keys()
        .copied()
        .filter(|id| model.landmarks.contains_key(id))
        .collect();
    let from: Vec<Vec3> = ids.iter().map(|id| model.landmark(*id).unwrap()).collect();
    let to: Vec<Vec3> = ids.iter().map(|id| marks[id]).collect();
    let sim = Similarity::fit(&from, &to, true).unwrap();
    let height = marks[&FeatureId::of(9, 12)].distance(marks[&FeatureId::of(2, 1)]);
    let landmark = from
        .iter()
        .zip(&to)
        .map(|(a, b)| sim.apply(*a).distance(*b))
        .sum::<f32>()
        / ids.len() as f32;
    if std::env::var("PZ_DEBUG").is_ok() {
        for ((id, a), b) in ids.iter().zip(&from).zip(&to) {
            let d = sim.apply(*a) - *b;
            eprintln!(
                "{id}: {:.1} {:.1} {:.1}",
                100.0 * d.x / 120.0,
                100.0 * d.y / 120.0,
                100.0 * d.z / 120.0
            );
        }
    }
    let moved: Vec<Vec3> = model.positions.iter().map(|p| sim.apply(*p)).collect();
    // The inner face: true vertices between the brows and the chin and no
    // farther out than the outer eye corners (the SFM mask's edge is not a face feature).
    let top = marks[&FeatureId::of(4, 3)]
        .y
        .max(marks[&FeatureId::of(4, 4)].y);
    let bottom = marks[&FeatureId::of(2, 1)].y;
    let half_width = marks[&FeatureId::of(3, 7)]
        .x
        .abs()
        .max(marks[&FeatureId::of(3, 8)].x.abs());
    let used: Vec<usize> = tris_true
        .iter()
        .flatten()
        .map(|&v| v as usize)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|&v| {
            let p = truth[v];
            p.y <= top && p.y >= bottom && p.x.abs() <= half_width
        })
        .step_by(3)
        .collect();
    let surface = used
        .iter()
        .map(|&v| mesh::point_to_mesh(truth[v], &moved, &model.triangles))
        .sum::<f32>()
        / used.len() as f32;
    Fidelity {
        landmark: landmark / height,
        surface: surface / height,
    }
}

#[test]
fn sfm_identities_are_reproduced_better_than_by_the_generic_face() {
    let Some(dir) = common::reference("reference/faces/eos_sfm") else {
        return;
    };
    let model =
        sfm::ShapeModel::parse(&std::fs::read(dir.join("sfm_shape_3448.bin")).unwrap()).unwrap();
    assert_eq!(
        (model.rows, model.cols, model.triangles.len()),
        (10344, 63, 6736)
    );
    let g = builtin(Lod::Medium);
    let profile_ids = mimic::proto::feature::PROFILE_FEATURES;
    let mut rng = Rng(2002);
    let (mut ours, mut base) = (Vec::new(), Vec::new());
    for _ in 0..6 {
        let alpha: Vec<f32> = (0..model.cols).map(|_| rng.normal()).collect();
        let truth = model.sample(&alpha);
        let marks: BTreeMap<FeatureId, Vec3> = sfm_landmarks()
            .into_iter()
            .map(|(id, vs)| {
                (
                    id,
                    vs.iter().map(|&v| truth[v as usize]).sum::<Vec3>() / vs.len() as f32,
                )
            })
            .collect();
        // Orthographic "photos" at 5 px/mm sharing one vertical axis.
        let front: BTreeMap<FeatureId, Vec2> = marks
            .iter()
            .map(|(id, p)| (*id, Vec2::new(675.0 + 5.0 * p.x, 675.0 - 5.0 * p.y)))
            .collect();
        // The right profile shows the midline and the subject's right side.
        let profile: BTreeMap<FeatureId, Vec2> = marks
            .iter()
            .filter(|(id, p)| profile_ids.contains(id) || p.x <= 0.0 || partner(**id).is_none())
            .map(|(id, p)| (*id, Vec2::new(675.0 + 5.0 * p.z, 675.0 - 5.0 * p.y)))
            .collect();
        let (targets, _) = targets_from_views(&front, &profile).unwrap();
        let r = personalize(&g, &targets, &PersonalizeOptions::default()).unwrap();
        if std::env::var("PZ_DEBUG").is_ok() {
            eprintln!("{:?}", r.warnings);
            let rep = mesh::check_triangles(
                &g.positions,
                &r.model.positions,
                &g.triangles,
                face_height(&g),
            );
            for &t in rep.flipped.iter().chain(&rep.degenerate) {
                let v = g.triangles[t][0] as usize;
                eprintln!(
                    "bad {t} {:?} {} -> {}",
                    g.regions[v], g.positions[v], r.model.positions[v]
                );
            }
        }
        ours.push(fidelity(&r.model, &truth, &model.triangles, &marks));
        base.push(fidelity(&g, &truth, &model.triangles, &marks));
    }
    let mean =
        |v: &[Fidelity], f: fn(&Fidelity) -> f32| v.iter().map(f).sum::<f32>() / v.len() as f32;
    let (ol, os) = (mean(&ours, |f| f.landmark), mean(&ours, |f| f.surface));
    let (bl, bs) = (mean(&base, |f| f.landmark), mean(&base, |f| f.surface));
    eprintln!(
        "SFM fidelity (% of face height 9.12–2.1): personalised landmarks {:.2} surface {:.2}; generic landmarks {:.2} surface {:.2}",
        100.0 * ol, 100.0 * os, 100.0 * bl, 100.0 * bs
    );
    let _ = FeatureTargets::default();
    assert!(
        ol < bl && os < bs,
        "personalisation must beat the generic face"
    );
    assert!(
        ol <= 0.01,
        "landmark error {:.2}% above the 1% goal",
        100.0 * ol
    );
    assert!(
        os <= 0.03,
        "surface distance {:.2}% above the 3% goal",
        100.0 * os
    );
}
