//! The sender side of a call: hello as `sender`, then one frame per tick of a
//! steady clock (or back to back with `as_fast_as_possible`), each stamped with
//! the wall clock in µs so receivers can measure latency; `bye` at the end.
//! Server messages (stats, errors) are read concurrently.

use crate::net::{self, Incoming, NetError};
use crate::playlist::Playlist;
use crate::stats::{unix_micros, Traffic};
use futures_util::StreamExt;
use mimic_proto::{ClientMessage, Hello, Role, SenderFrame, ServerMessage, Stats};
use std::time::Duration;
use tokio::time::Instant;

/// What to send where.
#[derive(Clone, Debug)]
pub struct SendOptions {
    pub server: String,
    pub room: String,
    pub model: String,
    /// Play the playlist this many times (0 = until stopped).
    pub repeat: u32,
    pub as_fast_as_possible: bool,
}

/// What a send run did.
#[derive(Clone, Debug, Default)]
pub struct SendReport {
    pub frames: u64,
    pub bytes: u64,
    pub elapsed: Duration,
    /// Largest lateness of a frame against its tick.
    pub max_late: Duration,
    /// The last stats the server sent (frames accepted, ignored).
    pub server_stats: Option<Stats>,
}

impl SendReport {
    pub fn kbit_per_s(&self) -> f64 {
        crate::stats::kbit_per_s(self.bytes, self.elapsed)
    }
}

impl std::fmt::Display for SendReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let per_frame = if self.frames > 0 {
            self.bytes as f64 / self.frames as f64
        } else {
            0.0
        };
        write!(
            f,
            "sent {} frames, {} bytes ({:.1} bytes/frame) in {:.2} s: {:.2} kbit/s out; max lateness {:.1} ms",
            self.frames,
            self.bytes,
            per_frame,
            self.elapsed.as_secs_f64(),
            self.kbit_per_s(),
            self.max_late.as_secs_f64() * 1000.0
        )?;
        if let Some(s) = &self.server_stats {
            write!(
                f,
                "; server accepted {}, ignored {}, receivers {}",
                s.frames, s.dropped, s.receivers
            )?;
        }
        Ok(())
    }
}

/// Streams `playlist` into the room; returns when it has been played
/// `repeat` times, or with the server's error.
pub async fn run(opts: &SendOptions, playlist: &Playlist) -> Result<SendReport, NetError> {
    let mut socket = net::connect(&opts.server).await?;
    net::send(
        &mut socket,
        &ClientMessage::Hello(Hello::current(Role::Sender, &opts.room, &opts.model, None)),
    )
    .await?;
    net::expect_welcome(&mut socket).await?;
    let (mut sink, mut stream) = socket.split();

    // Reader: keeps the last stats; ends with the server's error, if any.
    let reader = tokio::spawn(async move {
        let mut last: Option<Stats> = None;
        loop {
            match net::recv(&mut stream).await {
                Ok(Incoming::Message(ServerMessage::Stats(s), _)) => last = Some(s),
                Ok(Incoming::Message(ServerMessage::Error(e), _)) => {
                    return (
                        last,
                        Some(NetError::Refused {
                            code: e.code,
                            message: e.message,
                        }),
                    )
                }
                Ok(Incoming::Message(_, _)) => {}
                Ok(Incoming::Closed) => return (last, None),
                Err(e) => return (last, Some(e)),
            }
        }
    });

    let mut traffic = Traffic::new();
    let mut report = SendReport::default();
    let tick = Duration::from_secs_f64(1.0 / f64::from(playlist.fps));
    let start = Instant::now();
    let mut seq: u32 = 0;
    let mut round = 0;
    'outer: while opts.repeat == 0 || round < opts.repeat {
        round += 1;
        for input in &playlist.inputs {
            if reader.is_finished() {
                break 'outer;
            }
            let due = start + tick * seq;
            if !opts.as_fast_as_possible {
                tokio::time::sleep_until(due).await;
                report.max_late = report
                    .max_late
                    .max(Instant::now().saturating_duration_since(due));
            }
            seq += 1;
            let msg = ClientMessage::Frame(SenderFrame {
                seq,
                timestamp_us: unix_micros(),
                input: input.clone(),
            });
            let bytes = mimic_proto::codec::to_binary(&msg);
            traffic.add(bytes.len());
            use futures_util::SinkExt;
            if sink
                .send(tokio_tungstenite::tungstenite::Message::Binary(
                    bytes.into(),
                ))
                .await
                .is_err()
            {
                break 'outer;
            }
        }
    }
    report.frames = traffic.messages;
    report.bytes = traffic.bytes;
    report.elapsed = traffic.elapsed();
    {
        use futures_util::SinkExt;
        let bye = mimic_proto::codec::to_binary(&ClientMessage::Bye);
        let _ = sink
            .send(tokio_tungstenite::tungstenite::Message::Binary(bye.into()))
            .await;
    }
    let (stats, error) = match tokio::time::timeout(Duration::from_secs(3), reader).await {
        Ok(Ok(r)) => r,
        _ => (None, None),
    };
    report.server_stats = stats;
    match error {
        Some(e) => Err(e),
        None => Ok(report),
    }
}
