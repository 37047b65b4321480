//! Latest-frame-wins fan-out over loopback: a receiver that stops reading
//! drops frames (counted) while a normal receiver in the same room keeps up,
//! and a receiver the server closes sees its TCP connection end.

mod server_util;

use mimic_proto::*;
use server_util::*;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Upgrades a raw socket to `/v1/stream` and sends a receiver hello for `room`.
fn raw_receiver(sock: &socket2::Socket, room: &str) {
    let mut s: std::net::TcpStream = sock.try_clone().unwrap().into();
    let req = "GET /v1/stream HTTP/1.1\r\nHost: t\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
    s.write_all(req.as_bytes()).unwrap();
    let mut head = Vec::new();
    let mut b = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") {
        s.read_exact(&mut b).unwrap();
        head.push(b[0]);
    }
    assert!(
        head.starts_with(b"HTTP/1.1 101"),
        "{}",
        String::from_utf8_lossy(&head)
    );
    let msg = codec::to_binary(&hello(
        Role::Receiver,
        room,
        "",
        Some(Output::Vertices { delta: false }),
    ));
    let frame = wsframe::client_frame(wsframe::Opcode::Binary, true, &msg, [0; 4]);
    s.write_all(&frame).unwrap();
}

/// A receiver on a raw socket with a tiny receive buffer that never reads after hello.
fn stuck_receiver(addr: std::net::SocketAddr, room: &str) -> socket2::Socket {
    let sock = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
    sock.set_recv_buffer_size(2048).unwrap();
    sock.connect(&addr.into()).unwrap();
    raw_receiver(&sock, room);
    sock
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stuck_receiver_drops_frames_and_costs_the_others_nothing() {
    let mut cfg = config("fanout");
    cfg.receiver_send_buffer = 4096;
    let server = TestServer::start(cfg).await;
    let id = upload_model(server.addr, &test_face()).await;
    let mut fast = join(
        server.addr,
        Role::Receiver,
        "slow",
        &id,
        Some(Output::Vertices { delta: true }),
    )
    .await;
    let mut tx = join(server.addr, Role::Sender, "slow", &id, None).await;
    assert!(matches!(
        recv_msg(&mut tx).await.unwrap(),
        ServerMessage::Welcome(_)
    ));
    let stuck: Vec<_> = (0..3)
        .map(|_| stuck_receiver(server.addr, "slow"))
        .collect();

    // Drain the fast receiver concurrently.
    let reader = tokio::spawn(async move {
        let mut got = 0u32;
        let mut last = 0;
        while last < 400 {
            match recv_msg(&mut fast).await {
                Ok(ServerMessage::Vertices(v)) => {
                    got += 1;
                    last = v.seq;
                }
                Ok(_) => {}
                Err(e) => panic!("fast receiver closed: {e:?}"),
            }
        }
        (got, Instant::now())
    });
    let t0 = Instant::now();
    for seq in 1..=400u32 {
        send(
            &mut tx,
            &muscles_frame(seq, (seq % 20) as f32 / 10.0, (seq % 7) as f32 * 0.5),
        )
        .await;
        tokio::time::sleep(Duration::from_millis(2)).await;
    }
    let sent_at = Instant::now();
    let (got, done) = tokio::time::timeout(Duration::from_secs(20), reader)
        .await
        .expect("fast receiver got the last frame")
        .unwrap();
    assert!(
        done.duration_since(sent_at) < Duration::from_secs(2),
        "last frame arrived {:?} after sending",
        done - sent_at
    );
    assert!(
        got > 50,
        "fast receiver got only {got} frames in {:?}",
        t0.elapsed()
    );

    let (_, _, metrics) = http(server.addr, "GET", "/metrics", "", b"").await;
    let metrics = String::from_utf8(metrics).unwrap();
    let dropped: u64 = metrics
        .lines()
        .find(|l| l.starts_with("mimic_frames_dropped_total "))
        .and_then(|l| l.split(' ').nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(
        dropped > 100,
        "stuck receivers dropped only {dropped} frames"
    );
    drop(stuck);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_receiver_the_server_closes_sees_its_tcp_connection_end() {
    // The fan-out writes through a second descriptor of each receiver's
    // socket; closing a receiver must still end the TCP connection.
    let server = TestServer::start(config("eof")).await;
    let mut tx = join(server.addr, Role::Sender, "eof", "builtin", None).await;
    assert!(matches!(
        recv_msg(&mut tx).await.unwrap(),
        ServerMessage::Welcome(_)
    ));
    let addr = server.addr;
    let receiver = tokio::task::spawn_blocking(move || {
        let sock =
            socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
        sock.connect(&addr.into()).unwrap();
        raw_receiver(&sock, "eof");
        let mut s: std::net::TcpStream = sock.into();
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        // Let some frames flow, then break the protocol: a binary message
        // that is not a client message.
        std::thread::sleep(Duration::from_millis(300));
        let junk = wsframe::client_frame(wsframe::Opcode::Binary, true, &[0xff; 9], [7; 4]);
        s.write_all(&junk).unwrap();
        let mut all = Vec::new();
        let mut buf = [0u8; 65536];
        let started = Instant::now();
        loop {
            match s.read(&mut buf) {
                Ok(0) => break (all, true),
                Ok(n) => all.extend_from_slice(&buf[..n]),
                Err(_) => break (all, false),
            }
            if started.elapsed() > Duration::from_secs(5) {
                break (all, false);
            }
        }
    });
    // Frames flow to the receiver while it is in the room.
    for seq in 1..=100u32 {
        send(&mut tx, &muscles_frame(seq, (seq % 20) as f32 / 10.0, 0.5)).await;
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let (bytes, eof) = receiver.await.unwrap();
    // Unmasked binary frames (vertices) came first, then a close frame.
    assert!(
        bytes.first() == Some(&0x82),
        "no frame reached the receiver"
    );
    assert!(
        bytes.windows(2).any(|w| w[0] == 0x88),
        "the server sent no close frame"
    );
    assert!(eof, "the TCP connection did not end after the close frame");
    server.shutdown().await;
}
