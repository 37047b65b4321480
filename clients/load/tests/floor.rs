//! `mimic-floor` over real sockets: it must complete the WebSocket upgrade
//! correctly (RFC 6455's sample key) and pass a sender's frame unchanged to
//! every receiver of the room, and to no receiver of another room — otherwise
//! the floor it measures is not the same work as the server's fan-out.

use mimic_proto::wsframe::{self, Opcode};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

struct Floor(Child, String);

impl Drop for Floor {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_floor() -> Floor {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimic-floor"))
        .args(["--addr", "127.0.0.1:0"])
        .stderr(Stdio::piped())
        .spawn()
        .expect("start mimic-floor");
    let mut line = String::new();
    BufReader::new(child.stderr.take().expect("stderr"))
        .read_line(&mut line)
        .expect("read the listening line");
    let addr = line
        .trim()
        .rsplit(' ')
        .next()
        .expect("address in the listening line")
        .to_string();
    Floor(child, addr)
}

/// Upgrades with RFC 6455's sample key and returns the response head.
fn upgrade(addr: &str, query: &str) -> (TcpStream, String) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    write!(
        s,
        "GET /ws?{query} HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\n\
         Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\
         Sec-WebSocket-Version: 13\r\n\r\n"
    )
    .unwrap();
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        assert_eq!(s.read(&mut byte).expect("read head"), 1, "closed early");
        head.push(byte[0]);
    }
    (s, String::from_utf8(head).expect("ascii head"))
}

#[test]
fn the_floor_forwards_a_senders_frame_to_its_rooms_receivers_only() {
    let floor = start_floor();
    let (mut rx_a, head) = upgrade(&floor.1, "role=receiver&room=a");
    assert!(head.starts_with("HTTP/1.1 101"), "{head}");
    assert!(
        head.contains("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo="),
        "accept key of RFC 6455 §1.3: {head}"
    );
    let (mut rx_b, _) = upgrade(&floor.1, "role=receiver&room=b");
    let (mut tx, _) = upgrade(&floor.1, "role=sender&room=a");
    // Receivers are registered by the accept loop in connection order; the
    // sender's upgrade answer proves both receivers were taken first.
    let payload: Vec<u8> = (0..3450u32).map(|i| (i * 7) as u8).collect();
    tx.write_all(&wsframe::client_frame(
        Opcode::Binary,
        true,
        &payload,
        [1, 2, 3, 4],
    ))
    .unwrap();
    let want = wsframe::server_frame(Opcode::Binary, &payload);
    let mut got = vec![0u8; want.len()];
    rx_a.read_exact(&mut got).expect("frame for room a");
    assert_eq!(got, want);
    rx_b.set_read_timeout(Some(Duration::from_millis(300)))
        .unwrap();
    let mut one = [0u8; 1];
    assert!(
        rx_b.read(&mut one).is_err(),
        "a receiver of another room got bytes"
    );
}
