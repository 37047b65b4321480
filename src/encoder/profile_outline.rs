//! The profile's front outline and the geometry used on it ([`super::profile`]):
//! the right-most head pixel per row (the subject faces image-right), median
//! smoothed; polylines along it; the point farthest from a chord; and the depth
//! below the outline's convex hull. Knows nothing of which feature is where.

use super::window::WorkMap;
use mimic_proto::FeatureId;

use super::segment::Mask;

const fn f(g: u8, i: u8) -> FeatureId {
    FeatureId::of(g, i)
}

/// The head's front outline: `x[y]` is the right-most foreground pixel of row
/// `y` (or `None`), with rows of the outline smoothed.
#[derive(Clone, Debug)]
pub struct Outline {
    pub x: Vec<Option<f32>>,
    pub top: usize,
}

impl Outline {
    pub fn from_mask(fg: &Mask) -> Option<Outline> {
        let mut x = vec![None; fg.h];
        let mut top = None;
        for (y, slot) in x.iter_mut().enumerate() {
            if let Some(px) = (0..fg.w).rev().find(|&px| fg.get(px, y)) {
                *slot = Some(px as f32);
                top.get_or_insert(y);
            }
        }
        let top = top?;
        // 5-row median smoothing of the outline against ragged hair and noise.
        let raw = x.clone();
        for y in 0..fg.h {
            let mut v: Vec<f32> = (y.saturating_sub(2)..(y + 3).min(fg.h))
                .filter_map(|k| raw[k])
                .collect();
            if raw[y].is_some() && v.len() >= 3 {
                v.sort_by(f32::total_cmp);
                x[y] = Some(v[v.len() / 2]);
            }
        }
        Some(Outline { x, top })
    }

    /// Outline x at a real row (linear interpolation; None off the head).
    pub fn at(&self, y: f32) -> Option<f32> {
        let y0 = y.floor().max(0.0) as usize;
        let y1 = (y0 + 1).min(self.x.len() - 1);
        let t = y - y0 as f32;
        match (
            self.x.get(y0).copied().flatten(),
            self.x.get(y1).copied().flatten(),
        ) {
            (Some(a), Some(b)) => Some(a * (1.0 - t) + b * t),
            (Some(a), None) => Some(a),
            _ => None,
        }
    }

    pub(super) fn xs(&self, y: usize) -> f32 {
        self.x.get(y).copied().flatten().unwrap_or(0.0)
    }
}

/// Profile points defined on the silhouette outline.
pub const ON_OUTLINE: &[FeatureId] = &[
    f(9, 12),
    f(9, 3),
    f(9, 15),
    f(8, 1),
    f(2, 2),
    f(8, 2),
    f(2, 10),
    f(11, 1),
];

/// Moves a photo-pixel point horizontally (in the working image) onto the
/// front outline of the head mask at its height; `map` takes photo pixels to
/// the mask's working pixels and back.
pub fn snap_to_outline(fg: &Mask, map: &WorkMap, p: &mut [f32; 2]) {
    let q = map.to_work(*p);
    let y = (q[1].round().max(0.0) as usize).min(fg.h - 1);
    if let Some(x) = (0..fg.w).rev().find(|&x| fg.get(x, y)) {
        *p = map.to_photo([x as f32, q[1]]);
    }
}

/// Index of the outline point in `rows` farthest from the chord between the
/// first and last rows, on the side given by `concave` (true: deeper than the
/// chord, i.e. smaller x), with its distance.
pub(super) fn farthest_from_chord(pts: &[[f32; 2]], concave: bool) -> Option<(usize, f32)> {
    if pts.len() < 3 {
        return None;
    }
    let a = pts[0];
    let b = pts[pts.len() - 1];
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = (dx * dx + dy * dy).sqrt().max(1e-3);
    let mut best: Option<(usize, f32)> = None;
    for (i, p) in pts.iter().enumerate().take(pts.len() - 1).skip(1) {
        // Signed distance; positive to the right of a→b when y grows downwards.
        let cross = (dx * (p[1] - a[1]) - dy * (p[0] - a[0])) / len;
        // For a chord going down the face (dy>0) the face's back side is at
        // negative cross; "concave" = behind the chord = positive x deficit.
        let depth = if concave { cross } else { -cross };
        let depth = if dy >= 0.0 { depth } else { -depth };
        if best.is_none_or(|(_, d)| depth > d) {
            best = Some((i, depth));
        }
    }
    best
}

/// Polyline of the outline between two rows (inclusive), adding the bottom
/// boundary pixels where the outline steps back by more than a pixel (so the
/// nearly horizontal underside of the chin or nose is sampled too).
pub(super) fn polyline(o: &Outline, y0: usize, y1: usize) -> Vec<[f32; 2]> {
    let mut v = Vec::new();
    for y in y0..=y1.min(o.x.len() - 1) {
        let Some(x) = o.x[y] else { continue };
        v.push([x, y as f32]);
        if let Some(Some(next)) = o.x.get(y + 1) {
            let mut xx = x - 1.0;
            while xx > *next {
                v.push([xx, y as f32 + 0.5]);
                xx -= 1.0;
            }
        }
    }
    v
}

/// Depth of every row below the upper convex hull (front side) of the outline
/// between rows y0..=y1; returns the row of the deepest point.
pub(super) fn deepest_under_hull(o: &Outline, y0: usize, y1: usize) -> Option<(usize, f32)> {
    let pts: Vec<[f32; 2]> = (y0..=y1)
        .filter_map(|y| o.x[y].map(|x| [x, y as f32]))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    // Monotone-chain hull on the right side (max x), points ordered by y.
    let mut hull: Vec<[f32; 2]> = Vec::new();
    for p in &pts {
        while hull.len() >= 2 {
            let a = hull[hull.len() - 2];
            let b = hull[hull.len() - 1];
            // Keep the chain convex toward +x: drop `b` when it lies on or
            // behind (smaller x than) the line from `a` to `p`.
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            if cross <= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(*p);
    }
    let mut best: Option<(usize, f32)> = None;
    let mut k = 0;
    for p in &pts {
        while k + 1 < hull.len() - 1 && hull[k + 1][1] <= p[1] {
            k += 1;
        }
        let (a, b) = (hull[k], hull[(k + 1).min(hull.len() - 1)]);
        let hx = if (b[1] - a[1]).abs() < 1e-3 {
            a[0].max(b[0])
        } else {
            a[0] + (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1])
        };
        let d = hx - p[0];
        if best.is_none_or(|(_, bd)| d > bd) {
            best = Some((p[1] as usize, d));
        }
    }
    best
}
