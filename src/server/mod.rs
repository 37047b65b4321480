//! HTTP and WebSocket server: model building and animation streaming.
//!
//! [`Server::bind`] opens the listener; [`Server::run`] accepts connections
//! (HTTP/1.1 via hyper, routes via axum) until the shutdown future resolves,
//! then closes every room (receivers get `error gone` + close 1001), lets
//! in-flight requests finish, and returns. The HTTP API is in [`http`], the
//! streaming endpoint in [`stream`], the fan-out in [`fanout`].

pub mod assets;
pub mod build;
pub mod build_errors;
pub mod export;
pub mod fanout;
pub mod http;
pub mod limits;
pub mod metrics;
pub mod models;
pub mod openapi;
pub mod pipeline;
pub mod problem;
pub mod requests;
pub mod room;
pub mod stream;
pub mod upload;
pub mod ws;

use crate::store::{DiskStore, Store, StoreError};
use axum::extract::ConnectInfo;
use hyper_util::rt::{TokioIo, TokioTimer};
use limits::{UploadLimiter, WorkerPool};
use metrics::Metrics;
use models::Models;
use room::Rooms;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::TcpListener;
use tower::ServiceExt;

/// Everything configurable about a server (flags and env of `mimic serve`).
#[derive(Clone, Debug)]
pub struct ServerConfig {
    pub addr: SocketAddr,
    /// Where models are stored.
    pub data_dir: PathBuf,
    /// `face::source::load_model` spec of the model served as `builtin`.
    pub builtin_model: String,
    /// Blocking workers for encoding, building and rendering.
    pub workers: usize,
    /// How long a request may wait for a worker before `503`.
    pub queue_wait: Duration,
    /// Largest request body in bytes.
    pub max_body: usize,
    /// Largest uploaded image in pixels (width × height).
    pub max_pixels: u64,
    /// Uploads per minute per client address (and the burst allowed).
    pub uploads_per_minute: u32,
    pub upload_burst: u32,
    pub max_rooms: usize,
    pub max_receivers_per_room: u32,
    /// Rooms with nobody in them are closed after this long.
    pub room_idle: Duration,
    pub hello_timeout: Duration,
    /// Kernel send buffer of receiver sockets (bounds per-receiver latency).
    pub receiver_send_buffer: usize,
    /// Serve the browser client from this folder instead of the embedded copy.
    pub static_dir: Option<PathBuf>,
}

impl Default for ServerConfig {
    fn default() -> Self {
        ServerConfig {
            addr: SocketAddr::from(([127, 0, 0, 1], 8080)),
            data_dir: PathBuf::from("mimic-data"),
            builtin_model: "builtin".into(),
            workers: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(2),
            queue_wait: Duration::from_secs(2),
            max_body: 16 * 1024 * 1024,
            max_pixels: 24_000_000,
            uploads_per_minute: 30,
            upload_burst: 10,
            max_rooms: 1000,
            max_receivers_per_room: 10_000,
            room_idle: Duration::from_secs(60),
            hello_timeout: stream::HELLO_TIMEOUT,
            receiver_send_buffer: 64 * 1024,
            static_dir: None,
        }
    }
}

/// Shared state of a running server.
pub struct AppState {
    pub config: ServerConfig,
    pub models: Arc<Models>,
    pub metrics: Arc<Metrics>,
    pub pool: WorkerPool,
    pub uploads: UploadLimiter,
    pub rooms: Rooms,
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: SocketAddr,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// A bound, not yet running server.
pub struct Server {
    listener: TcpListener,
    state: Arc<AppState>,
}

impl Server {
    /// Opens the store and the listening socket.
    pub async fn bind(config: ServerConfig) -> Result<Server, ServerError> {
        let store: Arc<dyn Store> = Arc::new(DiskStore::open(&config.data_dir)?);
        Server::bind_with_store(config, store).await
    }

    /// Like [`Server::bind`] with another store implementation.
    pub async fn bind_with_store(
        config: ServerConfig,
        store: Arc<dyn Store>,
    ) -> Result<Server, ServerError> {
        let listener =
            TcpListener::bind(config.addr)
                .await
                .map_err(|source| ServerError::Bind {
                    addr: config.addr,
                    source,
                })?;
        let metrics = Arc::new(Metrics::default());
        let pool = WorkerPool::new(config.workers, config.queue_wait);
        let state = Arc::new(AppState {
            models: Arc::new(Models::new(&config.builtin_model, store)),
            uploads: UploadLimiter::new(config.upload_burst, config.uploads_per_minute),
            rooms: Rooms::new(
                metrics.clone(),
                pool.clone(),
                config.max_rooms,
                config.max_receivers_per_room,
            ),
            metrics,
            pool,
            config,
        });
        Ok(Server { listener, state })
    }

    /// The address actually bound (useful with port 0).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    pub fn state(&self) -> Arc<AppState> {
        self.state.clone()
    }

    /// Serves until `shutdown` resolves, then shuts down gracefully.
    pub async fn run(self, shutdown: impl std::future::Future<Output = ()>) {
        let Server { listener, state } = self;
        let router = http::router(state.clone());
        let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
        let expiry = {
            let state = state.clone();
            tokio::spawn(async move {
                let mut tick = tokio::time::interval(Duration::from_secs(5));
                loop {
                    tick.tick().await;
                    state.rooms.expire(state.config.room_idle);
                }
            })
        };
        tokio::pin!(shutdown);
        loop {
            let (tcp, peer) = tokio::select! {
                _ = &mut shutdown => break,
                r = listener.accept() => match r {
                    Ok(x) => x,
                    Err(e) => {
                        // Out of file descriptors and the like: back off briefly.
                        tracing::warn!("accept failed: {e}");
                        tokio::time::sleep(Duration::from_millis(20)).await;
                        continue;
                    }
                },
            };
            let _ = tcp.set_nodelay(true);
            let router = router.clone();
            let mut stop = stop_rx.clone();
            tokio::spawn(async move {
                let service = hyper::service::service_fn(
                    move |mut req: hyper::Request<hyper::body::Incoming>| {
                        req.extensions_mut().insert(ConnectInfo(peer));
                        router.clone().oneshot(req)
                    },
                );
                let conn = hyper::server::conn::http1::Builder::new()
                    .timer(TokioTimer::new())
                    .header_read_timeout(Duration::from_secs(10))
                    .serve_connection(TokioIo::new(tcp), service)
                    .with_upgrades();
                tokio::pin!(conn);
                tokio::select! {
                    _ = conn.as_mut() => {}
                    _ = stop.changed() => {
                        conn.as_mut().graceful_shutdown();
                        let _ = tokio::time::timeout(Duration::from_secs(10), conn).await;
                    }
                }
            });
        }
        tracing::info!("shutting down");
        drop(listener);
        expiry.abort();
        let _ = stop_tx.send(true);
        state.rooms.close_all("the server is shutting down");
        // Give close frames and in-flight requests a moment to go out.
        let deadline = tokio::time::Instant::now() + Duration::from_secs(5);
        while state.metrics.sessions.load(Ordering::Relaxed) > 0
            && tokio::time::Instant::now() < deadline
        {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
}
