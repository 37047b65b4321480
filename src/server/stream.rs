//! `GET /v1/stream`: the WebSocket upgrade, the hello exchange, then either
//! the sender loop (read frames, feed the room) or a receiver's registration
//! with the fan-out plus a small reader that notices close and ping.
//!
//! The socket is taken over from hyper after the `101` response as a plain
//! `TcpStream`, so the fan-out can write pre-encoded frames to it directly.
//! Every malformed, oversized or out-of-order input ends only its own
//! connection, with an error message and a documented close code.

use super::fanout::{Channel, Conn};
use super::room::{ws_message, ChannelKey, Room};
use super::ws::{self, Incoming, Parser};
use super::AppState;
use crate::server::pipeline::{self, Input};
use crate::server::problem::Problem;
use axum::body::Body;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, Request, StatusCode};
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use hyper_util::rt::TokioIo;
use mimic_proto::codec::MAX_CLIENT_MESSAGE;
use mimic_proto::session::{ServerEvent, ServerSession, SessionError};
use mimic_proto::{ErrorCode, Hello, Output, Role, ServerMessage, Stats, Welcome};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

static NEXT_CONN: AtomicU64 = AtomicU64::new(1);

fn header_has(headers: &HeaderMap, name: header::HeaderName, token: &str) -> bool {
    headers.get_all(name).iter().any(|v| {
        v.to_str()
            .map(|s| s.split(',').any(|t| t.trim().eq_ignore_ascii_case(token)))
            .unwrap_or(false)
    })
}

/// Handles the upgrade request and spawns the connection task.
pub async fn upgrade(State(state): State<Arc<AppState>>, mut req: Request<Body>) -> Response {
    let h = req.headers();
    if !header_has(h, header::UPGRADE, "websocket") || !header_has(h, header::CONNECTION, "upgrade")
    {
        return Problem::new(
            StatusCode::UPGRADE_REQUIRED,
            "upgrade-required",
            "/v1/stream is a WebSocket endpoint (see PROTOCOL.md)",
        )
        .into_response();
    }
    if h.get(header::SEC_WEBSOCKET_VERSION).map(|v| v.as_bytes()) != Some(b"13") {
        return Problem::bad_request("Sec-WebSocket-Version must be 13").into_response();
    }
    let Some(key) = h
        .get(header::SEC_WEBSOCKET_KEY)
        .map(|k| ws::accept_key(k.as_bytes()))
    else {
        return Problem::bad_request("missing Sec-WebSocket-Key").into_response();
    };
    let Some(on_upgrade) = req.extensions_mut().remove::<hyper::upgrade::OnUpgrade>() else {
        return Problem::internal("connection cannot be upgraded").into_response();
    };
    tokio::spawn(async move {
        let Ok(upgraded) = on_upgrade.await else {
            return;
        };
        match upgraded.downcast::<TokioIo<TcpStream>>() {
            Ok(parts) => {
                let stream = parts.io.into_inner();
                connection(state, stream, parts.read_buf).await;
            }
            Err(_) => tracing::warn!("upgraded connection is not a TCP stream"),
        }
    });
    let mut resp = StatusCode::SWITCHING_PROTOCOLS.into_response();
    let rh = resp.headers_mut();
    rh.insert(header::UPGRADE, HeaderValue::from_static("websocket"));
    rh.insert(header::CONNECTION, HeaderValue::from_static("Upgrade"));
    if let Ok(v) = HeaderValue::from_str(&key) {
        rh.insert(header::SEC_WEBSOCKET_ACCEPT, v);
    }
    resp
}

/// Decrements the session gauge when a connection ends.
struct SessionGuard(Arc<AppState>);
impl Drop for SessionGuard {
    fn drop(&mut self) {
        self.0.metrics.sessions.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Reads from `stream` until the parser yields one message.
async fn read_message(
    stream: &mut TcpStream,
    parser: &mut Parser,
    buf: &mut [u8],
) -> Result<Incoming, SessionError> {
    loop {
        match parser.next_message() {
            Ok(Some(m)) => return Ok(m),
            Ok(None) => {}
            Err(e) => {
                let code = if e.close_code() == 1009 {
                    ErrorCode::TooLarge
                } else {
                    ErrorCode::Malformed
                };
                return Err(SessionError::new(code, e.to_string()));
            }
        }
        let n = stream
            .read(buf)
            .await
            .map_err(|e| SessionError::new(ErrorCode::Gone, e.to_string()))?;
        if n == 0 {
            return Err(SessionError::new(ErrorCode::Gone, "connection closed"));
        }
        parser.feed(&buf[..n]);
    }
}

/// Sends an error message and a close frame, best effort.
async fn fail(stream: &mut TcpStream, e: &SessionError, json: bool) {
    tracing::info!(code = ?e.code, close = e.code.close_code(), "stream closed: {}", e.message);
    if e.code != ErrorCode::Gone || e.message.contains("shutting down") {
        let _ = stream.write_all(&ws_message(&e.to_message(), json)).await;
    }
    let _ = stream
        .write_all(&ws::close_frame(e.close_code(), &e.message))
        .await;
    let _ = stream.shutdown().await;
}

async fn connection(state: Arc<AppState>, mut stream: TcpStream, pre: Bytes) {
    state.metrics.sessions.fetch_add(1, Ordering::Relaxed);
    let _guard = SessionGuard(state.clone());
    let _ = stream.set_nodelay(true);
    let mut parser = Parser::new(MAX_CLIENT_MESSAGE);
    parser.feed(&pre);
    let mut buf = vec![0u8; 2048];
    let mut session = ServerSession::new();
    // Hello, within the hello timeout.
    let first = tokio::time::timeout(state.config.hello_timeout, async {
        loop {
            match read_message(&mut stream, &mut parser, &mut buf).await? {
                Incoming::Binary(b) => return Ok((session.on_binary(&b)?, false)),
                Incoming::Text(t) => {
                    let text = std::str::from_utf8(&t).map_err(|_| {
                        SessionError::new(ErrorCode::Malformed, "text message is not UTF-8")
                    })?;
                    return Ok((session.on_text(text)?, true));
                }
                Incoming::Ping(p) => {
                    let _ = stream.write_all(&ws::frame(ws::Opcode::Pong, &p)).await;
                }
                Incoming::Pong => {}
                Incoming::Close(_) => {
                    return Err(SessionError::new(ErrorCode::Gone, "closed before hello"))
                }
            }
        }
    })
    .await;
    let (hello, version, json) = match first {
        Err(_) => {
            let e = SessionError::new(ErrorCode::Idle, "no hello within the timeout");
            return fail(&mut stream, &e, false).await;
        }
        Ok(Err(e)) => return fail(&mut stream, &e, false).await,
        Ok(Ok((ServerEvent::Hello { version, hello }, json))) => (hello, version, json),
        Ok(Ok(_)) => {
            let e = SessionError::new(ErrorCode::OutOfOrder, "the first message must be hello");
            return fail(&mut stream, &e, false).await;
        }
    };
    let room = match join_room(&state, &hello).await {
        Ok(r) => r,
        Err(e) => return fail(&mut stream, &e, json).await,
    };
    // Receivers keep their task for the whole call: free the hello buffers now.
    drop(buf);
    parser.shrink();
    let id = NEXT_CONN.fetch_add(1, Ordering::Relaxed);
    let welcome = ServerMessage::Welcome(Welcome {
        version,
        role: hello.role,
        room: room.name.clone(),
        model: room.model.id.clone(),
        sender_present: room.sender_present(),
    });
    match (hello.role, hello.output) {
        (Role::Sender, _) => {
            if let Err(e) = room.claim_sender(id) {
                return fail(&mut stream, &e, json).await;
            }
            if stream.write_all(&ws_message(&welcome, json)).await.is_ok() {
                sender_loop(&state, &room, &mut stream, parser, session, json).await;
            }
            room.release_sender(id);
        }
        (Role::Receiver, Some(output)) => {
            let mut first = vec![ws_message(&welcome, json)];
            if matches!(output, Output::Vertices { .. }) {
                first.push(ws_message(
                    &ServerMessage::ModelInit(room.model.init.clone()),
                    json,
                ));
            }
            let delta = matches!(output, Output::Vertices { delta: true });
            let _ = socket2::SockRef::from(&stream)
                .set_send_buffer_size(state.config.receiver_send_buffer);
            let conn = Arc::new(Conn::new(id, stream));
            let key = ChannelKey::of(output, json);
            let Some(channel) = room.add_receiver(key, conn.clone(), first, delta) else {
                return;
            };
            tracing::info!(room = %room.name, conn = id, output = ?output, json, "receiver joined");
            receiver_reader(&channel, json, conn, parser, session).await;
            tracing::info!(room = %room.name, conn = id, "receiver left");
        }
        (Role::Receiver, None) => {} // rejected by hello validation
    }
}

async fn join_room(state: &Arc<AppState>, hello: &Hello) -> Result<Arc<Room>, SessionError> {
    let model_id = if hello.model.is_empty() {
        super::models::BUILTIN
    } else {
        hello.model.as_str()
    };
    let wanted = hello.model.clone();
    // Loading a stored model reads files: do it on a blocking thread.
    let models = state.models.clone();
    let mid = model_id.to_owned();
    let existing_ok = state.rooms.join(&hello.room, &wanted, || {
        Err(SessionError::new(ErrorCode::Internal, "load deferred"))
    });
    if let Ok(room) = existing_ok {
        return Ok(room);
    }
    let model = tokio::task::spawn_blocking(move || models.get(&mid))
        .await
        .map_err(|_| SessionError::new(ErrorCode::Internal, "model loader failed"))?
        .map_err(|e| match e {
            super::models::ModelLookupError::NotFound(_) => {
                SessionError::new(ErrorCode::UnknownModel, e.to_string())
            }
            other => SessionError::new(ErrorCode::Internal, other.to_string()),
        })?;
    state.rooms.join(&hello.room, &wanted, || Ok(model))
}

async fn sender_loop(
    state: &Arc<AppState>,
    room: &Arc<Room>,
    stream: &mut TcpStream,
    mut parser: Parser,
    mut session: ServerSession,
    json: bool,
) {
    let mut closed = room.closed();
    let mut buf = vec![0u8; 4096];
    let mut tick = tokio::time::interval(super::fanout::STATS_PERIOD);
    tick.tick().await;
    loop {
        // Drain every complete message already buffered.
        loop {
            let msg = match parser.next_message() {
                Ok(Some(m)) => m,
                Ok(None) => break,
                Err(e) => {
                    let code = if e.close_code() == 1009 {
                        ErrorCode::TooLarge
                    } else {
                        ErrorCode::Malformed
                    };
                    return fail(stream, &SessionError::new(code, e.to_string()), json).await;
                }
            };
            let event = match msg {
                Incoming::Binary(b) => session.on_binary(&b),
                Incoming::Text(t) => match std::str::from_utf8(&t) {
                    Ok(text) => session.on_text(text),
                    Err(_) => Err(SessionError::new(
                        ErrorCode::Malformed,
                        "text message is not UTF-8",
                    )),
                },
                Incoming::Ping(p) => {
                    let _ = stream.write_all(&ws::frame(ws::Opcode::Pong, &p)).await;
                    continue;
                }
                Incoming::Pong => continue,
                Incoming::Close(_) => {
                    let _ = stream.write_all(&ws::close_frame(1000, "")).await;
                    return;
                }
            };
            match event {
                Ok(ServerEvent::Frame(f)) => match pipeline::face_state(&room.model, &f.input) {
                    Ok((face, displacements)) => {
                        state.metrics.frames_in.fetch_add(1, Ordering::Relaxed);
                        room.submit(Input {
                            seq: f.seq,
                            timestamp_us: f.timestamp_us,
                            state: face,
                            displacements,
                        });
                    }
                    Err(m) => {
                        return fail(stream, &SessionError::new(ErrorCode::InvalidField, m), json)
                            .await;
                    }
                },
                Ok(ServerEvent::Stale { .. }) => {
                    state.metrics.frames_stale.fetch_add(1, Ordering::Relaxed);
                }
                Ok(ServerEvent::Bye) => {
                    let _ = stream.write_all(&ws::close_frame(1000, "bye")).await;
                    return;
                }
                Ok(ServerEvent::Hello { .. }) => {}
                Err(e) => return fail(stream, &e, json).await,
            }
        }
        tokio::select! {
            r = stream.read(&mut buf) => match r {
                Ok(0) | Err(_) => return,
                Ok(n) => parser.feed(&buf[..n]),
            },
            _ = tick.tick() => {
                let stats = ServerMessage::Stats(Stats {
                    frames: session.frames,
                    dropped: session.stale,
                    receivers: room.counters.receivers.load(Ordering::Relaxed),
                });
                if stream.write_all(&ws_message(&stats, json)).await.is_err() {
                    return;
                }
            }
            _ = closed.changed() => {
                let e = SessionError::new(ErrorCode::Gone, "the server is shutting down or the room closed");
                return fail(stream, &e, json).await;
            }
        }
    }
}

/// Reads what a receiver sends after hello: pings, close, bye. Anything else
/// is a protocol error. Ends when the fan-out drops the connection.
async fn receiver_reader(
    channel: &Channel,
    json: bool,
    conn: Arc<Conn>,
    mut parser: Parser,
    mut session: ServerSession,
) {
    let mut buf = [0u8; 512];
    let kick = |frame: Bytes, close: bool| {
        conn.push_control(frame, close);
        channel.kick(conn.id);
    };
    loop {
        loop {
            let msg = match parser.next_message() {
                Ok(Some(m)) => m,
                Ok(None) => break,
                Err(e) => return kick(ws::close_frame(e.close_code(), &e.to_string()), true),
            };
            match msg {
                Incoming::Ping(p) => kick(ws::frame(ws::Opcode::Pong, &p), false),
                Incoming::Pong => {}
                Incoming::Close(_) => return kick(ws::close_frame(1000, ""), true),
                Incoming::Binary(b) => match session.on_binary(&b) {
                    Ok(ServerEvent::Bye) => return kick(ws::close_frame(1000, "bye"), true),
                    Ok(_) => {}
                    Err(e) => {
                        conn.push_control(ws_message(&e.to_message(), json), false);
                        return kick(ws::close_frame(e.close_code(), &e.message), true);
                    }
                },
                Incoming::Text(t) => {
                    let r = std::str::from_utf8(&t)
                        .map_err(|_| SessionError::new(ErrorCode::Malformed, "not UTF-8"))
                        .and_then(|s| session.on_text(s));
                    match r {
                        Ok(ServerEvent::Bye) => return kick(ws::close_frame(1000, "bye"), true),
                        Ok(_) => {}
                        Err(e) => {
                            conn.push_control(ws_message(&e.to_message(), json), false);
                            return kick(ws::close_frame(e.close_code(), &e.message), true);
                        }
                    }
                }
            }
        }
        tokio::select! {
            r = conn.stream.readable() => {
                if r.is_err() {
                    return kick(Bytes::new(), true);
                }
                match conn.stream.try_read(&mut buf) {
                    Ok(0) => return kick(Bytes::new(), true),
                    Ok(n) => parser.feed(&buf[..n]),
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
                    Err(_) => return kick(Bytes::new(), true),
                }
            }
            _ = conn.dropped.notified() => return,
        }
    }
}

/// How long a connection may take to send its hello (see PROTOCOL.md §6).
pub const HELLO_TIMEOUT: Duration = Duration::from_secs(10);
