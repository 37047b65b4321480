//! The models a server can show: the built-in face and models in the store,
//! loaded on demand and cached, each with what streaming needs precomputed
//! (quantisation box, model-init message, texture).
//!
//! Stored layout per model (see `store`): `model.json` (the [`FaceModel`] as
//! JSON), optional `texture.png`, `features.json` (the encoder result),
//! `front.img`, `profile.img` (the uploaded photos as sent), and `meta.json`
//! written last. Building models is `build`'s job.

use crate::anim::FapRig;
use crate::face::FaceModel;
use crate::render::texture::Texture;
use crate::store::{ModelId, Store, StoreError};
use bytes::Bytes;
use mimic_proto::quant::QuantBox;
use mimic_proto::ModelInit;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Margin of the quantisation box beyond the neutral mesh (PROTOCOL.md §5).
pub const QUANT_MARGIN: f32 = 0.5;
/// Most stored models kept in memory.
const CACHE_SIZE: usize = 32;

/// Id of the built-in face.
pub const BUILTIN: &str = "builtin";

/// What `meta.json` holds.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ModelMeta {
    pub id: String,
    pub name: String,
    /// `photos`, `features` or `model`.
    pub source: String,
    /// Seconds since the Unix epoch.
    pub created: u64,
    pub has_texture: bool,
    pub vertex_count: usize,
    pub muscle_count: usize,
    /// The encoder method of a photo build; a rebuild uses the same one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<crate::encoder::EncodeMethod>,
    /// The texture side of a photo build; a rebuild uses the same one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub texture_size: Option<u32>,
}

/// A model ready to stream and render.
pub struct ServedModel {
    pub id: String,
    pub model: Arc<FaceModel>,
    pub qbox: QuantBox,
    pub init: ModelInit,
    pub texture_png: Option<Bytes>,
    pub texture: Option<Arc<Texture>>,
    fap_rig: OnceLock<Result<Arc<FapRig>, String>>,
}

impl ServedModel {
    /// The model's FAP rig (built on first use; an error if the model lacks
    /// the feature points FAPs need).
    pub fn fap_rig(&self) -> Result<Arc<FapRig>, String> {
        self.fap_rig
            .get_or_init(|| {
                FapRig::new(&self.model)
                    .map(Arc::new)
                    .map_err(|e| e.to_string())
            })
            .clone()
    }

    /// Precomputes streaming data for `model`; `texture_png` is decoded once.
    pub fn new(
        id: &str,
        model: FaceModel,
        texture_png: Option<Vec<u8>>,
    ) -> Result<ServedModel, String> {
        model.validate().map_err(|e| format!("model {id}: {e}"))?;
        let qbox = QuantBox::around(model.positions.iter().map(|p| p.to_array()), QUANT_MARGIN);
        let texture = match &texture_png {
            Some(png) => {
                let img =
                    image::load_from_memory(png).map_err(|e| format!("texture of {id}: {e}"))?;
                Some(Arc::new(
                    Texture::from_image(&img.to_rgba8())
                        .map_err(|e| format!("texture of {id}: {e}"))?,
                ))
            }
            None => None,
        };
        let uvs = match &model.uvs {
            Some(uv) => uv.clone(),
            None => {
                let mut out = Vec::new();
                crate::render::texture::default_uvs(&model.positions, &mut out);
                out
            }
        };
        let init = ModelInit {
            model: id.to_owned(),
            vertex_count: model.positions.len() as u32,
            triangles: model.triangles.iter().flatten().copied().collect(),
            uvs: Some(uvs.iter().flat_map(|v| [v.x, v.y]).collect()),
            texture_url: texture
                .as_ref()
                .map(|_| format!("/v1/models/{id}/texture.png")),
            muscles: model.muscles.iter().map(|m| m.name().to_owned()).collect(),
            expressions: model.expressions.iter().map(|e| e.name.clone()).collect(),
            quant_min: qbox.min,
            quant_max: qbox.max,
        };
        Ok(ServedModel {
            id: id.to_owned(),
            model: Arc::new(model),
            qbox,
            init,
            texture_png: texture_png.map(Bytes::from),
            texture,
            fap_rig: OnceLock::new(),
        })
    }
}

/// Why a model could not be provided.
#[derive(Debug, thiserror::Error)]
pub enum ModelLookupError {
    #[error("no model {0:?}")]
    NotFound(String),
    #[error("the built-in model is not available: {0}")]
    Builtin(String),
    #[error("stored model {0} is damaged: {1}")]
    Damaged(String, String),
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// The built-in model plus a cache of stored models.
pub struct Models {
    builtin_spec: String,
    builtin: OnceLock<Result<Arc<ServedModel>, String>>,
    pub store: Arc<dyn Store>,
    cache: Mutex<HashMap<String, Arc<ServedModel>>>,
}

impl Models {
    /// `builtin_spec` is a `face::source::load_model` spec (`builtin`, `waters:DIR`, …).
    pub fn new(builtin_spec: &str, store: Arc<dyn Store>) -> Models {
        Models {
            builtin_spec: builtin_spec.to_owned(),
            builtin: OnceLock::new(),
            store,
            cache: Mutex::new(HashMap::new()),
        }
    }

    /// The built-in model, loaded on first use.
    pub fn builtin(&self) -> Result<Arc<ServedModel>, ModelLookupError> {
        self.builtin
            .get_or_init(|| {
                let model = crate::face::source::load_model(&self.builtin_spec)
                    .map_err(|e| e.to_string())?;
                ServedModel::new(BUILTIN, model, None).map(Arc::new)
            })
            .clone()
            .map_err(ModelLookupError::Builtin)
    }

    /// A model by id (`builtin` or a stored id). Blocking I/O: call from a worker.
    pub fn get(&self, id: &str) -> Result<Arc<ServedModel>, ModelLookupError> {
        if id == BUILTIN {
            return self.builtin();
        }
        let not_found = || ModelLookupError::NotFound(id.to_owned());
        let mid: ModelId = id.parse().map_err(|_| not_found())?;
        if let Some(m) = self.cache.lock().ok().and_then(|c| c.get(id).cloned()) {
            return Ok(m);
        }
        let json = self.store.get(&mid, "model.json")?.ok_or_else(not_found)?;
        let model = crate::face::source::model_from_json(&json)
            .map_err(|e| ModelLookupError::Damaged(id.to_owned(), e))?;
        let texture = self.store.get(&mid, "texture.png")?;
        let served = Arc::new(
            ServedModel::new(id, model, texture)
                .map_err(|e| ModelLookupError::Damaged(id.to_owned(), e))?,
        );
        if let Ok(mut c) = self.cache.lock() {
            if c.len() >= CACHE_SIZE {
                c.clear();
            }
            c.insert(id.to_owned(), served.clone());
        }
        Ok(served)
    }

    /// Drops a stored model from the cache (after an update or deletion).
    pub fn forget(&self, id: &str) {
        if let Ok(mut c) = self.cache.lock() {
            c.remove(id);
        }
    }
}
