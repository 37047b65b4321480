//! Animation over time: key frames of [`FaceState`], the three in-between
//! schemes (the thesis' `cosine`, `ease-in-out`, `linear`) and sampling a
//! key-framed [`Animation`] at any frame or time.
//!
//! The state type itself is `pose::FaceState` (head rotation, jaw, one
//! contraction per muscle, optional gaze). This module does not read files
//! (see `keyframe` and `fapfile`) or pose meshes (see `pose`).

use crate::pose::FaceState;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How in-between frames move from one key to the next.
///
/// With `u` = the fraction of the way from key 1 to key 2 (0 at key 1, 1 at
/// key 2), each scheme gives the blend weight `w(u)` of key 2:
///
/// | scheme | `w(u)` | speed at key 1 | speed at key 2 |
/// |---|---|---|---|
/// | `cosine` | `1 − cos(uπ/2)` | 0 | π/2 (fastest) |
/// | `ease-in-out` | `(1 − cos(uπ))/2` | 0 | 0 |
/// | `linear` | `u` | 1 | 1 |
///
/// `cosine` is thesis eq. 6.4, `t_Bi = t1 + Δt(1 − cos θ)` with
/// `θ = iπ/(2(n+1))` for in-between `i` of `n`: with `u = i/(n+1)` the
/// in-between shows the state of time `t_Bi`, so motion starts slowly and
/// accelerates into the next key ("also known as acceleration", §6.2.2).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// Thesis eq. 6.4: accelerates into the next key.
    #[default]
    Cosine,
    /// Raised cosine: starts and ends at rest.
    EaseInOut,
    /// Constant speed.
    Linear,
}

impl Interpolation {
    /// Every scheme, for listing.
    pub const ALL: [Interpolation; 3] = [
        Interpolation::Cosine,
        Interpolation::EaseInOut,
        Interpolation::Linear,
    ];

    /// Blend weight of the next key at fraction `u` (clamped to 0..=1);
    /// exactly 0 at `u = 0` and exactly 1 at `u = 1`.
    pub fn weight(self, u: f32) -> f32 {
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
        if u == 0.0 || u == 1.0 {
            return u;
        }
        let half_pi = std::f32::consts::FRAC_PI_2;
        match self {
            Interpolation::Cosine => 1.0 - (u * half_pi).cos(),
            Interpolation::EaseInOut => 0.5 * (1.0 - (u * std::f32::consts::PI).cos()),
            Interpolation::Linear => u,
        }
    }

    /// Thesis eq. 6.4 literally: display time of in-between `i` (1..=n) of
    /// `n` between keys at times `t1` and `t1 + dt`.
    pub fn thesis_display_time(t1: f32, dt: f32, i: u32, n: u32) -> f32 {
        let theta = i as f32 * std::f32::consts::PI / (2.0 * (n as f32 + 1.0));
        t1 + dt * (1.0 - theta.cos())
    }

    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Cosine => "cosine",
            Interpolation::EaseInOut => "ease-in-out",
            Interpolation::Linear => "linear",
        }
    }
}

impl fmt::Display for Interpolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Interpolation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Interpolation::ALL
            .into_iter()
            .find(|i| i.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown interpolation {s:?} (cosine, ease-in-out, linear)"))
    }
}

fn mix(a: f32, b: f32, w: f32) -> f32 {
    a + (b - a) * w
}

/// The state `w` of the way from `a` to `b` (`w` = 0 gives `a`, 1 gives `b`).
///
/// Contraction vectors of different lengths are padded with 0 (a missing
/// entry means relaxed); a missing gaze counts as straight ahead, and the
/// result has a gaze when either side has one.
pub fn blend_states(a: &FaceState, b: &FaceState, w: f32) -> FaceState {
    if w == 0.0 {
        return a.clone();
    }
    if w == 1.0 {
        return b.clone();
    }
    let n = a.contractions.len().max(b.contractions.len());
    let at = |v: &[f32], i: usize| v.get(i).copied().unwrap_or(0.0);
    let gaze = match (a.gaze, b.gaze) {
        (None, None) => None,
        (ga, gb) => {
            let (ga, gb) = (ga.unwrap_or([0.0; 2]), gb.unwrap_or([0.0; 2]));
            Some([mix(ga[0], gb[0], w), mix(ga[1], gb[1], w)])
        }
    };
    FaceState {
        head: a.head + (b.head - a.head) * w,
        jaw: mix(a.jaw, b.jaw, w),
        contractions: (0..n)
            .map(|i| mix(at(&a.contractions, i), at(&b.contractions, i), w))
            .collect(),
        gaze,
    }
}

/// One key frame: a frame number (0-based) and the state it shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Key {
    pub frame: u32,
    pub state: FaceState,
}

/// A key-framed animation: `frame_count` frames at `fps`, keys in increasing
/// frame order, in-betweens by `scheme`. Before the first key the first key's
/// state holds; after the last key the last one holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Animation {
    pub fps: f32,
    pub frame_count: u32,
    pub keys: Vec<Key>,
    pub scheme: Interpolation,
}

impl Animation {
    /// Duration in seconds (`frame_count / fps`).
    pub fn duration(&self) -> f32 {
        if self.fps > 0.0 {
            self.frame_count as f32 / self.fps
        } else {
            0.0
        }
    }

    /// The state at a (possibly fractional) frame position.
    pub fn state_at(&self, frame: f32) -> FaceState {
        let keys = &self.keys;
        let Some(first) = keys.first() else {
            return FaceState::default();
        };
        // Index of the first key strictly after `frame`.
        let next = keys.partition_point(|k| k.frame as f32 <= frame);
        if next == 0 {
            return first.state.clone();
        }
        let prev = &keys[next - 1];
        match keys.get(next) {
            None => prev.state.clone(),
            Some(k2) => {
                let span = (k2.frame - prev.frame) as f32;
                let u = (frame - prev.frame as f32) / span;
                blend_states(&prev.state, &k2.state, self.scheme.weight(u))
            }
        }
    }

    /// The state at a time in seconds from the start.
    pub fn state_at_time(&self, seconds: f32) -> FaceState {
        self.state_at(seconds * self.fps)
    }

    /// Every frame's state, frames 0..frame_count.
    pub fn frames(&self) -> impl Iterator<Item = FaceState> + '_ {
        (0..self.frame_count).map(|f| self.state_at(f as f32))
    }

    /// The states sampled at `out_fps` over the animation's duration
    /// (resampling when it differs from the animation's own rate).
    pub fn resample(&self, out_fps: f32) -> Vec<FaceState> {
        if out_fps <= 0.0 || !out_fps.is_finite() || self.fps <= 0.0 {
            return self.frames().collect();
        }
        let count = (self.duration() * out_fps).round().max(1.0) as u32;
        (0..count)
            .map(|i| self.state_at_time(i as f32 / out_fps))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn st(jaw: f32, c: &[f32]) -> FaceState {
        FaceState {
            head: Vec3::new(jaw, -jaw, 0.0),
            jaw,
            contractions: c.to_vec(),
            gaze: None,
        }
    }

    #[test]
    fn cosine_scheme_is_thesis_equation_6_4() {
        // n = 3 in-betweens between keys at t = 0 and t = 4.
        for i in 1..=3 {
            let t = Interpolation::thesis_display_time(0.0, 4.0, i, 3);
            let w = Interpolation::Cosine.weight(i as f32 / 4.0);
            assert!((t / 4.0 - w).abs() < 1e-6);
        }
        // Accelerates: successive steps grow.
        let w: Vec<f32> = (0..=4)
            .map(|i| Interpolation::Cosine.weight(i as f32 / 4.0))
            .collect();
        for k in 1..4 {
            assert!(w[k + 1] - w[k] > w[k] - w[k - 1]);
        }
    }

    #[test]
    fn keys_are_hit_exactly_and_in_betweens_are_monotone() {
        let anim = |scheme| Animation {
            fps: 25.0,
            frame_count: 30,
            keys: vec![
                Key {
                    frame: 2,
                    state: st(0.0, &[0.0, 1.0]),
                },
                Key {
                    frame: 11,
                    state: st(3.0, &[2.0, 0.5]),
                },
                Key {
                    frame: 20,
                    state: st(3.5, &[2.5, 0.0, 1.0]),
                },
            ],
            scheme,
        };
        for scheme in Interpolation::ALL {
            let a = anim(scheme);
            for k in &a.keys {
                let s = a.state_at(k.frame as f32);
                assert_eq!(s.jaw, k.state.jaw, "{scheme}");
                assert_eq!(
                    s.contractions[..k.state.contractions.len()],
                    k.state.contractions[..]
                );
            }
            assert_eq!(a.state_at(0.0), a.keys[0].state);
            assert_eq!(a.state_at(29.0), a.keys[2].state);
            let frames: Vec<FaceState> = a.frames().collect();
            for f in 3..20 {
                assert!(frames[f].jaw >= frames[f - 1].jaw, "{scheme} frame {f}");
                if f <= 11 {
                    assert!(frames[f].contractions[1] <= frames[f - 1].contractions[1]);
                }
            }
        }
    }

    #[test]
    fn blending_pads_missing_entries_and_gaze() {
        let mut a = st(1.0, &[1.0]);
        let mut b = st(3.0, &[3.0, 2.0]);
        b.gaze = Some([10.0, -4.0]);
        let m = blend_states(&a, &b, 0.5);
        assert_eq!(m.contractions, vec![2.0, 1.0]);
        assert_eq!(m.gaze, Some([5.0, -2.0]));
        assert_eq!(m.jaw, 2.0);
        a.gaze = None;
        assert_eq!(blend_states(&a, &b, 0.0), a);
    }

    #[test]
    fn resampling_keeps_the_duration() {
        let a = Animation {
            fps: 10.0,
            frame_count: 10,
            keys: vec![
                Key {
                    frame: 0,
                    state: st(0.0, &[]),
                },
                Key {
                    frame: 9,
                    state: st(4.0, &[]),
                },
            ],
            scheme: Interpolation::Linear,
        };
        let out = a.resample(25.0);
        assert_eq!(out.len(), 25);
        assert!((out[5].jaw - a.state_at(2.0).jaw).abs() < 1e-5);
        assert_eq!(
            "ease-in-out".parse::<Interpolation>(),
            Ok(Interpolation::EaseInOut)
        );
        assert!("spline".parse::<Interpolation>().is_err());
    }
}
