//! Both views together (issue item 5): heights of points seen in both photos
//! must agree once a scale and offset are solved, `y_front = s · y_profile + t`.
//! The fit is MSAC (truncated squared residuals) over pairs of shared points, then
//! confidence-weighted least squares on the inliers. A shared point whose
//! heights disagree by more than the inlier spread is repaired in the view
//! where it is less confident (its height set from the other view, confidence
//! lowered) and reported.

use mimic_proto::FeatureId;

use super::intake::View;
use super::types::{Alignment, ViewPoints};

const fn f(g: u8, i: u8) -> FeatureId {
    FeatureId::of(g, i)
}

/// Points that both photos show (same FDP id in both views).
pub const SHARED: &[FeatureId] = &[
    f(9, 3),
    f(2, 1),
    f(8, 1),
    f(8, 2),
    f(2, 2),
    f(9, 15),
    f(2, 10),
    f(3, 12),
    f(3, 8),
    f(8, 4),
    f(11, 1),
    f(4, 6),
    f(9, 12),
];

/// Shared points that take part in the fit but are never copied across: the
/// frontal nose tip (the tip's highlight, mid-tip) lies above the profile's
/// front-most point, and the brow's outer end wraps round the temple so the
/// profile's last visible brow point lies above the frontal end (in the London
/// truths by about 0.07 and 0.13 pupil distances). A height from one view
/// would move the other's point away from where that view shows it.
const NOT_TRANSFERRED: &[FeatureId] = &[f(9, 3), f(4, 6)];

/// Solves the alignment and repairs outliers in place. `fixed` lists, per view,
/// the points the user set (never moved).
pub fn align(
    front: &mut ViewPoints,
    profile: &mut ViewPoints,
    fixed: &[(View, FeatureId)],
) -> Alignment {
    let pairs: Vec<(FeatureId, f32, f32, f32)> = SHARED
        .iter()
        .filter_map(|&id| {
            let a = front.get(id)?;
            let b = profile.get(id)?;
            let wa = front.confidence.get(&id).copied().unwrap_or(0.0);
            let wb = profile.confidence.get(&id).copied().unwrap_or(0.0);
            Some((id, a[1], b[1], (wa * wb).powi(2).max(1e-4)))
        })
        .collect();
    if pairs.len() < 2 {
        return Alignment {
            scale: 1.0,
            offset: 0.0,
            used: pairs.iter().map(|p| p.0).collect(),
            rms_px: 0.0,
            repaired: Vec::new(),
        };
    }
    // Height span of the shared points sets the tolerance scale.
    let span = {
        let lo = pairs.iter().map(|p| p.1).fold(f32::MAX, f32::min);
        let hi = pairs.iter().map(|p| p.1).fold(f32::MIN, f32::max);
        (hi - lo).max(1.0)
    };
    let cap = 0.04 * span;
    // The photos may differ in size: the scale's expected value is the ratio
    // of the shared points' height spans in the two views.
    let span_profile = {
        let lo = pairs.iter().map(|p| p.2).fold(f32::MAX, f32::min);
        let hi = pairs.iter().map(|p| p.2).fold(f32::MIN, f32::max);
        (hi - lo).max(1.0)
    };
    let s0 = span / span_profile;
    // MSAC over all point pairs: confidence-weighted squared residuals
    // truncated at `cap`, so a few wrong points cannot pull the fit.
    let mut best = (f32::MAX, 1.0f32, 0.0f32);
    for i in 0..pairs.len() {
        for j in i + 1..pairs.len() {
            let dyp = pairs[j].2 - pairs[i].2;
            if dyp.abs() < 0.1 * span_profile {
                continue;
            }
            let s = (pairs[j].1 - pairs[i].1) / dyp;
            if !(0.5 * s0..=2.0 * s0).contains(&s) {
                continue;
            }
            let t = pairs[i].1 - s * pairs[i].2;
            // A mild prior keeps the scale near the span ratio unless the
            // points clearly say otherwise.
            let prior = ((s / s0).ln() / 0.15).powi(2) * cap * cap;
            let cost: f32 = pairs
                .iter()
                .map(|p| p.3 * (p.1 - (s * p.2 + t)).powi(2).min(cap * cap))
                .sum::<f32>()
                + prior;
            if cost < best.0 {
                best = (cost, s, t);
            }
        }
    }
    if best.0 == f32::MAX {
        // Degenerate: fall back to matching the mean heights at the span ratio.
        let n = pairs.len() as f32;
        let t = pairs.iter().map(|p| p.1 - s0 * p.2).sum::<f32>() / n;
        best = (0.0, s0, t);
    }
    let (mut s, mut t) = (best.1, best.2);
    let tol = cap;
    let inliers: Vec<&(FeatureId, f32, f32, f32)> = pairs
        .iter()
        .filter(|p| (p.1 - (s * p.2 + t)).abs() <= tol)
        .collect();
    if inliers.len() >= 2 {
        let sw: f32 = inliers.iter().map(|p| p.3).sum();
        let mx = inliers.iter().map(|p| p.3 * p.2).sum::<f32>() / sw;
        let my = inliers.iter().map(|p| p.3 * p.1).sum::<f32>() / sw;
        let sxx: f32 = inliers.iter().map(|p| p.3 * (p.2 - mx).powi(2)).sum();
        let sxy: f32 = inliers.iter().map(|p| p.3 * (p.2 - mx) * (p.1 - my)).sum();
        if sxx > 1e-3 {
            s = sxy / sxx;
            t = my - s * mx;
        }
    }
    let rms = (inliers
        .iter()
        .map(|p| (p.1 - (s * p.2 + t)).powi(2))
        .sum::<f32>()
        / inliers.len().max(1) as f32)
        .sqrt();
    let mut repaired = Vec::new();
    for p in &pairs {
        let resid = p.1 - (s * p.2 + t);
        if resid.abs() <= tol || NOT_TRANSFERRED.contains(&p.0) {
            continue;
        }
        let cf = front.confidence.get(&p.0).copied().unwrap_or(0.0);
        let cp = profile.confidence.get(&p.0).copied().unwrap_or(0.0);
        let front_fixed = fixed.contains(&(View::Front, p.0));
        let profile_fixed = fixed.contains(&(View::Profile, p.0));
        // Only a clearly weaker point is moved, toward a clearly stronger one.
        let fix_profile = !profile_fixed && (front_fixed || (cp < cf && cp < 0.5 && cf >= 0.6));
        let fix_front = !front_fixed && (profile_fixed || (cf < cp && cf < 0.5 && cp >= 0.6));
        if !fix_profile && !fix_front {
            continue;
        }
        if fix_profile {
            if let Some(q) = profile.points.get_mut(&p.0) {
                q[1] = (p.1 - t) / s;
                profile.confidence.insert(p.0, (cp.min(cf) * 0.8).max(0.1));
                repaired.push((p.0, View::Profile));
            }
        } else if fix_front {
            if let Some(q) = front.points.get_mut(&p.0) {
                q[1] = s * p.2 + t;
                front.confidence.insert(p.0, (cf.min(cp) * 0.8).max(0.1));
                repaired.push((p.0, View::Front));
            }
        }
    }
    Alignment {
        scale: s,
        offset: t,
        used: inliers.iter().map(|p| p.0).collect(),
        rms_px: rms,
        repaired,
    }
}
