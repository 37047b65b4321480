//! Interior points of the profile ([`super::profile`]): the searches for the
//! brow end (darkest spot near its expected place) and the mouth corner
//! (following the dark line between the lips), and the shape prior that
//! steadies them, the eye corners and the hairline's height: each measured point is averaged with
//! equal weight with its mean position from the nose bridge 9.12 in units of
//! the README's length `l` (9.12–2.1), as a point distribution model would
//! pull a noisy fit towards the mean shape. Knows nothing of the outline.

use super::raster::Plane;
use super::segment::Mask;

/// Mean positions from 9.12 in units of `l` (x forward, y down), measured on
/// the London set's profile truths (12 people).
pub const PRIOR_3_12: [f32; 2] = [-0.126, 0.020];
pub const PRIOR_3_8: [f32; 2] = [-0.240, -0.010];
pub const PRIOR_4_6: [f32; 2] = [-0.274, -0.153];
pub const PRIOR_8_4: [f32; 2] = [-0.103, 0.593];
/// Height of the hairline 11.1 on the outline (same units).
pub const PRIOR_11_1_Y: f32 = -0.61;

/// The measured point `m` averaged with equal weight with its prior position.
pub fn shrink_to_prior(m: [f32; 2], prior: [f32; 2], bridge: [f32; 2], l: f32) -> [f32; 2] {
    [
        0.5 * (m[0] + bridge[0] + prior[0] * l),
        0.5 * (m[1] + bridge[1] + prior[1] * l),
    ]
}

/// Darkest pixel of `plane` within radius `r` of `p` on the head.
pub fn darkest_near(plane: &Plane, fg: &Mask, p: [f32; 2], r: f32) -> [f32; 2] {
    let mut best = (f32::MAX, p);
    let r = r.max(1.0) as isize;
    for dy in -r..=r {
        for dx in -r..=r {
            let (x, y) = (p[0] as isize + dx, p[1] as isize + dy);
            if fg.at(x, y) {
                let v = plane.at(x, y);
                if v < best.0 {
                    best = (v, [x as f32, y as f32]);
                }
            }
        }
    }
    best.1
}

/// Walks left from the mouth line point along the darkest row (±1 px per step)
/// while it stays darker than the lips above and below it.
pub fn follow_mouth_line(blur: &Plane, start: [f32; 2], l: f32) -> ([f32; 2], f32) {
    let mut x = start[0] - 0.03 * l;
    let mut y = start[1];
    let max_len = 0.3 * l;
    let gap = (0.03 * l).max(2.0);
    let mut steps = 0.0;
    let mut last_good = [x, y];
    let mut misses = 0;
    while steps < max_len && x > 1.0 {
        x -= 1.0;
        steps += 1.0;
        let cands = [y - 1.0, y, y + 1.0];
        y = cands
            .into_iter()
            .min_by(|a, b| blur.sample(x, *a).total_cmp(&blur.sample(x, *b)))
            .unwrap_or(y);
        let centre = blur.sample(x, y);
        let around = 0.5 * (blur.sample(x, y - gap) + blur.sample(x, y + gap));
        if around - centre > 4.0 {
            last_good = [x, y];
            misses = 0;
        } else {
            misses += 1;
            if misses as f32 > 0.03 * l + 2.0 {
                break;
            }
        }
    }
    let len = start[0] - last_good[0];
    let conf = if len > 0.08 * l { 0.55 } else { 0.2 };
    let p = if len > 0.08 * l {
        last_good
    } else {
        [start[0] - 0.16 * l, start[1]]
    };
    (p, conf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shrink_goes_halfway_to_the_prior() {
        let p = shrink_to_prior([0.0, 0.0], [-0.5, 0.25], [100.0, 100.0], 100.0);
        assert_eq!(p, [25.0, 62.5]);
    }
}
