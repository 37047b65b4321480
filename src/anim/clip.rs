//! An animation clip from any of Mimic's sources — the thesis' key-frame file
//! (`.txt`), an MPEG-4 FAP file (`.fap`) or JSON (`.json`) — sampled at any
//! output frame rate and resolved to a [`FapPose`] for a model.
//!
//! JSON clips are objects with an `fps` and one of (first found wins): `faps`
//! (a list of FAP frames: `{"values": {"3": 120, …}, "viseme": …,
//! "expression": …}`), `states` (a list of `FaceState`s; `mimic play
//! --dump-states` writes both) or `arkit`
//! (a list of `{"jawOpen": 0.4, …}` weight maps).
//!
//! Timing: a key-frame file has no frame rate of its own: frame N of the file
//! is shown at `(N − 1) / fps` with the caller's fps. FAP files and JSON clips
//! carry theirs; sampling between their frames is linear. FAPs that a frame's
//! mask leaves out keep their last value (Greta and VREng behaviour).
//! This module does not render (see `cli::play`).

use super::arkit::{arkit_to_fap, ArkitError};
use super::fapfile::{parse_fap, FapFileError};
use super::fapmap::{FapPose, FapRig};
use super::keyframe::{parse_keyframes, KeyframeError};
use super::state::{Animation, Interpolation, Key};
use crate::files::LimitedReadError;
use crate::pose::FaceState;
use mimic_proto::fap::FapFrame;
use std::collections::BTreeMap;
use std::path::Path;

/// Largest clip file read (bytes).
pub const MAX_CLIP_BYTES: u64 = 64 << 20;

/// Why a clip could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ClipError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{0}: larger than the {MAX_CLIP_BYTES}-byte limit")]
    TooLarge(String),
    #[error("{0}: unknown animation format (use .txt key frames, .fap or .json)")]
    Format(String),
    #[error("key-frame file: {0}")]
    Keyframe(#[from] KeyframeError),
    #[error("FAP file: {0}")]
    Fap(#[from] FapFileError),
    #[error("JSON clip: {0}")]
    Json(String),
    #[error("JSON clip frame {frame}: {source}")]
    Arkit { frame: usize, source: ArkitError },
}

/// A loaded clip.
#[derive(Clone, Debug, PartialEq)]
pub enum Clip {
    /// Face states with in-betweens (key-frame files, JSON `states`).
    States(Animation),
    /// FAP frames on a timeline at `fps` (FAP files, JSON `faps`/`arkit`):
    /// (frame number, frame with held values), frame numbers increasing.
    Faps {
        fps: f32,
        frames: Vec<(u32, FapFrame)>,
    },
}

/// One sampled instant of a clip: a face state, or a FAP frame to resolve.
#[derive(Clone, Debug, PartialEq)]
pub enum ClipSample {
    State(FaceState),
    Fap(FapFrame),
}

impl Clip {
    /// The clip's own frame rate.
    pub fn fps(&self) -> f32 {
        match self {
            Clip::States(a) => a.fps,
            Clip::Faps { fps, .. } => *fps,
        }
    }

    /// Number of frames at the clip's own rate.
    pub fn frame_count(&self) -> u32 {
        match self {
            Clip::States(a) => a.frame_count,
            Clip::Faps { frames, .. } => frames.last().map_or(0, |f| f.0 + 1),
        }
    }

    /// Frames when played at `out_fps` (the duration kept, at least 1).
    pub fn frames_at(&self, out_fps: f32) -> u32 {
        let native = self.frame_count();
        if !(out_fps.is_finite() && out_fps > 0.0) || out_fps == self.fps() {
            return native.max(1);
        }
        ((native as f32 / self.fps() * out_fps).round() as u32).max(1)
    }

    /// The clip at time `t` seconds.
    pub fn sample(&self, t: f32) -> ClipSample {
        match self {
            Clip::States(a) => ClipSample::State(a.state_at_time(t)),
            Clip::Faps { fps, frames } => {
                let f = t * fps;
                let next = frames.partition_point(|(n, _)| (*n as f32) <= f);
                let Some(prev) = next.checked_sub(1).map(|i| &frames[i]) else {
                    return ClipSample::Fap(
                        frames.first().map(|f| f.1.clone()).unwrap_or_default(),
                    );
                };
                let Some(after) = frames.get(next) else {
                    return ClipSample::Fap(prev.1.clone());
                };
                let u = (f - prev.0 as f32) / (after.0 - prev.0) as f32;
                ClipSample::Fap(lerp_fap(&prev.1, &after.1, u))
            }
        }
    }

    /// Output frame `i` at `out_fps`.
    pub fn sample_frame(&self, i: u32, out_fps: f32) -> ClipSample {
        let fps = if out_fps.is_finite() && out_fps > 0.0 {
            out_fps
        } else {
            self.fps()
        };
        self.sample(i as f32 / fps)
    }
}

/// Linear blend of two FAP frames' values; high-level parameters switch at
/// the midpoint.
fn lerp_fap(a: &FapFrame, b: &FapFrame, u: f32) -> FapFrame {
    let mut values = BTreeMap::new();
    for n in a.values.keys().chain(b.values.keys()) {
        let (va, vb) = (a.get(*n), b.get(*n));
        values.insert(*n, va + (vb - va) * u);
    }
    let pick = if u < 0.5 { a } else { b };
    FapFrame {
        values,
        viseme: pick.viseme,
        expression: pick.expression,
    }
}

/// Resolves a sample on a model's FAP rig (states need no rig).
pub fn resolve(sample: ClipSample, rig: Option<&FapRig>) -> FapPose {
    match (sample, rig) {
        (ClipSample::State(state), _) => FapPose {
            state,
            ..FapPose::default()
        },
        (ClipSample::Fap(f), Some(rig)) => rig.apply(&f),
        (ClipSample::Fap(_), None) => FapPose::default(),
    }
}

/// Holds values across frames: each frame gets every FAP seen so far.
fn hold(frames: impl IntoIterator<Item = (u32, FapFrame)>) -> Vec<(u32, FapFrame)> {
    let mut held = FapFrame::default();
    let mut out = Vec::new();
    for (n, f) in frames {
        held.values.extend(f.values);
        if f.viseme.is_some() {
            held.viseme = f.viseme;
        }
        if f.expression.is_some() {
            held.expression = f.expression;
        }
        out.push((n, held.clone()));
    }
    out
}

/// Reads a clip file; the extension picks the format. `muscles` checks the
/// key-frame file's contraction count; `keyframe_fps` and `scheme` time it.
pub fn load_clip(
    path: &Path,
    muscles: Option<usize>,
    keyframe_fps: f32,
    scheme: Interpolation,
) -> Result<Clip, ClipError> {
    let name = path.display().to_string();
    let io = |source| ClipError::Io {
        path: name.clone(),
        source,
    };
    let bytes = match crate::files::read_limited(path, MAX_CLIP_BYTES) {
        Ok(bytes) => bytes,
        Err(LimitedReadError::Io(e)) => return Err(io(e)),
        Err(LimitedReadError::TooLarge { .. }) => return Err(ClipError::TooLarge(name)),
    };
    let text = String::from_utf8_lossy(&bytes);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("txt") | Some("anim") | Some("key") => {
            let f = parse_keyframes(&text, muscles)?;
            for w in &f.warnings {
                tracing::warn!(
                    "{name}: line {}, column {}: {}",
                    w.line,
                    w.column,
                    w.message
                );
            }
            Ok(Clip::States(f.to_animation(keyframe_fps, scheme)))
        }
        Some("fap") => {
            let f = parse_fap(&text)?;
            for w in &f.warnings {
                tracing::warn!("{name}: {}", w.message);
            }
            Ok(Clip::Faps {
                fps: f.fps,
                frames: hold(f.frames.into_iter().map(|f| (f.number, f.fap))),
            })
        }
        Some("json") => parse_json_clip(&text),
        _ => Err(ClipError::Format(name)),
    }
}

/// Reads a JSON clip (see the module doc).
pub fn parse_json_clip(text: &str) -> Result<Clip, ClipError> {
    let bad = |m: String| ClipError::Json(m);
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let fps = v
        .get("fps")
        .and_then(|f| f.as_f64())
        .filter(|f| f.is_finite() && *f > 0.0 && *f <= 1000.0)
        .ok_or_else(|| bad("needs \"fps\": a number in (0, 1000]".into()))? as f32;
    let list = |key: &str| v.get(key).and_then(|l| l.as_array());
    if let Some(faps) = list("faps") {
        let frames = faps
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let frame: FapFrame = serde_json::from_value(f.clone())
                    .map_err(|e| bad(format!("faps[{i}]: {e}")))?;
                frame
                    .validate()
                    .map_err(|e| bad(format!("faps[{i}]: {e}")))?;
                Ok((i as u32, frame))
            })
            .collect::<Result<Vec<_>, ClipError>>()?;
        return Ok(Clip::Faps {
            fps,
            frames: hold(frames),
        });
    }
    if let Some(states) = list("states") {
        let keys = states
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let state: FaceState = serde_json::from_value(s.clone())
                    .map_err(|e| bad(format!("states[{i}]: {e}")))?;
                Ok(Key {
                    frame: i as u32,
                    state,
                })
            })
            .collect::<Result<Vec<_>, ClipError>>()?;
        return Ok(Clip::States(Animation {
            fps,
            frame_count: keys.len() as u32,
            keys,
            scheme: Interpolation::Linear,
        }));
    }
    if let Some(weights) = list("arkit") {
        let frames = weights
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let map = w
                    .as_object()
                    .ok_or_else(|| bad(format!("arkit[{i}] is not an object")))?;
                let pairs: Vec<(&str, f32)> = map
                    .iter()
                    .map(|(k, v)| (k.as_str(), v.as_f64().map_or(f32::NAN, |x| x as f32)))
                    .collect();
                let frame =
                    arkit_to_fap(pairs).map_err(|source| ClipError::Arkit { frame: i, source })?;
                Ok((i as u32, frame))
            })
            .collect::<Result<Vec<_>, ClipError>>()?;
        return Ok(Clip::Faps { fps, frames });
    }
    Err(bad("needs one of \"states\", \"faps\" or \"arkit\"".into()))
}
