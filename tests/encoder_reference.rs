//! Scores the encoder on the London sets in `../shared/reference/faces`:
//! `london_frll` (12 people, frontal and profile truth; the set the encoder's
//! constants and the landmark-to-FDP table were tuned on — the profile path
//! only on its first six) and `london_frll_dev` (30 more people, frontal truth
//! only, never tuned on). Prints per-person, per-point and per-set NME (run
//! with `--nocapture`); BENCHMARKS.md has the figures. With
//! `MIMIC_ENCODER_OVERLAYS=DIR` it writes overlays (found points, and the
//! truth in yellow); with `MIMIC_LANDMARK_DUMP=FILE` the learned method's
//! mirror-averaged landmarks of every frontal photo (the input of
//! `tools/measure/fit_fdp_map.py`).

mod common;

use std::path::Path;

use common::faces::{self, SetReport, PROFILE_TUNING};
use mimic::encoder::{self, EncodeMethod, EncodeOptions, View, ViewPoints};

fn opts(method: EncodeMethod) -> EncodeOptions {
    EncodeOptions {
        method,
        ..EncodeOptions::default()
    }
}

fn overlays(report: &SetReport, dir: &Path) {
    let Some(out) = std::env::var_os("MIMIC_ENCODER_OVERLAYS") else {
        return;
    };
    let out = Path::new(&out);
    std::fs::create_dir_all(out).unwrap();
    for (p, s) in faces::people(dir).iter().zip(&report.people) {
        let Ok(e) = &s.result else { continue };
        let prof = e.profile.clone();
        for (view, pts, truth, photo) in [
            (View::Front, &e.front, Some(&p.front_truth), p.photo("03")),
            (
                View::Profile,
                &prof,
                p.profile_truth.as_ref(),
                p.photo("05"),
            ),
        ] {
            let bytes = std::fs::read(&photo).unwrap();
            let a = encoder::correct::analyse(&bytes, view, &EncodeOptions::default());
            let Ok(a) = a else { continue };
            let tvp = truth.map(|t| {
                let mut vp = ViewPoints::new(pts.width, pts.height, view);
                for (k, q) in &t.points {
                    vp.set(k.parse().unwrap(), *q, 1.0);
                }
                vp
            });
            let name = format!("{}_{}_{view}.png", report.name, p.id);
            encoder::debug::save_overlay(&a.work, pts, tvp.as_ref(), &out.join(name)).unwrap();
        }
    }
}

fn dump_landmarks(sets: &[(&str, &Path)]) {
    let Some(file) = std::env::var_os("MIMIC_LANDMARK_DUMP") else {
        return;
    };
    let mut all = serde_json::Map::new();
    for (name, dir) in sets {
        for p in faces::people(dir) {
            let photo = encoder::intake::decode_oriented(
                &std::fs::read(p.photo("03")).unwrap(),
                View::Front,
                u64::MAX,
            )
            .unwrap();
            if let Ok(f) = encoder::learned_front::analyse(&photo, &EncodeOptions::default()) {
                let pts: Vec<[f32; 2]> = f.mesh.iter().map(|q| [q[0], q[1]]).collect();
                all.insert(format!("{name}/{}_03", p.id), serde_json::json!(pts));
            }
        }
    }
    std::fs::write(file, serde_json::to_vec(&all).unwrap()).unwrap();
}

#[test]
fn thesis_method_on_the_tuning_set() {
    let Some(dir) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let mut o = opts(EncodeMethod::Thesis);
    o.refuse_implausible = false;
    let r = SetReport::run("thesis/london_frll", &dir, &o);
    r.print();
    overlays(&r, &dir);
    // Regression bounds above the measured values (BENCHMARKS.md); a broken
    // pipeline (missing points count 1.0) fails them.
    assert!(r.front() < 0.06, "frontal NME {}", r.front());
    assert!(r.profile(None) < 0.045, "profile NME {}", r.profile(None));
}

#[test]
fn learned_method_on_the_tuning_set() {
    let Some(dir) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let r = SetReport::run("learned/london_frll", &dir, &opts(EncodeMethod::Learned));
    r.print();
    let tuned = r.profile(Some((&PROFILE_TUNING, true)));
    let unseen = r.profile(Some((&PROFILE_TUNING, false)));
    println!("profile: tuning six {tuned:.4}  measured-only six {unseen:.4}");
    overlays(&r, &dir);
    assert!(r.refused().is_empty(), "a clean studio pair was refused");
    assert!(r.front() < 0.045, "frontal NME {}", r.front());
    assert!(r.dlib28() < 0.03, "dlib-28 NME {}", r.dlib28());
    assert!(
        unseen < 0.045,
        "profile NME on the measured-only six {unseen}"
    );
}

#[test]
fn learned_method_on_people_it_was_not_tuned_on() {
    let (Some(dev), Some(tune)) = (
        common::reference("reference/faces/london_frll_dev"),
        common::reference("reference/faces/london_frll"),
    ) else {
        return;
    };
    let r = SetReport::run(
        "learned/london_frll_dev",
        &dev,
        &opts(EncodeMethod::Learned),
    );
    r.print();
    overlays(&r, &dev);
    dump_landmarks(&[("london_frll", &tune), ("london_frll_dev", &dev)]);
    let refused = r.refused().len();
    let worst = r
        .people
        .iter()
        .filter(|s| s.result.is_ok())
        .map(|s| s.front)
        .fold(0.0f32, f32::max);
    assert!(
        refused <= 2,
        "{refused} of {} clean studio pairs refused",
        r.people.len()
    );
    assert!(worst < 0.08, "a person at frontal NME {worst}");
    assert!(r.front() < 0.05, "frontal NME {}", r.front());
    assert!(r.dlib28() < 0.032, "dlib-28 NME {}", r.dlib28());
    // The thesis method on the same people, for comparison: its constants
    // were tuned on the 12 of london_frll, and it does not hold here.
    let mut o = opts(EncodeMethod::Thesis);
    o.refuse_implausible = false;
    let t = SetReport::run("thesis/london_frll_dev", &dev, &o);
    t.print();
    assert!(
        r.front() < t.front(),
        "learned {} vs thesis {}",
        r.front(),
        t.front()
    );
}
