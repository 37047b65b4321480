//! `/v1/stream` over real loopback sockets: vertices and rendered frames
//! follow the sender, receivers of different kinds share a room, protocol
//! violations get typed errors and documented close codes, and a receiver
//! that stops reading costs the others nothing.

mod server_util;

use futures_util::SinkExt;
use mimic_proto::session::{ClientEvent, ClientSession};
use mimic_proto::*;
use server_util::*;
use std::time::Duration;
use tokio_tungstenite::tungstenite::Message;

/// Reads until the next vertex frame; returns (seq, quantised positions).
async fn next_vertices(ws: &mut Ws, session: &mut ClientSession) -> (u32, Vec<u16>) {
    loop {
        let msg = recv_msg(ws).await.expect("a message");
        if let ClientEvent::Vertices { seq, .. } = session.on_message(msg).expect("valid order") {
            return (seq, session.positions().to_vec());
        }
    }
}

async fn next_image(ws: &mut Ws) -> ImageFrame {
    loop {
        if let ServerMessage::Image(img) = recv_msg(ws).await.expect("a message") {
            return img;
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn vertices_and_frames_follow_the_sender_in_one_room() {
    let server = TestServer::start(config("stream")).await;
    let id = upload_model(server.addr, &test_face()).await;

    let mut vr = join(
        server.addr,
        Role::Receiver,
        "call",
        &id,
        Some(Output::Vertices { delta: true }),
    )
    .await;
    let mut vs = ClientSession::new();
    // Welcome then model init.
    let w = vs.on_message(recv_msg(&mut vr).await.unwrap()).unwrap();
    assert!(
        matches!(w, ClientEvent::Welcome(Welcome { version: 1, ref model, .. }) if model == &id)
    );
    assert_eq!(
        vs.on_message(recv_msg(&mut vr).await.unwrap()).unwrap(),
        ClientEvent::ModelInit
    );
    let init = vs.model().unwrap().clone();
    assert_eq!(init.vertex_count, 121);
    assert_eq!(init.triangles.len(), 200 * 3);
    assert_eq!(init.muscles, vec!["test_zygomatic".to_string()]);

    let mut fr = connect(server.addr).await;
    let frames = Output::Frames {
        width: 64,
        height: 48,
        mode: RenderMode::Gouraud,
        format: ImageFormat::Png,
    };
    send(&mut fr, &hello(Role::Receiver, "call", "", Some(frames))).await;
    assert!(matches!(
        recv_msg(&mut fr).await.unwrap(),
        ServerMessage::Welcome(_)
    ));

    let mut tx = join(server.addr, Role::Sender, "call", &id, None).await;
    assert!(matches!(
        recv_msg(&mut tx).await.unwrap(),
        ServerMessage::Welcome(Welcome {
            role: Role::Sender,
            ..
        })
    ));
    assert_eq!(
        recv_msg(&mut vr).await.unwrap(),
        ServerMessage::Sender { present: true }
    );

    send(&mut tx, &muscles_frame(1, 0.0, 0.0)).await;
    let (seq1, neutral) = next_vertices(&mut vr, &mut vs).await;
    assert_eq!(seq1, 1);
    let img1 = next_image(&mut fr).await;
    assert_eq!((img1.seq, img1.width, img1.height), (1, 64, 48));

    // Expression change: muscle contraction and an open jaw.
    tokio::time::sleep(Duration::from_millis(100)).await;
    send(&mut tx, &muscles_frame(2, 1.5, 3.0)).await;
    let (seq2, moved) = next_vertices(&mut vr, &mut vs).await;
    assert_eq!(seq2, 2);
    let img2 = next_image(&mut fr).await;
    assert_eq!(img2.seq, 2);

    // The neutral frame is the model's neutral mesh (up to quantisation).
    let qb = quant::QuantBox {
        min: init.quant_min,
        max: init.quant_max,
    };
    let model = test_face();
    for (v, p) in model.positions.iter().enumerate() {
        for a in 0..3 {
            let got = qb.dequantise(a, neutral[v * 3 + a]);
            assert!(
                (got - p[a]).abs() < 1e-3,
                "vertex {v} axis {a}: {got} vs {}",
                p[a]
            );
        }
    }
    // Jaw vertices (y < -2) turned about x: the chin row moved in y/z.
    let chin = 5; // bottom row, middle
    assert_ne!(
        &neutral[chin * 3..chin * 3 + 3],
        &moved[chin * 3..chin * 3 + 3]
    );
    // A top-row vertex far from the muscle and the jaw did not move.
    let top = 120;
    assert_eq!(&neutral[top * 3..top * 3 + 3], &moved[top * 3..top * 3 + 3]);
    // The rendered image changed too.
    let a = image::load_from_memory(&img1.data).unwrap().to_rgba8();
    let b = image::load_from_memory(&img2.data).unwrap().to_rgba8();
    assert_eq!(a.dimensions(), (64, 48));
    let diff = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(diff > 20, "only {diff} pixels changed");

    // Sender leaves: receivers are told.
    send(&mut tx, &ClientMessage::Bye).await;
    loop {
        match recv_msg(&mut vr).await.unwrap() {
            ServerMessage::Sender { present } => {
                assert!(!present);
                break;
            }
            ServerMessage::Vertices(_) | ServerMessage::Stats(_) => {}
            other => panic!("unexpected {other:?}"),
        }
    }
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn protocol_violations_get_typed_errors_and_close_codes() {
    let server = TestServer::start(config("violations")).await;
    let id = upload_model(server.addr, &test_face()).await;

    async fn expect_error(ws: &mut Ws, code: ErrorCode) {
        match recv_msg(ws).await {
            Ok(ServerMessage::Error(e)) => assert_eq!(e.code, code, "{}", e.message),
            other => panic!("expected error {code:?}, got {other:?}"),
        }
        assert_eq!(recv_msg(ws).await, Err(Some(code.close_code())));
    }

    // A frame before hello.
    let mut ws = connect(server.addr).await;
    send(&mut ws, &muscles_frame(1, 0.0, 0.0)).await;
    expect_error(&mut ws, ErrorCode::OutOfOrder).await;

    // Garbage bytes.
    let mut ws = connect(server.addr).await;
    ws.send(Message::Binary(vec![0xff, 0xff, 0xff].into()))
        .await
        .unwrap();
    expect_error(&mut ws, ErrorCode::Malformed).await;

    // Malformed JSON text.
    let mut ws = connect(server.addr).await;
    ws.send(Message::Text("{\"hello\": 5}".into()))
        .await
        .unwrap();
    expect_error(&mut ws, ErrorCode::Malformed).await;

    // A version the server does not speak.
    let mut ws = connect(server.addr).await;
    let future = ClientMessage::Hello(Hello {
        version_min: 7,
        version_max: 9,
        role: Role::Sender,
        room: "r".into(),
        model: id.clone(),
        output: None,
    });
    send(&mut ws, &future).await;
    expect_error(&mut ws, ErrorCode::UnsupportedVersion).await;

    // An unknown model.
    let mut ws = join(
        server.addr,
        Role::Sender,
        "r2",
        "aaaaaaaaaaaaaaaaaaaaaaaaaa",
        None,
    )
    .await;
    expect_error(&mut ws, ErrorCode::UnknownModel).await;

    // A second sender in a room.
    let mut first = join(server.addr, Role::Sender, "r3", &id, None).await;
    assert!(matches!(
        recv_msg(&mut first).await.unwrap(),
        ServerMessage::Welcome(_)
    ));
    let mut second = join(server.addr, Role::Sender, "r3", &id, None).await;
    expect_error(&mut second, ErrorCode::SenderTaken).await;

    // Oversized message.
    let mut ws = connect(server.addr).await;
    ws.send(Message::Binary(vec![0u8; 64 * 1024].into()))
        .await
        .unwrap();
    expect_error(&mut ws, ErrorCode::TooLarge).await;

    // Hello twice from the sender (the first one keeps working before that).
    send(&mut first, &muscles_frame(5, 0.5, 0.0)).await;
    send(&mut first, &muscles_frame(4, 0.5, 0.0)).await; // stale: ignored, not an error
    send(&mut first, &hello(Role::Sender, "r3", &id, None)).await;
    loop {
        match recv_msg(&mut first).await {
            Ok(ServerMessage::Stats(_)) => continue,
            Ok(ServerMessage::Error(e)) => {
                assert_eq!(e.code, ErrorCode::OutOfOrder);
                break;
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_eq!(recv_msg(&mut first).await, Err(Some(1002)));

    // The server is still healthy.
    let (status, _, _) = http(server.addr, "GET", "/healthz", "text/plain", b"").await;
    assert_eq!(status, 200);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_tells_receivers_the_server_is_going_away() {
    let server = TestServer::start(config("shutdown")).await;
    let id = upload_model(server.addr, &test_face()).await;
    let mut vr = join(
        server.addr,
        Role::Receiver,
        "bye",
        &id,
        Some(Output::Vertices { delta: false }),
    )
    .await;
    assert!(matches!(
        recv_msg(&mut vr).await.unwrap(),
        ServerMessage::Welcome(_)
    ));
    assert!(matches!(
        recv_msg(&mut vr).await.unwrap(),
        ServerMessage::ModelInit(_)
    ));
    server.shutdown().await;
    match recv_msg(&mut vr).await {
        Ok(ServerMessage::Error(e)) => assert_eq!(e.code, ErrorCode::Gone),
        other => panic!("expected gone, got {other:?}"),
    }
    assert_eq!(recv_msg(&mut vr).await, Err(Some(1001)));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fap_and_arkit_input_move_the_builtin_face() {
    let server = TestServer::start(config("fap")).await;
    let mut vr = join(
        server.addr,
        Role::Receiver,
        "fap",
        "builtin",
        Some(Output::Vertices { delta: false }),
    )
    .await;
    let mut vs = ClientSession::new();
    vs.on_message(recv_msg(&mut vr).await.unwrap()).unwrap();
    assert_eq!(
        vs.on_message(recv_msg(&mut vr).await.unwrap()).unwrap(),
        ClientEvent::ModelInit
    );
    let mut tx = join(server.addr, Role::Sender, "fap", "builtin", None).await;
    assert!(matches!(
        recv_msg(&mut tx).await.unwrap(),
        ServerMessage::Welcome(_)
    ));

    let frame = |seq, input| {
        ClientMessage::Frame(SenderFrame {
            seq,
            timestamp_us: 0,
            input,
        })
    };
    let (mask0, values0) = codec::fap_mask_from(&[(3, 0)]);
    send(
        &mut tx,
        &frame(
            1,
            AnimInput::Fap {
                mask: mask0,
                values: values0,
            },
        ),
    )
    .await;
    let (_, neutral) = next_vertices(&mut vr, &mut vs).await;
    // FAP 3 open_jaw, in MNS units (ISO/IEC 14496-2): a wide open mouth.
    let (mask, values) = codec::fap_mask_from(&[(3, 600)]);
    send(&mut tx, &frame(2, AnimInput::Fap { mask, values })).await;
    let (seq, open) = next_vertices(&mut vr, &mut vs).await;
    assert_eq!(seq, 2);
    let moved = neutral
        .chunks(3)
        .zip(open.chunks(3))
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > 20, "open_jaw moved only {moved} vertices");
    // ARKit jawOpen (index 17) moves the face too.
    let mut weights = vec![0.0; 52];
    weights[arkit::index_of("jawOpen").unwrap()] = 0.8;
    send(&mut tx, &frame(3, AnimInput::Arkit { weights })).await;
    let (seq, arkit_open) = next_vertices(&mut vr, &mut vs).await;
    assert_eq!(seq, 3);
    assert!(
        neutral
            .chunks(3)
            .zip(arkit_open.chunks(3))
            .filter(|(a, b)| a != b)
            .count()
            > 20
    );
    // An invalid FAP frame (viseme select out of range) is refused with invalid_field.
    let (mask, _) = codec::fap_mask_from(&[(1, 0)]);
    send(
        &mut tx,
        &frame(
            4,
            AnimInput::Fap {
                mask,
                values: vec![99],
            },
        ),
    )
    .await;
    match recv_msg(&mut tx).await {
        Ok(ServerMessage::Error(e)) => assert_eq!(e.code, ErrorCode::InvalidField),
        other => panic!("expected invalid_field, got {other:?}"),
    }
    server.shutdown().await;
}
