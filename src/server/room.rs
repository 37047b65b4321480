//! Rooms: one sender, many receivers, each receiver in the fan-out
//! [`Channel`] of its output kind; idle rooms expire.
//!
//! A room fixes its model when created. Sender frames go into a
//! latest-input-wins slot read by the room's pipeline task (see `pipeline`),
//! which poses once per frame and publishes to every channel. This module
//! manages membership and lifetimes; it does not pose or render.

use super::fanout::{Channel, Conn, RoomCounters};
use super::metrics::Metrics;
use super::models::ServedModel;
use super::pipeline::{self, Input};
use super::ws;
use crate::server::limits::WorkerPool;
use bytes::Bytes;
use mimic_proto::session::SessionError;
use mimic_proto::{
    codec, ErrorCode, ErrorMessage, ImageFormat, Output, RenderMode, ServerMessage, Stats,
};
use std::collections::HashMap;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// One fan-out channel per distinct output kind (and text/binary encoding).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChannelKey {
    Vertices { json: bool },
    Frames(ImageKey),
}

/// Everything that makes two rendered images identical.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ImageKey {
    pub width: u16,
    pub height: u16,
    pub mode: RenderMode,
    pub format: ImageFormat,
    pub json: bool,
}

impl ChannelKey {
    pub fn of(output: Output, json: bool) -> ChannelKey {
        match output {
            Output::Vertices { .. } => ChannelKey::Vertices { json },
            Output::Frames {
                width,
                height,
                mode,
                format,
            } => ChannelKey::Frames(ImageKey {
                width,
                height,
                mode,
                format,
                json,
            }),
        }
    }
    pub fn json(&self) -> bool {
        match self {
            ChannelKey::Vertices { json } => *json,
            ChannelKey::Frames(k) => k.json,
        }
    }
}

/// A server message as one complete WebSocket frame, binary or text.
pub fn ws_message(msg: &ServerMessage, json: bool) -> Bytes {
    if json {
        ws::frame(ws::Opcode::Text, codec::to_json(msg).as_bytes())
    } else {
        ws::frame(ws::Opcode::Binary, &codec::to_binary(msg))
    }
}

fn stats_binary(frames: u64, dropped: u64, receivers: u32) -> Bytes {
    ws_message(
        &ServerMessage::Stats(Stats {
            frames,
            dropped,
            receivers,
        }),
        false,
    )
}
fn stats_json(frames: u64, dropped: u64, receivers: u32) -> Bytes {
    ws_message(
        &ServerMessage::Stats(Stats {
            frames,
            dropped,
            receivers,
        }),
        true,
    )
}

/// One room.
pub struct Room {
    pub name: String,
    pub model: Arc<ServedModel>,
    pub counters: Arc<RoomCounters>,
    metrics: Arc<Metrics>,
    sender: Mutex<Option<u64>>,
    channels: Mutex<HashMap<ChannelKey, Arc<Channel>>>,
    input: Mutex<Option<watch::Sender<Option<Arc<Input>>>>>,
    /// Flips to `true` when the room closes (senders watch it).
    closed: watch::Sender<bool>,
    last_active: Mutex<Instant>,
}

impl Room {
    /// Whether a sender is connected.
    pub fn sender_present(&self) -> bool {
        self.sender.lock().map(|s| s.is_some()).unwrap_or(false)
    }

    /// Channels currently in the room, with their keys.
    pub fn channels(&self) -> Vec<(ChannelKey, Arc<Channel>)> {
        self.channels
            .lock()
            .map(|c| c.iter().map(|(k, v)| (*k, v.clone())).collect())
            .unwrap_or_default()
    }

    /// The channel for `key`, created on first use.
    pub fn channel(&self, key: ChannelKey) -> Option<Arc<Channel>> {
        let mut map = self.channels.lock().ok()?;
        let stats = if key.json() { stats_json } else { stats_binary };
        Some(
            map.entry(key)
                .or_insert_with(|| {
                    Arc::new(Channel::new(
                        self.counters.clone(),
                        self.metrics.clone(),
                        stats,
                    ))
                })
                .clone(),
        )
    }

    /// Adds a receiver to its channel; `first` frames go out before any output frame.
    pub fn add_receiver(
        &self,
        key: ChannelKey,
        conn: Arc<Conn>,
        first: Vec<Bytes>,
        delta: bool,
    ) -> Option<Arc<Channel>> {
        if *self.closed.borrow() {
            return None;
        }
        let ch = self.channel(key)?;
        self.counters.receivers.fetch_add(1, Ordering::Relaxed);
        ch.add(conn, first, delta);
        self.touch();
        Some(ch)
    }

    /// Claims the sender seat for connection `id`.
    pub fn claim_sender(&self, id: u64) -> Result<(), SessionError> {
        let mut s = self
            .sender
            .lock()
            .map_err(|_| SessionError::new(ErrorCode::Internal, "room lock poisoned"))?;
        if s.is_some() {
            tracing::info!(room = %self.name, conn = id, "sender refused: the room has a sender");
            return Err(SessionError::new(
                ErrorCode::SenderTaken,
                "this room already has a sender",
            ));
        }
        *s = Some(id);
        drop(s);
        tracing::info!(room = %self.name, conn = id, "sender claimed the room");
        self.announce_sender(true);
        self.touch();
        Ok(())
    }

    /// Frees the sender seat if `id` holds it, and tells receivers.
    pub fn release_sender(&self, id: u64) {
        let freed = self
            .sender
            .lock()
            .map(|mut s| {
                if *s == Some(id) {
                    *s = None;
                    true
                } else {
                    false
                }
            })
            .unwrap_or(false);
        if freed {
            tracing::info!(room = %self.name, conn = id, "sender left");
            self.announce_sender(false);
            self.touch();
        }
    }

    fn announce_sender(&self, present: bool) {
        for (key, ch) in self.channels() {
            ch.broadcast(ws_message(&ServerMessage::Sender { present }, key.json()));
        }
    }

    /// Hands a sender frame to the pipeline (replacing any not yet posed).
    pub fn submit(&self, input: Input) {
        if let Ok(slot) = self.input.lock() {
            if let Some(tx) = slot.as_ref() {
                tx.send_replace(Some(Arc::new(input)));
            }
        }
        self.touch();
    }

    /// A receiver that resolves when the room closes.
    pub fn closed(&self) -> watch::Receiver<bool> {
        self.closed.subscribe()
    }

    fn touch(&self) {
        if let Ok(mut t) = self.last_active.lock() {
            *t = Instant::now();
        }
    }

    fn is_idle(&self, limit: Duration) -> bool {
        let empty =
            !self.sender_present() && self.channels().iter().all(|(_, c)| c.receiver_count() == 0);
        let since = self
            .last_active
            .lock()
            .map(|t| t.elapsed())
            .unwrap_or_default();
        empty && since > limit
    }

    /// Ends the room: receivers get an error message and a close frame.
    pub fn close(&self, code: ErrorCode, message: &str) {
        if let Ok(mut slot) = self.input.lock() {
            slot.take();
        }
        self.closed.send_replace(true);
        let err = ServerMessage::Error(ErrorMessage {
            code,
            message: message.to_owned(),
        });
        let channels: Vec<_> = self
            .channels
            .lock()
            .map(|mut c| c.drain().collect())
            .unwrap_or_default();
        for (key, ch) in channels {
            ch.close_all(vec![
                ws_message(&err, key.json()),
                ws::close_frame(code.close_code(), message),
            ]);
        }
    }
}

/// All rooms of a server.
pub struct Rooms {
    rooms: Mutex<HashMap<String, Arc<Room>>>,
    metrics: Arc<Metrics>,
    pool: WorkerPool,
    pub max_rooms: usize,
    pub max_receivers: u32,
}

impl Rooms {
    pub fn new(
        metrics: Arc<Metrics>,
        pool: WorkerPool,
        max_rooms: usize,
        max_receivers: u32,
    ) -> Rooms {
        Rooms {
            rooms: Mutex::new(HashMap::new()),
            metrics,
            pool,
            max_rooms,
            max_receivers,
        }
    }

    /// The room `name`, created with `model` if it does not exist. An existing
    /// room's model must match `model_id` unless that is empty.
    pub fn join(
        &self,
        name: &str,
        model_id: &str,
        load: impl FnOnce() -> Result<Arc<ServedModel>, SessionError>,
    ) -> Result<Arc<Room>, SessionError> {
        let mut rooms = self
            .rooms
            .lock()
            .map_err(|_| SessionError::new(ErrorCode::Internal, "rooms lock poisoned"))?;
        if let Some(room) = rooms.get(name) {
            if !model_id.is_empty() && model_id != room.model.id {
                return Err(SessionError::new(
                    ErrorCode::UnknownModel,
                    format!("room {name} shows model {}, not {model_id}", room.model.id),
                ));
            }
            if room.counters.receivers.load(Ordering::Relaxed) >= self.max_receivers {
                return Err(SessionError::new(ErrorCode::RoomFull, "the room is full"));
            }
            return Ok(room.clone());
        }
        if rooms.len() >= self.max_rooms {
            return Err(SessionError::new(ErrorCode::Busy, "too many rooms"));
        }
        let model = load()?;
        let (input_tx, input_rx) = watch::channel(None);
        let room = Arc::new(Room {
            name: name.to_owned(),
            model,
            counters: Arc::default(),
            metrics: self.metrics.clone(),
            sender: Mutex::new(None),
            channels: Mutex::new(HashMap::new()),
            input: Mutex::new(Some(input_tx)),
            closed: watch::channel(false).0,
            last_active: Mutex::new(Instant::now()),
        });
        tokio::spawn(pipeline::run(
            room.clone(),
            input_rx,
            self.metrics.clone(),
            self.pool.clone(),
        ));
        rooms.insert(name.to_owned(), room.clone());
        self.metrics.rooms.fetch_add(1, Ordering::Relaxed);
        tracing::info!(room = %name, model = %room.model.id, "room opened");
        Ok(room)
    }

    /// Closes and forgets rooms idle for longer than `limit`.
    pub fn expire(&self, limit: Duration) -> usize {
        let expired: Vec<Arc<Room>> = match self.rooms.lock() {
            Ok(mut rooms) => {
                let names: Vec<String> = rooms
                    .iter()
                    .filter(|(_, r)| r.is_idle(limit))
                    .map(|(n, _)| n.clone())
                    .collect();
                names.iter().filter_map(|n| rooms.remove(n)).collect()
            }
            Err(_) => Vec::new(),
        };
        for r in &expired {
            tracing::info!(room = %r.name, "room expired");
            r.close(ErrorCode::Gone, "the room expired");
        }
        self.metrics
            .rooms
            .fetch_sub(expired.len() as i64, Ordering::Relaxed);
        expired.len()
    }

    /// Closes every room (server shutdown).
    pub fn close_all(&self, message: &str) {
        let all: Vec<Arc<Room>> = self
            .rooms
            .lock()
            .map(|mut r| r.drain().map(|(_, v)| v).collect())
            .unwrap_or_default();
        for r in &all {
            tracing::info!(room = %r.name, "room closed: {message}");
            r.close(ErrorCode::Gone, message);
        }
        self.metrics
            .rooms
            .fetch_sub(all.len() as i64, Ordering::Relaxed);
    }

    /// Number of rooms.
    pub fn len(&self) -> usize {
        self.rooms.lock().map(|r| r.len()).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
