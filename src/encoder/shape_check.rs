//! Plausibility of a point set: how far it is from every face shape a small
//! statistical shape model can make (a point distribution model: a mean
//! shape plus a few principal modes, built from the tuning set's truth files
//! by `tools/measure/shape_model.py` into `shape_model.json`).
//!
//! The residual is what is left after a similarity alignment and the best
//! mode weights (each limited to ±3 standard deviations), as an RMS over the
//! points in units of the view's normaliser (pupil distance frontally,
//! nasion–chin in profile). A real face found well scores about 0.05–0.1;
//! points in the hair or scattered score several times more. It does not
//! decide what to refuse (see [`super::checks`]).

use std::collections::BTreeMap;
use std::sync::OnceLock;

use mimic_proto::FeatureId;
use serde::Deserialize;

use super::intake::View;
use super::numeric::solve;

#[derive(Deserialize)]
struct ViewModel {
    ids: Vec<String>,
    mean: Vec<[f32; 2]>,
    modes: Vec<Vec<[f32; 2]>>,
}

#[derive(Deserialize)]
struct Models {
    front: ViewModel,
    profile: ViewModel,
}

/// One view's model with parsed ids.
struct ShapeModel {
    ids: Vec<FeatureId>,
    mean: Vec<[f32; 2]>,
    modes: Vec<Vec<[f32; 2]>>,
}

fn parse(m: ViewModel) -> ShapeModel {
    ShapeModel {
        ids: m
            .ids
            .iter()
            .map(|s| s.parse().expect("shape model id"))
            .collect(),
        mean: m.mean,
        modes: m.modes,
    }
}

fn models() -> &'static (ShapeModel, ShapeModel) {
    static MODELS: OnceLock<(ShapeModel, ShapeModel)> = OnceLock::new();
    MODELS.get_or_init(|| {
        let m: Models = serde_json::from_str(include_str!("shape_model.json"))
            .expect("shape_model.json is part of the crate");
        (parse(m.front), parse(m.profile))
    })
}

/// Smallest number of model points a residual is computed from.
pub const MIN_POINTS: usize = 6;

/// The residual of `points` (photo pixels) against the view's shape model,
/// or `None` when fewer than [`MIN_POINTS`] of the model's points are given
/// or they are degenerate (all in one place).
pub fn residual(view: View, points: &BTreeMap<FeatureId, [f32; 2]>) -> Option<f32> {
    let model = match view {
        View::Front => &models().0,
        View::Profile => &models().1,
    };
    let idx: Vec<usize> = (0..model.ids.len())
        .filter(|&k| {
            points
                .get(&model.ids[k])
                .is_some_and(|p| p[0].is_finite() && p[1].is_finite())
        })
        .collect();
    if idx.len() < MIN_POINTS {
        return None;
    }
    let obs: Vec<[f32; 2]> = idx.iter().map(|&k| points[&model.ids[k]]).collect();
    let mut b = vec![0.0f32; model.modes.len()];
    let mut residual = f32::INFINITY;
    for _ in 0..4 {
        let target: Vec<[f32; 2]> = idx.iter().map(|&k| model_point(model, k, &b)).collect();
        let aligned = align_onto(&obs, &target)?;
        b = mode_weights(model, &idx, &aligned);
        let fitted: Vec<[f32; 2]> = idx.iter().map(|&k| model_point(model, k, &b)).collect();
        let ss: f32 = aligned
            .iter()
            .zip(&fitted)
            .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
            .sum();
        residual = (ss / idx.len() as f32).sqrt();
    }
    Some(residual)
}

fn model_point(m: &ShapeModel, k: usize, b: &[f32]) -> [f32; 2] {
    let mut p = m.mean[k];
    for (mode, w) in m.modes.iter().zip(b) {
        p[0] += w * mode[k][0];
        p[1] += w * mode[k][1];
    }
    p
}

/// Least-squares mode weights for the points `idx`, each clamped to ±3.
fn mode_weights(m: &ShapeModel, idx: &[usize], aligned: &[[f32; 2]]) -> Vec<f32> {
    let n = m.modes.len();
    let mut ata = vec![vec![0.0f64; n]; n];
    let mut atb = vec![0.0f64; n];
    for (j, &k) in idx.iter().enumerate() {
        let d = [aligned[j][0] - m.mean[k][0], aligned[j][1] - m.mean[k][1]];
        for a in 0..n {
            let ma = m.modes[a][k];
            atb[a] += f64::from(ma[0] * d[0] + ma[1] * d[1]);
            for (cell, mode) in ata[a].iter_mut().zip(&m.modes) {
                let mc = mode[k];
                *cell += f64::from(ma[0] * mc[0] + ma[1] * mc[1]);
            }
        }
    }
    // A small ridge keeps the system solvable when few points are given.
    for (a, row) in ata.iter_mut().enumerate() {
        row[a] += 1e-2;
    }
    solve(ata, atb)
        .unwrap_or_else(|| vec![0.0; n])
        .into_iter()
        .map(|w| (w as f32).clamp(-3.0, 3.0))
        .collect()
}

/// `src` moved by the least-squares similarity transform that best takes it
/// onto `dst`; `None` when `src` is degenerate.
fn align_onto(src: &[[f32; 2]], dst: &[[f32; 2]]) -> Option<Vec<[f32; 2]>> {
    let n = src.len() as f32;
    let mean = |v: &[[f32; 2]]| {
        let s = v.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / n, s[1] / n]
    };
    let (ms, md) = (mean(src), mean(dst));
    let (mut den, mut c, mut s) = (0.0f32, 0.0f32, 0.0f32);
    for (p, q) in src.iter().zip(dst) {
        let a = [p[0] - ms[0], p[1] - ms[1]];
        let b = [q[0] - md[0], q[1] - md[1]];
        den += a[0] * a[0] + a[1] * a[1];
        c += a[0] * b[0] + a[1] * b[1];
        s += a[0] * b[1] - a[1] * b[0];
    }
    if den < 1e-6 {
        return None;
    }
    let (c, s) = (c / den, s / den);
    Some(
        src.iter()
            .map(|p| {
                let a = [p[0] - ms[0], p[1] - ms[1]];
                [c * a[0] - s * a[1] + md[0], s * a[0] + c * a[1] + md[1]]
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean_shape(
        view: View,
        scale: f32,
        angle: f32,
        shift: [f32; 2],
    ) -> BTreeMap<FeatureId, [f32; 2]> {
        let m = match view {
            View::Front => &models().0,
            View::Profile => &models().1,
        };
        let (c, s) = (angle.cos(), angle.sin());
        m.ids
            .iter()
            .zip(&m.mean)
            .map(|(id, p)| {
                (
                    *id,
                    [
                        scale * (c * p[0] - s * p[1]) + shift[0],
                        scale * (s * p[0] + c * p[1]) + shift[1],
                    ],
                )
            })
            .collect()
    }

    #[test]
    fn the_mean_face_anywhere_in_a_photo_fits() {
        for view in [View::Front, View::Profile] {
            let pts = mean_shape(view, 180.0, 0.3, [600.0, 700.0]);
            let r = residual(view, &pts).unwrap();
            assert!(r < 1e-3, "{view}: {r}");
        }
    }

    #[test]
    fn scattered_points_do_not_fit() {
        let mut pts = mean_shape(View::Front, 200.0, 0.0, [600.0, 600.0]);
        // A deterministic scatter of every point by about a pupil distance.
        for (k, p) in pts.values_mut().enumerate() {
            p[0] += 200.0 * ((k * 37 % 11) as f32 / 11.0 - 0.5);
            p[1] += 200.0 * ((k * 53 % 7) as f32 / 7.0 - 0.5);
        }
        let r = residual(View::Front, &pts).unwrap();
        assert!(r > 0.2, "{r}");
    }

    #[test]
    fn too_few_points_give_no_residual() {
        let pts: BTreeMap<FeatureId, [f32; 2]> = mean_shape(View::Front, 100.0, 0.0, [0.0, 0.0])
            .into_iter()
            .take(MIN_POINTS - 1)
            .collect();
        assert_eq!(residual(View::Front, &pts), None);
    }
}
