//! `mimic serve`: runs the HTTP/WebSocket server until Ctrl-C or SIGTERM.
//!
//! Every flag has an environment variable (`MIMIC_ADDR`, `MIMIC_DATA`, …) so
//! containers can be configured without a command line.

use crate::server::{Server, ServerConfig};
use clap::Args;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `mimic serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "MIMIC_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Folder for stored models (created if missing).
    #[arg(long, env = "MIMIC_DATA", default_value = "mimic-data")]
    pub data: PathBuf,
    /// The model served as `builtin` (`builtin[:lod]`, `waters:DIR`, `FILE.obj`).
    #[arg(long, env = "MIMIC_BUILTIN_MODEL", default_value = "builtin")]
    pub builtin_model: String,
    /// Worker threads for encoding, building and rendering (default: CPU count).
    #[arg(long, env = "MIMIC_WORKERS")]
    pub workers: Option<usize>,
    /// Seconds a request may wait for a worker before 503.
    #[arg(long, env = "MIMIC_QUEUE_WAIT", default_value_t = 2)]
    pub queue_wait: u64,
    /// Largest request body in MiB.
    #[arg(long, env = "MIMIC_MAX_BODY_MB", default_value_t = 16)]
    pub max_body_mb: usize,
    /// Largest uploaded image in megapixels.
    #[arg(long, env = "MIMIC_MAX_MEGAPIXELS", default_value_t = 24)]
    pub max_megapixels: u64,
    /// Uploads per minute per client address.
    #[arg(long, env = "MIMIC_UPLOADS_PER_MINUTE", default_value_t = 30)]
    pub uploads_per_minute: u32,
    /// Most receivers in one room.
    #[arg(long, env = "MIMIC_MAX_RECEIVERS", default_value_t = 10_000)]
    pub max_receivers: u32,
    /// Seconds an empty room lives.
    #[arg(long, env = "MIMIC_ROOM_IDLE", default_value_t = 60)]
    pub room_idle: u64,
    /// Kernel send buffer per receiver socket, KiB.
    #[arg(long, env = "MIMIC_RECEIVER_SNDBUF_KB", default_value_t = 64)]
    pub receiver_sndbuf_kb: usize,
    /// Serve the browser client from this folder instead of the embedded copy.
    #[arg(long, env = "MIMIC_STATIC_DIR")]
    pub static_dir: Option<PathBuf>,
    /// Tokio worker threads for networking (default: CPU count).
    #[arg(long, env = "MIMIC_IO_THREADS")]
    pub io_threads: Option<usize>,
    /// Log lines as text or JSON (one object per line). Requests and room
    /// events are logged at info level: run with `-v` or `RUST_LOG=info`.
    #[arg(long, env = "MIMIC_LOG_FORMAT", value_enum, default_value_t = super::LogFormat::Text)]
    pub log_format: super::LogFormat,
}

impl ServeArgs {
    pub fn config(&self) -> ServerConfig {
        let d = ServerConfig::default();
        ServerConfig {
            addr: self.addr,
            data_dir: self.data.clone(),
            builtin_model: self.builtin_model.clone(),
            workers: self.workers.unwrap_or(d.workers),
            queue_wait: Duration::from_secs(self.queue_wait),
            max_body: self.max_body_mb * 1024 * 1024,
            max_pixels: self.max_megapixels * 1_000_000,
            uploads_per_minute: self.uploads_per_minute,
            max_receivers_per_room: self.max_receivers,
            room_idle: Duration::from_secs(self.room_idle),
            receiver_send_buffer: self.receiver_sndbuf_kb * 1024,
            static_dir: self.static_dir.clone(),
            ..d
        }
    }
}

/// Resolves on Ctrl-C or SIGTERM.
async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

/// Each stream receiver holds two descriptors of its socket (see
/// `server::fanout`), so the soft limit (often 1024) is raised to the hard
/// limit at start; the result is logged.
fn raise_descriptor_limit() {
    match rlimit::increase_nofile_limit(u64::MAX) {
        Ok(n) => tracing::info!("open-file limit: {n}"),
        Err(e) => tracing::warn!("could not raise the open-file limit: {e}"),
    }
}

/// Runs the server.
pub fn run(args: ServeArgs) -> Result<(), super::CliError> {
    raise_descriptor_limit();
    let mut rt = tokio::runtime::Builder::new_multi_thread();
    if let Some(n) = args.io_threads {
        rt.worker_threads(n.max(1));
    }
    let rt = rt.enable_all().build()?;
    let config = args.config();
    rt.block_on(async move {
        let server = Server::bind(config.clone()).await?;
        let addr = server.local_addr()?;
        // Load the built-in model now so a broken one fails at start, not on first use.
        let state = server.state();
        let models = state.models.clone();
        match tokio::task::spawn_blocking(move || models.builtin().map(|m| m.model.positions.len()))
            .await
        {
            Ok(Ok(n)) => tracing::info!("built-in model: {n} vertices"),
            Ok(Err(e)) => tracing::warn!("{e}"),
            Err(e) => tracing::warn!("built-in model loader failed: {e}"),
        }
        eprintln!(
            "mimic serving on http://{addr}/ (data in {})",
            config.data_dir.display()
        );
        server.run(shutdown_signal()).await;
        Ok::<(), super::CliError>(())
    })
}
