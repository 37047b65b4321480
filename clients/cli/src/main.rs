//! `mimic-call`: send an animation file into a Mimic room, or receive a room's
//! vertices or rendered frames, and print latency and bit-rate statistics.
//! This file parses the command line; the work is in the `mimic_call` library.

#![forbid(unsafe_code)]

use clap::{Parser, Subcommand, ValueEnum};
use mimic_call::{playlist, recv, send};
use mimic_proto::{ImageFormat, Output, RenderMode};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, Parser)]
#[command(
    name = "mimic-call",
    version,
    about = "Command-line participant of a Mimic call"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Play a .fap or key-frame file into a room as its sender.
    Send {
        /// Server base URL, e.g. http://127.0.0.1:8080
        #[arg(long, env = "MIMIC_SERVER", default_value = "http://127.0.0.1:8080")]
        server: String,
        /// Room name to send into (the room is opened if it does not exist).
        #[arg(long)]
        room: String,
        /// Model id (`builtin` or an id from POST /v1/models).
        #[arg(long, default_value = "builtin")]
        model: String,
        /// Animation: MPEG-4 `.fap`, or the thesis' key-frame text (any other extension).
        #[arg(long)]
        anim: PathBuf,
        /// Frames per second to sample the animation at and to send.
        #[arg(long, default_value_t = 25.0)]
        fps: f32,
        /// Send frames back to back instead of in real time (load testing).
        #[arg(long)]
        as_fast_as_possible: bool,
        /// Times to play the file; 0 plays until interrupted.
        #[arg(long, default_value_t = 1)]
        repeat: u32,
    },
    /// Join a room as a receiver, save frames and print statistics.
    Recv {
        /// Server base URL, e.g. http://127.0.0.1:8080
        #[arg(long, env = "MIMIC_SERVER", default_value = "http://127.0.0.1:8080")]
        server: String,
        /// Room name to join.
        #[arg(long)]
        room: String,
        /// The room's model id (needed only when this receiver opens the room).
        #[arg(long, default_value = "")]
        model: String,
        /// What the server sends this receiver.
        #[arg(long, value_enum, default_value_t = Mode::Vertices)]
        mode: Mode,
        /// Directory for received frames (JPEG/PNG images or OBJ meshes).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Save one frame in N.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        save_every: u32,
        /// Ask for absolute vertex frames only (no deltas).
        #[arg(long)]
        no_delta: bool,
        /// Width in pixels of rendered frames (`--mode frames`).
        #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u16).range(1..))]
        width: u16,
        /// Height in pixels of rendered frames (`--mode frames`).
        #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u16).range(1..))]
        height: u16,
        /// Shading of rendered frames (`--mode frames`).
        #[arg(long, value_enum, default_value_t = Shading::Textured)]
        render: Shading,
        /// JPEG quality 1-100 of rendered frames; 0 asks for PNG.
        #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(u8).range(0..=100))]
        quality: u8,
        /// Stop after this many frames.
        #[arg(long)]
        frames: Option<u64>,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
        /// Keep receiving after the sender leaves.
        #[arg(long)]
        stay: bool,
    },
}

/// What a receiver asks the server for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Mode {
    /// Deformed vertex positions (saved as OBJ meshes).
    Vertices,
    /// Frames rendered by the server (saved as JPEG or PNG).
    Frames,
}

/// How the server renders frames for `--mode frames`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Shading {
    /// Triangle edges.
    Wireframe,
    /// One colour per triangle.
    Flat,
    /// Smooth per-vertex lighting.
    Gouraud,
    /// The model's texture, lit per vertex.
    Textured,
}

fn render_mode(s: Shading) -> RenderMode {
    match s {
        Shading::Wireframe => RenderMode::Wireframe,
        Shading::Flat => RenderMode::Flat,
        Shading::Gouraud => RenderMode::Gouraud,
        Shading::Textured => RenderMode::Textured,
    }
}

async fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Send {
            server,
            room,
            model,
            anim,
            fps,
            as_fast_as_possible,
            repeat,
        } => {
            let list = playlist::load(&anim, fps)?;
            if list.dropped_high_level > 0 {
                eprintln!(
                    "note: FAP 1/2 (viseme, expression) left out of {} frames: no wire form in protocol v1",
                    list.dropped_high_level
                );
            }
            let opts = send::SendOptions {
                server,
                room,
                model,
                repeat,
                as_fast_as_possible,
            };
            let report = send::run(&opts, &list).await?;
            println!("{report}");
        }
        Command::Recv {
            server,
            room,
            model,
            mode,
            out,
            save_every,
            no_delta,
            width,
            height,
            render,
            quality,
            frames,
            seconds,
            stay,
        } => {
            let output = match mode {
                Mode::Vertices => Output::Vertices { delta: !no_delta },
                Mode::Frames => Output::Frames {
                    width,
                    height,
                    mode: render_mode(render),
                    format: if quality == 0 {
                        ImageFormat::Png
                    } else {
                        ImageFormat::Jpeg { quality }
                    },
                },
            };
            let max_time = match seconds {
                Some(s) if s.is_finite() && s > 0.0 => Some(Duration::from_secs_f64(s)),
                Some(s) => return Err(format!("--seconds {s} must be a positive number").into()),
                None => None,
            };
            let opts = recv::RecvOptions {
                server,
                room,
                model,
                output,
                out,
                save_every,
                max_frames: frames,
                max_time,
                until_sender_leaves: !stay,
            };
            let report = recv::run(&opts).await?;
            println!("{report}");
        }
    }
    Ok(())
}

#[tokio::main]
async fn main() -> ExitCode {
    match run(Cli::parse()).await {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn every_flag_has_help_text() {
        let cli = Cli::command();
        let mut checked = 0;
        for sub in cli.get_subcommands() {
            assert!(sub.get_about().is_some(), "{} has no help", sub.get_name());
            for arg in sub.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                assert!(
                    arg.get_help()
                        .is_some_and(|h| !h.to_string().trim().is_empty()),
                    "{} --{id} has no help text",
                    sub.get_name()
                );
                checked += 1;
            }
        }
        assert!(checked >= 20, "{checked} flags checked");
    }

    #[test]
    fn word_flags_offer_their_choices_and_refuse_others() {
        let err = Cli::try_parse_from(["mimic-call", "recv", "--room", "r", "--mode", "audio"])
            .unwrap_err();
        assert_eq!(err.kind(), clap::error::ErrorKind::InvalidValue);
        let text = err.to_string();
        assert!(
            text.contains("[possible values: vertices, frames]"),
            "{text}"
        );
        let err = Cli::try_parse_from(["mimic-call", "recv", "--room", "r", "--render", "cel"])
            .unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("[possible values: wireframe, flat, gouraud, textured]"),
            "{text}"
        );
        let ok = Cli::try_parse_from([
            "mimic-call",
            "recv",
            "--room",
            "r",
            "--mode",
            "frames",
            "--render",
            "flat",
        ])
        .unwrap();
        match ok.command {
            Command::Recv { mode, render, .. } => {
                assert_eq!(mode, Mode::Frames);
                assert_eq!(render, Shading::Flat);
            }
            other => panic!("parsed as {other:?}"),
        }
    }

    #[test]
    fn out_of_range_numbers_are_refused() {
        for (flag, value) in [
            ("--quality", "101"),
            ("--width", "0"),
            ("--save-every", "0"),
        ] {
            let r = Cli::try_parse_from(["mimic-call", "recv", "--room", "r", flag, value]);
            assert!(r.is_err(), "{flag} {value} was accepted");
        }
    }
}
