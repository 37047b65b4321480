//! The parts of a FAP file line by line: header, value lines (with the FAP 1/2
//! forms) and the frame timeline (re-basing, timestamps).

use super::{
    value_counts, FapFile, FapFileError, FapFileFrame, FapReadOptions, Raw, Timing, Warning,
    MAX_FRAME_NUMBER,
};
use mimic_proto::fap::{ExpressionParam, FapFrame, VisemeParam, FAP_COUNT};

pub(super) fn read_header(
    toks: &[(usize, &str)],
    line: usize,
    file: &mut FapFile,
) -> Result<(), FapFileError> {
    let bad = |reason: String| FapFileError::Header { line, reason };
    if let [(_, only)] = toks {
        if let Ok(chunk) = only.parse::<i64>() {
            file.chunk = Some(chunk);
            return Ok(());
        }
    }
    if toks.len() < 4 {
        return Err(bad(format!(
            "expected `version name fps nframes`, a SEMAINE chunk's single integer or a 68-value mask line, found {} tokens",
            toks.len()
        )));
    }
    let version = toks[0].1;
    if version.parse::<f32>().map_or(true, |v| !v.is_finite()) {
        return Err(bad(format!("version {version:?} is not a number")));
    }
    let fps_tok = toks[toks.len() - 2].1;
    let fps: f32 = fps_tok
        .parse()
        .ok()
        .filter(|f: &f32| f.is_finite() && *f > 0.0 && *f <= 1000.0)
        .ok_or_else(|| {
            bad(format!(
                "frame rate {fps_tok:?} is not a number in (0, 1000]"
            ))
        })?;
    let n_tok = toks[toks.len() - 1].1;
    let n: u32 = n_tok
        .parse()
        .ok()
        .filter(|n| *n <= MAX_FRAME_NUMBER)
        .ok_or_else(|| {
            bad(format!(
                "frame count {n_tok:?} is not an integer up to {MAX_FRAME_NUMBER}"
            ))
        })?;
    let name: Vec<&str> = toks[1..toks.len() - 2].iter().map(|t| t.1).collect();
    file.version = Some(version.to_string());
    file.name = Some(name.join(" "));
    file.fps = fps;
    file.declared_frames = Some(n);
    Ok(())
}

pub(super) fn read_values(
    toks: &[(usize, &str)],
    mask: &[bool; FAP_COUNT],
    line: usize,
    frame: usize,
    file: &FapFile,
    options: FapReadOptions,
) -> Result<Raw, FapFileError> {
    let (single, multi) = value_counts(mask);
    let got = toks.len().saturating_sub(1);
    let multi_form = if got == multi {
        true
    } else if got == single {
        false
    } else {
        return Err(FapFileError::ValueCount {
            line,
            frame,
            got,
            single,
            multi,
        });
    };
    let number_tok = toks[0];
    let number: f64 = number_tok
        .1
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v >= 0.0)
        .ok_or_else(|| FapFileError::Number {
            line,
            column: number_tok.0,
            frame,
            what: "frame number",
            token: number_tok.1.chars().take(40).collect(),
        })?;
    let scale = if options.vreng_v20_scale && file.version.as_deref() == Some("2.0") {
        1.0 / 20.0
    } else {
        1.0
    };
    let mut it = toks[1..].iter();
    let mut next = |what: &'static str| -> Result<f32, FapFileError> {
        let (column, t) = it.next().copied().unwrap_or((0, ""));
        t.parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| FapFileError::Number {
                line,
                column,
                frame,
                what,
                token: t.chars().take(40).collect(),
            })
    };
    let mut fap = FapFrame::default();
    let small = |v: f32| v.clamp(0.0, 255.0).round() as u8;
    for (i, _) in mask.iter().enumerate().filter(|(_, b)| **b) {
        let number = (i + 1) as u8;
        match (number, multi_form) {
            (1, true) => {
                let [a, b, c, d] = [
                    next("viseme")?,
                    next("viseme")?,
                    next("viseme")?,
                    next("viseme")?,
                ];
                fap.viseme = Some(VisemeParam {
                    select1: small(a),
                    select2: small(b),
                    blend: small(c),
                    def: small(d),
                });
            }
            (1, false) => {
                let v = next("viseme")?;
                fap.viseme = Some(VisemeParam {
                    select1: small(v),
                    select2: small(v),
                    blend: 63,
                    def: 0,
                });
            }
            (2, true) => {
                let mut e = [0u8; 6];
                for slot in &mut e {
                    *slot = small(next("expression")?);
                }
                fap.expression = Some(ExpressionParam {
                    select1: e[0],
                    intensity1: e[1],
                    select2: e[2],
                    intensity2: e[3],
                    init_face: e[4],
                    def: e[5],
                });
            }
            (2, false) => {
                let v = next("expression")?;
                fap.expression = Some(ExpressionParam {
                    select1: small(v),
                    intensity1: 63,
                    ..Default::default()
                });
            }
            _ => {
                fap.values.insert(number, next("FAP value")? * scale);
            }
        }
    }
    fap.validate().map_err(|e| FapFileError::Number {
        line,
        column: number_tok.0,
        frame,
        what: "high-level FAP",
        token: e.to_string(),
    })?;
    Ok(Raw { line, number, fap })
}

/// Re-bases frame numbers to start at 0, detecting millisecond timestamps.
pub(super) fn rebase(file: &mut FapFile, raws: Vec<Raw>) -> Result<(), FapFileError> {
    let first = raws[0].number;
    let integral = raws.iter().all(|r| r.number.fract() == 0.0);
    let steps: Vec<f64> = raws.windows(2).map(|w| w[1].number - w[0].number).collect();
    let fps = f64::from(file.fps);
    let steps_near =
        |step: f64| !steps.is_empty() && steps.iter().all(|s| (s - step).abs() <= 0.25 * step);
    file.timing = if file.chunk.is_some() || (integral && fps <= 100.0 && steps_near(1000.0 / fps))
    {
        Timing::Milliseconds
    } else if !integral && steps_near(1.0 / fps) {
        Timing::Seconds
    } else if integral {
        Timing::FrameNumbers
    } else {
        let r = raws
            .iter()
            .find(|r| r.number.fract() != 0.0)
            .unwrap_or(&raws[0]);
        return Err(FapFileError::Number {
            line: r.line,
            column: 1,
            frame: 1,
            what: "frame number (not an integer, nor seconds 1/fps apart)",
            token: r.number.to_string(),
        });
    };
    let per_unit = match file.timing {
        Timing::FrameNumbers => 1.0,
        Timing::Milliseconds => 1000.0 / fps,
        Timing::Seconds => 1.0 / fps,
    };
    let mut previous: Option<i64> = None;
    for (k, r) in raws.into_iter().enumerate() {
        let rel = r.number - first;
        let number = (rel / per_unit).round().min(1e12) as i64;
        if let Some(p) = previous {
            if number <= p {
                return Err(FapFileError::Order {
                    line: r.line,
                    frame: k + 1,
                    number,
                    previous: p,
                });
            }
        }
        if number > i64::from(MAX_FRAME_NUMBER) {
            return Err(FapFileError::FrameLimit {
                line: r.line,
                frame: k + 1,
                number,
            });
        }
        previous = Some(number);
        file.frames.push(FapFileFrame {
            number: number as u32,
            fap: r.fap,
        });
    }
    if let Some(n) = file.declared_frames {
        if n as usize != file.frames.len() {
            file.warnings.push(Warning {
                line: 1,
                column: 1,
                message: format!(
                    "header declares {n} frames, the file has {}",
                    file.frames.len()
                ),
            });
        }
    }
    Ok(())
}
