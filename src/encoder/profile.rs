//! Profile pipeline (thesis §4.3.2, extended): the head silhouette from the
//! background segmentation, its front outline (right-most head pixel per row;
//! the subject faces image-right), and the points the ground-truth README
//! defines on that outline — nose tip as the front-most point of the middle band,
//! nasion and subnasale as the deepest points under the spanning line (convex
//! hull), lips as outline bumps, chin and throat by the farthest-from-chord rule.
//! Interior points (eye corners, mouth corner, brow end, ear, jaw corner) are
//! searched in windows set by the outline scale; what cannot be measured is
//! placed by proportion with a low confidence. Works at working resolution and
//! returns working-pixel coordinates. The outline itself and its geometric
//! rules (hull depth, farthest-from-chord) are in [`super::profile_outline`].

use std::collections::BTreeMap;

use mimic_proto::FeatureId;

use super::profile_ear;
use super::profile_outline::{deepest_under_hull, farthest_from_chord, polyline};
pub use super::profile_outline::{snap_to_outline, Outline, ON_OUTLINE};
use super::raster::Plane;
use super::segment::Mask;
use super::snake;

/// Points of the profile view with confidences (working pixels).
pub type Found = BTreeMap<FeatureId, ([f32; 2], f32)>;

const fn f(g: u8, i: u8) -> FeatureId {
    FeatureId::of(g, i)
}

/// Finds the profile points. `gray` and `skin` are working-resolution planes.
pub fn locate(gray: &Plane, fg: &Mask, skin: &Mask, refine: bool) -> Result<Found, String> {
    let (w, h) = (fg.w, fg.h);
    let o = Outline::from_mask(fg).ok_or("no head silhouette")?;
    let mut out = Found::new();
    let top = o.top;
    if top + h / 8 >= h {
        return Err("silhouette only touches the bottom of the image".into());
    }
    // 11.4: the highest point of the head outline (centre of the top row's run).
    let top_run: Vec<usize> = (0..w).filter(|&x| fg.get(x, top)).collect();
    let top_x = top_run.iter().sum::<usize>() as f32 / top_run.len().max(1) as f32;
    out.insert(
        f(11, 4),
        ([top_x, top as f32], if top == 0 { 0.3 } else { 0.85 }),
    );

    // 9.3: front-most point of the middle band.
    let span = (h - top) as f32;
    let band0 = top + (0.2 * span) as usize;
    let band1 = (top + (0.75 * span) as usize).min(h - 1);
    let (tip_y, tip_x) = (band0..=band1)
        .filter_map(|y| o.x[y].map(|x| (y, x)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or("no outline in the middle band")?;
    if tip_x >= (w - 2) as f32 {
        return Err("the face touches the right edge (cut off)".into());
    }
    // Scale: head top to nose tip.
    let s = (tip_y - top) as f32;
    if s < 20.0 {
        return Err("head too small".into());
    }
    let row = |v: f32| (v.max(0.0) as usize).min(h - 1);

    // Chin underside: the largest backward step of the outline below the tip.
    let d = (0.04 * s).max(2.0) as usize;
    let mut best_drop = (0usize, 0.0f32);
    for y in row(tip_y as f32 + 0.2 * s)..row(tip_y as f32 + 1.0 * s).saturating_sub(d) {
        let (Some(a), Some(b)) = (o.x[y.saturating_sub(d)], o.x[y + d]) else {
            continue;
        };
        if a - b > best_drop.1 {
            best_drop = (y, a - b);
        }
    }
    let y_drop = if best_drop.1 > 0.0 {
        best_drop.0
    } else {
        row(tip_y as f32 + 0.6 * s)
    };
    let drop_conf = (best_drop.1 / (0.1 * s)).clamp(0.2, 1.0);
    // 2.10: front-most chin point above the step and below the hollow under
    // the lower lip (the lower lip may stand further forward than the chin).
    let chin_top = row(y_drop as f32 - 0.25 * s);
    // The step itself spans ±d rows around `y_drop`; the chin front ends above it.
    let chin_end = y_drop.saturating_sub(d).max(chin_top + 1);
    let chin_from = match deepest_under_hull(&o, chin_top, chin_end) {
        Some((y, depth)) if depth > 0.01 * s && y + 2 < chin_end => y,
        _ => chin_top,
    };
    let (chin_y, chin_x) = (chin_from..=chin_end)
        .filter_map(|y| o.x[y].map(|x| (y, x)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((y_drop, o.xs(y_drop)));
    out.insert(f(2, 10), ([chin_x, chin_y as f32], 0.8 * drop_conf));

    // Throat: deepest point (behind the chord) between 2.10 and the neck below.
    let neck_y = row(y_drop as f32 + 0.3 * s);
    let seg = polyline(&o, chin_y, neck_y);
    let throat = farthest_from_chord(&seg, true)
        .map(|(i, _)| seg[i])
        .unwrap_or([o.xs(neck_y), neck_y as f32]);
    out.insert(FeatureId::Throat, (throat, 0.7 * drop_conf));
    // 2.1: the chin outline point farthest (in front) from the chord 2.10–throat.
    let seg = polyline(&o, chin_y, throat[1].ceil() as usize);
    let chin_bottom = farthest_from_chord(&seg, false)
        .map(|(i, _)| seg[i])
        .unwrap_or([chin_x, y_drop as f32]);
    out.insert(f(2, 1), (chin_bottom, 0.8 * drop_conf));

    // Lips: bumps of the outline above the line from the tip to the chin boss.
    let line = |y: f32| {
        tip_x + (chin_x - tip_x) * (y - tip_y as f32) / (chin_y as f32 - tip_y as f32).max(1.0)
    };
    let y_a = row(tip_y as f32 + 0.06 * s);
    let y_b = row(chin_y as f32 - 0.04 * s);
    let resid: Vec<(usize, f32)> = (y_a..=y_b.max(y_a))
        .filter_map(|y| o.x[y].map(|x| (y, x - line(y as f32))))
        .collect();
    let rad = (0.02 * s).max(2.0) as usize;
    let mut peaks: Vec<(usize, f32)> = Vec::new();
    for i in 0..resid.len() {
        let lo = i.saturating_sub(rad);
        let hi = (i + rad + 1).min(resid.len());
        if resid[lo..hi].iter().all(|r| r.1 <= resid[i].1)
            && (i == 0
                || resid[i - 1].1 < resid[i].1
                || resid[lo..hi].iter().filter(|r| r.1 == resid[i].1).count() == 1)
        {
            peaks.push(resid[i]);
        }
    }
    // Drop peaks at the very ends (they are the tip's or chin's flanks).
    peaks.retain(|p| p.0 > y_a + rad && p.0 + rad < y_b);
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(2);
    peaks.sort_by_key(|p| p.0);
    let nose_to_chin = (chin_y as f32 - tip_y as f32).max(4.0);
    let (upper, lower, lip_conf) = match peaks.as_slice() {
        [a, b] => (a.0, b.0, 0.8),
        [a] => {
            // One bump: decide by where it sits between the tip and the chin.
            let frac = (a.0 as f32 - tip_y as f32) / nose_to_chin;
            if frac < 0.45 {
                (a.0, row(a.0 as f32 + 0.18 * nose_to_chin), 0.5)
            } else {
                (row(a.0 as f32 - 0.18 * nose_to_chin), a.0, 0.5)
            }
        }
        _ => (
            row(tip_y as f32 + 0.35 * nose_to_chin),
            row(tip_y as f32 + 0.6 * nose_to_chin),
            0.25,
        ),
    };
    out.insert(f(8, 1), ([o.xs(upper), upper as f32], lip_conf));
    out.insert(f(8, 2), ([o.xs(lower), lower as f32], lip_conf));
    // 2.2: deepest point between the lips (behind their chord).
    let seg = polyline(&o, upper, lower);
    let mouth = farthest_from_chord(&seg, true)
        .map(|(i, _)| seg[i])
        .unwrap_or([o.xs((upper + lower) / 2), ((upper + lower) / 2) as f32]);
    out.insert(f(2, 2), (mouth, lip_conf * 0.9));
    // 9.15: deepest point between the tip and the upper lip.
    let seg = polyline(&o, tip_y, upper);
    let base = farthest_from_chord(&seg, true)
        .map(|(i, _)| seg[i])
        .unwrap_or([o.xs(tip_y + 4), tip_y as f32 + 4.0]);
    out.insert(f(9, 15), (base, 0.75));
    out.insert(f(9, 3), ([tip_x, tip_y as f32], 0.9));

    // 9.12: deepest point under the hull between the brow and the tip; the
    // window is set by the tip-to-chin height (the brow is ~0.7 of it above).
    let t_len = (chin_bottom[1] - tip_y as f32).max(8.0);
    let y_up = row(tip_y as f32 - 0.8 * t_len);
    let (bridge_y, depth) =
        deepest_under_hull(&o, y_up, tip_y).unwrap_or((row(tip_y as f32 - 0.35 * t_len), 0.0));
    let bridge = [o.xs(bridge_y), bridge_y as f32];
    out.insert(
        f(9, 12),
        (bridge, (depth / (0.05 * t_len)).clamp(0.2, 0.45)),
    );

    // Length unit of the README's normaliser (9.12–2.1).
    let l = ((chin_bottom[0] - bridge[0]).powi(2) + (chin_bottom[1] - bridge[1]).powi(2))
        .sqrt()
        .max(8.0);

    // 11.1: going up the outline from the brow, the first row whose pixels just
    // inside the outline stop being skin.
    let inset = (0.03 * l).max(2.0);
    let mut hairline = None;
    let mut run = 0;
    // Start above the brow, whose hairs also meet the outline.
    let y_brow = row(bridge[1] - 0.28 * l);
    let forehead = {
        let x = o.at(y_brow as f32).unwrap_or(bridge[0]) - 2.0 * inset;
        gray.mean_rect(
            x as isize - 2,
            y_brow as isize - 2,
            x as isize + 3,
            y_brow as isize + 3,
        )
    };
    for y in (top..=y_brow).rev() {
        let Some(x) = o.x[y] else { break };
        let xi = (x - inset).max(0.0) as usize;
        let x2 = (x - 2.0 * inset).max(0.0) as usize;
        let skin_here = (skin.get(xi, y) || skin.get(x2, y))
            && gray.get(xi, y).max(gray.get(x2, y)) > 0.6 * forehead;
        if skin_here {
            run = 0;
        } else {
            run += 1;
            if run >= (0.02 * l).max(2.0) as usize {
                hairline = Some(y + run - 1);
                break;
            }
        }
    }
    let (hl, hl_conf) = match hairline {
        Some(y) if (y as f32) < bridge[1] - 0.2 * l => (y, 0.6),
        _ => (row(bridge[1] - 0.55 * l), 0.2),
    };
    out.insert(f(11, 1), ([o.xs(hl), hl as f32], hl_conf));

    // Eye: darkest compact spot behind the bridge.
    let blur = gray.box_blur((0.012 * l).max(1.0) as usize);
    let ex0 = (bridge[0] - 0.34 * l).max(0.0) as usize;
    let ex1 = (bridge[0] - 0.06 * l).max(1.0) as usize;
    let ey0 = row(bridge[1] - 0.05 * l);
    let ey1 = row(bridge[1] + 0.16 * l);
    let mut dark = (f32::MAX, ex0, ey0);
    for y in ey0..=ey1 {
        for x in ex0..ex1.min(w) {
            if fg.get(x, y) && blur.get(x, y) < dark.0 {
                dark = (blur.get(x, y), x, y);
            }
        }
    }
    let skin_level = {
        let sx = (bridge[0] - 0.1 * l) as isize;
        let sy = (bridge[1] + 0.25 * l) as isize;
        gray.mean_rect(sx - 3, sy - 3, sx + 3, sy + 3)
    };
    let contrast = (skin_level - dark.0) / skin_level.max(1.0);
    let eye_conf = (contrast * 2.0).clamp(0.1, 0.7);
    // Extent of the dark eye opening along its row.
    let level = dark.0 + 0.45 * (skin_level - dark.0);
    let ey = dark.2;
    let ymin = ey.saturating_sub((0.015 * l) as usize);
    let ymax = (ey + (0.015 * l) as usize).min(h - 1);
    let darkest_in_col = |x: usize| {
        (ymin..=ymax)
            .map(|y| blur.get(x, y))
            .fold(f32::MAX, f32::min)
    };
    let mut front = dark.1;
    while front + 1 < ex1.min(w) + (0.05 * l) as usize
        && front + 1 < w
        && darkest_in_col(front + 1) < level
    {
        front += 1;
    }
    let mut back = dark.1;
    while back > ex0.saturating_sub((0.1 * l) as usize) && darkest_in_col(back - 1) < level {
        back -= 1;
    }
    let eye_front = [front as f32, ey as f32 + 0.02 * l];
    let eye_back = [back as f32, ey as f32];
    out.insert(f(3, 12), (eye_front, eye_conf));
    out.insert(f(3, 8), (eye_back, eye_conf * 0.8));

    // 4.6: outer end of the brow, behind and above the eye (by proportion, then
    // moved to the darkest nearby spot).
    let brow_guess = [bridge[0] - 0.34 * l, bridge[1] - 0.1 * l];
    let brow = darkest_near(&blur, fg, brow_guess, 0.05 * l);
    out.insert(f(4, 6), (brow, 0.25));

    // 8.4: follow the dark line between the lips backwards from 2.2.
    let (corner, corner_conf) = follow_mouth_line(&blur, mouth, l);
    out.insert(f(8, 4), (corner, corner_conf));

    // Ear top and lobe by the ear template; the jaw corner by proportion.
    for (id, p, c) in profile_ear::place(gray, bridge, l) {
        out.insert(id, (p, c));
    }
    out.insert(
        f(2, 14),
        ([bridge[0] - 0.95 * l, bridge[1] + 0.7 * l], 0.15),
    );

    if refine {
        refine_with_snake(&mut out, gray, &o);
    }
    for (p, _) in out.values_mut() {
        p[0] = p[0].clamp(0.0, (w - 1) as f32);
        p[1] = p[1].clamp(0.0, (h - 1) as f32);
    }
    Ok(out)
}

/// Darkest pixel of `plane` within radius `r` of `p` on the head.
fn darkest_near(plane: &Plane, fg: &Mask, p: [f32; 2], r: f32) -> [f32; 2] {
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
fn follow_mouth_line(blur: &Plane, start: [f32; 2], l: f32) -> ([f32; 2], f32) {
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

/// Snaps the outline points onto the silhouette edge with the greedy snake
/// (§4.2.1) run on the gradient magnitude along the front outline.
fn refine_with_snake(out: &mut Found, gray: &Plane, o: &Outline) {
    let Some(y0) = out.get(&f(9, 12)).map(|p| p.0[1] as usize) else {
        return;
    };
    let Some(y1) = out.get(&f(2, 10)).map(|p| p.0[1] as usize) else {
        return;
    };
    if y1 <= y0 + 4 {
        return;
    }
    let pts: Vec<[f32; 2]> = (y0..=y1)
        .step_by(2)
        .filter_map(|y| o.x[y].map(|x| [x, y as f32]))
        .collect();
    let (_, _, mag) = super::raster::sobel(gray);
    let fitted = snake::greedy(&pts, &mag, &snake::SnakeParams::thesis(), false);
    // The outline points between 9.12 and 2.10, where the snake runs (the
    // hairline 11.1 lies above that stretch).
    for id in ON_OUTLINE.iter().filter(|id| **id != f(11, 1)) {
        if let Some((p, _)) = out.get_mut(id) {
            // Move each point horizontally to the fitted contour at its row.
            if let Some(q) = fitted
                .iter()
                .min_by(|a, b| (a[1] - p[1]).abs().total_cmp(&(b[1] - p[1]).abs()))
            {
                if (q[1] - p[1]).abs() <= 2.0 && (q[0] - p[0]).abs() <= 3.0 {
                    p[0] = q[0];
                }
            }
        }
    }
}
