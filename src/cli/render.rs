//! `mimic render`: poses a model and writes one rendered frame (PNG, JPEG or
//! raw RGBA), and `mimic bench render`: animates the face (new muscle values
//! every frame, as a stream does) and reports render and encode speed on one
//! thread. The drawing itself is `render`'s; this file parses arguments.

use super::pose::{state_from_args, PoseArgs};
use super::CliError;
use crate::face::FaceModel;
use crate::pose::{rigid, FaceState, Poser};
use crate::render::{
    Camera, FrameEncoder, ImageFormat, Lighting, RenderMode, RenderOptions, Renderer,
};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Model: builtin[:base|2k|8k], waters:DIR, FILE.obj (with FILE.mimic.json),
    /// or a model built by `mimic build` (DIR/model.json or DIR; the textured
    /// mode uses its texture.png unless --texture is given).
    #[arg(long, default_value = "builtin")]
    pub model: String,
    /// A named expression of the model (neutral, happiness, surprise, …).
    #[arg(long)]
    pub expression: Option<String>,
    /// Contractions by muscle name, e.g. `L_Zygomatic_Major=1.0` (on top of --expression).
    #[arg(long)]
    pub muscles: Option<String>,
    /// JSON array of contractions in model muscle order.
    #[arg(long, conflicts_with = "expression")]
    pub muscles_json: Option<PathBuf>,
    /// Jaw value, 0.00 (closed) … 4.00 (fully open).
    #[arg(long, allow_negative_numbers = true)]
    pub jaw: Option<f32>,
    /// Head rotation in degrees: `rx,ry[,rz]`.
    #[arg(long, allow_hyphen_values = true)]
    pub head: Option<String>,
    /// Render mode.
    #[arg(long, value_enum, default_value_t = RenderMode::Gouraud)]
    pub mode: RenderMode,
    /// Texture image for the textured mode (PNG/JPEG/WebP).
    #[arg(long)]
    pub texture: Option<PathBuf>,
    /// No lights: full light everywhere. The textured mode then shows the
    /// texture as it is (a photo texture holds the person's own shading).
    #[arg(long)]
    pub unlit: bool,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Viewer position: degrees about the vertical axis (0 front, 35 three-quarter,
    /// 90 the subject's left profile, negative the right).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub yaw: f32,
    /// Orthographic instead of perspective projection.
    #[arg(long)]
    pub ortho: bool,
    /// Draw the muscle vectors over the face (thesis fig. 5.20).
    #[arg(long)]
    pub muscle_overlay: bool,
    /// Draw the mesh edges over the shaded face.
    #[arg(long)]
    pub wire_overlay: bool,
    /// Draw the model's feature points with their FDP ids.
    #[arg(long)]
    pub landmarks: bool,
    /// JPEG quality for .jpg output.
    #[arg(long, default_value_t = 90, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub quality: u8,
    /// Output file: .png, .jpg/.jpeg or .rgba (raw).
    #[arg(long)]
    pub out: PathBuf,
}

/// Parses `WIDTHxHEIGHT` (each 1–8192).
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{text:?}: expected WIDTHxHEIGHT, e.g. 512x512"))?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (1..=crate::render::MAX_SIDE).contains(v))
            .ok_or_else(|| format!("{text:?}: sides must be 1 to {}", crate::render::MAX_SIDE))
    };
    Ok((side(w)?, side(h)?))
}

fn pose_args(args: &RenderArgs) -> PoseArgs {
    PoseArgs {
        model: args.model.clone(),
        muscles: args.muscles.clone(),
        muscles_json: args.muscles_json.clone(),
        expression: args.expression.clone(),
        jaw: args.jaw,
        head: args.head.clone(),
        out: args.out.clone(),
    }
}

/// Render options for the arguments, given the model and the state it is posed in.
fn options(
    args: &RenderArgs,
    model: &FaceModel,
    state: &FaceState,
) -> Result<RenderOptions, CliError> {
    let mut opts = RenderOptions::with_mode(args.mode);
    if args.unlit {
        opts.lighting = Lighting::unlit();
    }
    opts.camera = Camera {
        projection: if args.ortho {
            crate::render::Projection::Orthographic
        } else {
            Camera::default().projection
        },
        ..Camera::default()
    }
    .with_yaw(args.yaw);
    if let Some(path) = &args.texture {
        let tex = crate::render::Texture::load(path)
            .map_err(|e| format!("--texture {}: {e}", path.display()))?;
        opts.texture = Some(Arc::new(tex));
    } else if args.mode == RenderMode::Textured {
        opts.texture = built_texture(&args.model)?;
    }
    opts.overlays.muscles = args.muscle_overlay;
    opts.overlays.landmarks = args.landmarks;
    if args.wire_overlay {
        opts.overlays.wireframe = Some([20, 20, 20, 160]);
    }
    if state.head != glam::Vec3::ZERO {
        opts.overlays.head = Some((rigid::head_rotation(state.head), rigid::head_pivot(model)));
    }
    Ok(opts)
}

/// The texture of the built model `spec` names (its `texture.png`), if it has one.
pub fn built_texture(spec: &str) -> Result<Option<Arc<crate::render::Texture>>, CliError> {
    let Some(path) = crate::face::source::built_texture(spec) else {
        return Ok(None);
    };
    let tex = crate::render::Texture::load(&path)
        .map_err(|e| format!("model texture {}: {e}", path.display()))?;
    Ok(Some(Arc::new(tex)))
}

pub fn run(args: RenderArgs) -> Result<(), CliError> {
    let model = crate::face::source::load_model(&args.model)?;
    let state = state_from_args(&model, &pose_args(&args))?;
    let format = match ImageFormat::from_extension(&args.out) {
        Some(ImageFormat::Jpeg { .. }) => ImageFormat::Jpeg {
            quality: args.quality,
        },
        Some(f) => f,
        None => {
            return Err(format!("--out {}: use .png, .jpg or .rgba", args.out.display()).into())
        }
    };
    let opts = options(&args, &model, &state)?;
    let mut poser = Poser::new(&model);
    let posed = poser.pose(&model, &state);
    let mut renderer = Renderer::new(args.size.0, args.size.1);
    let frame = renderer.render(&model, posed, &opts);
    let mut encoder = FrameEncoder::new();
    let bytes = encoder.encode(frame, format)?;
    std::fs::write(&args.out, bytes).map_err(|e| format!("{}: {e}", args.out.display()))?;
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct BenchRenderArgs {
    /// Model: builtin[:base|2k|8k], waters:DIR, FILE.obj or a built DIR/model.json.
    #[arg(long, default_value = "builtin")]
    pub model: String,
    /// Render mode.
    #[arg(long, value_enum, default_value_t = RenderMode::Gouraud)]
    pub mode: RenderMode,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value = "256x256", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Also encode every frame: raw, png, jpeg or jpeg:QUALITY.
    #[arg(long)]
    pub encode: Option<ImageFormat>,
    /// Texture for the textured mode (default: a generated skin-like texture).
    #[arg(long)]
    pub texture: Option<PathBuf>,
    /// No lights (as `mimic render --unlit`).
    #[arg(long)]
    pub unlit: bool,
    /// Frames to time (after 50 untimed warm-up frames).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
    pub frames: u32,
}

pub fn bench(args: BenchRenderArgs) -> Result<(), CliError> {
    let model = crate::face::source::load_model(&args.model)?;
    let mut opts = RenderOptions::with_mode(args.mode);
    if args.unlit {
        opts.lighting = Lighting::unlit();
    }
    opts.texture = Some(Arc::new(match &args.texture {
        Some(p) => crate::render::Texture::load(p)
            .map_err(|e| format!("--texture {}: {e}", p.display()))?,
        None => crate::render::testface::grain_texture(),
    }));
    let mut poser = Poser::new(&model);
    let mut renderer = Renderer::new(args.size.0, args.size.1);
    let mut encoder = FrameEncoder::new();
    let mut state = FaceState {
        contractions: vec![0.0; model.muscles.len()],
        ..Default::default()
    };
    let (mut pose_ns, mut render_ns, mut encode_ns, mut bytes) = (0u128, 0u128, 0u128, 0usize);
    let warm_up = 50;
    for frame in 0..warm_up + args.frames {
        // Every muscle and the jaw move a little each frame, as in a stream.
        let t = frame as f32 * 0.05;
        for (m, c) in state.contractions.iter_mut().enumerate() {
            *c = 0.5 + 0.5 * (t + m as f32 * 0.7).sin();
        }
        state.jaw = 1.0 + (1.3 * t).sin();
        let t0 = Instant::now();
        let posed = poser.pose(&model, &state);
        let t1 = Instant::now();
        let frame_ref = renderer.render(&model, posed, &opts);
        let t2 = Instant::now();
        let size = match args.encode {
            Some(format) => encoder.encode(frame_ref, format)?.len(),
            None => 0,
        };
        let t3 = Instant::now();
        black_box(size);
        if frame >= warm_up {
            pose_ns += (t1 - t0).as_nanos();
            render_ns += (t2 - t1).as_nanos();
            encode_ns += (t3 - t2).as_nanos();
            bytes += size;
        }
    }
    let n = args.frames as f64;
    let ms = |ns: u128| ns as f64 / n / 1e6;
    let fps = |ns: u128| {
        if ns == 0 {
            f64::INFINITY
        } else {
            n * 1e9 / ns as f64
        }
    };
    println!(
        "model {} ({} triangles), {} {}x{}, {} frames, one thread",
        args.model,
        model.triangles.len(),
        args.mode,
        args.size.0,
        args.size.1,
        args.frames
    );
    println!(
        "pose:   {:8.3} ms/frame {:9.0} frames/s",
        ms(pose_ns),
        fps(pose_ns)
    );
    println!(
        "render: {:8.3} ms/frame {:9.0} frames/s",
        ms(render_ns),
        fps(render_ns)
    );
    if let Some(format) = args.encode {
        println!(
            "encode: {:8.3} ms/frame {:9.0} frames/s ({format:?}, {:.0} bytes/frame)",
            ms(encode_ns),
            fps(encode_ns),
            bytes as f64 / n
        );
        let both = render_ns + encode_ns;
        println!(
            "render+encode: {:8.3} ms/frame {:9.0} frames/s",
            ms(both),
            fps(both)
        );
    }
    Ok(())
}
