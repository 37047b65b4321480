//! Scores the encoder on the London set (`../shared/reference/faces/london_frll`):
//! normalised mean error as its truth README defines — frontal errors over the
//! truth pupil distance 3.5–3.6, profile errors over the truth 9.12–2.1 distance,
//! a missing point counts 1.0, `hidden` and `uncertain` points are not in the NME.
//! Prints per-point and per-view NME (run with `--nocapture`). With
//! `MIMIC_ENCODER_OVERLAYS=DIR` it also writes overlays (found points and, in
//! yellow, the truth) for looking at; with `MIMIC_ENCODER_DUMP=DIR` it writes
//! each person's found points as JSON.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use mimic::encoder::{self, EncodeOptions, View, ViewPoints};
use mimic_proto::FeatureId;

#[derive(serde::Deserialize)]
struct Truth {
    points: BTreeMap<String, [f32; 2]>,
    #[serde(default)]
    hidden: Vec<String>,
    #[serde(default)]
    uncertain: Vec<String>,
}

/// The 28 frontal FDP points dlib's 68-point detector also gives (issue item
/// 9's anchor): eye corners, lids, pupils, brows, lips, 9.3 9.15 9.12, 2.1.
const DLIB28: [&str; 28] = [
    "3.7", "3.8", "3.11", "3.12", "3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "4.1", "4.2", "4.3",
    "4.4", "4.5", "4.6", "8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3", "9.3", "9.15",
    "9.12", "2.1",
];

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Per-point errors of one view (uncertain points flagged) and the normaliser.
fn score(pred: Option<&ViewPoints>, truth: &Truth, front: bool) -> Vec<(String, f32, bool)> {
    let (a, b) = if front {
        ("3.5", "3.6")
    } else {
        ("9.12", "2.1")
    };
    let norm = dist(truth.points[a], truth.points[b]);
    let mut out = Vec::new();
    for (name, &t) in &truth.points {
        if truth.hidden.contains(name) {
            continue;
        }
        let id: FeatureId = name.parse().expect("truth id");
        let err = match pred.and_then(|p| p.get(id)) {
            Some(p) if p[0].is_finite() && p[1].is_finite() => dist(p, t) / norm,
            _ => 1.0,
        };
        out.push((name.clone(), err, truth.uncertain.contains(name)));
    }
    out
}

fn to_truth_points(t: &Truth, w: u32, h: u32, view: View) -> ViewPoints {
    let mut vp = ViewPoints::new(w, h, view);
    for (k, p) in &t.points {
        vp.set(k.parse().unwrap(), *p, 1.0);
    }
    vp
}

#[test]
fn london_set_normalised_mean_error() {
    let Some(dir) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let overlays = std::env::var_os("MIMIC_ENCODER_OVERLAYS").map(std::path::PathBuf::from);
    let opts = EncodeOptions::default();
    let mut people: Vec<String> = std::fs::read_dir(dir.join("truth"))
        .unwrap()
        .filter_map(|e| {
            let n = e.ok()?.file_name().into_string().ok()?;
            n.strip_suffix("_front.json").map(str::to_string)
        })
        .collect();
    people.sort();
    assert!(!people.is_empty());
    let mut per_point: [BTreeMap<String, Vec<f32>>; 2] = [BTreeMap::new(), BTreeMap::new()];
    let mut view_nme = [Vec::new(), Vec::new()];
    let mut dlib_nme = Vec::new();
    for person in &people {
        let read = |p: &Path| std::fs::read(p).unwrap();
        let front = read(&dir.join(format!("{person}_03.jpg")));
        let profile = read(&dir.join(format!("{person}_05.jpg")));
        let tf: Truth =
            serde_json::from_slice(&read(&dir.join(format!("truth/{person}_front.json")))).unwrap();
        let tp: Truth =
            serde_json::from_slice(&read(&dir.join(format!("truth/{person}_profile.json"))))
                .unwrap();
        let enc = encoder::encode_pair(&front, &profile, &opts);
        let (pf, pp) = match &enc {
            Ok(e) => (Some(&e.front), Some(&e.profile)),
            Err(e) => {
                println!("{person}: encode failed: {e}");
                (None, None)
            }
        };
        let mut line = format!("{person}:");
        for (k, (pred, truth)) in [(pf, &tf), (pp, &tp)].into_iter().enumerate() {
            let errs = score(pred, truth, k == 0);
            let scored: Vec<f32> = errs.iter().filter(|e| !e.2).map(|e| e.1).collect();
            let nme = scored.iter().sum::<f32>() / scored.len().max(1) as f32;
            view_nme[k].push(nme);
            if k == 0 {
                let d: Vec<f32> = errs
                    .iter()
                    .filter(|e| DLIB28.contains(&e.0.as_str()))
                    .map(|e| e.1)
                    .collect();
                dlib_nme.push(d.iter().sum::<f32>() / d.len().max(1) as f32);
            }
            if std::env::var_os("MIMIC_ENCODER_WORST").is_some() {
                let worst: Vec<String> = errs
                    .iter()
                    .filter(|e| e.1 > 0.15)
                    .map(|e| format!("{}:{:.2}", e.0, e.1))
                    .collect();
                println!("  {person} {k} worst: {}", worst.join(" "));
            }
            for (name, e, _) in errs {
                per_point[k].entry(name).or_default().push(e);
            }
            line += &format!(" {} {:.4}", if k == 0 { "front" } else { "profile" }, nme);
            if k == 0 {
                line += &format!(" (dlib-28 {:.4})", dlib_nme[dlib_nme.len() - 1]);
            }
        }
        println!("{line}");
        if let (Some(dump), Ok(e)) = (std::env::var_os("MIMIC_ENCODER_DUMP"), &enc) {
            // Raw predictions of both views, for analysing errors offline.
            std::fs::create_dir_all(&dump).unwrap();
            let json = serde_json::json!({"front": e.front, "profile": e.profile});
            std::fs::write(
                Path::new(&dump).join(format!("{person}.json")),
                serde_json::to_vec_pretty(&json).unwrap(),
            )
            .unwrap();
        }
        if let (Some(dir_out), Ok(e)) = (&overlays, &enc) {
            std::fs::create_dir_all(dir_out).unwrap();
            for (view, bytes, pts, truth) in [
                (View::Front, &front, &e.front, &tf),
                (View::Profile, &profile, &e.profile, &tp),
            ] {
                let a = encoder::correct::analyse(bytes, view, &opts).unwrap();
                let tvp = to_truth_points(truth, pts.width, pts.height, view);
                encoder::debug::save_overlay(
                    &a.work,
                    pts,
                    Some(&tvp),
                    &dir_out.join(format!("{person}_{view}.png")),
                )
                .unwrap();
            }
        }
    }
    for (k, name) in ["front", "profile"].iter().enumerate() {
        println!("per-point NME ({name}, mean over people; * = uncertain, not in the NME):");
        let mut rows: Vec<(&String, f32)> = per_point[k]
            .iter()
            .map(|(n, v)| (n, v.iter().sum::<f32>() / v.len() as f32))
            .collect();
        rows.sort_by(|a, b| {
            a.0.parse::<FeatureId>()
                .unwrap()
                .cmp(&b.0.parse::<FeatureId>().unwrap())
        });
        let mut text = String::new();
        for (n, e) in rows {
            text += &format!(
                "  {n}{} {:.3}",
                if n == "2.14" && k == 1 { "*" } else { "" },
                e
            );
        }
        println!("{text}");
    }
    let sub: Vec<f32> = DLIB28
        .iter()
        .map(|n| {
            let v = &per_point[0][*n];
            v.iter().sum::<f32>() / v.len() as f32
        })
        .collect();
    println!(
        "front NME on the 28 dlib-comparable points: {:.4}",
        sub.iter().sum::<f32>() / 28.0
    );
    let mean = |v: &Vec<f32>| v.iter().sum::<f32>() / v.len() as f32;
    let (nf, np) = (mean(&view_nme[0]), mean(&view_nme[1]));
    println!(
        "OVERALL NME: front {nf:.4}  profile {np:.4}  ({} people)",
        people.len()
    );
    // Held-out style check of the global constants: both halves of the set
    // should score alike (a constant fitted to some people would not).
    let half = people.len() / 2;
    for (name, range) in [("first", 0..half), ("last", half..people.len())] {
        let m = |v: &[f32]| v[range.clone()].iter().sum::<f32>() / range.len().max(1) as f32;
        println!(
            "{name} {} people: front {:.4}  dlib-28 {:.4}  profile {:.4}",
            range.len(),
            m(&view_nme[0]),
            m(&dlib_nme),
            m(&view_nme[1])
        );
    }
    // Regression bounds well above the measured values (see BENCHMARKS.md);
    // a broken pipeline (missing points count 1.0) fails them.
    assert!(nf < 0.06, "frontal NME {nf}");
    assert!(np < 0.045, "profile NME {np}");
}
