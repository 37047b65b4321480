//! The receiver side of a call: hello as a `vertices` or `frames` receiver,
//! then every frame is decoded (vertices through `mimic_proto::session`),
//! timed against the sender's timestamp and optionally saved — images as
//! JPEG/PNG files, vertex frames as Wavefront OBJ meshes with the model's
//! triangles. Ends when the sender leaves, after a frame or time limit, or
//! when the server closes.

use crate::net::{self, Incoming, NetError};
use crate::stats::{unix_micros, GapCounter, Latency, LatencySummary, Traffic};
use mimic_proto::session::{ClientEvent, ClientSession};
use mimic_proto::{ClientMessage, Hello, ImageFormat, Output, Role, ServerMessage, Stats};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;

/// Where and how to receive.
#[derive(Clone, Debug)]
pub struct RecvOptions {
    pub server: String,
    pub room: String,
    /// The room's model id; empty accepts whatever the room has (a receiver
    /// that opens a room must name it, or the room gets `builtin`).
    pub model: String,
    pub output: Output,
    /// Directory to save frames in (created); `None` saves nothing.
    pub out: Option<PathBuf>,
    /// Save one frame in this many (1 = all).
    pub save_every: u32,
    /// Stop after this many frames.
    pub max_frames: Option<u64>,
    /// Stop after this long.
    pub max_time: Option<Duration>,
    /// Stop when the sender leaves (after it was present).
    pub until_sender_leaves: bool,
}

/// What a receive run measured.
#[derive(Clone, Debug, Default)]
pub struct RecvReport {
    pub frames: u64,
    pub bytes: u64,
    pub elapsed: Duration,
    pub latency: Option<LatencySummary>,
    /// Room frames this receiver never got (gaps in the frame counter).
    pub missing: u64,
    pub saved: u64,
    /// The last stats the server sent (its count of drops for this receiver).
    pub server_stats: Option<Stats>,
}

impl std::fmt::Display for RecvReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let secs = self.elapsed.as_secs_f64().max(1e-9);
        writeln!(
            f,
            "received {} frames, {} bytes in {:.2} s: {:.1} fps, {:.2} kbit/s in; {} room frames missed; {} saved",
            self.frames,
            self.bytes,
            secs,
            self.frames as f64 / secs,
            crate::stats::kbit_per_s(self.bytes, self.elapsed),
            self.missing,
            self.saved
        )?;
        match &self.latency {
            Some(l) => write!(f, "{l}")?,
            None => write!(f, "latency: no frames")?,
        }
        if let Some(s) = &self.server_stats {
            write!(
                f,
                "\nserver: {} frames written, {} dropped, {} receivers",
                s.frames, s.dropped, s.receivers
            )?;
        }
        Ok(())
    }
}

fn save_error(path: &std::path::Path, e: std::io::Error) -> NetError {
    NetError::Unexpected {
        expected: "a writable output directory",
        got: format!("{}: {e}", path.display()),
    }
}

/// Writes the current vertex frame as an OBJ file.
fn write_obj(session: &ClientSession, path: &std::path::Path) -> std::io::Result<()> {
    let mut s = String::new();
    for p in session.positions_f32() {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    if let Some(init) = session.model() {
        for t in init.triangles.chunks_exact(3) {
            let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
    }
    std::fs::write(path, s)
}

/// [`run`] taking its options by value (for spawning).
pub async fn run_owned(opts: RecvOptions) -> Result<RecvReport, NetError> {
    run(&opts).await
}

/// Joins the room and receives until a stop condition holds.
pub async fn run(opts: &RecvOptions) -> Result<RecvReport, NetError> {
    if let Some(dir) = &opts.out {
        std::fs::create_dir_all(dir).map_err(|e| save_error(dir, e))?;
    }
    let mut socket = net::connect(&opts.server).await?;
    net::send(
        &mut socket,
        &ClientMessage::Hello(Hello::current(
            Role::Receiver,
            &opts.room,
            &opts.model,
            Some(opts.output),
        )),
    )
    .await?;
    let mut session = ClientSession::new();
    let mut latency = Latency::default();
    let mut traffic = Traffic::new();
    let mut gaps = GapCounter::default();
    let mut report = RecvReport::default();
    let mut sender_seen = false;
    let deadline = opts.max_time.map(|t| tokio::time::Instant::now() + t);
    loop {
        let next = net::recv(&mut socket);
        let incoming = match deadline {
            Some(d) => match tokio::time::timeout_at(d, next).await {
                Ok(r) => r?,
                Err(_) => break,
            },
            None => next.await?,
        };
        let (msg, size) = match incoming {
            Incoming::Message(m, n) => (m, n),
            Incoming::Closed => break,
        };
        traffic.add(size);
        let now = unix_micros();
        if let ServerMessage::Welcome(w) = &msg {
            sender_seen |= w.sender_present;
        }
        let event = session.on_message(msg).map_err(|e| NetError::Unexpected {
            expected: "a valid server message",
            got: e.to_string(),
        })?;
        let (timestamp, frame) = match event {
            ClientEvent::Error(e) => {
                return Err(NetError::Refused {
                    code: e.code,
                    message: e.message,
                })
            }
            ClientEvent::Stats(s) => {
                report.server_stats = Some(s);
                continue;
            }
            ClientEvent::Sender { present } => {
                if present {
                    sender_seen = true;
                } else if sender_seen && opts.until_sender_leaves {
                    break;
                }
                continue;
            }
            ClientEvent::Vertices {
                timestamp_us,
                frame,
                ..
            } => (timestamp_us, frame),
            ClientEvent::Image(img) => {
                if let Some(dir) = opts
                    .out
                    .as_ref()
                    .filter(|_| report.frames % u64::from(opts.save_every.max(1)) == 0)
                {
                    let ext = match img.format {
                        ImageFormat::Jpeg { .. } => "jpg",
                        ImageFormat::Png => "png",
                    };
                    let path = dir.join(format!("frame_{:06}.{ext}", img.frame));
                    std::fs::write(&path, &img.data).map_err(|e| save_error(&path, e))?;
                    report.saved += 1;
                }
                (img.timestamp_us, img.frame)
            }
            ClientEvent::Welcome(_) | ClientEvent::ModelInit => continue,
        };
        if matches!(opts.output, Output::Vertices { .. }) {
            if let Some(dir) = opts
                .out
                .as_ref()
                .filter(|_| report.frames % u64::from(opts.save_every.max(1)) == 0)
            {
                let path = dir.join(format!("frame_{frame:06}.obj"));
                write_obj(&session, &path).map_err(|e| save_error(&path, e))?;
                report.saved += 1;
            }
        }
        // The frame a receiver gets at join shows an old sender timestamp; only
        // frames sent while we listen measure latency.
        if report.frames > 0 {
            latency.record(timestamp, now);
        }
        gaps.see(frame);
        report.frames += 1;
        if opts.max_frames.is_some_and(|m| report.frames >= m) {
            break;
        }
    }
    let _ = net::send(&mut socket, &ClientMessage::Bye).await;
    report.bytes = traffic.bytes;
    report.elapsed = traffic.elapsed();
    report.latency = latency.summary();
    report.missing = gaps.missing;
    Ok(report)
}
