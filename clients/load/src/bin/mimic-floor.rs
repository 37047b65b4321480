//! `mimic-floor`: the cheapest fan-out server we can write, used as the kernel
//! floor beside `mimic serve` in the streaming benchmark. It speaks the
//! yardstick's protocol (`/ws?role=sender|receiver&room=…`, raw binary
//! frames passed through), so `mimic-load --protocol anchor` drives it.
//!
//! Per sender frame it does nothing but one non-blocking `write` of the same
//! bytes to every receiver socket of the room, from `--writers` plain threads
//! (no async runtime, no epoll, no per-receiver state). Whatever CPU it spends
//! per delivered message is what loopback TCP itself costs on this machine,
//! which tells how far any server design can get. It is a measuring tool, not
//! a product: no limits beyond a frame size cap, no close handshake, no
//! metrics endpoint; a receiver whose socket is full loses that frame.

use base64::Engine;
use clap::Parser;
use mimic_proto::wsframe::{self, Opcode};
use sha1::{Digest, Sha1};
use std::collections::HashMap;
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};

#[derive(Parser, Debug)]
#[command(about = "Minimal fan-out server: the loopback TCP floor for mimic-load")]
struct Args {
    #[arg(long, default_value = "127.0.0.1:8090")]
    addr: String,
    /// Threads writing each frame, each to its share of the room's sockets.
    #[arg(long, default_value_t = 1)]
    writers: usize,
}

/// Largest sender frame accepted.
const MAX_FRAME: u64 = 1 << 20;

type Rooms = Arc<Mutex<HashMap<String, Vec<TcpStream>>>>;

fn main() -> std::io::Result<()> {
    let args = Args::parse();
    let listener = TcpListener::bind(&args.addr)?;
    eprintln!("mimic-floor listening on {}", listener.local_addr()?);
    let rooms: Rooms = Arc::default();
    for conn in listener.incoming() {
        let Ok(mut sock) = conn else { continue };
        let Ok((role, room)) = upgrade(&mut sock) else {
            continue;
        };
        let _ = sock.set_nodelay(true);
        if role == "receiver" {
            if sock.set_nonblocking(true).is_ok() {
                if let Ok(mut r) = rooms.lock() {
                    r.entry(room).or_default().push(sock);
                }
            }
        } else {
            let (rooms, writers) = (rooms.clone(), args.writers.max(1));
            std::thread::spawn(move || sender_loop(sock, room, rooms, writers));
        }
    }
    Ok(())
}

/// Reads the HTTP upgrade request and answers 101; returns (role, room).
fn upgrade(sock: &mut TcpStream) -> std::io::Result<(String, String)> {
    let mut head = Vec::with_capacity(512);
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        if sock.read(&mut byte)? == 0 || head.len() > 8192 {
            return Err(ErrorKind::InvalidData.into());
        }
        head.push(byte[0]);
    }
    let text = String::from_utf8_lossy(&head);
    let query = text
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.split_once('?'))
        .map(|(_, q)| q)
        .unwrap_or("");
    let param = |name: &str| {
        query
            .split('&')
            .find_map(|kv| kv.strip_prefix(name)?.strip_prefix('='))
            .unwrap_or("")
            .to_string()
    };
    let key = text
        .lines()
        .find_map(|l| {
            let (k, v) = l.split_once(':')?;
            k.eq_ignore_ascii_case("sec-websocket-key")
                .then(|| v.trim())
        })
        .unwrap_or("");
    let mut h = Sha1::new();
    h.update(key.as_bytes());
    h.update(b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11");
    let accept = base64::engine::general_purpose::STANDARD.encode(h.finalize());
    sock.write_all(
        format!(
            "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\n\
             Connection: Upgrade\r\nSec-WebSocket-Accept: {accept}\r\n\r\n"
        )
        .as_bytes(),
    )?;
    Ok((param("role"), param("room")))
}

/// Reads one masked client frame; returns (opcode bits, unmasked payload).
fn read_frame(sock: &mut TcpStream) -> std::io::Result<(u8, Vec<u8>)> {
    let mut head = [0u8; 14];
    sock.read_exact(&mut head[..2])?;
    let need = wsframe::header_len(head[1]);
    sock.read_exact(&mut head[2..need])?;
    let len = wsframe::payload_len(&head[..need]).ok_or(ErrorKind::InvalidData)?;
    if len > MAX_FRAME || head[1] & 0x80 == 0 {
        return Err(ErrorKind::InvalidData.into());
    }
    let mask = [
        head[need - 4],
        head[need - 3],
        head[need - 2],
        head[need - 1],
    ];
    let mut payload = vec![0u8; len as usize];
    sock.read_exact(&mut payload)?;
    for (i, b) in payload.iter_mut().enumerate() {
        *b ^= mask[i % 4];
    }
    Ok((head[0] & 0x0f, payload))
}

/// Forwards every binary frame of one sender to its room's receivers.
fn sender_loop(mut sock: TcpStream, room: String, rooms: Rooms, writers: usize) {
    while let Ok((op, payload)) = read_frame(&mut sock) {
        if op == 8 {
            break;
        }
        if op != 2 {
            continue;
        }
        let frame = wsframe::server_frame(Opcode::Binary, &payload);
        let Ok(mut all) = rooms.lock() else { break };
        let Some(socks) = all.get_mut(&room) else {
            continue;
        };
        let share = socks.len().div_ceil(writers).max(1);
        // Scoped threads per frame: one spawn per extra writer, ≈ 30 µs a
        // frame against ≈ 10 ms of writes at 2000 receivers (< 0.05 µs of
        // the CPU per message the floor reports).
        std::thread::scope(|s| {
            let mut chunks = socks.chunks_mut(share);
            let first = chunks.next();
            for chunk in chunks {
                let frame = &frame;
                s.spawn(move || write_all_once(chunk, frame));
            }
            if let Some(chunk) = first {
                write_all_once(chunk, &frame);
            }
        });
    }
}

/// One non-blocking write of `frame` to each socket; a short write is left
/// as it is (the floor never buffers), which a full socket never causes at
/// these rates with the kernel's default buffers.
fn write_all_once(socks: &mut [TcpStream], frame: &[u8]) {
    for s in socks {
        let _ = s.write(frame);
    }
}
