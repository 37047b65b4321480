//! The HTTP API v1 (documented in `/openapi.json`, see `openapi`): model
//! upload, lookup, mesh and texture download, rendering, deletion; plus
//! `/healthz`, `/metrics` and the embedded browser client at `/`.
//!
//! Handlers validate input, run CPU work on the bounded worker pool and
//! answer errors as problem+json. Model building is in `build`; the helpers
//! every handler shares (body limit, worker pool, storing) are in `requests`.

use super::assets;
use super::export;
use super::models::{ServedModel, BUILTIN};
use super::problem::Problem;
use super::requests::{
    check_upload, created, on_pool, read_body, served, store_model, ApiResult, Provenance,
};
use super::{stream, AppState};
use crate::face::FaceModel;
use crate::pose::{FaceState, Poser};
use crate::store::{ModelId, META_KEY};
use axum::extract::{ConnectInfo, Path, Query, Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode, Uri};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::Deserialize;
use serde_json::json;
use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Instant;

/// All routes.
pub fn router(state: Arc<AppState>) -> Router {
    Router::new()
        .route("/healthz", get(healthz))
        .route("/metrics", get(metrics))
        .route("/openapi.json", get(openapi))
        .route("/v1/stream", get(stream::upgrade))
        .route("/v1/encode", post(super::build::encode))
        .route("/v1/models", post(create_model))
        .route("/v1/models/{id}", get(get_model).delete(delete_model))
        .route(
            "/v1/models/{id}/features",
            axum::routing::put(super::build::put_features),
        )
        .route("/v1/models/{id}/mesh", get(mesh_json))
        .route("/v1/models/{id}/mesh.obj", get(mesh_obj))
        .route("/v1/models/{id}/mesh.glb", get(mesh_glb))
        .route("/v1/models/{id}/texture.png", get(texture))
        .route("/v1/models/{id}/render", get(render))
        .fallback(fallback)
        .layer(middleware::from_fn(errors_as_problems))
        .layer(middleware::from_fn_with_state(
            state.clone(),
            count_requests,
        ))
        .with_state(state)
}

/// Counts every request for `/metrics` and logs it (info level, target
/// `mimic::server::http`): method, path (without the query), status, latency
/// in microseconds and the client address. A WebSocket upgrade is logged with
/// its `101`; the call that follows is logged as room events.
async fn count_requests(State(state): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    let started = Instant::now();
    let method = req.method().clone();
    let path = req.uri().path().to_owned();
    let client = req
        .extensions()
        .get::<ConnectInfo<SocketAddr>>()
        .map(|c| c.0.to_string())
        .unwrap_or_default();
    let resp = next.run(req).await;
    tracing::info!(
        method = %method,
        path = %path,
        status = resp.status().as_u16(),
        latency_us = started.elapsed().as_micros() as u64,
        client = %client,
        "request"
    );
    state.metrics.http_requests.fetch_add(1, Ordering::Relaxed);
    if resp.status().is_client_error() || resp.status().is_server_error() {
        state.metrics.http_errors.fetch_add(1, Ordering::Relaxed);
    }
    if resp.status() == StatusCode::SERVICE_UNAVAILABLE {
        state
            .metrics
            .busy_rejections
            .fetch_add(1, Ordering::Relaxed);
    }
    resp
}

/// Rewrites error replies that axum makes itself (a malformed query or path,
/// 405 Method Not Allowed, …) as problem documents, keeping their status and
/// headers (`Allow`, `Retry-After`) and their text as the detail.
async fn errors_as_problems(req: Request, next: Next) -> Response {
    let method = req.method().clone();
    let resp = next.run(req).await;
    let status = resp.status();
    let is_problem = resp
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(b"application/problem+json"));
    if !(status.is_client_error() || status.is_server_error()) || is_problem {
        return resp;
    }
    let (mut parts, body) = resp.into_parts();
    let text = axum::body::to_bytes(body, 4096).await.unwrap_or_default();
    let text = String::from_utf8_lossy(&text);
    // (axum adds the `Allow` header of a 405 outside this layer.)
    let detail = match text.trim() {
        "" if status == StatusCode::METHOD_NOT_ALLOWED => {
            format!("{method} is not allowed on this resource; the Allow header lists what is")
        }
        "" => status.canonical_reason().unwrap_or("error").to_owned(),
        t => t.to_owned(),
    };
    let kind = status
        .canonical_reason()
        .unwrap_or("error")
        .to_ascii_lowercase()
        .replace(' ', "-");
    let problem = Problem::new(status, &kind, detail).into_response();
    let (problem_parts, problem_body) = problem.into_parts();
    parts.headers.remove(header::CONTENT_LENGTH);
    for (name, value) in problem_parts.headers.iter() {
        parts.headers.insert(name.clone(), value.clone());
    }
    Response::from_parts(parts, problem_body)
}

async fn fallback(
    State(state): State<Arc<AppState>>,
    method: Method,
    headers: HeaderMap,
    uri: Uri,
) -> Response {
    let cond = assets::Conditional::of(&method, &headers);
    match assets::lookup(uri.path(), state.config.static_dir.as_deref(), cond) {
        Some(r) => r,
        None => Problem::not_found(format!("no resource at {}", uri.path())).into_response(),
    }
}

async fn healthz(State(state): State<Arc<AppState>>) -> Response {
    Json(json!({
        "status": "ok",
        "rooms": state.rooms.len(),
        "sessions": state.metrics.sessions.load(Ordering::Relaxed),
    }))
    .into_response()
}

async fn metrics(State(state): State<Arc<AppState>>) -> Response {
    let mut r = state.metrics.render().into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
    );
    r
}

async fn openapi() -> Response {
    let mut r = super::openapi::document().to_string().into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    r
}

/// `POST /v1/models` with a JSON body.
#[derive(Deserialize)]
struct CreateModelJson {
    name: Option<String>,
    /// A complete face model (as `GET /v1/models/{id}/mesh?format=model` returns).
    model: Option<FaceModel>,
    /// Feature points and FDP for personalisation of the generic face.
    features: Option<serde_json::Value>,
}

async fn create_model(
    State(state): State<Arc<AppState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    req: Request,
) -> ApiResult<Response> {
    check_upload(&state, peer)?;
    let ctype = req
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ctype.starts_with("multipart/form-data") {
        return super::build::create_from_photos(state, req).await;
    }
    if !ctype.starts_with("application/json") {
        return Err(Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "send multipart/form-data (front, profile photos) or application/json",
        ));
    }
    let body = read_body(&state, req.into_body()).await?;
    let parsed: CreateModelJson = serde_json::from_slice(&body).map_err(|e| {
        Problem::bad_request(format!(
            "JSON body, line {} column {}: {e}",
            e.line(),
            e.column()
        ))
    })?;
    match (parsed.model, parsed.features) {
        (Some(model), _) => {
            let name = parsed.name.unwrap_or_else(|| model.name.clone());
            let st = state.clone();
            let made = move || {
                let source = Provenance {
                    name: &name,
                    source: "model",
                    method: None,
                    texture_size: None,
                };
                store_model(&st, &source, &model, &[])
            };
            let meta = on_pool(&state, made).await??;
            Ok(created(&meta.id, &meta))
        }
        (None, Some(features)) => {
            super::build::create_from_features(state, parsed.name, features).await
        }
        (None, None) => Err(Problem::unprocessable(
            "the JSON body needs `model` or `features`",
        )),
    }
}

async fn get_model(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let m = served(&state, &id).await?;
    let meta: serde_json::Value = if id == BUILTIN {
        json!({"id": BUILTIN, "name": m.model.name, "source": "builtin", "has_texture": m.texture.is_some()})
    } else {
        let mid: ModelId = id
            .parse()
            .map_err(|_| Problem::not_found(format!("no model {id:?}")))?;
        let store = state.models.store.clone();
        let raw = on_pool(&state, move || store.get(&mid, META_KEY))
            .await?
            .map_err(|e| Problem::internal(e.to_string()))?
            .ok_or_else(|| Problem::not_found(format!("no model {id:?}")))?;
        serde_json::from_slice(&raw).map_err(|e| Problem::internal(e.to_string()))?
    };
    let features = if id == BUILTIN {
        None
    } else {
        let store = state.models.store.clone();
        let mid: Option<ModelId> = id.parse().ok();
        match mid {
            Some(mid) => on_pool(&state, move || {
                store.get(&mid, "features.json").ok().flatten()
            })
            .await?
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok()),
            None => None,
        }
    };
    let (lo, hi) = m.model.bounds();
    let landmarks: HashMap<String, u32> = m
        .model
        .landmarks
        .iter()
        .map(|(k, v)| (k.to_string(), *v))
        .collect();
    Ok(Json(json!({
        "id": id,
        "meta": meta,
        "vertex_count": m.model.positions.len(),
        "triangle_count": m.model.triangles.len(),
        "units": m.model.units,
        "bounds": {"min": lo.to_array(), "max": hi.to_array()},
        "muscles": m.init.muscles,
        "expressions": m.init.expressions,
        // Contractions and jaw of each expression, so a sender can play them.
        "expression_states": m.model.expressions.iter()
            .map(|e| (e.name.clone(), json!({"contractions": e.contractions, "jaw": e.jaw})))
            .collect::<serde_json::Map<String, serde_json::Value>>(),
        "jaw_max": m.model.jaw.max_value,
        "landmarks": landmarks,
        "features": features,
        "links": {
            "mesh": format!("/v1/models/{id}/mesh"),
            "obj": format!("/v1/models/{id}/mesh.obj"),
            "glb": format!("/v1/models/{id}/mesh.glb"),
            "texture": m.init.texture_url,
            "render": format!("/v1/models/{id}/render"),
        },
    }))
    .into_response())
}

async fn delete_model(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    if id == BUILTIN {
        return Err(Problem::new(
            StatusCode::CONFLICT,
            "read-only",
            "the built-in model cannot be deleted",
        ));
    }
    let mid: ModelId = id
        .parse()
        .map_err(|_| Problem::not_found(format!("no model {id:?}")))?;
    let store = state.models.store.clone();
    let gone = on_pool(&state, move || store.delete(&mid))
        .await?
        .map_err(|e| Problem::internal(e.to_string()))?;
    state.models.forget(&id);
    if gone {
        Ok(StatusCode::NO_CONTENT.into_response())
    } else {
        Err(Problem::not_found(format!("no model {id:?}")))
    }
}

/// Pose parameters shared by `/mesh*` and `/render`.
#[derive(Deserialize, Default)]
pub struct PoseQuery {
    /// Expression name (`happiness`, …).
    pub expression: Option<String>,
    /// `name=value,…` or `index=value,…` muscle contractions (override the expression).
    pub muscles: Option<String>,
    pub jaw: Option<f32>,
    /// `pitch,yaw,roll` in degrees.
    pub head: Option<String>,
    pub mode: Option<String>,
    /// `portrait` (default) or `unlit` (no lights: the texture as it is).
    pub lighting: Option<String>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// `png` (default), `jpeg` or `jpeg:Q`.
    pub format: Option<String>,
}

/// The face state a query asks for.
pub fn state_from_query(model: &FaceModel, q: &PoseQuery) -> ApiResult<FaceState> {
    let mut s = FaceState {
        contractions: vec![0.0; model.muscles.len()],
        ..FaceState::default()
    };
    if let Some(name) = &q.expression {
        let e = model.expression(name).ok_or_else(|| {
            let known: Vec<&str> = model.expressions.iter().map(|e| e.name.as_str()).collect();
            Problem::bad_request(format!(
                "unknown expression {name:?}; this model has: {}",
                known.join(", ")
            ))
        })?;
        s.contractions.clone_from(&e.contractions);
        s.jaw = e.jaw;
    }
    if let Some(list) = &q.muscles {
        for item in list.split(',').filter(|i| !i.trim().is_empty()) {
            let (k, v) = item.split_once('=').ok_or_else(|| {
                Problem::bad_request(format!("muscles: {item:?} is not NAME=VALUE"))
            })?;
            let value: f32 = v
                .trim()
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| Problem::bad_request(format!("muscles: bad value in {item:?}")))?;
            let k = k.trim();
            let i = model
                .muscle_index(k)
                .or_else(|| k.parse::<usize>().ok().filter(|&i| i < model.muscles.len()))
                .ok_or_else(|| Problem::bad_request(format!("muscles: unknown muscle {k:?}")))?;
            s.contractions[i] = value;
        }
    }
    if let Some(j) = q.jaw {
        if !j.is_finite() {
            return Err(Problem::bad_request("jaw must be a number"));
        }
        s.jaw = j.clamp(0.0, model.jaw.max_value);
    }
    if let Some(h) = &q.head {
        let v: Vec<f32> = h
            .split(',')
            .filter_map(|x| x.trim().parse().ok())
            .filter(|x: &f32| x.is_finite())
            .collect();
        if v.len() != 3 {
            return Err(Problem::bad_request(
                "head must be pitch,yaw,roll in degrees",
            ));
        }
        s.head = glam::Vec3::new(v[0], v[1], v[2]);
    }
    Ok(s)
}

async fn posed_mesh(
    state: &Arc<AppState>,
    id: &str,
    q: PoseQuery,
) -> ApiResult<(Arc<ServedModel>, crate::pose::PosedFace)> {
    let m = served(state, id).await?;
    let face = state_from_query(&m.model, &q)?;
    let mm = m.clone();
    let posed = on_pool(state, move || {
        Poser::new(&mm.model).pose(&mm.model, &face).clone()
    })
    .await?;
    Ok((m, posed))
}

async fn mesh_json(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    Query(q): Query<PoseQuery>,
) -> ApiResult<Response> {
    let (m, posed) = posed_mesh(&state, &id, q).await?;
    Ok(Json(json!({
        "id": id,
        "vertex_count": posed.positions.len(),
        "positions": posed.positions.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>(),
        "normals": posed.normals.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>(),
        "triangles": m.init.triangles,
        "uvs": m.init.uvs,
        "muscles": m.init.muscles,
        "texture_url": m.init.texture_url,
    }))
    .into_response())
}

fn with_type(body: impl IntoResponse, ctype: &'static str) -> Response {
    let mut r = body.into_response();
    r.headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(ctype));
    r
}

async fn mesh_obj(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    Query(q): Query<PoseQuery>,
) -> ApiResult<Response> {
    let (m, posed) = posed_mesh(&state, &id, q).await?;
    Ok(with_type(
        export::obj(&m.model, &posed.positions, &posed.normals),
        "model/obj",
    ))
}

async fn mesh_glb(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    Query(q): Query<PoseQuery>,
) -> ApiResult<Response> {
    let (m, posed) = posed_mesh(&state, &id, q).await?;
    let bytes = export::glb(
        &m.model,
        &posed.positions,
        &posed.normals,
        m.texture_png.as_deref(),
    );
    Ok(with_type(bytes, "model/gltf-binary"))
}

async fn texture(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let m = served(&state, &id).await?;
    match &m.texture_png {
        Some(png) => Ok(with_type(png.clone(), "image/png")),
        None => Err(Problem::not_found(format!("model {id} has no texture"))),
    }
}

async fn render(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    Query(q): Query<PoseQuery>,
) -> ApiResult<Response> {
    use crate::render::{FrameEncoder, ImageFormat, RenderMode, Renderer};
    let (w, h) = (q.width.unwrap_or(512), q.height.unwrap_or(512));
    let side = mimic_proto::MAX_IMAGE_SIDE as u32;
    if w == 0 || h == 0 || w > side || h > side {
        return Err(Problem::bad_request(format!(
            "width and height must be 1..={side}"
        )));
    }
    let mode: RenderMode = match &q.mode {
        Some(m) => m
            .parse()
            .map_err(|e: crate::render::ParseModeError| Problem::bad_request(e.to_string()))?,
        None => RenderMode::Gouraud,
    };
    let lighting = match q.lighting.as_deref() {
        None | Some("portrait") => crate::render::Lighting::portrait(),
        Some("unlit") => crate::render::Lighting::unlit(),
        Some(other) => {
            return Err(Problem::bad_request(format!(
                "lighting {other:?}: expected portrait or unlit"
            )))
        }
    };
    let format: ImageFormat = match q.format.as_deref() {
        None => ImageFormat::Png,
        Some(f) => match f.parse() {
            Ok(ImageFormat::Raw) | Err(_) => {
                return Err(Problem::bad_request("format must be png, jpeg or jpeg:Q"))
            }
            Ok(fmt) => fmt,
        },
    };
    let m = served(&state, &id).await?;
    let face = state_from_query(&m.model, &q)?;
    let metrics = state.metrics.clone();
    let bytes = on_pool(&state, move || {
        let t = Instant::now();
        let mut poser = Poser::new(&m.model);
        let posed = poser.pose(&m.model, &face);
        let mut opts = crate::render::RenderOptions::with_mode(mode);
        opts.texture = m.texture.clone();
        opts.lighting = lighting;
        let mut r = Renderer::new(w, h);
        let frame = r.render(&m.model, posed, &opts);
        let out = FrameEncoder::new()
            .encode(frame, format)
            .map(|b| b.to_vec());
        metrics.render_seconds.observe(t.elapsed());
        out
    })
    .await?
    .map_err(|e| Problem::internal(e.to_string()))?;
    Ok(with_type(bytes, format.mime()))
}
