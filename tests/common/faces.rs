//! Scoring the encoder on the London face sets in `../shared/reference/faces`:
//! normalised mean error as the truth README defines it (frontal errors over
//! the truth pupil distance 3.5–3.6, profile errors over the truth 9.12–2.1
//! distance; a missing point counts 1.0; `hidden` and `uncertain` points are
//! not scored), per person, per point and per set, with refusals counted.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mimic::encoder::{self, EncodeError, EncodeOptions, Encoding, View, ViewPoints};
use mimic_proto::FeatureId;

#[derive(serde::Deserialize, Clone)]
pub struct Truth {
    pub points: BTreeMap<String, [f32; 2]>,
    #[serde(default)]
    pub hidden: Vec<String>,
    #[serde(default)]
    pub uncertain: Vec<String>,
}

/// The 28 frontal FDP points dlib's 68-point model also gives.
pub const DLIB28: [&str; 28] = [
    "3.7", "3.8", "3.11", "3.12", "3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "4.1", "4.2", "4.3",
    "4.4", "4.5", "4.6", "8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3", "9.3", "9.15",
    "9.12", "2.1",
];

/// The first six people of `london_frll`, on which the profile path's
/// constants were set; the other six are measured only.
pub const PROFILE_TUNING: [&str; 6] = ["001", "002", "004", "005", "006", "008"];

pub fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// One person of a set.
pub struct Person {
    pub id: String,
    pub dir: PathBuf,
    pub front_truth: Truth,
    pub profile_truth: Option<Truth>,
}

impl Person {
    pub fn photo(&self, view: &str) -> PathBuf {
        self.dir.join(format!("{}_{view}.jpg", self.id))
    }
}

/// Everyone in a set folder with a frontal truth file, sorted.
pub fn people(dir: &Path) -> Vec<Person> {
    let mut ids: Vec<String> = std::fs::read_dir(dir.join("truth"))
        .expect("truth folder")
        .filter_map(|e| {
            let n = e.ok()?.file_name().into_string().ok()?;
            n.strip_suffix("_front.json").map(str::to_string)
        })
        .collect();
    ids.sort();
    let read = |p: PathBuf| -> Option<Truth> {
        let bytes = std::fs::read(p).ok()?;
        Some(serde_json::from_slice(&bytes).expect("truth json"))
    };
    ids.into_iter()
        .map(|id| Person {
            front_truth: read(dir.join(format!("truth/{id}_front.json"))).unwrap(),
            profile_truth: read(dir.join(format!("truth/{id}_profile.json"))),
            id,
            dir: dir.to_path_buf(),
        })
        .collect()
}

/// Per-point errors of one view: (id, error, uncertain).
pub fn score(pred: Option<&ViewPoints>, truth: &Truth, view: View) -> Vec<(String, f32, bool)> {
    let (a, b) = match view {
        View::Front => ("3.5", "3.6"),
        View::Profile => ("9.12", "2.1"),
    };
    let norm = dist(truth.points[a], truth.points[b]);
    truth
        .points
        .iter()
        .filter(|(name, _)| !truth.hidden.contains(name))
        .map(|(name, &t)| {
            let id: FeatureId = name.parse().expect("truth id");
            let err = match pred.and_then(|p| p.get(id)) {
                Some(p) if p[0].is_finite() && p[1].is_finite() => dist(p, t) / norm,
                _ => 1.0,
            };
            (name.clone(), err, truth.uncertain.contains(name))
        })
        .collect()
}

pub fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len().max(1) as f32
}

/// One person's result.
pub struct Scored {
    pub id: String,
    pub result: Result<Encoding, EncodeError>,
    pub front: f32,
    pub dlib28: f32,
    pub profile: Option<f32>,
    pub front_points: Vec<(String, f32, bool)>,
    pub profile_points: Vec<(String, f32, bool)>,
}

/// Encodes and scores one person (`NNN_03` + `NNN_05`).
pub fn encode_and_score(p: &Person, opts: &EncodeOptions) -> Scored {
    let front = std::fs::read(p.photo("03")).unwrap();
    let profile = std::fs::read(p.photo("05")).unwrap();
    let result = encoder::encode_pair(&front, &profile, opts);
    score_result(p, result)
}

pub fn score_result(p: &Person, result: Result<Encoding, EncodeError>) -> Scored {
    let (pf, pp) = match &result {
        Ok(e) => (Some(e.front.clone()), Some(e.profile.clone())),
        Err(_) => (None, None),
    };
    let fe = score(pf.as_ref(), &p.front_truth, View::Front);
    let scored = |v: &[(String, f32, bool)]| {
        mean(&v.iter().filter(|e| !e.2).map(|e| e.1).collect::<Vec<_>>())
    };
    let dl: Vec<f32> = fe
        .iter()
        .filter(|e| DLIB28.contains(&e.0.as_str()))
        .map(|e| e.1)
        .collect();
    let pe = p
        .profile_truth
        .as_ref()
        .map(|t| score(pp.as_ref(), t, View::Profile))
        .unwrap_or_default();
    Scored {
        id: p.id.clone(),
        front: scored(&fe),
        dlib28: mean(&dl),
        profile: p.profile_truth.as_ref().map(|_| scored(&pe)),
        front_points: fe,
        profile_points: pe,
        result,
    }
}

/// A whole set's scores, printed per person, per point and in total.
pub struct SetReport {
    pub name: String,
    pub people: Vec<Scored>,
}

impl SetReport {
    pub fn run(name: &str, dir: &Path, opts: &EncodeOptions) -> SetReport {
        let people = people(dir)
            .iter()
            .map(|p| encode_and_score(p, opts))
            .collect();
        SetReport {
            name: name.to_string(),
            people,
        }
    }

    pub fn refused(&self) -> Vec<&Scored> {
        self.people.iter().filter(|s| s.result.is_err()).collect()
    }

    pub fn front(&self) -> f32 {
        mean(&self.people.iter().map(|s| s.front).collect::<Vec<_>>())
    }

    pub fn dlib28(&self) -> f32 {
        mean(&self.people.iter().map(|s| s.dlib28).collect::<Vec<_>>())
    }

    /// Mean profile NME over the people with profile truth, optionally only
    /// those in (or not in) `subset`.
    pub fn profile(&self, subset: Option<(&[&str], bool)>) -> f32 {
        let v: Vec<f32> = self
            .people
            .iter()
            .filter(|s| subset.is_none_or(|(ids, inside)| ids.contains(&s.id.as_str()) == inside))
            .filter_map(|s| s.profile)
            .collect();
        mean(&v)
    }

    pub fn print(&self) {
        println!("== {} ({} people)", self.name, self.people.len());
        for s in &self.people {
            let mut line = format!("{} front {:.4} (dlib-28 {:.4})", s.id, s.front, s.dlib28);
            if let Some(p) = s.profile {
                line += &format!(" profile {p:.4}");
            }
            match &s.result {
                Ok(e) => {
                    line += &format!(
                        "  checks front {:.2} (residual {:.3}, face {:.2}) profile {:.2} (residual {:.3}) heights {:.3}{}",
                        e.checks.front.score,
                        e.checks.front.shape_residual,
                        e.checks.front.face_score,
                        e.checks.profile.score,
                        e.checks.profile.shape_residual,
                        e.checks.height_disagreement,
                        if e.profile_mirrored { " mirrored" } else { "" }
                    );
                }
                Err(e) => line += &format!("  REFUSED: {e}"),
            }
            println!("{line}");
        }
        for (k, name) in ["front", "profile"].iter().enumerate() {
            let mut per: BTreeMap<String, Vec<f32>> = BTreeMap::new();
            for s in &self.people {
                let pts = if k == 0 {
                    &s.front_points
                } else {
                    &s.profile_points
                };
                for (n, e, _) in pts {
                    per.entry(n.clone()).or_default().push(*e);
                }
            }
            if per.is_empty() {
                continue;
            }
            let mut rows: Vec<(FeatureId, f32)> = per
                .iter()
                .map(|(n, v)| (n.parse().unwrap(), mean(v)))
                .collect();
            rows.sort_by_key(|r| r.0);
            let text: Vec<String> = rows.iter().map(|(n, e)| format!("{n} {e:.3}")).collect();
            println!("per-point NME ({name}): {}", text.join("  "));
        }
        let worst = self.people.iter().map(|s| s.front).fold(0.0f32, f32::max);
        println!(
            "{}: front {:.4}  dlib-28 {:.4}  worst front {:.4}  profile {:.4}  refused {}",
            self.name,
            self.front(),
            self.dlib28(),
            worst,
            self.profile(None),
            self.refused().len()
        );
    }
}
