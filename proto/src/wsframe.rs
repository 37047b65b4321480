//! RFC 6455 WebSocket frame headers, sans-IO: opcodes, writing a complete
//! frame (server frames unmasked, client frames masked), and reading the
//! length of a frame header from its first bytes.
//!
//! The server, the load generator and tests all build frames here, so the
//! byte layout of `/v1/stream` frames lives in one place. This module does
//! not parse whole messages (the server's incremental parser enforces size
//! limits and reassembles fragments), does no handshake and no I/O.

/// Frame opcodes (RFC 6455 §5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Opcode {
    Continuation = 0,
    Text = 1,
    Binary = 2,
    Close = 8,
    Ping = 9,
    Pong = 10,
}

impl Opcode {
    /// The opcode of a frame's first byte, if RFC 6455 defines it.
    pub fn from_bits(bits: u8) -> Option<Opcode> {
        Some(match bits & 0x0f {
            0 => Opcode::Continuation,
            1 => Opcode::Text,
            2 => Opcode::Binary,
            8 => Opcode::Close,
            9 => Opcode::Ping,
            10 => Opcode::Pong,
            _ => return None,
        })
    }
}

/// Appends a frame header: FIN bit, opcode, the shortest payload length
/// encoding (§5.2: 7 bits, 16 or 64 bits) and, for client frames, the mask key.
pub fn write_header(out: &mut Vec<u8>, fin: bool, op: Opcode, len: usize, mask: Option<[u8; 4]>) {
    out.push((if fin { 0x80 } else { 0 }) | op as u8);
    let mask_bit = if mask.is_some() { 0x80 } else { 0 };
    match len {
        n @ 0..=125 => out.push(mask_bit | n as u8),
        n @ 126..=0xffff => {
            out.push(mask_bit | 126);
            out.extend_from_slice(&(n as u16).to_be_bytes());
        }
        n => {
            out.push(mask_bit | 127);
            out.extend_from_slice(&(n as u64).to_be_bytes());
        }
    }
    if let Some(m) = mask {
        out.extend_from_slice(&m);
    }
}

/// A complete, final, unmasked frame (as servers send them).
pub fn server_frame(op: Opcode, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + 10);
    write_header(&mut out, true, op, payload.len(), None);
    out.extend_from_slice(payload);
    out
}

/// A complete masked frame (as clients must send them, §5.3).
pub fn client_frame(op: Opcode, fin: bool, payload: &[u8], mask: [u8; 4]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + 14);
    write_header(&mut out, fin, op, payload.len(), Some(mask));
    out.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i & 3]));
    out
}

/// How many header bytes a frame has, from its second byte: 2, 4 or 10
/// without the mask key, plus 4 when the mask bit is set.
pub fn header_len(second_byte: u8) -> usize {
    let base = match second_byte & 0x7f {
        126 => 4,
        127 => 10,
        _ => 2,
    };
    base + if second_byte & 0x80 != 0 { 4 } else { 0 }
}

/// The payload length of a complete header (`header_len` bytes of it).
/// `None` if `header` is shorter than its own length field says.
pub fn payload_len(header: &[u8]) -> Option<u64> {
    let second = *header.get(1)?;
    match second & 0x7f {
        126 => Some(u64::from(u16::from_be_bytes([
            *header.get(2)?,
            *header.get(3)?,
        ]))),
        127 => Some(u64::from_be_bytes(header.get(2..10)?.try_into().ok()?)),
        n => Some(u64::from(n)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_use_the_shortest_encoding() {
        for (len, hdr) in [
            (0usize, 2usize),
            (125, 2),
            (126, 4),
            (65535, 4),
            (65536, 10),
        ] {
            let f = server_frame(Opcode::Binary, &vec![7; len]);
            assert_eq!(f.len(), hdr + len, "payload {len}");
            assert_eq!(header_len(f[1]), hdr);
            assert_eq!(payload_len(&f[..hdr]), Some(len as u64));
            assert_eq!(f[0], 0x82);
        }
    }

    #[test]
    fn client_frames_are_masked_and_unmask_to_the_payload() {
        let mask = [0x37, 0xfa, 0x21, 0x3d];
        // RFC 6455 §5.7: a masked "Hello" text frame.
        let f = client_frame(Opcode::Text, true, b"Hello", mask);
        assert_eq!(
            f,
            [0x81, 0x85, 0x37, 0xfa, 0x21, 0x3d, 0x7f, 0x9f, 0x4d, 0x51, 0x58]
        );
        assert_eq!(header_len(f[1]), 6);
        assert_eq!(payload_len(&f), Some(5));
    }

    #[test]
    fn a_short_header_has_no_length() {
        assert_eq!(payload_len(&[0x82]), None);
        assert_eq!(payload_len(&[0x82, 126, 1]), None);
        assert_eq!(Opcode::from_bits(0x83), None);
        assert_eq!(Opcode::from_bits(0x8a), Some(Opcode::Pong));
    }
}
