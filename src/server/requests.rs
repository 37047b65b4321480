//! What the HTTP handlers share: reading a body up to the configured limit,
//! the per-address upload limit, running blocking work on the worker pool,
//! looking a model up, and writing a new model to the store. No routes and no
//! face work live here.

use super::models::{ModelLookupError, ModelMeta, ServedModel};
use super::problem::Problem;
use super::AppState;
use crate::encoder::EncodeMethod;
use crate::face::FaceModel;
use crate::store::META_KEY;
use axum::body::{Body, Bytes};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

pub type ApiResult<T> = Result<T, Problem>;

/// Reads the whole body up to the configured limit (413 beyond it).
pub async fn read_body(state: &AppState, body: Body) -> ApiResult<Bytes> {
    axum::body::to_bytes(body, state.config.max_body)
        .await
        .map_err(|_| {
            Problem::too_large(format!(
                "request body exceeds {} bytes",
                state.config.max_body
            ))
        })
}

/// Takes an upload token for the client address (429 when exhausted).
pub fn check_upload(state: &AppState, peer: SocketAddr) -> ApiResult<()> {
    state
        .uploads
        .check(peer.ip())
        .map_err(Problem::rate_limited)
}

/// Runs a blocking job on the worker pool (503 + Retry-After when full).
pub async fn on_pool<R: Send + 'static>(
    state: &AppState,
    job: impl FnOnce() -> R + Send + 'static,
) -> ApiResult<R> {
    state
        .pool
        .run(job)
        .await
        .map_err(|_| Problem::busy(state.pool.retry_after_s()))
}

/// Looks a model up on the worker pool.
pub async fn served(state: &Arc<AppState>, id: &str) -> ApiResult<Arc<ServedModel>> {
    let models = state.models.clone();
    let id = id.to_owned();
    on_pool(state, move || models.get(&id))
        .await?
        .map_err(|e| match e {
            ModelLookupError::NotFound(_) => Problem::not_found(e.to_string()),
            other => Problem::internal(other.to_string()),
        })
}

pub fn now_s() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// How a new model was made (what `meta.json` records besides its size).
pub struct Provenance<'a> {
    pub name: &'a str,
    /// `photos`, `features` or `model`.
    pub source: &'a str,
    /// The encoder method of a photo build (reused by rebuilds).
    pub method: Option<EncodeMethod>,
    /// The texture side of a photo build (reused by rebuilds).
    pub texture_size: Option<u32>,
}

/// Writes a new model (blobs first, `meta.json` last); its metadata.
pub fn store_model(
    state: &AppState,
    made: &Provenance,
    model: &FaceModel,
    extra: &[(&str, Vec<u8>)],
) -> ApiResult<ModelMeta> {
    model
        .validate()
        .map_err(|e| Problem::unprocessable(format!("invalid model: {e}")))?;
    let store = &state.models.store;
    let io = |e: crate::store::StoreError| Problem::internal(e.to_string());
    let id = store.create().map_err(io)?;
    let json = serde_json::to_vec(model).map_err(|e| Problem::internal(e.to_string()))?;
    store.put(&id, "model.json", &json).map_err(io)?;
    for (key, bytes) in extra {
        store.put(&id, key, bytes).map_err(io)?;
    }
    let meta = ModelMeta {
        id: id.to_string(),
        name: made.name.to_owned(),
        source: made.source.to_owned(),
        created: now_s(),
        has_texture: extra.iter().any(|(k, _)| *k == "texture.png"),
        vertex_count: model.positions.len(),
        muscle_count: model.muscles.len(),
        method: made.method,
        texture_size: made.texture_size,
    };
    let meta_json = serde_json::to_vec(&meta).map_err(|e| Problem::internal(e.to_string()))?;
    store.put(&id, META_KEY, &meta_json).map_err(io)?;
    Ok(meta)
}

/// `201 Created` with `body` and a `Location` naming model `id`.
pub fn created(id: &str, body: impl serde::Serialize) -> Response {
    let mut r = (StatusCode::CREATED, Json(body)).into_response();
    if let Ok(v) = HeaderValue::from_str(&format!("/v1/models/{id}")) {
        r.headers_mut().insert(header::LOCATION, v);
    }
    r
}
