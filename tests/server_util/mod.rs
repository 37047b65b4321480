//! Helpers for the server tests: a small synthetic face model, a server on a
//! loopback port with its own data folder, and WebSocket client helpers.
#![allow(dead_code)]

use futures_util::{SinkExt, StreamExt};
use glam::{Vec2, Vec3};
use mimic::face::{Expression, FaceModel, Jaw, Region};
use mimic::muscle::{FalloffLaw, LinearMuscle, Muscle};
use mimic::server::{Server, ServerConfig};
use mimic_proto::codec::{decode_server_binary, to_binary};
use mimic_proto::*;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

pub type Ws = WebSocketStream<MaybeTlsStream<TcpStream>>;

/// An 11×11 curved sheet with one linear muscle, a jaw and two expressions.
pub fn test_face() -> FaceModel {
    let n = 11;
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32 - 5.0, j as f32 - 5.0);
            positions.push(Vec3::new(x, y, 3.0 - 0.05 * (x * x + y * y)));
            uvs.push(Vec2::new(i as f32 / 10.0, j as f32 / 10.0));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = (j * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
    }
    let count = positions.len();
    let weights = positions
        .iter()
        .map(|p| if p.y < -2.0 { 1.0 } else { 0.0 })
        .collect();
    FaceModel {
        name: "test-sheet".into(),
        triangles,
        regions: vec![Region::Cheek; count],
        uvs: Some(uvs),
        landmarks: Default::default(),
        muscles: vec![Muscle::Linear(LinearMuscle {
            name: "test_zygomatic".into(),
            head: Vec3::new(1.5, -1.5, 2.8),
            tail: Vec3::new(4.0, 2.0, 2.0),
            fall_start: 2.0,
            fall_end: 6.0,
            zone_deg: 45.0,
            spring_k: 1.0,
        })],
        falloff: FalloffLaw::Geoface,
        jaw: Jaw {
            pivot: Vec3::new(0.0, 0.0, -3.0),
            axis: Vec3::X,
            degrees_per_unit: 5.0,
            max_value: 4.0,
            weights,
        },
        eyes: Vec::new(),
        mirror: None,
        expressions: vec![
            Expression {
                name: "neutral".into(),
                contractions: vec![0.0],
                jaw: 0.0,
            },
            Expression {
                name: "happiness".into(),
                contractions: vec![1.5],
                jaw: 1.0,
            },
        ],
        units: "cm".into(),
        positions,
    }
}

/// A fresh data folder under the system temp dir.
pub fn temp_data(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let d = std::env::temp_dir().join(format!("mimic-test-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A running test server; dropping `stop` shuts it down.
pub struct TestServer {
    pub addr: SocketAddr,
    pub stop: Option<tokio::sync::oneshot::Sender<()>>,
    pub task: tokio::task::JoinHandle<()>,
}

impl TestServer {
    pub async fn start(mut config: ServerConfig) -> TestServer {
        config.addr = "127.0.0.1:0".parse().unwrap();
        let server = Server::bind(config).await.unwrap();
        let addr = server.local_addr().unwrap();
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let task = tokio::spawn(server.run(async {
            let _ = rx.await;
        }));
        TestServer {
            addr,
            stop: Some(tx),
            task,
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.addr)
    }

    /// Stops the server and waits for it to finish.
    pub async fn shutdown(mut self) {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        let _ = tokio::time::timeout(Duration::from_secs(10), self.task).await;
    }
}

/// A config with a data folder for this test.
pub fn config(tag: &str) -> ServerConfig {
    ServerConfig {
        data_dir: temp_data(tag),
        ..ServerConfig::default()
    }
}

/// Raw HTTP/1.1 request over a fresh connection: (status, headers, body).
pub async fn http(
    addr: SocketAddr,
    method: &str,
    path: &str,
    ctype: &str,
    body: &[u8],
) -> (u16, String, Vec<u8>) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = TcpStream::connect(addr).await.unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: test\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).await.unwrap();
    // The server may answer (e.g. 413) before reading the whole body.
    let _ = s.write_all(body).await;
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out).await;
    let split = out
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("HTTP response head");
    let headers = String::from_utf8_lossy(&out[..split]).into_owned();
    let status: u16 = headers.split(' ').nth(1).unwrap().parse().unwrap();
    let mut body = out[split + 4..].to_vec();
    if headers
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        body = dechunk(&body);
    }
    (status, headers, body)
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(eol) = b.windows(2).position(|w| w == b"\r\n") {
        let len =
            usize::from_str_radix(std::str::from_utf8(&b[..eol]).unwrap().trim(), 16).unwrap_or(0);
        if len == 0 {
            break;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + len]);
        b = &b[eol + 2 + len + 2..];
    }
    out
}

/// A multipart/form-data body of `fields` (name, bytes): its content type and bytes.
pub fn multipart(fields: &[(&str, &[u8])]) -> (String, Vec<u8>) {
    let boundary = "mimic-test-boundary-7f3a";
    let mut body = Vec::new();
    for (name, data) in fields {
        body.extend_from_slice(
            format!("--{boundary}\r\nContent-Disposition: form-data; name=\"{name}\"; filename=\"{name}.bin\"\r\nContent-Type: application/octet-stream\r\n\r\n").as_bytes(),
        );
        body.extend_from_slice(data);
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(format!("--{boundary}--\r\n").as_bytes());
    (format!("multipart/form-data; boundary={boundary}"), body)
}

/// Uploads `model` as JSON and returns its id.
pub async fn upload_model(addr: SocketAddr, model: &FaceModel) -> String {
    let body = serde_json::to_vec(&serde_json::json!({"name": "t", "model": model})).unwrap();
    let (status, _, resp) = http(addr, "POST", "/v1/models", "application/json", &body).await;
    assert_eq!(status, 201, "{}", String::from_utf8_lossy(&resp));
    let v: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    v["id"].as_str().unwrap().to_owned()
}

pub async fn connect(addr: SocketAddr) -> Ws {
    let (ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/v1/stream"))
        .await
        .unwrap();
    ws
}

/// Connects and sends a hello with these fields.
pub async fn join(
    addr: SocketAddr,
    role: Role,
    room: &str,
    model: &str,
    output: Option<Output>,
) -> Ws {
    let mut ws = connect(addr).await;
    send(&mut ws, &hello(role, room, model, output)).await;
    ws
}

pub fn hello(role: Role, room: &str, model: &str, output: Option<Output>) -> ClientMessage {
    ClientMessage::Hello(Hello::current(role, room, model, output))
}

pub async fn send(ws: &mut Ws, msg: &ClientMessage) {
    ws.send(Message::Binary(to_binary(msg).into()))
        .await
        .unwrap();
}

/// Next server message, skipping pings; `None` on close (with its code) or timeout.
pub async fn recv(ws: &mut Ws) -> Result<ServerMessage, Option<u16>> {
    loop {
        let m = tokio::time::timeout(Duration::from_secs(10), ws.next())
            .await
            .map_err(|_| None)?;
        match m {
            Some(Ok(Message::Binary(b))) => return Ok(decode_server_binary(&b).unwrap()),
            Some(Ok(Message::Text(t))) => {
                return Ok(mimic_proto::codec::decode_server_json(&t).unwrap())
            }
            Some(Ok(Message::Close(c))) => return Err(c.map(|c| u16::from(c.code))),
            Some(Ok(_)) => continue,
            Some(Err(_)) | None => return Err(None),
        }
    }
}

/// Like [`recv`] but skips periodic `stats` messages.
pub async fn recv_msg(ws: &mut Ws) -> Result<ServerMessage, Option<u16>> {
    loop {
        match recv(ws).await {
            Ok(ServerMessage::Stats(_)) => continue,
            other => return other,
        }
    }
}

pub fn muscles_frame(seq: u32, contraction: f32, jaw: f32) -> ClientMessage {
    ClientMessage::Frame(SenderFrame {
        seq,
        timestamp_us: seq as u64 * 40_000,
        input: AnimInput::Muscles {
            head: [0.0; 3],
            jaw,
            contractions: vec![contraction],
            gaze: None,
        },
    })
}
