//! `mimic build --front F --profile P [--features corrected.json] [--model base]
//! [--method learned|thesis] --out DIR/`: personalises the generic face from a
//! photo pair and writes `model.json` (the personalised model and everything
//! it was made from), `mesh.obj` + `mesh.mtl`, `texture.png`, `face.glb` and
//! preview renders, printing one line per step. The work is in
//! `personalize::build` (the same pipeline the server runs); a refused photo
//! pair is an error whose text is the refusal's.

use super::CliError;
use crate::encoder::{EncodeMethod, EncodeOptions};
use crate::face::source::load_model;
use crate::face::FeatureId;
use crate::personalize::build::{build, BuildOptions, TextureMethod, ViewFeatures};
use crate::personalize::export::write_bundle;
use crate::personalize::preview::{render, sheet, View};
use crate::personalize::{PersonalizeOptions, Symmetry};
use crate::render::RenderMode;
use glam::Vec2;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Largest photo or features file read.
const MAX_INPUT_BYTES: u64 = 64 << 20;

#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// Frontal photo (JPEG, PNG or WebP).
    #[arg(long)]
    pub front: PathBuf,
    /// Profile photo facing image-right (the subject's right side).
    #[arg(long)]
    pub profile: PathBuf,
    /// Feature points (`mimic features` JSON, possibly corrected by hand):
    /// complete point sets are used as they are, partial ones fix those points
    /// and the encoder finds the rest.
    #[arg(long)]
    pub features: Option<PathBuf>,
    /// Generic model: base, 2k, 8k (built-in levels of detail), builtin[:lod],
    /// waters:DIR or FILE.obj.
    #[arg(long, default_value = "base")]
    pub model: String,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// How the encoder finds the feature points.
    #[arg(long, value_enum, default_value_t = EncodeMethod::Learned)]
    pub method: EncodeMethod,
    /// Texture method.
    #[arg(long, value_enum, default_value_t = TextureMethod::Blended)]
    pub texture: TextureMethod,
    /// Texture side in texels.
    #[arg(long, default_value_t = 1024)]
    pub texture_size: u32,
    /// Take each half of the face from its own side of the frontal photo
    /// instead of mirroring one half (thesis default).
    #[arg(long)]
    pub both_sides: bool,
    /// Leave the expression and viseme morph targets out of face.glb.
    #[arg(long)]
    pub no_morphs: bool,
}

fn read_limited(path: &Path) -> Result<Vec<u8>, CliError> {
    crate::files::read_limited(path, MAX_INPUT_BYTES)
        .map_err(|e| format!("{}: {e}", path.display()).into())
}

/// Reads the `front.points` and `profile.points` of a features file.
pub fn read_features(path: &Path) -> Result<ViewFeatures, CliError> {
    let text = String::from_utf8(read_limited(path)?)
        .map_err(|_| format!("{}: not UTF-8 text", path.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}: line {} column {}: {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    let view = |name: &str| -> Result<BTreeMap<FeatureId, Vec2>, CliError> {
        let Some(points) = doc.get(name).and_then(|v| v.get("points")) else {
            return Ok(BTreeMap::new());
        };
        let obj = points
            .as_object()
            .ok_or_else(|| format!("{}: {name}.points is not an object", path.display()))?;
        obj.iter()
            .map(|(k, v)| {
                let id: FeatureId = k
                    .parse()
                    .map_err(|e| format!("{}: {name}.points: {e}", path.display()))?;
                let xy: [f32; 2] = serde_json::from_value(v.clone())
                    .map_err(|_| format!("{}: {name}.points.{k} is not [x, y]", path.display()))?;
                if !xy.iter().all(|c| c.is_finite()) {
                    return Err(
                        format!("{}: {name}.points.{k} is not finite", path.display()).into(),
                    );
                }
                Ok((id, Vec2::from(xy)))
            })
            .collect()
    };
    Ok(ViewFeatures {
        front: view("front")?,
        profile: view("profile")?,
    })
}

/// The generic model a `--model` value names: the built-in face at a level
/// of detail (`base`, `2k`, `8k`, `builtin[:lod]`) or any spec `face::source`
/// loads.
fn load_generic(spec: &str) -> Result<crate::face::FaceModel, CliError> {
    use crate::face::generic::{builtin, Lod};
    let lod = match spec
        .trim()
        .trim_start_matches("builtin")
        .trim_start_matches(':')
    {
        "" | "base" => Some(Lod::Base),
        "2k" | "medium" => Some(Lod::Medium),
        "8k" | "high" => Some(Lod::High),
        _ => None,
    };
    match lod {
        Some(lod) if spec.trim().starts_with("builtin") || !spec.contains(['.', '/', ':']) => {
            Ok(builtin(lod))
        }
        _ => Ok(load_model(spec)?),
    }
}

pub fn run(args: BuildArgs) -> Result<(), CliError> {
    let step = std::cell::Cell::new(0);
    let mut progress = |msg: &str| {
        step.set(step.get() + 1);
        eprintln!("[{}] {msg}", step.get());
    };
    progress(&format!("loading the generic model {}", args.model));
    let generic = load_generic(&args.model)?;
    let front = read_limited(&args.front)?;
    let profile = read_limited(&args.profile)?;
    let features = args.features.as_deref().map(read_features).transpose()?;
    let opts = BuildOptions {
        personalize: PersonalizeOptions {
            symmetry: if args.both_sides {
                Symmetry::BothSides
            } else {
                Symmetry::Mirror
            },
            ..Default::default()
        },
        encode: EncodeOptions {
            method: args.method,
            ..Default::default()
        },
        texture: args.texture,
        texture_size: args.texture_size,
    };
    let built = build(
        &generic,
        &front,
        &profile,
        features.as_ref(),
        &opts,
        &mut progress,
    )?;
    for w in &built.personalized.warnings {
        eprintln!("    warning: {w}");
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    progress(&format!(
        "writing mesh.obj, texture.png and face.glb{} to {}",
        if args.no_morphs {
            ""
        } else {
            " (with morph targets)"
        },
        args.out.display()
    ));
    let model = &built.personalized.model;
    write_bundle(&args.out, model, Some(&built.texture), !args.no_morphs)?;
    progress("writing model.json");
    let doc = serde_json::json!({
        "generic": args.model,
        "front_photo": args.front.display().to_string(),
        "profile_photo": args.profile.display().to_string(),
        "features": {"front": built.features.front, "profile": built.features.profile},
        "view_alignment": {"scale": built.view_alignment.scale, "offset": built.view_alignment.offset},
        "fdp": built.personalized.targets,
        "xy_only": built.personalized.xy_only,
        "alignment": built.personalized.alignment,
        "measures": built.personalized.measures,
        "params": built.encoding.as_ref().map(|e| serde_json::to_value(&e.params).unwrap_or_default()),
        "fapu": built.encoding.as_ref().map(|e| serde_json::to_value(&e.fapu).unwrap_or_default()),
        "method": built.encoding.as_ref().map(|e| e.method),
        "checks": built.encoding.as_ref().map(|e| serde_json::to_value(&e.checks).unwrap_or_default()),
        "profile_mirrored": built.encoding.as_ref().map(|e| e.profile_mirrored),
        "options": {
            "personalize": opts.personalize,
            "texture": opts.texture,
            "texture_size": opts.texture_size,
            "method": opts.encode.method,
        },
        "warnings": built.personalized.warnings,
        "model": model,
    });
    let json = serde_json::to_string_pretty(&doc)?;
    std::fs::write(args.out.join("model.json"), json).map_err(|e| format!("model.json: {e}"))?;
    progress("rendering previews");
    let size = 512;
    let previews = [
        ("preview_gouraud.png", RenderMode::Gouraud, None, 0.0, false),
        (
            "preview_textured.png",
            RenderMode::Textured,
            None,
            0.0,
            true,
        ),
        (
            "preview_smile.png",
            RenderMode::Textured,
            Some("happiness"),
            0.0,
            true,
        ),
        (
            "preview_three_quarter.png",
            RenderMode::Textured,
            None,
            35.0,
            true,
        ),
    ];
    for (name, mode, expression, yaw, textured) in previews {
        let view = View {
            mode,
            expression,
            yaw,
        };
        let img = render(model, textured.then_some(&built.texture), &view, size);
        img.save(args.out.join(name))
            .map_err(|e| format!("{name}: {e}"))?;
    }
    let s = sheet(
        model,
        &built.texture,
        &built.front_photo,
        &built.features.front,
        384,
    );
    s.save(args.out.join("preview_sheet.png"))
        .map_err(|e| format!("preview_sheet.png: {e}"))?;
    progress("done");
    Ok(())
}
