//! Resolving a model spec from the command line (`builtin[:lod]`,
//! `waters:DIR`, `FILE.obj`, or a model built by `mimic build`: its
//! `model.json` or its output directory) to a loaded [`FaceModel`], and
//! finding a built model's `texture.png`. Every CLI that takes `--model` goes
//! through [`load_model`]; the server reads its stored `model.json` with
//! [`model_from_json`]. Decoding the texture is the renderer's job.

use super::FaceModel;
use std::path::{Path, PathBuf};

/// Largest `model.json` read (bytes).
pub const MAX_MODEL_JSON_BYTES: u64 = 256 << 20;

/// Why a model spec could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadModelError {
    #[error("model spec {0:?}: expected builtin[:base|2k|8k], waters:DIR, FILE.obj, a built model's model.json or its directory")]
    Spec(String),
    #[error("built model {path}: {reason}")]
    Built { path: PathBuf, reason: String },
    #[error("model spec {spec:?}: {source}")]
    Lod {
        spec: String,
        source: super::generic::ParseLodError,
    },
    #[error("Waters model: {0}")]
    Waters(#[from] super::waters::WatersError),
    #[error("external model: {0}")]
    External(#[from] super::external::ExternalError),
}

/// Loads the model a spec names.
pub fn load_model(spec: &str) -> Result<FaceModel, LoadModelError> {
    let spec = spec.trim();
    if spec == "builtin" {
        return Ok(super::generic::builtin(super::generic::Lod::default()));
    }
    if let Some(lod) = spec.strip_prefix("builtin:") {
        let lod = lod.parse().map_err(|source| LoadModelError::Lod {
            spec: spec.to_string(),
            source,
        })?;
        return Ok(super::generic::builtin(lod));
    }
    if let Some(dir) = spec.strip_prefix("waters:") {
        return Ok(super::waters::load(Path::new(dir))?);
    }
    let path = Path::new(spec);
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
    {
        return Ok(super::external::load(path)?);
    }
    if let Some(json) = built_model_json(path) {
        return load_built(&json);
    }
    Err(LoadModelError::Spec(spec.to_string()))
}

/// The `model.json` a spec names: a `.json` path, or a directory's
/// `model.json`.
fn built_model_json(path: &Path) -> Option<PathBuf> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        Some(path.to_path_buf())
    } else if path.is_dir() {
        Some(path.join("model.json"))
    } else {
        None
    }
}

/// Loads a built model's `model.json` (as `mimic build` or the server's store
/// writes it).
pub fn load_built(path: &Path) -> Result<FaceModel, LoadModelError> {
    let bad = |reason: String| LoadModelError::Built {
        path: path.to_path_buf(),
        reason,
    };
    let size = std::fs::metadata(path)
        .map_err(|e| bad(e.to_string()))?
        .len();
    if size > MAX_MODEL_JSON_BYTES {
        return Err(bad(format!(
            "{size} bytes, more than the {MAX_MODEL_JSON_BYTES}-byte limit"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
    let model = model_from_json(&bytes).map_err(bad)?;
    model.validate().map_err(|e| bad(e.to_string()))?;
    Ok(model)
}

/// A model from a `model.json`: `mimic build`'s document (the model under
/// `"model"`) or the bare [`FaceModel`] the server stores. Not validated.
pub fn model_from_json(bytes: &[u8]) -> Result<FaceModel, String> {
    let mut doc: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| e.to_string())?;
    let inner = match doc.get_mut("model") {
        Some(m) if m.is_object() => m.take(),
        _ => doc,
    };
    serde_json::from_value(inner).map_err(|e| e.to_string())
}

/// The `texture.png` beside a built model a spec names, if there is one.
pub fn built_texture(spec: &str) -> Option<PathBuf> {
    let json = built_model_json(Path::new(spec.trim()))?;
    let texture = json.with_file_name("texture.png");
    texture.is_file().then_some(texture)
}
