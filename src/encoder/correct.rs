//! The encoding driver and manual correction (issue item 7): decodes both
//! photos, runs the frontal and profile pipelines, overrides any user-supplied
//! points, re-estimates the dependent points around them, aligns the views and
//! computes FDP, FAPUs and parameters from the result.

use mimic_proto::FeatureId;

use super::intake::{self, View, WorkImage};
use super::segment::{self, Mask};
use super::types::{EncodeError, EncodeOptions, Encoding, ViewPoints};
use super::window::WorkMap;
use super::{
    align, checks, fdp, frontal, learned_front, learned_profile, params, profile, Corrections,
    EncodeMethod,
};

/// Intermediate per-view state (also used by `--debug`).
pub struct Analysed {
    pub work: WorkImage,
    pub fg: Mask,
    pub skin: Mask,
    pub points: ViewPoints,
}

/// Decodes and analyses one view.
pub fn analyse(bytes: &[u8], view: View, opts: &EncodeOptions) -> Result<Analysed, EncodeError> {
    let work = intake::decode(bytes, view, opts.max_pixels, opts.working_size)?;
    analyse_work(work, view, opts)
}

/// Analyses an already decoded working image.
pub fn analyse_work(
    work: WorkImage,
    view: View,
    opts: &EncodeOptions,
) -> Result<Analysed, EncodeError> {
    let right_rows = if view == View::Profile { 0.95 } else { 0.6 };
    let bg = segment::background(&work.rgb, right_rows);
    let fg = segment::foreground(&bg);
    let no_face = |reason: String| EncodeError::NoFace { view, reason };
    let area = fg.count() as f32 / (fg.w * fg.h) as f32;
    if area < 0.02 {
        return Err(no_face(format!(
            "nothing stands out from the background ({:.1} % of the image)",
            100.0 * area
        )));
    }
    let skin = segment::skin(&work.rgb, &fg);
    let found = match view {
        View::Front => {
            frontal::locate(&work.gray, &work.rgb, &fg, &skin, opts.refine).map(|(f, _)| f)
        }
        View::Profile => profile::locate(&work.gray, &fg, &skin, opts.refine),
    }
    .map_err(no_face)?;
    let mut points = ViewPoints::new(work.input_width, work.input_height, view);
    for (id, (p, c)) in found {
        points.set(id, work.to_input(p), c);
    }
    // Area sanity: a head covering almost the whole frame, or a sliver, is doubtful.
    if !(0.05..=0.95).contains(&area) {
        for c in points.confidence.values_mut() {
            *c *= 0.5;
        }
    }
    Ok(Analysed {
        work,
        fg,
        skin,
        points,
    })
}

/// Like [`super::encode_pair`], with some points fixed by the user. Fixed points
/// keep their positions (confidence 1); the points derived from them are
/// re-estimated, the views re-aligned and all parameters recomputed.
pub fn encode_with_corrections(
    front: &[u8],
    profile: &[u8],
    opts: &EncodeOptions,
    corrections: &Corrections,
) -> Result<Encoding, EncodeError> {
    let front = intake::decode_oriented(front, View::Front, opts.max_pixels)?;
    let profile = intake::decode_oriented(profile, View::Profile, opts.max_pixels)?;
    encode_photos(&front, &profile, opts, corrections)
}

/// Encodes an already decoded pair (full resolution, EXIF orientation
/// applied, as [`intake::decode_oriented`] gives them): the entry point of
/// the build pipeline, which decodes each photo once.
pub fn encode_photos(
    front: &image::RgbImage,
    profile: &image::RgbImage,
    opts: &EncodeOptions,
    corrections: &Corrections,
) -> Result<Encoding, EncodeError> {
    let enc = match opts.method {
        EncodeMethod::Thesis => encode_thesis(front, profile, opts, corrections)?,
        EncodeMethod::Learned => encode_learned(front, profile, opts, corrections)?,
    };
    if opts.refuse_implausible {
        if let Some(r) = checks::refusal(&enc.checks) {
            return Err(EncodeError::Refused(r));
        }
    }
    Ok(enc)
}

fn encode_thesis(
    front: &image::RgbImage,
    profile: &image::RgbImage,
    opts: &EncodeOptions,
    corrections: &Corrections,
) -> Result<Encoding, EncodeError> {
    let f = analyse_work(
        intake::from_rgb8(front, opts.working_size),
        View::Front,
        opts,
    )?;
    let p = analyse_work(
        intake::from_rgb8(profile, opts.working_size),
        View::Profile,
        opts,
    )?;
    let map = WorkMap::Reduced {
        factor: p.work.factor,
    };
    let mut enc = finish_with_outline(f.points, p.points, corrections, Some((&p.fg, &map)))?;
    enc.checks = checks::evaluate(&enc, (1.0, 0.0), (1.0, 0.0));
    Ok(enc)
}

fn encode_learned(
    front: &image::RgbImage,
    profile: &image::RgbImage,
    opts: &EncodeOptions,
    corrections: &Corrections,
) -> Result<Encoding, EncodeError> {
    let f = learned_front::analyse(front, opts)?;
    let p = learned_profile::analyse(profile, opts)?;
    // The user corrects points on the photo as given; the profile's points
    // are in the right-facing (mirrored) photo.
    let mut fixes = corrections.clone();
    if p.mirrored {
        let w = profile.width() as f32;
        for q in fixes.profile.values_mut() {
            q[0] = w - q[0];
        }
    }
    let mut enc = finish_with_outline(f.points, p.points, &fixes, Some((&p.fg, &p.map)))?;
    enc.method = EncodeMethod::Learned;
    enc.profile_mirrored = p.mirrored;
    enc.checks = checks::evaluate(
        &enc,
        (f.face_score, f.sharpness),
        (p.detection.score, p.sharpness),
    );
    if let (Some(a), Some(b)) = (f.skin, p.skin) {
        enc.checks.skin_tone_difference = (a[0] - b[0]).hypot(a[1] - b[1]);
    }
    if p.mirrored {
        enc.profile = enc.profile.mirrored();
    }
    Ok(enc)
}

/// Applies corrections, aligns and derives FDP, FAPU and parameters.
pub fn finish(
    front: ViewPoints,
    profile: ViewPoints,
    corrections: &Corrections,
) -> Result<Encoding, EncodeError> {
    finish_with_outline(front, profile, corrections, None)
}

/// [`finish`] with the profile's head mask (and its working-image factor), so
/// outline points whose height the alignment repaired are put back onto the
/// silhouette at their new height.
pub fn finish_with_outline(
    mut front: ViewPoints,
    mut profile: ViewPoints,
    corrections: &Corrections,
    profile_fg: Option<(&Mask, &WorkMap)>,
) -> Result<Encoding, EncodeError> {
    let mut fixed = Vec::new();
    for (view, vp, fixes) in [
        (View::Front, &mut front, &corrections.front),
        (View::Profile, &mut profile, &corrections.profile),
    ] {
        for (&id, &p) in fixes {
            check_point(view, id, p, vp)?;
            let old = vp.get(id);
            vp.set(id, p, 1.0);
            fixed.push((view, id));
            if let Some(old) = old {
                rederive(vp, id, old, p, fixes);
            }
        }
    }
    let alignment = align::align(&mut front, &mut profile, &fixed);
    // Ears: the frontal photo measures their height (skin-outline bulge); the
    // profile has no such cue, so its ear heights follow the frontal ones.
    for id in [FeatureId::of(10, 2), FeatureId::of(10, 6)] {
        let (Some(pf), Some(&cf)) = (front.get(id), front.confidence.get(&id)) else {
            continue;
        };
        let weak = profile.confidence.get(&id).is_none_or(|&c| c < 0.3);
        if cf >= 0.35 && weak && !corrections.profile.contains_key(&id) && alignment.scale > 0.0 {
            if let Some(p) = profile.points.get_mut(&id) {
                p[1] = (pf[1] - alignment.offset) / alignment.scale;
            }
        }
    }
    if let Some((fg, map)) = profile_fg {
        for (id, view) in &alignment.repaired {
            if *view == View::Profile && profile::ON_OUTLINE.contains(id) {
                if let Some(p) = profile.points.get_mut(id) {
                    profile::snap_to_outline(fg, map, p);
                }
            }
        }
    }
    let fdp = fdp::fdp_points(&front, &profile, &alignment);
    let fapu = fdp::Fapu::from_fdp(&fdp);
    let params = params::FaceParams::from_views(&front, &profile, &alignment);
    Ok(Encoding {
        front,
        profile,
        alignment,
        fdp,
        fapu,
        params,
        method: super::EncodeMethod::Thesis,
        checks: Default::default(),
        profile_mirrored: false,
    })
}

fn check_point(view: View, id: FeatureId, p: [f32; 2], vp: &ViewPoints) -> Result<(), EncodeError> {
    let bad = |reason: &str| EncodeError::BadCorrection {
        view,
        id,
        reason: reason.to_string(),
    };
    if !p[0].is_finite() || !p[1].is_finite() {
        return Err(bad("coordinates must be finite numbers"));
    }
    if p[0] < 0.0 || p[1] < 0.0 || p[0] > vp.width as f32 || p[1] > vp.height as f32 {
        return Err(bad("outside the image"));
    }
    let allowed = match view {
        View::Front => {
            mimic_proto::feature::MODEL_FEATURES.contains(&id) && id != FeatureId::Throat
        }
        View::Profile => mimic_proto::feature::PROFILE_FEATURES.contains(&id),
    };
    if !allowed {
        return Err(bad("the encoder does not report this point in this view"));
    }
    Ok(())
}

/// Points that were estimated from another point move with it when the user
/// corrects it (unless the user fixed them too).
fn dependants(id: FeatureId) -> Vec<FeatureId> {
    let f = FeatureId::of;
    match id {
        FeatureId::Fdp { group: 3, index: 5 } => vec![
            f(3, 1),
            f(3, 3),
            f(3, 7),
            f(3, 11),
            f(4, 1),
            f(4, 3),
            f(4, 5),
        ],
        FeatureId::Fdp { group: 3, index: 6 } => vec![
            f(3, 2),
            f(3, 4),
            f(3, 8),
            f(3, 12),
            f(4, 2),
            f(4, 4),
            f(4, 6),
        ],
        FeatureId::Fdp {
            group: 9,
            index: 15,
        } => vec![f(9, 3), f(9, 1), f(9, 2), f(9, 4), f(9, 5)],
        FeatureId::Fdp { group: 2, index: 2 } => vec![f(2, 3), f(8, 1), f(8, 2), f(8, 9), f(8, 10)],
        FeatureId::Fdp { group: 2, index: 1 } => vec![f(2, 10), f(2, 11), f(2, 12)],
        FeatureId::Fdp {
            group: 9,
            index: 12,
        } => vec![f(3, 12), f(3, 8), f(4, 6), f(10, 2), f(10, 6), f(2, 14)],
        _ => Vec::new(),
    }
}

/// Moves the dependants of a corrected point by the same displacement, scaled
/// down for lower-confidence (more guessed) points not at all.
fn rederive(
    vp: &mut ViewPoints,
    id: FeatureId,
    old: [f32; 2],
    new: [f32; 2],
    fixes: &std::collections::BTreeMap<FeatureId, [f32; 2]>,
) {
    let (dx, dy) = (new[0] - old[0], new[1] - old[1]);
    for dep in &dependants(id) {
        if fixes.contains_key(dep) {
            continue;
        }
        if let Some(q) = vp.points.get_mut(dep) {
            q[0] += dx;
            q[1] += dy;
        }
    }
}
