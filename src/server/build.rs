//! Model building over HTTP: `POST /v1/encode` (photos → feature points),
//! `POST /v1/models` with photos or features, `PUT /v1/models/{id}/features`.
//!
//! Photo builds run the one pipeline of `mimic build`
//! (`personalize::build::build`) on the worker pool, with the method and
//! texture size the request names (stored in `meta.json`, so a rebuild uses
//! the same ones), and store what it made. A failed or refused build stores
//! nothing and leaves an existing model as it was. Upload parsing and
//! validation are in `upload`, the error mapping in `build_errors`.

use super::models::{ModelMeta, BUILTIN};
use super::problem::Problem;
use super::requests::{
    check_upload, created, on_pool, read_body, served, store_model, ApiResult, Provenance,
};
use super::upload::{read_upload, Upload};
use super::AppState;
use crate::encoder::{self, Corrections, EncodeMethod, EncodeOptions, Encoding};
use crate::face::FaceModel;
use crate::personalize::build::{build, BuildOptions, ViewFeatures};
use crate::personalize::{self, texture, FeatureTargets, PersonalizeOptions};
use crate::store::{ModelId, META_KEY};
use axum::extract::{ConnectInfo, Path, Request};
use axum::response::{IntoResponse, Response};
use axum::Json;
use glam::Vec3;
use mimic_proto::FeatureId;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Instant;

/// What a build made, ready to store.
pub struct Made {
    pub model: FaceModel,
    pub texture_png: Option<Vec<u8>>,
    pub encoding: Option<Encoding>,
    pub warnings: Vec<String>,
}

impl Made {
    /// The blobs to store beside `model.json`.
    fn blobs(&self) -> ApiResult<Vec<(&'static str, Vec<u8>)>> {
        let mut out = Vec::new();
        if let Some(png) = &self.texture_png {
            out.push(("texture.png", png.clone()));
        }
        if let Some(enc) = &self.encoding {
            let json = serde_json::to_vec(enc).map_err(|e| Problem::internal(e.to_string()))?;
            out.push(("features.json", json));
        }
        Ok(out)
    }

    /// For a response: `encoding` (the method that found the points, the
    /// plausibility checks, whether the profile was mirrored; null without
    /// photos) and the personalisation `warnings`.
    fn report(&self) -> Value {
        let encoding = self.encoding.as_ref().map(|e| {
            json!({"method": e.method, "checks": e.checks, "profile_mirrored": e.profile_mirrored})
        });
        json!({"encoding": encoding, "warnings": self.warnings})
    }
}

fn encode_options(state: &AppState, method: Option<EncodeMethod>) -> EncodeOptions {
    EncodeOptions {
        max_pixels: state.config.max_pixels,
        method: method.unwrap_or_default(),
        ..EncodeOptions::default()
    }
}

/// Runs the build pipeline on a photo pair (blocking: call on the pool).
fn from_photos(
    generic: &FaceModel,
    front: &[u8],
    profile: &[u8],
    fixed: Option<&ViewFeatures>,
    opts: &BuildOptions,
    name: &str,
) -> ApiResult<Made> {
    let built =
        build(generic, front, profile, fixed, opts, &mut |_| {}).map_err(|e| Problem::from(&e))?;
    let mut png = std::io::Cursor::new(Vec::new());
    built
        .texture
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| Problem::internal(format!("texture PNG: {e}")))?;
    let mut model = built.personalized.model;
    model.name = name.to_owned();
    Ok(Made {
        model,
        texture_png: Some(png.into_inner()),
        encoding: built.encoding,
        warnings: built
            .personalized
            .warnings
            .iter()
            .map(|w| w.to_string())
            .collect(),
    })
}

/// Personalises `generic` to 3D FDP targets, without photos or texture.
fn from_fdp(generic: &FaceModel, fdp: BTreeMap<FeatureId, Vec3>, name: &str) -> ApiResult<Made> {
    let targets = FeatureTargets::from_points(fdp);
    let p = personalize::personalize(generic, &targets, &PersonalizeOptions::default())
        .map_err(|e| Problem::unprocessable(format!("personalisation failed: {e}")))?;
    let mut model = p.model;
    model.name = name.to_owned();
    Ok(Made {
        model,
        texture_png: None,
        encoding: None,
        warnings: p.warnings.iter().map(|w| w.to_string()).collect(),
    })
}

/// `POST /v1/encode`: feature points, FDP, FAPUs, §5.2 parameters, method
/// and checks of a photo pair (the decoding and encoder of the build).
pub async fn encode(
    axum::extract::State(state): axum::extract::State<Arc<AppState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    req: Request,
) -> ApiResult<Response> {
    check_upload(&state, peer)?;
    let up = read_upload(&state, req).await?;
    let opts = encode_options(&state, up.method);
    let metrics = state.metrics.clone();
    let enc = on_pool(&state, move || {
        let t = Instant::now();
        let r = encoder::encode_pair(&up.front, &up.profile, &opts);
        metrics.encode_seconds.observe(t.elapsed());
        r
    })
    .await?
    .map_err(|e| Problem::from(&e))?;
    Ok(Json(enc).into_response())
}

/// The build options of a photo model made with `method` and `texture_size`.
fn build_options(
    state: &AppState,
    method: Option<EncodeMethod>,
    size: Option<u32>,
) -> BuildOptions {
    BuildOptions {
        encode: encode_options(state, method),
        texture_size: size.unwrap_or(texture::DEFAULT_SIZE),
        ..BuildOptions::default()
    }
}

/// `POST /v1/models` with multipart photos: build, then store the model,
/// texture, encoder result and photos; `201` with the metadata (whose
/// `method` is the one asked for, reused by rebuilds), the encoder's method
/// and checks, and the warnings.
pub async fn create_from_photos(state: Arc<AppState>, req: Request) -> ApiResult<Response> {
    let Upload {
        front,
        profile,
        name,
        method,
        texture_size,
    } = read_upload(&state, req).await?;
    let generic = served(&state, BUILTIN).await?;
    let opts = build_options(&state, method, texture_size);
    let st = state.clone();
    let name = name.unwrap_or_else(|| "person".into());
    on_pool(&state, move || {
        let t = Instant::now();
        let made = from_photos(&generic.model, &front, &profile, None, &opts, &name)?;
        st.metrics.build_seconds.observe(t.elapsed());
        let mut blobs = made.blobs()?;
        blobs.push(("front.img", front.to_vec()));
        blobs.push(("profile.img", profile.to_vec()));
        let source = Provenance {
            name: &name,
            source: "photos",
            method: Some(opts.encode.method),
            texture_size: Some(opts.texture_size),
        };
        let meta = store_model(&st, &source, &made.model, &blobs)?;
        Ok(created(&meta.id, merged(&meta, made.report())))
    })
    .await?
}

/// `meta`'s JSON object with the members of `report` added.
fn merged(meta: &ModelMeta, report: Value) -> Value {
    let mut v = json!(meta);
    if let (Some(m), Value::Object(r)) = (v.as_object_mut(), report) {
        m.extend(r);
    }
    v
}

/// FDP targets from a JSON `features` value: an encoder result (with `fdp`)
/// or a plain `{ "8.3": [x, y, z], … }` map.
fn fdp_from_json(v: &Value) -> ApiResult<BTreeMap<FeatureId, Vec3>> {
    let map = v.get("fdp").unwrap_or(v);
    let raw: BTreeMap<String, [f32; 3]> = serde_json::from_value(map.clone()).map_err(|e| {
        Problem::unprocessable(format!("features: expected {{\"FDP id\": [x, y, z]}}: {e}"))
    })?;
    let mut out = BTreeMap::new();
    for (k, p) in raw {
        let id: FeatureId = k
            .parse()
            .map_err(|e| Problem::unprocessable(format!("features: {e}")))?;
        if !p.iter().all(|c| c.is_finite()) {
            return Err(Problem::unprocessable(format!(
                "features: {k} is not finite"
            )));
        }
        out.insert(id, Vec3::from_array(p));
    }
    if out.len() < 3 {
        return Err(Problem::unprocessable(
            "features: at least 3 feature points are needed",
        ));
    }
    Ok(out)
}

/// `POST /v1/models` with JSON features: personalise without a texture.
pub async fn create_from_features(
    state: Arc<AppState>,
    name: Option<String>,
    features: Value,
) -> ApiResult<Response> {
    let fdp = fdp_from_json(&features)?;
    let generic = served(&state, BUILTIN).await?;
    let st = state.clone();
    let name = name.unwrap_or_else(|| "person".into());
    on_pool(&state, move || {
        let t = Instant::now();
        let made = from_fdp(&generic.model, fdp, &name)?;
        st.metrics.build_seconds.observe(t.elapsed());
        let source = Provenance {
            name: &name,
            source: "features",
            method: None,
            texture_size: None,
        };
        let meta = store_model(&st, &source, &made.model, &made.blobs()?)?;
        Ok(created(&meta.id, merged(&meta, made.report())))
    })
    .await?
}

/// Rebuilds stored model `mid` from `body` (blocking: call on the pool).
fn rebuild(
    st: &AppState,
    generic: &FaceModel,
    mid: &ModelId,
    meta: &ModelMeta,
    body: Value,
) -> ApiResult<Made> {
    if body.get("front").is_none() && body.get("profile").is_none() {
        return from_fdp(generic, fdp_from_json(&body)?, &meta.name);
    }
    let corrections: Corrections = serde_json::from_value(body)
        .map_err(|e| Problem::unprocessable(format!("corrections: {e}")))?;
    let store = &st.models.store;
    let io = |e: crate::store::StoreError| Problem::internal(e.to_string());
    let (Some(front), Some(profile)) = (
        store.get(mid, "front.img").map_err(io)?,
        store.get(mid, "profile.img").map_err(io)?,
    ) else {
        return Err(Problem::unprocessable(
            "this model has no photos to re-encode; send {\"fdp\": …} instead",
        ));
    };
    let opts = build_options(st, meta.method, meta.texture_size);
    let fixed = ViewFeatures::from_corrections(&corrections);
    from_photos(generic, &front, &profile, Some(&fixed), &opts, &meta.name)
}

/// Replaces model `mid`'s blobs with `made` and updates its metadata.
fn replace(st: &AppState, mid: &ModelId, meta: &mut ModelMeta, made: &Made) -> ApiResult<()> {
    made.model
        .validate()
        .map_err(|e| Problem::unprocessable(format!("rebuilt model: {e}")))?;
    let store = &st.models.store;
    let io = |e: crate::store::StoreError| Problem::internal(e.to_string());
    let json = serde_json::to_vec(&made.model).map_err(|e| Problem::internal(e.to_string()))?;
    store.put(mid, "model.json", &json).map_err(io)?;
    for (key, bytes) in made.blobs()? {
        store.put(mid, key, &bytes).map_err(io)?;
    }
    meta.vertex_count = made.model.positions.len();
    meta.muscle_count = made.model.muscles.len();
    meta.has_texture = meta.has_texture || made.texture_png.is_some();
    let m = serde_json::to_vec(&meta).map_err(|e| Problem::internal(e.to_string()))?;
    store.put(mid, META_KEY, &m).map_err(io)?;
    st.models.forget(mid.as_str());
    Ok(())
}

/// `PUT /v1/models/{id}/features`: manual correction, then rebuild in place
/// with the model's method and texture size. The body is either encoder
/// corrections (`{"front": {"8.3": [x, y]}, "profile": {…}}`, photo pixels;
/// needs the model's photos) or new FDP targets (`{"fdp": {…}}`). A failed
/// or refused rebuild keeps the previous model.
pub async fn put_features(
    axum::extract::State(state): axum::extract::State<Arc<AppState>>,
    Path(id): Path<String>,
    req: Request,
) -> ApiResult<Response> {
    let mid: ModelId = id
        .parse()
        .map_err(|_| Problem::not_found(format!("no model {id:?}")))?;
    let body = read_body(&state, req.into_body()).await?;
    let v: Value = serde_json::from_slice(&body).map_err(|e| {
        Problem::bad_request(format!(
            "JSON body, line {} column {}: {e}",
            e.line(),
            e.column()
        ))
    })?;
    let generic = served(&state, BUILTIN).await?;
    let st = state.clone();
    on_pool(&state, move || -> ApiResult<Response> {
        let io = |e: crate::store::StoreError| Problem::internal(e.to_string());
        let meta_raw = st
            .models
            .store
            .get(&mid, META_KEY)
            .map_err(io)?
            .ok_or_else(|| Problem::not_found(format!("no model {mid}")))?;
        let mut meta: ModelMeta =
            serde_json::from_slice(&meta_raw).map_err(|e| Problem::internal(e.to_string()))?;
        let t = Instant::now();
        let made = rebuild(&st, &generic.model, &mid, &meta, v)?;
        st.metrics.build_seconds.observe(t.elapsed());
        replace(&st, &mid, &mut meta, &made)?;
        let mut report = made.report();
        report["meta"] = json!(meta);
        Ok(Json(report).into_response())
    })
    .await?
}
