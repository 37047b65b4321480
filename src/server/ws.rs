//! Minimal RFC 6455 WebSocket framing for `/v1/stream`, sans-IO: the opening
//! handshake's accept key, a server-side frame encoder (unmasked), and an
//! incremental parser of client frames (masked) with a size limit.
//!
//! The server writes each outgoing frame once as complete bytes (header +
//! payload) and hands the same bytes to every receiver socket, which is why
//! it does its own framing instead of a per-socket WebSocket object. This
//! module does no I/O and supports no extensions (no compression).

use base64::Engine;
use bytes::{Buf, Bytes, BytesMut};
use mimic_proto::wsframe;
use sha1::{Digest, Sha1};

/// The `Sec-WebSocket-Accept` value for a client's `Sec-WebSocket-Key` (RFC 6455 §4.2.2).
pub fn accept_key(client_key: &[u8]) -> String {
    let mut h = Sha1::new();
    h.update(client_key);
    h.update(b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11");
    base64::engine::general_purpose::STANDARD.encode(h.finalize())
}

pub use mimic_proto::wsframe::{client_frame, Opcode};

/// A complete server frame: header then payload, ready to write.
pub fn frame(op: Opcode, payload: &[u8]) -> Bytes {
    Bytes::from(mimic_proto::wsframe::server_frame(op, payload))
}

/// A close frame with a status code and a reason (truncated to fit 125 bytes).
pub fn close_frame(code: u16, reason: &str) -> Bytes {
    let mut payload = code.to_be_bytes().to_vec();
    let mut end = reason.len().min(123);
    while !reason.is_char_boundary(end) {
        end -= 1;
    }
    payload.extend_from_slice(&reason.as_bytes()[..end]);
    frame(Opcode::Close, &payload)
}

/// One complete message or control frame from a client.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Incoming {
    Text(Bytes),
    Binary(Bytes),
    Ping(Bytes),
    Pong,
    /// Close with its status code, if any.
    Close(Option<u16>),
}

/// A framing violation; the connection must be closed with [`WsError::close_code`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WsError {
    #[error("client frames must be masked")]
    Unmasked,
    #[error("reserved bits or unknown opcode {0:#x}")]
    BadOpcode(u8),
    #[error("control frame longer than 125 bytes or fragmented")]
    BadControl,
    #[error("message of at least {len} bytes exceeds the limit of {limit}")]
    TooLarge { len: u64, limit: usize },
    #[error("continuation without a started message, or a new message inside one")]
    BadContinuation,
}

impl WsError {
    /// Close code: 1009 for size, 1002 for everything else.
    pub fn close_code(&self) -> u16 {
        match self {
            WsError::TooLarge { .. } => 1009,
            _ => 1002,
        }
    }
}

/// Incremental parser of client frames: feed bytes, take complete messages.
#[derive(Debug)]
pub struct Parser {
    buf: BytesMut,
    limit: usize,
    /// Opcode and collected payload of a fragmented message in progress.
    partial: Option<(Opcode, BytesMut)>,
}

impl Parser {
    /// A parser accepting messages up to `limit` payload bytes.
    pub fn new(limit: usize) -> Parser {
        Parser {
            buf: BytesMut::new(),
            limit,
            partial: None,
        }
    }

    /// Appends received bytes.
    pub fn feed(&mut self, data: &[u8]) {
        self.buf.extend_from_slice(data);
    }

    /// Releases buffer capacity beyond what is buffered (after a burst).
    pub fn shrink(&mut self) {
        if self.buf.is_empty() {
            self.buf = BytesMut::new();
        }
    }

    /// Bytes buffered but not yet parsed.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// The next complete message, `Ok(None)` if more bytes are needed.
    pub fn next_message(&mut self) -> Result<Option<Incoming>, WsError> {
        loop {
            let Some((fin, op, payload)) = self.next_frame()? else {
                return Ok(None);
            };
            match op {
                Opcode::Close => {
                    let code =
                        (payload.len() >= 2).then(|| u16::from_be_bytes([payload[0], payload[1]]));
                    return Ok(Some(Incoming::Close(code)));
                }
                Opcode::Ping => return Ok(Some(Incoming::Ping(payload))),
                Opcode::Pong => return Ok(Some(Incoming::Pong)),
                Opcode::Continuation => {
                    let Some((_, acc)) = self.partial.as_mut() else {
                        return Err(WsError::BadContinuation);
                    };
                    if acc.len() + payload.len() > self.limit {
                        return Err(WsError::TooLarge {
                            len: (acc.len() + payload.len()) as u64,
                            limit: self.limit,
                        });
                    }
                    acc.extend_from_slice(&payload);
                    if fin {
                        let (op, acc) = self.partial.take().ok_or(WsError::BadContinuation)?;
                        return Ok(Some(data_message(op, acc.freeze())));
                    }
                }
                Opcode::Text | Opcode::Binary => {
                    if self.partial.is_some() {
                        return Err(WsError::BadContinuation);
                    }
                    if fin {
                        return Ok(Some(data_message(op, payload)));
                    }
                    self.partial = Some((op, BytesMut::from(&payload[..])));
                }
            }
        }
    }

    /// Parses one frame off the buffer (unmasked payload).
    fn next_frame(&mut self) -> Result<Option<(bool, Opcode, Bytes)>, WsError> {
        let b = &self.buf[..];
        if b.len() < 2 {
            return Ok(None);
        }
        let fin = b[0] & 0x80 != 0;
        if b[0] & 0x70 != 0 {
            return Err(WsError::BadOpcode(b[0]));
        }
        let op = Opcode::from_bits(b[0]).ok_or(WsError::BadOpcode(b[0] & 0x0f))?;
        if b[1] & 0x80 == 0 {
            return Err(WsError::Unmasked);
        }
        // Header without the mask key, then the key.
        let mut at = wsframe::header_len(b[1]) - 4;
        let Some(len) = b.get(..at).and_then(wsframe::payload_len) else {
            return Ok(None);
        };
        let control = matches!(op, Opcode::Close | Opcode::Ping | Opcode::Pong);
        if control && (len > 125 || !fin) {
            return Err(WsError::BadControl);
        }
        if len > self.limit as u64 {
            return Err(WsError::TooLarge {
                len,
                limit: self.limit,
            });
        }
        let len = len as usize;
        if b.len() < at + 4 + len {
            return Ok(None);
        }
        let mask = [b[at], b[at + 1], b[at + 2], b[at + 3]];
        at += 4;
        self.buf.advance(at);
        let mut payload = self.buf.split_to(len);
        for (i, byte) in payload.iter_mut().enumerate() {
            *byte ^= mask[i & 3];
        }
        Ok(Some((fin, op, payload.freeze())))
    }
}

fn data_message(op: Opcode, payload: Bytes) -> Incoming {
    if op == Opcode::Text {
        Incoming::Text(payload)
    } else {
        Incoming::Binary(payload)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accept_key_matches_rfc_example() {
        // RFC 6455 §1.3.
        assert_eq!(
            accept_key(b"dGhlIHNhbXBsZSBub25jZQ=="),
            "s3pPLMBiTxaQ9kYGzzhZRbK+xOo="
        );
    }

    #[test]
    fn parses_masked_fragmented_and_control_frames_byte_by_byte() {
        let mut wire = client_frame(Opcode::Binary, false, b"hel", [1, 2, 3, 4]);
        wire.extend(client_frame(Opcode::Ping, true, b"p", [9, 9, 9, 9]));
        wire.extend(client_frame(
            Opcode::Continuation,
            true,
            b"lo",
            [5, 6, 7, 8],
        ));
        let big = vec![7u8; 300];
        wire.extend(client_frame(Opcode::Text, true, &big, [0, 1, 0, 1]));
        wire.extend(client_frame(
            Opcode::Close,
            true,
            &1000u16.to_be_bytes(),
            [3, 3, 3, 3],
        ));
        let mut p = Parser::new(1024);
        let mut got = Vec::new();
        for byte in wire {
            p.feed(&[byte]);
            while let Some(m) = p.next_message().unwrap() {
                got.push(m);
            }
        }
        assert_eq!(
            got,
            vec![
                Incoming::Ping(Bytes::from_static(b"p")),
                Incoming::Binary(Bytes::from_static(b"hello")),
                Incoming::Text(Bytes::from(big)),
                Incoming::Close(Some(1000)),
            ]
        );
    }

    #[test]
    fn rejects_unmasked_oversized_and_bad_frames() {
        let mut p = Parser::new(100);
        p.feed(&[0x82, 0x01, 0x00]);
        assert_eq!(p.next_message(), Err(WsError::Unmasked));
        let mut p = Parser::new(100);
        p.feed(&client_frame(Opcode::Binary, true, &[0; 101], [0; 4])[..4]);
        assert!(matches!(p.next_message(), Err(WsError::TooLarge { .. })));
        let mut p = Parser::new(100);
        p.feed(&[0x82, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]);
        assert!(matches!(p.next_message(), Err(WsError::TooLarge { .. })));
        let mut p = Parser::new(100);
        p.feed(&client_frame(Opcode::Continuation, true, b"x", [0; 4]));
        assert_eq!(p.next_message(), Err(WsError::BadContinuation));
        let mut p = Parser::new(100);
        p.feed(&[0x83, 0x80, 0, 0, 0, 0]);
        assert_eq!(p.next_message(), Err(WsError::BadOpcode(3)));
    }

    #[test]
    fn random_bytes_never_panic_the_parser() {
        let mut x: u64 = 88172645463325252;
        for _ in 0..5000 {
            let mut p = Parser::new(64);
            let n = (x % 40) as usize;
            let bytes: Vec<u8> = (0..n)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    x as u8
                })
                .collect();
            p.feed(&bytes);
            while let Ok(Some(_)) = p.next_message() {}
        }
    }

    #[test]
    fn server_frames_have_correct_length_encoding() {
        assert_eq!(&frame(Opcode::Binary, b"ab")[..], &[0x82, 2, b'a', b'b']);
        let f = frame(Opcode::Binary, &[0; 300]);
        assert_eq!(&f[..4], &[0x82, 126, 1, 44]);
        let f = frame(Opcode::Binary, &[0; 70000]);
        assert_eq!(&f[..10], &[0x82, 127, 0, 0, 0, 0, 0, 1, 0x11, 0x70]);
        assert_eq!(
            &close_frame(1001, "bye")[..],
            &[0x88, 5, 0x03, 0xe9, b'b', b'y', b'e']
        );
    }
}
