//! `mimic-load`: opens N receivers (vertices or rendered frames) on R rooms of
//! a Mimic server plus one paced sender per room, over real loopback sockets,
//! and reports delivered frames/s, drops, sender→receiver latency
//! percentiles, server CPU per delivered message and RSS per receiver — with
//! a 1 ms sleep-loop probe beside it to show how much the VM itself stalls.
//!
//! It is cheap by design, since it shares the machine with the server: all
//! receivers of a thread are polled by one `mio` (epoll) loop, frames are
//! scanned without decoding payloads, and one thread paces all senders.
//! `--protocol anchor` drives the straightforward yardstick server
//! (`shared/tools/fanout-anchor`, `/ws?role=…&room=…`, raw frames) with the
//! same generator, so both servers are measured under identical load.

mod report;
mod ws;

use clap::Parser;
use mimic_proto::codec::{peek_frame_header, to_binary};
use mimic_proto::*;
use mio::{Events, Interest, Poll, Token};
use report::{Probe, Window};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Barrier, Mutex};
use std::time::{Duration, Instant};

#[derive(Parser, Debug, Clone)]
#[command(about = "Load generator for the /v1/stream fan-out")]
pub struct Args {
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: String,
    #[arg(long, default_value_t = 1)]
    pub rooms: usize,
    /// Vertex receivers per room.
    #[arg(long, default_value_t = 100)]
    pub per_room: usize,
    /// Rendered-frame receivers per room (256×256 JPEG unless --frame-size).
    #[arg(long, default_value_t = 0)]
    pub frames_per_room: usize,
    #[arg(long, default_value_t = 256)]
    pub frame_size: u16,
    /// Receivers per room that connect and never read (slow-receiver check).
    #[arg(long, default_value_t = 0)]
    pub slow_per_room: usize,
    /// Ask vertex receivers for delta frames.
    #[arg(long)]
    pub delta: bool,
    #[arg(long, default_value = "builtin")]
    pub model: String,
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Seconds measured (after the warm-up).
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    #[arg(long, default_value_t = 3.0)]
    pub warmup: f64,
    /// Receiver threads (each polls its share of sockets).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Server process to measure CPU and RSS of.
    #[arg(long)]
    pub server_pid: Option<u32>,
    #[arg(long, default_value = "run")]
    pub label: String,
    /// `mimic` (this server) or `anchor` (the yardstick server).
    #[arg(long, default_value = "mimic")]
    pub protocol: String,
    /// After events, keep polling without sleeping for this many µs before
    /// blocking again (0 = always block). Spinning through a frame's burst
    /// saves a wake-up per message, for this process and for the sender
    /// side of loopback, which otherwise pays to wake a sleeping reader.
    /// Empty polls yield the core, so spinning never delays the server.
    #[arg(long, default_value_t = 200)]
    pub spin_us: u64,
    /// Payload bytes per frame for `--protocol anchor`.
    #[arg(long, default_value_t = 3000)]
    pub size: usize,
}

/// Microseconds since the process-wide epoch (one clock for senders and receivers).
fn now_us(epoch: Instant) -> u64 {
    epoch.elapsed().as_micros() as u64
}

struct Shared {
    epoch: Instant,
    window: Window,
    stop: AtomicBool,
    /// Frames each room's sender sent with a timestamp inside the window.
    sent: Vec<AtomicU64>,
    latencies: Mutex<Vec<u32>>,
    /// Per-receiver frames received inside the window.
    received: Mutex<Vec<u64>>,
    bytes_in: AtomicU64,
    errors: AtomicU64,
}

fn connect(args: &Args, path: &str) -> std::io::Result<TcpStream> {
    let mut s = TcpStream::connect(&args.addr)?;
    s.set_nodelay(true)?;
    ws::handshake(&mut s, &args.addr, path)?;
    Ok(s)
}

fn hello_frame(role: Role, room: &str, model: &str, output: Option<Output>) -> Vec<u8> {
    let msg = ClientMessage::Hello(Hello::current(role, room, model, output));
    ws::client_frame(&to_binary(&msg))
}

fn room_name(r: usize) -> String {
    format!("load{r}")
}

/// Opens one receiver: upgrade, hello, non-blocking.
fn open_receiver(args: &Args, room: usize, frames: bool) -> std::io::Result<TcpStream> {
    if args.protocol == "anchor" {
        let s = connect(args, &format!("/ws?role=receiver&room={}", room_name(room)))?;
        s.set_nonblocking(true)?;
        return Ok(s);
    }
    let mut s = connect(args, "/v1/stream")?;
    let output = if frames {
        Output::Frames {
            width: args.frame_size,
            height: args.frame_size,
            mode: RenderMode::Gouraud,
            format: ImageFormat::Jpeg { quality: 80 },
        }
    } else {
        Output::Vertices { delta: args.delta }
    };
    s.write_all(&hello_frame(
        Role::Receiver,
        &room_name(room),
        "",
        Some(output),
    ))?;
    s.set_nonblocking(true)?;
    Ok(s)
}

/// One receiver thread: opens its share, waits for the start, polls until stop.
fn receiver_thread(
    args: Args,
    shared: Arc<Shared>,
    plan: Vec<(usize, bool)>,
    ready: Arc<Barrier>,
    first_index: usize,
) {
    let mut poll = match Poll::new() {
        Ok(p) => p,
        Err(e) => panic!("epoll: {e}"),
    };
    let mut socks = Vec::with_capacity(plan.len());
    for &(room, frames) in &plan {
        match open_receiver(&args, room, frames) {
            Ok(s) => {
                let mut ms = mio::net::TcpStream::from_std(s);
                let token = Token(socks.len());
                if poll
                    .registry()
                    .register(&mut ms, token, Interest::READABLE)
                    .is_ok()
                {
                    socks.push((ms, ws::Scanner::default(), 0u64));
                }
            }
            Err(e) => {
                shared.errors.fetch_add(1, Ordering::Relaxed);
                eprintln!("receiver connect failed: {e}");
            }
        }
    }
    ready.wait();
    let anchor = args.protocol == "anchor";
    let mut events = Events::with_capacity(1024);
    let mut buf = vec![0u8; 64 * 1024];
    let mut lat = Vec::with_capacity(1 << 16);
    let (w0, w1) = (shared.window.start_us, shared.window.end_us);
    let spin = Duration::from_micros(args.spin_us);
    let mut last_event = Instant::now();
    while !shared.stop.load(Ordering::Relaxed) {
        let timeout = if last_event.elapsed() < spin {
            Duration::ZERO
        } else {
            Duration::from_millis(50)
        };
        if poll.poll(&mut events, Some(timeout)).is_err() {
            continue;
        }
        if !events.is_empty() {
            last_event = Instant::now();
        } else if timeout.is_zero() {
            // Spinning: give the core to the server if it wants it.
            std::thread::yield_now();
        }
        for ev in events.iter() {
            let Some((sock, scan, got)) = socks.get_mut(ev.token().0) else {
                continue;
            };
            loop {
                match sock.read(&mut buf) {
                    Ok(0) => break,
                    Ok(n) => {
                        shared.bytes_in.fetch_add(n as u64, Ordering::Relaxed);
                        let now = now_us(shared.epoch);
                        scan.scan(&buf[..n], |op, head| {
                            if op != 2 {
                                return;
                            }
                            let ts = if anchor {
                                head.get(8..16)
                                    .and_then(|b| b.try_into().ok())
                                    .map(|b| u64::from_le_bytes(b) / 1000)
                            } else {
                                peek_frame_header(head).map(|h| h.timestamp_us)
                            };
                            if let Some(ts) = ts {
                                if ts >= w0 && ts < w1 {
                                    *got += 1;
                                    lat.push(now.saturating_sub(ts).min(u32::MAX as u64) as u32);
                                }
                            }
                        });
                        // A short read drained the socket (epoll(7), stream
                        // sockets): the next byte raises a new edge.
                        if n < buf.len() {
                            break;
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                    Err(_) => break,
                }
            }
        }
    }
    shared
        .latencies
        .lock()
        .map(|mut l| l.extend_from_slice(&lat))
        .ok();
    if let Ok(mut r) = shared.received.lock() {
        for (i, (_, _, got)) in socks.iter().enumerate() {
            if let Some(slot) = r.get_mut(first_index + i) {
                *slot = *got;
            }
        }
    }
}

/// Paces one sender per room at `fps`, rooms' phases spread over the period.
fn sender_thread(args: Args, shared: Arc<Shared>, ready: Arc<Barrier>) {
    let anchor = args.protocol == "anchor";
    let mut socks = Vec::new();
    for r in 0..args.rooms {
        let s = if anchor {
            connect(&args, &format!("/ws?role=sender&room={}", room_name(r)))
        } else {
            connect(&args, "/v1/stream").and_then(|mut s| {
                s.write_all(&hello_frame(Role::Sender, &room_name(r), &args.model, None))?;
                Ok(s)
            })
        };
        match s {
            Ok(s) => {
                let _ = s.set_nonblocking(true);
                socks.push(Some(s));
            }
            Err(e) => {
                eprintln!("sender connect failed: {e}");
                shared.errors.fetch_add(1, Ordering::Relaxed);
                socks.push(None);
            }
        }
    }
    ready.wait();
    let period = Duration::from_secs_f64(1.0 / args.fps);
    let start = Instant::now();
    let mut next: Vec<Instant> = (0..args.rooms)
        .map(|r| start + period.mul_f64(r as f64 / args.rooms as f64))
        .collect();
    let mut seq = vec![0u32; args.rooms];
    let mut sink = vec![0u8; 16 * 1024];
    let mut payload = vec![0u8; args.size.max(16)];
    while !shared.stop.load(Ordering::Relaxed) {
        let (r, &when) = match next.iter().enumerate().min_by_key(|(_, t)| **t) {
            Some(x) => x,
            None => break,
        };
        let now = Instant::now();
        if when > now {
            std::thread::sleep(when - now);
        }
        // Missed ticks are skipped, not sent in a burst.
        let late = Instant::now().saturating_duration_since(when);
        next[r] = when + period * (1 + (late.as_secs_f64() / period.as_secs_f64()) as u32);
        let Some(sock) = socks[r].as_mut() else {
            continue;
        };
        seq[r] += 1;
        let ts = now_us(shared.epoch);
        let frame = if anchor {
            payload[0..8].copy_from_slice(&(seq[r] as u64).to_le_bytes());
            payload[8..16].copy_from_slice(&(ts * 1000).to_le_bytes());
            ws::client_frame(&payload)
        } else {
            let t = seq[r] as f32 * 0.2;
            let msg = ClientMessage::Frame(SenderFrame {
                seq: seq[r],
                timestamp_us: ts,
                input: AnimInput::Muscles {
                    head: [3.0 * t.sin(), 8.0 * (0.7 * t).sin(), 0.0],
                    jaw: 1.0 + t.sin(),
                    contractions: (0..24).map(|i| 0.5 + 0.5 * (t + i as f32).sin()).collect(),
                    gaze: None,
                },
            });
            ws::client_frame(&to_binary(&msg))
        };
        let _ = sock.set_nonblocking(false);
        if sock.write_all(&frame).is_err() {
            shared.errors.fetch_add(1, Ordering::Relaxed);
        }
        let _ = sock.set_nonblocking(true);
        while let Ok(n) = sock.read(&mut sink) {
            if n == 0 {
                break;
            }
        }
        if ts >= shared.window.start_us && ts < shared.window.end_us {
            shared.sent[r].fetch_add(1, Ordering::Relaxed);
        }
    }
}

/// Slow receivers: connect, hello, then never read.
fn open_slow(args: &Args) -> Vec<TcpStream> {
    let mut out = Vec::new();
    for r in 0..args.rooms {
        for _ in 0..args.slow_per_room {
            if let Ok(s) = open_receiver(args, r, false) {
                out.push(s);
            }
        }
    }
    out
}

fn main() {
    let args = Args::parse();
    let epoch = Instant::now();
    let threads = args.threads.max(1);
    // Plan: which receivers each thread opens.
    let mut all: Vec<(usize, bool)> = Vec::new();
    for r in 0..args.rooms {
        all.extend(std::iter::repeat_n((r, false), args.per_room));
        all.extend(std::iter::repeat_n((r, true), args.frames_per_room));
    }
    let n = all.len();
    let baseline = args.server_pid.map(report::proc_sample);
    let setup_s = 2.0 + n as f64 / 1500.0;
    let start_us = ((setup_s + args.warmup) * 1e6) as u64;
    let shared = Arc::new(Shared {
        epoch,
        window: Window {
            start_us,
            end_us: start_us + (args.duration * 1e6) as u64,
        },
        stop: AtomicBool::new(false),
        sent: (0..args.rooms).map(|_| AtomicU64::new(0)).collect(),
        latencies: Mutex::new(Vec::new()),
        received: Mutex::new(vec![0; n]),
        bytes_in: AtomicU64::new(0),
        errors: AtomicU64::new(0),
    });
    let ready = Arc::new(Barrier::new(threads + 2));
    let mut handles = Vec::new();
    let chunk = n.div_ceil(threads);
    for t in 0..threads {
        let plan: Vec<(usize, bool)> = all.iter().skip(t * chunk).take(chunk).copied().collect();
        let (a, s, b) = (args.clone(), shared.clone(), ready.clone());
        handles.push(std::thread::spawn(move || {
            receiver_thread(a, s, plan, b, t * chunk)
        }));
    }
    let slow = open_slow(&args);
    {
        let (a, s, b) = (args.clone(), shared.clone(), ready.clone());
        handles.push(std::thread::spawn(move || sender_thread(a, s, b)));
    }
    ready.wait();
    let connected_at = now_us(epoch);
    if connected_at > start_us {
        eprintln!(
            "warning: setup took {:.1} s, longer than planned",
            connected_at as f64 / 1e6
        );
    }
    let probe = Probe::start(epoch, shared.window);
    // Wait for the window, sampling the server at its edges.
    let wait_until = |us: u64| {
        let now = now_us(epoch);
        if us > now {
            std::thread::sleep(Duration::from_micros(us - now));
        }
    };
    wait_until(shared.window.start_us);
    let s0 = args.server_pid.map(report::proc_sample);
    let self0 = report::proc_sample(std::process::id());
    let m0 = report::server_counters(&args.addr, &args.protocol);
    wait_until(shared.window.end_us);
    let s1 = args.server_pid.map(report::proc_sample);
    let self1 = report::proc_sample(std::process::id());
    let m1 = report::server_counters(&args.addr, &args.protocol);
    // Grace for in-flight frames, then stop.
    std::thread::sleep(Duration::from_millis(1500));
    shared.stop.store(true, Ordering::Relaxed);
    for h in handles {
        let _ = h.join();
    }
    drop(slow);
    let jitter = probe.finish();
    report::print(
        &args,
        &shared.window,
        &shared
            .sent
            .iter()
            .map(|a| a.load(Ordering::Relaxed))
            .collect::<Vec<_>>(),
        &shared
            .received
            .lock()
            .map(|r| r.clone())
            .unwrap_or_default(),
        &mut shared
            .latencies
            .lock()
            .map(|l| l.clone())
            .unwrap_or_default(),
        report::Samples {
            baseline,
            s0,
            s1,
            self0,
            self1,
            m0,
            m1,
        },
        shared.bytes_in.load(Ordering::Relaxed),
        shared.errors.load(Ordering::Relaxed),
        &jitter,
    );
}
