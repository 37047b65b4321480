//! Latest-frame-wins fan-out of pre-encoded WebSocket frames to many receiver
//! sockets.
//!
//! A [`Channel`] is one output kind of one room (e.g. "binary vertices" or
//! "256×256 JPEG, Gouraud"). Each frame is encoded once per channel into
//! complete WebSocket frame bytes ([`Encoded`]) and published through a
//! `watch` slot that holds only the newest frame. Receivers are grouped in
//! shards of at most [`SHARD_SIZE`] sockets; one task per shard writes each new
//! frame to all its sockets with non-blocking `try_write` — no per-receiver
//! task wake-up, no per-receiver copy, no queue. A socket whose kernel buffer
//! is full keeps its partly written frame and is retried when writable; frames
//! published meanwhile are skipped for it (counted as drops), so a slow
//! receiver costs the others nothing and memory stays bounded.
//!
//! Receivers' incoming bytes (close, ping) are read elsewhere (see `stream`),
//! which hands control frames to the shard through [`Conn::push_control`].

use super::metrics::Metrics;
use bytes::Bytes;
use std::collections::VecDeque;
use std::future::poll_fn;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::task::Poll;
use std::time::{Duration, Instant};
use tokio::net::TcpStream;
use tokio::sync::{mpsc, watch, Notify};

/// Most receivers one shard task writes to.
pub const SHARD_SIZE: usize = 256;
/// How often each receiver gets a `stats` message.
pub const STATS_PERIOD: Duration = Duration::from_secs(2);
/// A receiver that accepts no bytes for this long is disconnected.
pub const STALL_LIMIT: Duration = Duration::from_secs(30);

/// A receiver's socket, shared by its shard (writes) and its reader task.
#[derive(Debug)]
pub struct Conn {
    pub id: u64,
    pub stream: TcpStream,
    /// Set when the connection must end (peer closed, error, shutdown).
    closed: AtomicBool,
    /// Control frames (pong, close echo) queued by the reader for the shard.
    control: Mutex<Vec<Bytes>>,
    /// Wakes the reader task when the shard has dropped the connection.
    pub dropped: Notify,
}

impl Conn {
    pub fn new(id: u64, stream: TcpStream) -> Conn {
        Conn {
            id,
            stream,
            closed: AtomicBool::new(false),
            control: Mutex::new(Vec::new()),
            dropped: Notify::new(),
        }
    }

    pub fn is_closed(&self) -> bool {
        self.closed.load(Ordering::Acquire)
    }

    /// Queues a control frame; with `close`, the connection ends after it.
    pub fn push_control(&self, frame: Bytes, close: bool) {
        if !frame.is_empty() {
            if let Ok(mut q) = self.control.lock() {
                q.push(frame);
            }
        }
        if close {
            self.closed.store(true, Ordering::Release);
        }
    }

    fn take_control(&self) -> Vec<Bytes> {
        self.control
            .lock()
            .map(|mut q| std::mem::take(&mut *q))
            .unwrap_or_default()
    }
}

/// One output frame, encoded once for every receiver of a channel.
#[derive(Debug)]
pub struct Encoded {
    /// Room frame counter.
    pub frame: u32,
    /// Complete WebSocket frame: the absolute message.
    pub full: Bytes,
    /// Complete WebSocket frame: the delta against `frame - 1`, if computed.
    pub delta: Option<Bytes>,
}

/// Room-wide values shards report in `stats`.
#[derive(Debug, Default)]
pub struct RoomCounters {
    pub receivers: AtomicU32,
}

/// Builds the per-receiver `stats` frame from (delivered, dropped, receivers).
pub type StatsEncoder = fn(u64, u64, u32) -> Bytes;

enum Cmd {
    Add {
        conn: Arc<Conn>,
        first: Vec<Bytes>,
        delta: bool,
    },
    /// The reader queued control frames for this connection.
    Kick(u64),
    /// Send the same frame to every receiver of the shard.
    Broadcast(Bytes),
    /// Send these frames, then disconnect everyone.
    CloseAll(Vec<Bytes>),
}

struct ShardHandle {
    tx: mpsc::UnboundedSender<Cmd>,
    load: Arc<AtomicUsize>,
}

/// One output kind of one room and the shards that deliver it.
pub struct Channel {
    latest: watch::Sender<Option<Arc<Encoded>>>,
    shards: Mutex<Vec<ShardHandle>>,
    counters: Arc<RoomCounters>,
    metrics: Arc<Metrics>,
    stats: StatsEncoder,
}

impl Channel {
    pub fn new(counters: Arc<RoomCounters>, metrics: Arc<Metrics>, stats: StatsEncoder) -> Channel {
        Channel {
            latest: watch::channel(None).0,
            shards: Mutex::new(Vec::new()),
            counters,
            metrics,
            stats,
        }
    }

    /// Publishes a frame; receivers that are still writing an older one skip to it.
    pub fn publish(&self, frame: Encoded) {
        self.latest.send_replace(Some(Arc::new(frame)));
    }

    /// The newest published frame.
    pub fn latest(&self) -> Option<Arc<Encoded>> {
        self.latest.borrow().clone()
    }

    /// Receivers currently attached.
    pub fn receiver_count(&self) -> usize {
        self.shards
            .lock()
            .map(|s| s.iter().map(|h| h.load.load(Ordering::Relaxed)).sum())
            .unwrap_or(0)
    }

    /// Attaches a receiver: `first` frames (welcome, model init) go out before
    /// any output frame; `delta` lets it receive delta frames.
    pub fn add(&self, conn: Arc<Conn>, first: Vec<Bytes>, delta: bool) {
        let Ok(mut shards) = self.shards.lock() else {
            return;
        };
        shards.retain(|h| !h.tx.is_closed());
        let mut cmd = Cmd::Add { conn, first, delta };
        if let Some(h) = shards
            .iter()
            .filter(|h| h.load.load(Ordering::Relaxed) < SHARD_SIZE)
            .min_by_key(|h| h.load.load(Ordering::Relaxed))
        {
            h.load.fetch_add(1, Ordering::Relaxed);
            match h.tx.send(cmd) {
                Ok(()) => return,
                Err(mpsc::error::SendError(c)) => cmd = c,
            }
        }
        let (tx, rx) = mpsc::unbounded_channel();
        let load = Arc::new(AtomicUsize::new(1));
        let shard = Shard {
            slots: Vec::new(),
            latest: self.latest.subscribe(),
            cmds: rx,
            load: load.clone(),
            counters: self.counters.clone(),
            metrics: self.metrics.clone(),
            stats: self.stats,
        };
        // Writing to hundreds of sockets in one poll must not be cut short by
        // tokio's cooperative budget (it would make later sockets look blocked).
        tokio::spawn(tokio::task::unconstrained(shard.run()));
        let _ = tx.send(cmd);
        shards.push(ShardHandle { tx, load });
    }

    /// Tells the shard owning connection `id` that it has control frames queued.
    pub fn kick(&self, id: u64) {
        if let Ok(shards) = self.shards.lock() {
            for h in shards.iter() {
                let _ = h.tx.send(Cmd::Kick(id));
            }
        }
    }

    /// Sends one frame to every receiver of the channel.
    pub fn broadcast(&self, frame: Bytes) {
        if let Ok(shards) = self.shards.lock() {
            for h in shards.iter() {
                let _ = h.tx.send(Cmd::Broadcast(frame.clone()));
            }
        }
    }

    /// Sends `last` frames to everyone, then disconnects them.
    pub fn close_all(&self, last: Vec<Bytes>) {
        if let Ok(shards) = self.shards.lock() {
            for h in shards.iter() {
                let _ = h.tx.send(Cmd::CloseAll(last.clone()));
            }
        }
    }
}

struct Slot {
    conn: Arc<Conn>,
    /// A second descriptor of the same socket (`dup`), written directly for
    /// the first attempt at each frame. It skips tokio's readiness record,
    /// a cache miss per socket per frame; any write that cannot complete
    /// falls back to `conn.stream`, so readiness is cleared and waited for
    /// by tokio as usual.
    direct: Option<std::net::TcpStream>,
    delta: bool,
    /// Frame being written and how many bytes of it are out.
    writing: Option<(Bytes, usize)>,
    queue: VecDeque<Bytes>,
    last_frame: Option<u32>,
    /// Every room frame up to this one was delivered or counted as dropped.
    accounted: Option<u32>,
    delivered: u64,
    dropped: u64,
    blocked_since: Option<Instant>,
    closing: bool,
    dead: bool,
}

impl Slot {
    /// Writes as much as the socket takes: the partial frame, queued control
    /// frames, then the newest output frame if this receiver lacks it.
    /// Returns (frames started, frames skipped).
    fn service(&mut self, latest: &Option<Arc<Encoded>>) -> (u64, u64) {
        let (mut sent, mut skipped) = (0, 0);
        loop {
            if let Some((buf, off)) = &mut self.writing {
                let attempt = match (&self.direct, *off == 0 && self.blocked_since.is_none()) {
                    (Some(direct), true) => match (&mut &*direct).write(buf) {
                        // A full write needs no readiness bookkeeping; a short
                        // write or a full buffer goes through tokio next turn.
                        Ok(n) if n == buf.len() => Ok(n),
                        Ok(n) => {
                            *off = n;
                            continue;
                        }
                        Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                            self.conn.stream.try_write(buf)
                        }
                        Err(e) => Err(e),
                    },
                    _ => self.conn.stream.try_write(&buf[*off..]),
                };
                match attempt {
                    Ok(n) => {
                        *off += n;
                        self.blocked_since = None;
                        if *off >= buf.len() {
                            self.writing = None;
                        }
                        continue;
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                        self.blocked_since.get_or_insert_with(Instant::now);
                        // Frames superseded while this socket is full are lost now:
                        // only the newest stays pending.
                        if let (Some(f), Some(acc)) = (latest, self.accounted) {
                            let behind = f.frame.wrapping_sub(acc);
                            if behind > 1 && behind < u32::MAX / 2 {
                                let lost = u64::from(behind - 1);
                                self.dropped += lost;
                                skipped += lost;
                                self.accounted = Some(f.frame.wrapping_sub(1));
                            }
                        }
                        return (sent, skipped);
                    }
                    Err(_) => {
                        self.dead = true;
                        return (sent, skipped);
                    }
                }
            }
            if let Some(next) = self.queue.pop_front() {
                self.writing = Some((next, 0));
                continue;
            }
            if self.closing {
                self.dead = true;
                return (sent, skipped);
            }
            let Some(f) = latest else {
                return (sent, skipped);
            };
            if self.last_frame.is_some_and(|last| f.frame <= last) {
                return (sent, skipped);
            }
            let bytes = match (&f.delta, self.last_frame) {
                (Some(d), Some(last)) if self.delta && last.wrapping_add(1) == f.frame => d.clone(),
                _ => f.full.clone(),
            };
            if let Some(acc) = self.accounted {
                let missed = u64::from(f.frame.wrapping_sub(acc).saturating_sub(1));
                self.dropped += missed;
                skipped += missed;
            }
            self.accounted = Some(f.frame);
            self.last_frame = Some(f.frame);
            self.delivered += 1;
            sent += 1;
            self.writing = Some((bytes, 0));
        }
    }
}

struct Shard {
    slots: Vec<Slot>,
    latest: watch::Receiver<Option<Arc<Encoded>>>,
    cmds: mpsc::UnboundedReceiver<Cmd>,
    load: Arc<AtomicUsize>,
    counters: Arc<RoomCounters>,
    metrics: Arc<Metrics>,
    stats: StatsEncoder,
}

impl Shard {
    async fn run(mut self) {
        let mut tick =
            tokio::time::interval_at(tokio::time::Instant::now() + STATS_PERIOD, STATS_PERIOD);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        let mut channel_open = true;
        let mut cmds_open = true;
        loop {
            let any_blocked = self.slots.iter().any(|s| s.writing.is_some());
            tokio::select! {
                biased;
                cmd = self.cmds.recv(), if cmds_open => match cmd {
                    Some(cmd) => self.command(cmd),
                    None => {
                        // The channel was dropped: flush what is queued, then stop.
                        cmds_open = false;
                        channel_open = false;
                        for s in &mut self.slots {
                            s.closing = true;
                        }
                        self.service_all(false);
                    }
                },
                changed = self.latest.changed(), if channel_open => {
                    if changed.is_err() {
                        // The channel is gone: finish what is queued, then stop.
                        channel_open = false;
                        for s in &mut self.slots {
                            s.closing = true;
                        }
                    }
                    self.service_all(false);
                }
                _ = writable(&self.slots), if any_blocked => self.service_all(true),
                _ = tick.tick() => self.stats_tick(),
            }
            self.reap();
            if (!channel_open || !cmds_open) && self.slots.is_empty() {
                break;
            }
        }
        for s in self.slots.drain(..) {
            s.conn.dropped.notify_one();
        }
    }

    fn command(&mut self, cmd: Cmd) {
        match cmd {
            Cmd::Add { conn, first, delta } => {
                let direct = socket2::SockRef::from(&conn.stream)
                    .try_clone()
                    .ok()
                    .map(std::net::TcpStream::from);
                self.slots.push(Slot {
                    conn,
                    direct,
                    delta,
                    writing: None,
                    queue: first.into(),
                    last_frame: None,
                    accounted: None,
                    delivered: 0,
                    dropped: 0,
                    blocked_since: None,
                    closing: false,
                    dead: false,
                });
                let latest = self.latest.borrow().clone();
                if let Some(s) = self.slots.last_mut() {
                    s.service(&latest);
                }
            }
            Cmd::Kick(id) => {
                let latest = self.latest.borrow().clone();
                for s in self.slots.iter_mut().filter(|s| s.conn.id == id) {
                    s.queue.extend(s.conn.take_control());
                    s.closing |= s.conn.is_closed();
                    s.service(&latest);
                }
            }
            Cmd::Broadcast(frame) => {
                let latest = self.latest.borrow().clone();
                for s in &mut self.slots {
                    s.queue.push_back(frame.clone());
                    s.service(&latest);
                }
            }
            Cmd::CloseAll(last) => {
                let latest = self.latest.borrow().clone();
                for s in &mut self.slots {
                    s.queue.extend(last.iter().cloned());
                    s.closing = true;
                    s.service(&latest);
                }
            }
        }
    }

    /// Writes the newest frame to every socket (or only to blocked ones).
    fn service_all(&mut self, blocked_only: bool) {
        let latest = self.latest.borrow_and_update().clone();
        let (mut sent, mut skipped) = (0, 0);
        for s in &mut self.slots {
            if blocked_only && s.writing.is_none() {
                continue;
            }
            let (a, b) = s.service(&latest);
            sent += a;
            skipped += b;
        }
        self.metrics.frames_out.fetch_add(sent, Ordering::Relaxed);
        self.metrics
            .frames_dropped
            .fetch_add(skipped, Ordering::Relaxed);
    }

    fn stats_tick(&mut self) {
        let receivers = self.counters.receivers.load(Ordering::Relaxed);
        let latest = self.latest.borrow().clone();
        let now = Instant::now();
        for s in &mut self.slots {
            if s.blocked_since.is_some_and(|t| now - t > STALL_LIMIT) {
                s.dead = true;
                continue;
            }
            if !s.closing {
                s.queue
                    .push_back((self.stats)(s.delivered, s.dropped, receivers));
                s.service(&latest);
            }
        }
    }

    fn reap(&mut self) {
        let before = self.slots.len();
        self.slots.retain(|s| {
            if s.dead {
                s.conn.closed.store(true, Ordering::Release);
                s.conn.dropped.notify_one();
            }
            !s.dead
        });
        let gone = before - self.slots.len();
        if gone > 0 {
            self.load.fetch_sub(gone, Ordering::Relaxed);
            self.counters
                .receivers
                .fetch_sub(gone as u32, Ordering::Relaxed);
        }
    }
}

/// Resolves when any socket with a partly written frame becomes writable.
async fn writable(slots: &[Slot]) {
    poll_fn(|cx| {
        let mut ready = false;
        for s in slots.iter().filter(|s| s.writing.is_some()) {
            if s.conn.stream.poll_write_ready(cx).is_ready() {
                ready = true;
            }
        }
        if ready {
            Poll::Ready(())
        } else {
            Poll::Pending
        }
    })
    .await
}
