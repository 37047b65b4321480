//! Client side of the WebSocket handshake and framing, just enough for a load
//! generator: a blocking upgrade, masked client frames, and an incremental
//! frame scanner that keeps only the first bytes of each payload (where the
//! frame header with sequence number and timestamp lives).

use mimic_proto::wsframe;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// Performs the HTTP upgrade on a blocking stream.
pub fn handshake(stream: &mut TcpStream, host: &str, path: &str) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    let req = format!(
        "GET {path} HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: bWltaWMtbG9hZC1rZXktMDE=\r\nSec-WebSocket-Version: 13\r\n\r\n"
    );
    stream.write_all(req.as_bytes())?;
    let mut head = Vec::with_capacity(256);
    let mut byte = [0u8; 1];
    // Byte by byte so no frame byte after the head is consumed.
    while !head.ends_with(b"\r\n\r\n") {
        if stream.read(&mut byte)? == 0 || head.len() > 4096 {
            return Err(std::io::Error::other("connection closed during handshake"));
        }
        head.push(byte[0]);
    }
    if !head.starts_with(b"HTTP/1.1 101") {
        return Err(std::io::Error::other(format!(
            "upgrade refused: {}",
            String::from_utf8_lossy(&head).lines().next().unwrap_or("")
        )));
    }
    stream.set_read_timeout(None)
}

/// A masked, final binary client frame.
pub fn client_frame(payload: &[u8]) -> Vec<u8> {
    wsframe::client_frame(
        wsframe::Opcode::Binary,
        true,
        payload,
        [0x5a, 0x17, 0xc3, 0x88],
    )
}

/// Bytes of each payload kept for inspection.
pub const PEEK: usize = 32;

/// Incremental scanner of server frames.
#[derive(Default)]
pub struct Scanner {
    hdr: [u8; 10],
    hdr_len: usize,
    in_frame: bool,
    opcode: u8,
    remaining: u64,
    peek: [u8; PEEK],
    peek_len: usize,
    peek_want: usize,
}

impl Scanner {
    /// Scans `data`, calling `on_frame(opcode, first payload bytes)` per complete frame.
    pub fn scan(&mut self, mut data: &[u8], mut on_frame: impl FnMut(u8, &[u8])) {
        while !data.is_empty() {
            if !self.in_frame {
                self.hdr[self.hdr_len] = data[0];
                self.hdr_len += 1;
                data = &data[1..];
                if self.hdr_len < 2 {
                    continue;
                }
                // Server frames are unmasked: at most 10 header bytes.
                let need = wsframe::header_len(self.hdr[1] & 0x7f);
                if self.hdr_len < need {
                    continue;
                }
                let len = wsframe::payload_len(&self.hdr[..need]).unwrap_or(0);
                self.opcode = self.hdr[0] & 0x0f;
                self.hdr_len = 0;
                self.remaining = len;
                self.peek_len = 0;
                self.peek_want = (len as usize).min(PEEK);
                self.in_frame = true;
            } else {
                let take = (self.remaining as usize).min(data.len());
                if self.peek_len < self.peek_want {
                    let n = (self.peek_want - self.peek_len).min(take);
                    self.peek[self.peek_len..self.peek_len + n].copy_from_slice(&data[..n]);
                    self.peek_len += n;
                }
                self.remaining -= take as u64;
                data = &data[take..];
            }
            if self.in_frame && self.remaining == 0 {
                self.in_frame = false;
                on_frame(self.opcode, &self.peek[..self.peek_len]);
            }
        }
    }
}
