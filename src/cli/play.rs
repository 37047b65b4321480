//! `mimic play`: plays a key-frame (`.txt`), FAP (`.fap`) or JSON clip on a
//! model and writes numbered PNG frames (`--out DIR/`), an animated PNG
//! (`--out anim.png`) or a GIF (`--out anim.gif`), and/or the per-frame
//! animation states as JSON (`--dump-states FILE.json`).
//!
//! The maths lives in `anim` (clips, FAP rig, displacements), `pose` and
//! `render`; this file parses arguments, drives the frame loop and writes files.

use super::CliError;
use crate::anim::clip::{load_clip, resolve, Clip, ClipSample};
use crate::anim::displace::pose_with_displacements;
use crate::anim::{FapRig, Interpolation};
use crate::face::FaceModel;
use crate::pose::{PosedFace, Poser};
use crate::render::{FrameEncoder, ImageFormat, RenderMode, RenderOptions, Renderer};
use clap::Args;
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Arguments of `mimic play`.
#[derive(Debug, Args)]
pub struct PlayArgs {
    /// Face model: builtin[:lod], waters:DIR, FILE.obj, or a model built by
    /// `mimic build` (DIR/model.json or DIR; textured mode uses its texture.png).
    #[arg(long, default_value = "builtin")]
    pub model: String,
    /// The clip: FILE.txt (thesis key frames), FILE.fap (MPEG-4) or FILE.json.
    #[arg(long)]
    pub anim: PathBuf,
    /// Output frame rate (default: the clip's own; 25 for key-frame files).
    #[arg(long)]
    pub fps: Option<f32>,
    /// Render mode.
    #[arg(long, value_enum, default_value_t = RenderMode::Gouraud)]
    pub mode: RenderMode,
    /// Frame size WxH (16 to 4096 each).
    #[arg(long, default_value = "480x480", value_parser = parse_size)]
    pub size: (u32, u32),
    /// DIR/ (numbered PNG frames), FILE.png (animated PNG) or FILE.gif.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the per-frame animation states as JSON.
    #[arg(long)]
    pub dump_states: Option<PathBuf>,
    /// In-betweens of key-frame files (cosine is thesis eq. 6.4).
    #[arg(long, value_enum, default_value_t = Interpolation::Cosine)]
    pub interpolation: Interpolation,
    /// Stop after this many frames.
    #[arg(long)]
    pub max_frames: Option<u32>,
}

/// Where rendered frames go.
enum Sink {
    Dir { dir: PathBuf, encoder: FrameEncoder },
    Apng(png::Writer<BufWriter<File>>),
    Gif(gif::Encoder<BufWriter<File>>),
}

fn parse_size(s: &str) -> Result<(u32, u32), CliError> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?}: expected WxH, e.g. 480x480"))?;
    let (w, h): (u32, u32) = (w.trim().parse()?, h.trim().parse()?);
    if !(16..=4096).contains(&w) || !(16..=4096).contains(&h) {
        return Err(format!("{s:?}: width and height must be 16..=4096").into());
    }
    Ok((w, h))
}

fn open_sink(out: &Path, size: (u32, u32), frames: u32, fps: f32) -> Result<Sink, CliError> {
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let is_dir = out.to_string_lossy().ends_with('/') || out.is_dir() || ext.is_none();
    if is_dir {
        std::fs::create_dir_all(out)?;
        return Ok(Sink::Dir {
            dir: out.to_path_buf(),
            encoder: FrameEncoder::new(),
        });
    }
    let file = BufWriter::new(File::create(out)?);
    match ext.as_deref() {
        Some("png") => {
            let mut enc = png::Encoder::new(file, size.0, size.1);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            enc.set_animated(frames.max(1), 0)?;
            let (num, den) = frame_delay(fps);
            enc.set_frame_delay(num, den)?;
            Ok(Sink::Apng(enc.write_header()?))
        }
        Some("gif") => {
            let (w, h) = (u16::try_from(size.0)?, u16::try_from(size.1)?);
            let mut enc = gif::Encoder::new(file, w, h, &[])?;
            enc.set_repeat(gif::Repeat::Infinite)?;
            Ok(Sink::Gif(enc))
        }
        _ => Err(format!("--out {}: use DIR/, FILE.png or FILE.gif", out.display()).into()),
    }
}

/// APNG frame delay as a fraction of a second (1/fps, in millisecond steps).
fn frame_delay(fps: f32) -> (u16, u16) {
    let ms = (1000.0 / fps).round().clamp(1.0, 65535.0) as u16;
    (ms, 1000)
}

impl Sink {
    fn push(
        &mut self,
        index: u32,
        rgba: &[u8],
        size: (u32, u32),
        fps: f32,
    ) -> Result<(), CliError> {
        match self {
            Sink::Dir { dir, encoder } => {
                let frame = crate::render::Frame {
                    width: size.0,
                    height: size.1,
                    rgba: rgba.to_vec(),
                };
                let bytes = encoder.encode(&frame, ImageFormat::Png)?;
                std::fs::write(dir.join(format!("frame_{:05}.png", index + 1)), bytes)?;
            }
            Sink::Apng(w) => w.write_image_data(rgba)?,
            Sink::Gif(enc) => {
                let mut pixels = rgba.to_vec();
                let mut frame =
                    gif::Frame::from_rgba_speed(size.0 as u16, size.1 as u16, &mut pixels, 10);
                frame.delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
                enc.write_frame(&frame)?;
            }
        }
        Ok(())
    }

    fn finish(self) -> Result<(), CliError> {
        match self {
            Sink::Dir { .. } => {}
            Sink::Apng(w) => w.finish()?,
            Sink::Gif(enc) => {
                let mut file = enc.into_inner()?;
                file.flush()?;
            }
        }
        Ok(())
    }
}

/// A text progress bar on stderr, drawn only when stderr is a terminal.
struct Progress {
    total: u32,
    on: bool,
}

impl Progress {
    fn new(total: u32) -> Progress {
        Progress {
            total,
            on: std::io::stderr().is_terminal(),
        }
    }

    fn tick(&self, done: u32) {
        if !self.on {
            return;
        }
        let width = 30;
        let filled = (done as usize * width) / self.total.max(1) as usize;
        eprint!(
            "\r[{}{}] {done}/{} frames",
            "#".repeat(filled),
            ".".repeat(width - filled.min(width)),
            self.total
        );
        if done == self.total {
            eprintln!();
        }
    }
}

/// The posed mesh of one clip sample (see `anim::displace::pose_with_displacements`).
pub fn pose_frame<'a>(
    model: &FaceModel,
    poser: &'a mut Poser,
    rig: Option<&FapRig>,
    sample: ClipSample,
    scratch: &'a mut PosedFace,
) -> (&'a PosedFace, crate::pose::FaceState) {
    let pose = resolve(sample, rig);
    let posed = pose_with_displacements(model, poser, rig, &pose, scratch);
    (posed, pose.state)
}

/// Runs `mimic play`.
pub fn run(args: PlayArgs) -> Result<(), CliError> {
    if args.out.is_none() && args.dump_states.is_none() {
        return Err("nothing to do: give --out and/or --dump-states".into());
    }
    let scheme = args.interpolation;
    let mode = args.mode;
    let size = args.size;
    let model = crate::face::source::load_model(&args.model)?;
    let keyframe_fps = args.fps.unwrap_or(25.0);
    let clip = load_clip(&args.anim, Some(model.muscles.len()), keyframe_fps, scheme)?;
    let fps = args.fps.unwrap_or(clip.fps());
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(format!("--fps {fps}: must be in (0, 1000]").into());
    }
    let rig = match (&clip, FapRig::new(&model)) {
        (_, Ok(rig)) => Some(rig),
        (Clip::Faps { .. }, Err(e)) => return Err(format!("model {}: {e}", model.name).into()),
        (Clip::States(_), Err(_)) => None,
    };
    let mut frames = clip.frames_at(fps);
    if let Some(m) = args.max_frames {
        frames = frames.min(m.max(1));
    }
    let mut sink = match &args.out {
        Some(out) => Some(open_sink(out, size, frames, fps)?),
        None => None,
    };
    let mut poser = Poser::new(&model);
    let mut renderer = Renderer::new(size.0, size.1);
    let mut opts = RenderOptions::with_mode(mode);
    if mode == RenderMode::Textured {
        opts.texture = super::render::built_texture(&args.model)?;
    }
    let mut scratch = PosedFace::default();
    let mut states = Vec::new();
    let mut faps = Vec::new();
    let progress = Progress::new(frames);
    for i in 0..frames {
        let sample = clip.sample_frame(i, fps);
        if let ClipSample::Fap(f) = &sample {
            faps.push(f.clone());
        }
        let (posed, state) = pose_frame(&model, &mut poser, rig.as_ref(), sample, &mut scratch);
        if let Some(sink) = &mut sink {
            let frame = renderer.render(&model, posed, &opts);
            sink.push(i, &frame.rgba, size, fps)?;
        }
        states.push(state);
        progress.tick(i + 1);
    }
    if let Some(sink) = sink {
        sink.finish()?;
    }
    if let Some(path) = &args.dump_states {
        let mut doc = serde_json::json!({ "fps": fps, "states": states });
        if !faps.is_empty() {
            doc["faps"] = serde_json::to_value(&faps)?;
        }
        std::fs::write(path, serde_json::to_string_pretty(&doc)?)?;
    }
    eprintln!(
        "played {} frames at {fps} fps from {}{}",
        frames,
        args.anim.display(),
        args.out
            .as_ref()
            .map_or(String::new(), |o| format!(" to {}", o.display()))
    );
    Ok(())
}
