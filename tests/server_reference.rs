//! End to end against the reference data: build a model from a real photo
//! pair of the London set over HTTP, correct a point and rebuild, then stream
//! a real MPEG-4 FAP file to it and receive changing vertices and frames.
//! Skips without `../shared` (fails under MIMIC_REQUIRE_REFERENCE=1).

mod common;
mod server_util;

use mimic_proto::session::{ClientEvent, ClientSession};
use mimic_proto::*;
use server_util::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn photo_model_is_built_corrected_and_animated_over_the_network() {
    let Some(faces) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let Some(faps) = common::reference("reference/fap") else {
        return;
    };
    let front = std::fs::read(faces.join("001_03.jpg")).unwrap();
    let profile = std::fs::read(faces.join("001_05.jpg")).unwrap();
    let server = TestServer::start(config("reference")).await;

    // Encoder endpoint.
    let (ctype, body) = multipart(&[("front", &front), ("profile", &profile)]);
    let (status, _, resp) = http(server.addr, "POST", "/v1/encode", &ctype, &body).await;
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&resp));
    let enc: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    assert!(
        enc["front"]["points"]
            .as_object()
            .is_some_and(|p| p.len() > 10),
        "{enc}"
    );
    assert!(enc["fdp"].as_object().is_some_and(|p| p.len() > 10));

    // Build the model.
    let (status, _, resp) = http(server.addr, "POST", "/v1/models", &ctype, &body).await;
    assert_eq!(status, 201, "{}", String::from_utf8_lossy(&resp));
    let meta: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    let id = meta["id"].as_str().unwrap().to_owned();
    assert_eq!(meta["source"], "photos");
    let (status, _, tex) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/texture.png"),
        "",
        b"",
    )
    .await;
    if meta["has_texture"] == true {
        assert_eq!(status, 200);
        assert!(image::load_from_memory(&tex).is_ok());
    }
    let (_, _, mesh0) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh"),
        "",
        b"",
    )
    .await;
    let mesh0: serde_json::Value = serde_json::from_slice(&mesh0).unwrap();

    // Manual correction of one frontal point (the chin 2.1 moved down 25 px), then rebuild.
    let chin = enc["front"]["points"]["2.1"]
        .as_array()
        .expect("chin point")
        .clone();
    let (x, y) = (chin[0].as_f64().unwrap(), chin[1].as_f64().unwrap() + 25.0);
    let fix = serde_json::json!({"front": {"2.1": [x, y]}});
    let (status, _, resp) = http(
        server.addr,
        "PUT",
        &format!("/v1/models/{id}/features"),
        "application/json",
        fix.to_string().as_bytes(),
    )
    .await;
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&resp));
    let (_, _, mesh1) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh"),
        "",
        b"",
    )
    .await;
    let mesh1: serde_json::Value = serde_json::from_slice(&mesh1).unwrap();
    assert_ne!(
        mesh0["positions"], mesh1["positions"],
        "the rebuild changed the mesh"
    );

    // Stream a real FAP file to a vertex and a frame receiver.
    let fap_text = std::fs::read_to_string(faps.join("xface__joy.fap")).unwrap();
    let fap = mimic::anim::parse_fap(&fap_text).unwrap();
    let mut vr = join(
        server.addr,
        Role::Receiver,
        "ref",
        &id,
        Some(Output::Vertices { delta: true }),
    )
    .await;
    let mut fr = connect(server.addr).await;
    let frames = Output::Frames {
        width: 128,
        height: 128,
        mode: RenderMode::Textured,
        format: ImageFormat::Jpeg { quality: 80 },
    };
    send(&mut fr, &hello(Role::Receiver, "ref", &id, Some(frames))).await;
    let mut tx = join(server.addr, Role::Sender, "ref", &id, None).await;
    assert!(matches!(
        recv_msg(&mut tx).await.unwrap(),
        ServerMessage::Welcome(_)
    ));
    let mut vs = ClientSession::new();
    let mut bytes = 0usize;
    let count = fap.frames.len().min(60);
    for (i, f) in fap.frames.iter().take(count).enumerate() {
        let (mask, values) = codec::fap_frame_to_wire(&f.fap);
        let msg = ClientMessage::Frame(SenderFrame {
            seq: i as u32 + 1,
            timestamp_us: i as u64 * 40_000,
            input: AnimInput::Fap { mask, values },
        });
        bytes += codec::to_binary(&msg).len() + 6; // + masked WebSocket header (≤125 B payloads)
        send(&mut tx, &msg).await;
        tokio::time::sleep(std::time::Duration::from_millis(40)).await;
    }
    let _ = bytes;
    // Sender bit rate of whole real FAP files at 25 fps (reported in BENCHMARKS.md).
    for name in [
        "xface__joy.fap",
        "vreng__sad.fap",
        "greta__AU_Interpolation_1111.fap",
    ] {
        let Ok(text) = std::fs::read_to_string(faps.join(name)) else {
            continue;
        };
        let Ok(file) = mimic::anim::parse_fap(&text) else {
            continue;
        };
        let total: usize = file
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let (mask, values) = codec::fap_frame_to_wire(&f.fap);
                let msg = ClientMessage::Frame(SenderFrame {
                    seq: i as u32 + 1,
                    timestamp_us: i as u64 * 40_000,
                    input: AnimInput::Fap { mask, values },
                });
                let n = codec::to_binary(&msg).len();
                n + if n <= 125 { 6 } else { 8 } // masked WebSocket frame header
            })
            .sum();
        let per_frame = total as f64 / file.frames.len().max(1) as f64;
        eprintln!(
            "sender stream of {name}: {} frames, {per_frame:.1} B/frame on the wire, {:.0} B/s = {:.1} kbit/s at 25 fps",
            file.frames.len(),
            per_frame * 25.0,
            per_frame * 25.0 * 8.0 / 1000.0
        );
    }
    let mut distinct = std::collections::HashSet::new();
    let mut last_seq = 0;
    while last_seq < count as u32 {
        match vs.on_message(recv_msg(&mut vr).await.unwrap()).unwrap() {
            ClientEvent::Vertices { seq, .. } => {
                last_seq = seq;
                distinct.insert(vs.positions().to_vec());
            }
            _ => continue,
        }
    }
    assert!(
        distinct.len() > 5,
        "only {} distinct vertex frames",
        distinct.len()
    );
    let mut images = Vec::new();
    while images.len() < 3 {
        if let Ok(ServerMessage::Image(img)) = recv_msg(&mut fr).await {
            images.push(img);
        }
    }
    assert!(images
        .iter()
        .all(|i| image::load_from_memory(&i.data).is_ok()));
    server.shutdown().await;
}
