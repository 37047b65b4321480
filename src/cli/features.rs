//! `mimic features --front F --profile P --json OUT.json [--method learned|thesis]
//! [--debug DIR]`: runs the encoder on a photo pair — the same decoding and
//! `encoder::encode_photos` as `POST /v1/encode` and `mimic build` — and writes
//! the points, confidences, alignment, FDP, FAPUs, §5.2 parameters, method and
//! checks as JSON; `--debug` also writes the intermediate intensity/edge images
//! and point overlays. A refused pair is an error with the refusal's text. No
//! detection logic lives here.

use std::path::PathBuf;

use clap::Args;

use crate::encoder::{self, correct, intake, Corrections, EncodeMethod, EncodeOptions, View};
use crate::personalize::build::decode_pair;

use super::CliError;

/// Arguments of `mimic features`.
#[derive(Debug, Args)]
pub struct FeaturesArgs {
    /// Frontal photo (JPEG, PNG or WebP).
    #[arg(long)]
    pub front: PathBuf,
    /// Profile photo, subject facing image-right.
    #[arg(long)]
    pub profile: PathBuf,
    /// Where to write the result JSON.
    #[arg(long)]
    pub json: PathBuf,
    /// Directory for debug images (intensity/edge images, masks, overlays).
    #[arg(long)]
    pub debug: Option<PathBuf>,
    /// JSON file with user-fixed points: {"front": {"8.3": [x, y]}, "profile": {…}}.
    #[arg(long)]
    pub corrections: Option<PathBuf>,
    /// How the encoder finds the feature points.
    #[arg(long, value_enum, default_value_t = EncodeMethod::Learned)]
    pub method: EncodeMethod,
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Runs the subcommand.
pub fn run(args: &FeaturesArgs) -> Result<(), CliError> {
    let opts = EncodeOptions {
        method: args.method,
        ..EncodeOptions::default()
    };
    let front = std::fs::read(&args.front).map_err(|e| format!("{}: {e}", args.front.display()))?;
    let profile =
        std::fs::read(&args.profile).map_err(|e| format!("{}: {e}", args.profile.display()))?;
    let corrections: Corrections = match &args.corrections {
        Some(p) => {
            let text = std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))?;
            serde_json::from_slice(&text).map_err(|e| format!("{}: {e}", p.display()))?
        }
        None => Corrections::default(),
    };
    let (front, profile) = decode_pair(&front, &profile, opts.max_pixels)?;
    let mut enc = encoder::encode_photos(&front, &profile, &opts, &corrections)?;
    enc.front.image = file_name(&args.front);
    enc.profile.image = file_name(&args.profile);
    if let Some(dir) = &args.debug {
        std::fs::create_dir_all(dir)?;
        for (rgb, view, pts) in [
            (&front, View::Front, &enc.front),
            (&profile, View::Profile, &enc.profile),
        ] {
            let a = correct::analyse_work(intake::from_rgb8(rgb, opts.working_size), view, &opts)?;
            let name = view.to_string();
            encoder::debug::save_intermediates(&a.work, &a.fg, &a.skin, dir, &name)?;
            encoder::debug::save_overlay(
                &a.work,
                pts,
                None,
                &dir.join(format!("{name}_points.png")),
            )?;
        }
    }
    let json = serde_json::to_string_pretty(&enc)?;
    std::fs::write(&args.json, json).map_err(|e| format!("{}: {e}", args.json.display()))?;
    let low: Vec<String> = enc
        .front
        .confidence
        .iter()
        .filter(|(_, &c)| c < 0.3)
        .map(|(id, _)| format!("front {id}"))
        .chain(
            enc.profile
                .confidence
                .iter()
                .filter(|(_, &c)| c < 0.3)
                .map(|(id, _)| format!("profile {id}")),
        )
        .collect();
    if !low.is_empty() {
        eprintln!("check these low-confidence points: {}", low.join(", "));
    }
    Ok(())
}
