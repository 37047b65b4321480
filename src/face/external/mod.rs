//! Mimic's external model format: `NAME.obj` (geometry, see [`obj`]) plus
//! the JSON sidecar `NAME.mimic.json` (everything else: regions, landmarks,
//! muscles and their fall-off law, jaw, eyes, mirror map, expressions). The
//! format is specified in `docs/model-format.md`. [`save`] writes a model,
//! [`load`] reads one back (the sidecar must match the OBJ's vertex count).

pub mod obj;

use super::{Expression, Eye, FaceModel, FeatureId, Jaw, ModelError, Region};
use crate::files::LimitedReadError;
use crate::muscle::{FalloffLaw, Muscle};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Format tag and version written into every sidecar.
pub const FORMAT: &str = "mimic-face";
pub const VERSION: u32 = 1;
/// Largest OBJ or sidecar file accepted.
pub const MAX_FILE_BYTES: u64 = 512 << 20;

/// The sidecar's contents.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    pub format: String,
    pub version: u32,
    pub name: String,
    #[serde(default)]
    pub units: String,
    pub regions: Vec<Region>,
    pub landmarks: BTreeMap<FeatureId, u32>,
    pub falloff: FalloffLaw,
    pub muscles: Vec<Muscle>,
    pub jaw: Jaw,
    #[serde(default)]
    pub eyes: Vec<Eye>,
    #[serde(default)]
    pub mirror: Option<Vec<u32>>,
    #[serde(default)]
    pub expressions: Vec<Expression>,
}

/// Why an external model could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ExternalError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: larger than {MAX_FILE_BYTES} bytes", path.display())]
    TooLarge { path: PathBuf },
    #[error("{}: {source}", path.display())]
    Obj {
        path: PathBuf,
        source: obj::ObjError,
    },
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Json {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{}: {message}", path.display())]
    Sidecar { path: PathBuf, message: String },
    #[error("model is inconsistent: {0}")]
    Model(#[from] ModelError),
}

/// The sidecar path for an OBJ path: `face.obj` → `face.mimic.json`.
pub fn sidecar_path(obj_path: &Path) -> PathBuf {
    obj_path.with_extension("mimic.json")
}

fn read_text(path: &Path) -> Result<String, ExternalError> {
    let io = |source| ExternalError::Io {
        path: path.to_path_buf(),
        source,
    };
    let bytes = match crate::files::read_limited(path, MAX_FILE_BYTES) {
        Ok(bytes) => bytes,
        Err(LimitedReadError::Io(e)) => return Err(io(e)),
        Err(LimitedReadError::TooLarge { .. }) => {
            return Err(ExternalError::TooLarge {
                path: path.to_path_buf(),
            })
        }
    };
    String::from_utf8(bytes).map_err(|e| ExternalError::Sidecar {
        path: path.to_path_buf(),
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })
}

/// Builds a model from OBJ text and sidecar JSON text (paths only name errors).
pub fn from_parts(
    obj_text: &str,
    sidecar_text: &str,
    obj_path: &Path,
    sidecar: &Path,
) -> Result<FaceModel, ExternalError> {
    let mesh = obj::parse_obj(obj_text).map_err(|source| ExternalError::Obj {
        path: obj_path.to_path_buf(),
        source,
    })?;
    let side: Sidecar = serde_json::from_str(sidecar_text).map_err(|e| ExternalError::Json {
        path: sidecar.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    if side.format != FORMAT || side.version != VERSION {
        return Err(ExternalError::Sidecar {
            path: sidecar.to_path_buf(),
            message: format!(
                "format {:?} version {} is not {FORMAT:?} version {VERSION}",
                side.format, side.version
            ),
        });
    }
    let model = FaceModel {
        name: side.name,
        positions: mesh.positions,
        triangles: mesh.triangles,
        regions: side.regions,
        uvs: mesh.uvs,
        landmarks: side.landmarks,
        muscles: side.muscles,
        falloff: side.falloff,
        jaw: side.jaw,
        eyes: side.eyes,
        mirror: side.mirror,
        expressions: side.expressions,
        units: side.units,
    };
    model.validate()?;
    Ok(model)
}

/// Loads `path` (an `.obj`) and its sidecar.
pub fn load(path: &Path) -> Result<FaceModel, ExternalError> {
    let side = sidecar_path(path);
    from_parts(&read_text(path)?, &read_text(&side)?, path, &side)
}

/// The sidecar of a model.
pub fn sidecar_of(model: &FaceModel) -> Sidecar {
    Sidecar {
        format: FORMAT.into(),
        version: VERSION,
        name: model.name.clone(),
        units: model.units.clone(),
        regions: model.regions.clone(),
        landmarks: model.landmarks.clone(),
        falloff: model.falloff,
        muscles: model.muscles.clone(),
        jaw: model.jaw.clone(),
        eyes: model.eyes.clone(),
        mirror: model.mirror.clone(),
        expressions: model.expressions.clone(),
    }
}

/// OBJ text of a model's neutral mesh (with its UVs when it has them).
pub fn obj_text(model: &FaceModel) -> String {
    let mut out = Vec::new();
    let header = format!(
        "Mimic face model {:?} ({} vertices, {} triangles); sidecar: .mimic.json",
        model.name,
        model.positions.len(),
        model.triangles.len()
    );
    obj::write_obj(
        &mut out,
        &header,
        &model.positions,
        model.uvs.as_deref(),
        None,
        &model.triangles,
    )
    .expect("writing to memory cannot fail");
    String::from_utf8(out).expect("OBJ text is ASCII")
}

/// Writes `path` (`.obj`) and its sidecar.
pub fn save(model: &FaceModel, path: &Path) -> Result<(), ExternalError> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| ExternalError::Io { path: p, source }
    };
    std::fs::write(path, obj_text(model)).map_err(io(path))?;
    let side = sidecar_path(path);
    let json = serde_json::to_string_pretty(&sidecar_of(model)).expect("sidecar serialises");
    std::fs::write(&side, json).map_err(io(&side))?;
    Ok(())
}

#[cfg(test)]
mod tests;
