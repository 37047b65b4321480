//! Command-line subcommands of the `mimic` binary: argument parsing and
//! dispatch. Each subcommand lives in its own file and calls the library; no
//! face maths lives here.

pub mod bench;
pub mod build;
pub mod export_generic;
pub mod play;
pub mod pose;
pub mod render;
pub mod serve;

use clap::{Parser, Subcommand};

pub mod features;

/// Any error a subcommand reports to the user (printed as `error: …`).
pub type CliError = Box<dyn std::error::Error + Send + Sync>;

/// Mimic: personalised, muscle-driven 3D faces from two photos.
#[derive(Debug, Parser)]
#[command(name = "mimic", version, about)]
pub struct Cli {
    /// More log output (-v info, -vv debug); `RUST_LOG` overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the MPEG-4 feature points (FDP ids) that Mimic face models name.
    Points,
    /// Pose a model (muscles, expression, jaw, head) and write the mesh as JSON or OBJ.
    Pose(pose::PoseArgs),
    /// Pose a model and write one rendered frame (PNG, JPEG or raw RGBA).
    Render(render::RenderArgs),
    /// Time the engine on this machine.
    Bench(bench::BenchArgs),
    /// Write the built-in generic face as OBJ + JSON sidecar (docs/model-format.md).
    ExportGeneric(export_generic::ExportGenericArgs),
    /// Play a key-frame, FAP or JSON animation on a model: PNG frames, APNG, GIF or states.
    Play(play::PlayArgs),
    /// Personalise the generic face from a frontal and a profile photo: model.json, OBJ, texture, glTF, previews.
    Build(build::BuildArgs),
    /// Run the HTTP/WebSocket server (built-in face, browser client, API).
    Serve(serve::ServeArgs),
    /// Find feature points, FDP, FAPUs and §5.2 parameters in a photo pair.
    Features(features::FeaturesArgs),
}

/// How log lines are written on stderr.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines (time, level, target, message, fields).
    #[default]
    Text,
    /// One JSON object per line (`timestamp`, `level`, `target`, `fields`), for log collectors.
    Json,
}

/// Sets up `tracing` output on stderr for `cli`: its verbosity (`RUST_LOG`
/// overrides) and, for `mimic serve`, its `--log-format`.
pub fn init_tracing(cli: &Cli) {
    let format = match &cli.command {
        Command::Serve(args) => args.log_format,
        _ => LogFormat::Text,
    };
    let default = match cli.verbose {
        0 => "warn",
        1 => "info",
        _ => "debug",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()));
    let _ = match format {
        LogFormat::Text => builder.try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Serve(args) => serve::run(args),
        Command::Points => {
            for id in mimic_proto::feature::MODEL_FEATURES {
                println!("{id}");
            }
            Ok(())
        }
        Command::Pose(args) => pose::run(args),
        Command::Render(args) => render::run(args),
        Command::Bench(args) => bench::run(args),
        Command::ExportGeneric(args) => export_generic::run(args),
        Command::Play(args) => play::run(args),
        Command::Features(args) => features::run(&args),
        Command::Build(args) => build::run(args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// Every flag of every (sub)subcommand, as (command path, flag id, help).
    fn flags(cmd: &clap::Command, path: &str, out: &mut Vec<(String, String, bool)>) {
        for arg in cmd.get_arguments() {
            let id = arg.get_id().as_str();
            if id == "help" || id == "version" {
                continue;
            }
            let has_help = arg
                .get_help()
                .is_some_and(|h| !h.to_string().trim().is_empty());
            out.push((path.to_owned(), id.to_owned(), has_help));
        }
        for sub in cmd.get_subcommands() {
            flags(sub, &format!("{path} {}", sub.get_name()), out);
        }
    }

    #[test]
    fn every_flag_has_help_text() {
        let mut all = Vec::new();
        flags(&Cli::command(), "mimic", &mut all);
        let missing: Vec<_> = all.iter().filter(|f| !f.2).collect();
        assert!(missing.is_empty(), "flags without help: {missing:?}");
        assert!(all.len() > 50, "{} flags", all.len());
    }

    #[test]
    fn word_flags_list_their_choices_when_refused() {
        let cases: [(&[&str], &str); 4] = [
            (
                &["play", "--anim", "a.fap", "--mode", "cubist"],
                "[possible values: wireframe, flat, gouraud, textured]",
            ),
            (
                &["play", "--anim", "a.fap", "--interpolation", "cubic"],
                "[possible values: cosine, ease-in-out, linear]",
            ),
            (
                &["serve", "--log-format", "xml"],
                "[possible values: text, json]",
            ),
            (
                &["bench", "render", "--mode", "x"],
                "[possible values: wireframe, flat, gouraud, textured]",
            ),
        ];
        for (args, choices) in cases {
            let err = Cli::try_parse_from([&["mimic"], args].concat()).unwrap_err();
            assert_eq!(err.kind(), clap::error::ErrorKind::InvalidValue, "{args:?}");
            assert!(err.to_string().contains(choices), "{args:?}: {err}");
        }
    }

    #[test]
    fn word_flags_parse_to_their_values() {
        let cli = Cli::try_parse_from([
            "mimic",
            "play",
            "--anim",
            "a.fap",
            "--mode",
            "flat",
            "--interpolation",
            "ease-in-out",
            "--size",
            "64x32",
        ])
        .unwrap();
        let Command::Play(p) = cli.command else {
            panic!("not play")
        };
        assert_eq!(p.mode, crate::render::RenderMode::Flat);
        assert_eq!(p.interpolation, crate::anim::Interpolation::EaseInOut);
        assert_eq!(p.size, (64, 32));
        let cli = Cli::try_parse_from(["mimic", "serve", "--log-format", "json"]).unwrap();
        let Command::Serve(s) = cli.command else {
            panic!("not serve")
        };
        assert_eq!(s.log_format, LogFormat::Json);
    }
}
