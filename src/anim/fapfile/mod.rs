//! MPEG-4 FAP text files (`.fap`) in every dialect described in
//! `research/mpeg4-fba.md` §7, and a writer.
//!
//! Accepted: `#` comment and blank lines anywhere; an optional header
//! `version name fps nframes` (the name may contain spaces, so the header has
//! 4 or more tokens: version first, fps and frame count last), or a SEMAINE
//! chunk's first line holding a single integer (then the value lines always
//! start with a millisecond time, at 25 fps); mask lines of
//! 68 or 69 (Greta) 0/1 values; value lines starting with a frame number or a
//! millisecond timestamp; FAP 1/FAP 2 as 4/6 values (Xface, Greta C++) or one
//! value (Greta Java, VREng), told apart by the line's token count; a value
//! line without a new mask reuses the previous mask; CRLF, tabs, integer or
//! decimal values. Frame numbers are re-based so the first frame is 0 (2.0
//! files count from 1). VREng's division of version-2.0 values by 20 is not
//! applied by default (the public 2.0 sample closes its eyelids with 1080
//! IRISD, a full closure in standard units); [`FapReadOptions::vreng_v20_scale`]
//! turns it on. This module reads and writes numbers; mapping FAPs onto a face
//! is `fapmap`'s job.

mod lines;
mod write;

pub use write::write_fap;

use super::keyframe::Warning;
use lines::{read_header, read_values, rebase};
use mimic_proto::fap::{FapFrame, FAP_COUNT};

/// Largest accepted file (bytes).
pub const MAX_FILE_BYTES: usize = 64 << 20;
/// Largest accepted frame number after re-basing.
pub const MAX_FRAME_NUMBER: u32 = 1_000_000;
/// Frame rate assumed for files without a header (Greta's 25 fps).
pub const DEFAULT_FPS: f32 = 25.0;

/// Reader switches for producer quirks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FapReadOptions {
    /// Divide every value of a version-2.0 file by 20, as VREng does.
    pub vreng_v20_scale: bool,
}

/// A parsed FAP file.
#[derive(Clone, Debug, PartialEq)]
pub struct FapFile {
    /// Header version token (`2.1`), if there was a header.
    pub version: Option<String>,
    /// Header name (often a path), if there was a header.
    pub name: Option<String>,
    pub fps: f32,
    /// Frame count the header declares.
    pub declared_frames: Option<u32>,
    /// The single integer a SEMAINE chunk's first line holds (kept as read;
    /// `None` for the other dialects).
    pub chunk: Option<i64>,
    /// Frames in file order with re-based frame numbers (first = 0).
    pub frames: Vec<FapFileFrame>,
    /// What the first number of each value line was.
    pub timing: Timing,
    pub warnings: Vec<Warning>,
}

/// What the leading number of the value lines counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    /// Frame numbers (the usual case).
    FrameNumbers,
    /// Milliseconds (lines about `1000 / fps` apart, fps ≤ 100, or any SEMAINE
    /// chunk), converted to frames.
    Milliseconds,
    /// Seconds (non-integral, about `1 / fps` apart), converted to frames.
    Seconds,
}

/// One frame of a FAP file: only the FAPs its mask sets.
#[derive(Clone, Debug, PartialEq)]
pub struct FapFileFrame {
    /// Frame number on the timeline (0-based; frame `k` plays at `k / fps` s).
    pub number: u32,
    pub fap: FapFrame,
}

/// Why a FAP file could not be read. `frame` counts frames from 1 in file order.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FapFileError {
    #[error("file is {0} bytes, more than the {MAX_FILE_BYTES}-byte limit")]
    TooLarge(usize),
    #[error("the file has no frames")]
    Empty,
    #[error("line {line}: bad header: {reason}")]
    Header { line: usize, reason: String },
    #[error("line {line}, column {column} (frame {frame}): bad mask line: {reason}")]
    Mask {
        line: usize,
        column: usize,
        frame: usize,
        reason: String,
    },
    #[error("line {line} (frame {frame}): a value line needs a mask line before it")]
    NoMask { line: usize, frame: usize },
    #[error("line {line} (frame {frame}): {got} values after the frame number, the mask needs {single}{}", multi_hint(*single, *multi))]
    ValueCount {
        line: usize,
        frame: usize,
        got: usize,
        single: usize,
        multi: usize,
    },
    #[error("line {line}, column {column} (frame {frame}): {what} {token:?} is not valid")]
    Number {
        line: usize,
        column: usize,
        frame: usize,
        what: &'static str,
        token: String,
    },
    #[error("line {line} (frame {frame}): frame number {number} does not follow {previous}")]
    Order {
        line: usize,
        frame: usize,
        number: i64,
        previous: i64,
    },
    #[error(
        "line {line} (frame {frame}): frame number {number} exceeds the limit {MAX_FRAME_NUMBER}"
    )]
    FrameLimit {
        line: usize,
        frame: usize,
        number: i64,
    },
}

fn multi_hint(single: usize, multi: usize) -> String {
    if single == multi {
        String::new()
    } else {
        format!(" (or {multi} with FAP 1/2 in their multi-value form)")
    }
}

fn tokens_with_columns(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut col = 0usize;
    let mut start: Option<(usize, usize)> = None;
    let bytes: Vec<(usize, char)> = line.char_indices().collect();
    let mut out = Vec::new();
    for (b, ch) in bytes {
        col += 1;
        if ch.is_whitespace() {
            if let Some((s, c)) = start.take() {
                out.push((c, &line[s..b]));
            }
        } else if start.is_none() {
            start = Some((b, col));
        }
    }
    if let Some((s, c)) = start {
        out.push((c, &line[s..]));
    }
    out.into_iter()
}

fn is_mask_line(tokens: &[(usize, &str)]) -> bool {
    (tokens.len() == FAP_COUNT || tokens.len() == FAP_COUNT + 1)
        && tokens.iter().all(|(_, t)| *t == "0" || *t == "1")
}

/// Values a value line must hold after its frame number for this mask: FAP 1/2
/// as one value each, or as 4 and 6 values.
fn value_counts(mask: &[bool; FAP_COUNT]) -> (usize, usize) {
    let set = mask.iter().filter(|b| **b).count();
    (
        set,
        set + 3 * usize::from(mask[0]) + 5 * usize::from(mask[1]),
    )
}

pub(crate) struct Raw {
    line: usize,
    number: f64,
    fap: FapFrame,
}

/// Reads a FAP file with the default options.
pub fn parse_fap(text: &str) -> Result<FapFile, FapFileError> {
    parse_fap_with(text, FapReadOptions::default())
}

/// Reads a FAP file.
pub fn parse_fap_with(text: &str, options: FapReadOptions) -> Result<FapFile, FapFileError> {
    if text.len() > MAX_FILE_BYTES {
        return Err(FapFileError::TooLarge(text.len()));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut file = FapFile {
        version: None,
        name: None,
        fps: DEFAULT_FPS,
        declared_frames: None,
        chunk: None,
        frames: Vec::new(),
        timing: Timing::FrameNumbers,
        warnings: Vec::new(),
    };
    let mut mask: Option<[bool; FAP_COUNT]> = None;
    let mut raws: Vec<Raw> = Vec::new();
    let mut seen_content = false;
    let mut after_mask = false;
    for (l, line) in text.split('\n').enumerate() {
        let line_no = l + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let toks: Vec<(usize, &str)> = tokens_with_columns(line).take(FAP_COUNT + 16).collect();
        let frame = raws.len() + 1;
        if !seen_content {
            seen_content = true;
            if !is_mask_line(&toks) {
                read_header(&toks, line_no, &mut file)?;
                continue;
            }
        }
        let expecting_values = after_mask;
        after_mask = false;
        if !expecting_values && is_mask_line(&toks) {
            let mut m = [false; FAP_COUNT];
            for (i, (_, t)) in toks.iter().take(FAP_COUNT).enumerate() {
                m[i] = *t == "1";
            }
            if toks.len() > FAP_COUNT && toks[FAP_COUNT].1 == "1" {
                return Err(FapFileError::Mask {
                    line: line_no,
                    column: toks[FAP_COUNT].0,
                    frame,
                    reason: "the 69th mask slot (past FAP 68) is set".into(),
                });
            }
            mask = Some(m);
            after_mask = true;
            continue;
        }
        let Some(m) = mask else {
            return Err(FapFileError::NoMask {
                line: line_no,
                frame,
            });
        };
        let (single, multi) = value_counts(&m);
        let got = toks.len().saturating_sub(1);
        let mask_like = toks.len() >= 40 && toks.iter().all(|(_, t)| *t == "0" || *t == "1");
        if !expecting_values && mask_like && got != single && got != multi {
            return Err(FapFileError::Mask {
                line: line_no,
                column: toks.last().map_or(1, |t| t.0),
                frame,
                reason: format!("{} values, expected 68 (or 69)", toks.len()),
            });
        }
        raws.push(read_values(&toks, &m, line_no, frame, &file, options)?);
    }
    if raws.is_empty() {
        return Err(FapFileError::Empty);
    }
    rebase(&mut file, raws)?;
    Ok(file)
}
