//! What the server writes to its log and how it caches the browser client,
//! over real sockets: `mimic serve -v --log-format json` logs each request
//! (method, path, status, latency) and the room events of a call as JSON
//! lines; the embedded client's files carry an `ETag` and `Cache-Control`
//! and a matching `If-None-Match` gets `304`. Log wording beyond the field
//! names and messages checked here is not part of any contract.

mod server_util;

use mimic_proto::{ErrorCode, Output, Role, ServerMessage};
use server_util::*;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A `mimic serve` child process and the lines of its stderr.
struct Served {
    child: Child,
    lines: mpsc::Receiver<String>,
    seen: Vec<String>,
    addr: std::net::SocketAddr,
}

impl Served {
    fn start(extra: &[&str]) -> Served {
        let data = temp_data("logs");
        let mut child = Command::new(env!("CARGO_BIN_EXE_mimic"))
            .args(["-v", "serve", "--addr", "127.0.0.1:0", "--data"])
            .arg(&data)
            .args(extra)
            .env_remove("RUST_LOG")
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("mimic serve starts");
        let stderr = child.stderr.take().unwrap();
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut served = Served {
            child,
            lines,
            seen: Vec::new(),
            addr: "127.0.0.1:0".parse().unwrap(),
        };
        let banner = served.wait_for(|l| l.starts_with("mimic serving on http://"));
        let addr = banner
            .trim_start_matches("mimic serving on http://")
            .split('/')
            .next()
            .unwrap();
        served.addr = addr.parse().expect("address in the banner");
        served
    }

    /// Waits (10 s at most) for a line that `pred` accepts; keeps every line.
    fn wait_for(&mut self, pred: impl Fn(&str) -> bool) -> String {
        if let Some(l) = self.seen.iter().find(|l| pred(l)) {
            return l.clone();
        }
        let deadline = Instant::now() + Duration::from_secs(10);
        while let Some(left) = deadline.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.seen.push(line.clone());
                    if pred(&line) {
                        return line;
                    }
                }
                Err(_) => break,
            }
        }
        panic!("no such log line; got:\n{}", self.seen.join("\n"));
    }

    /// Waits for the JSON log event whose message is `message` and whose
    /// fields include every (name, value) of `fields`; its `fields` object.
    fn event(&mut self, message: &str, fields: &[(&str, serde_json::Value)]) -> serde_json::Value {
        let matches = |line: &str| {
            let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
                return false;
            };
            let f = &v["fields"];
            f["message"] == message && fields.iter().all(|(k, want)| &f[*k] == want)
        };
        let line = self.wait_for(matches);
        serde_json::from_str::<serde_json::Value>(&line).unwrap()["fields"].clone()
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn json_logs_name_requests_and_room_events() {
    let mut s = Served::start(&["--log-format", "json"]);
    // Every log line but the start banner is one JSON object.
    let (status, _, _) = http(s.addr, "GET", "/healthz", "", b"").await;
    assert_eq!(status, 200);
    let req = s.event("request", &[("path", "/healthz".into())]);
    assert_eq!(req["method"], "GET");
    assert_eq!(req["status"], 200);
    assert!(req["latency_us"].as_u64().is_some(), "{req}");
    assert!(
        req["client"]
            .as_str()
            .is_some_and(|c| c.starts_with("127.0.0.1:")),
        "{req}"
    );
    let (status, _, _) = http(s.addr, "GET", "/no/such/thing", "", b"").await;
    assert_eq!(status, 404);
    s.event(
        "request",
        &[("path", "/no/such/thing".into()), ("status", 404.into())],
    );

    // A call: the sender opens the room, a receiver joins, a second sender is refused.
    let room = "log-room";
    let mut sender = join(s.addr, Role::Sender, room, "builtin", None).await;
    assert!(matches!(
        recv_msg(&mut sender).await,
        Ok(ServerMessage::Welcome(_))
    ));
    s.event(
        "room opened",
        &[("room", room.into()), ("model", "builtin".into())],
    );
    let claimed = s.event("sender claimed the room", &[("room", room.into())]);
    let sender_conn = claimed["conn"].clone();
    let mut receiver = join(
        s.addr,
        Role::Receiver,
        room,
        "",
        Some(Output::Vertices { delta: true }),
    )
    .await;
    assert!(matches!(
        recv_msg(&mut receiver).await,
        Ok(ServerMessage::Welcome(_))
    ));
    let joined = s.event("receiver joined", &[("room", room.into())]);
    let mut second = join(s.addr, Role::Sender, room, "builtin", None).await;
    match recv_msg(&mut second).await {
        Ok(ServerMessage::Error(e)) => assert_eq!(e.code, ErrorCode::SenderTaken),
        other => panic!("second sender: {other:?}"),
    }
    s.event(
        "sender refused: the room has a sender",
        &[("room", room.into())],
    );
    s.event(
        "stream closed: this room already has a sender",
        &[("code", "SenderTaken".into())],
    );
    drop(receiver);
    s.event(
        "receiver left",
        &[("room", room.into()), ("conn", joined["conn"].clone())],
    );
    drop(sender);
    s.event(
        "sender left",
        &[("room", room.into()), ("conn", sender_conn)],
    );
    // The upgrade itself is a request too.
    s.event(
        "request",
        &[("path", "/v1/stream".into()), ("status", 101.into())],
    );
    for line in &s.seen {
        if !line.starts_with("mimic serving on") {
            assert!(
                serde_json::from_str::<serde_json::Value>(line).is_ok(),
                "not JSON: {line}"
            );
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn text_logs_are_the_default() {
    let mut s = Served::start(&[]);
    let (status, _, _) = http(s.addr, "GET", "/healthz", "", b"").await;
    assert_eq!(status, 200);
    let line = s.wait_for(|l| l.contains("request") && l.contains("/healthz"));
    assert!(
        serde_json::from_str::<serde_json::Value>(&line).is_err(),
        "{line}"
    );
    assert!(line.contains("status=200"), "{line}");
}

/// GET `path` with extra request headers: (status, headers, body).
async fn get_with(addr: std::net::SocketAddr, path: &str, extra: &str) -> (u16, String, Vec<u8>) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    let head = format!("GET {path} HTTP/1.1\r\nHost: test\r\n{extra}Connection: close\r\n\r\n");
    s.write_all(head.as_bytes()).await.unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out).await;
    let split = out.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let headers = String::from_utf8_lossy(&out[..split]).to_ascii_lowercase();
    let status = headers.split(' ').nth(1).unwrap().parse().unwrap();
    (status, headers, out[split + 4..].to_vec())
}

fn header<'a>(headers: &'a str, name: &str) -> Option<&'a str> {
    headers
        .lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(':'))
        .map(str::trim)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn client_assets_revalidate_with_etags() {
    let server = TestServer::start(config("assets-etag")).await;
    for path in ["/", "/app.js", "/style.css"] {
        let (status, headers, body) = get_with(server.addr, path, "").await;
        assert_eq!(status, 200, "{path}");
        assert!(!body.is_empty());
        assert_eq!(
            header(&headers, "cache-control"),
            Some("no-cache"),
            "{headers}"
        );
        let etag = header(&headers, "etag").expect("an ETag").to_owned();
        assert!(etag.starts_with('"') && etag.ends_with('"'), "{etag}");
        // The same tag: 304 with no body, tag and caching repeated.
        let (status, headers, body) =
            get_with(server.addr, path, &format!("If-None-Match: {etag}\r\n")).await;
        assert_eq!(status, 304, "{path}");
        assert!(body.is_empty());
        assert_eq!(header(&headers, "etag"), Some(etag.as_str()));
        assert_eq!(header(&headers, "cache-control"), Some("no-cache"));
        // Another tag, or a list without ours: the full file again.
        let (status, _, body) =
            get_with(server.addr, path, "If-None-Match: \"0123456789abcdef\"\r\n").await;
        assert_eq!(status, 200);
        assert!(!body.is_empty());
    }
    // Different files have different tags.
    let (_, a, _) = get_with(server.addr, "/app.js", "").await;
    let (_, b, _) = get_with(server.addr, "/style.css", "").await;
    assert_ne!(header(&a, "etag"), header(&b, "etag"));
    // The client's unit tests are not served.
    let (status, _, _) = get_with(server.addr, "/test/proto.test.mjs", "").await;
    assert_eq!(status, 404);
    server.shutdown().await;
}
