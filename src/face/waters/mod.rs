//! Waters' original geoface model as an external model: reads `faceline.dat`,
//! `index.dat`, `muscle.dat` and, when present, `expression-macros.dat` from a
//! directory and builds a [`FaceModel`] the engine poses exactly as the C does.
//!
//! Vertex order is the golden files' welded order: the half-face nodes in
//! `faceline.dat` order, then the mirror (x negated) of every node not on the
//! midline (x = 0), in node order. Triangles are the C's polygons in the C's
//! order (each row's triangles, each followed by its mirror; duplicated rows
//! kept), stored counter-clockwise from outside, i.e. `[c0, c2, c1]` of the
//! C's clockwise corners. Regions, landmarks, jaw and eyes are derived from
//! the mesh's holes by [`rig`] (Waters' files carry none of them).

pub mod parse;
pub mod rig;

use super::{Expression, FaceModel, ModelError};
use crate::files::LimitedReadError;
use crate::muscle::{FalloffLaw, LinearMuscle, Muscle};
use glam::Vec3;
use parse::{IndexRow, ParseError};
use std::path::{Path, PathBuf};

/// Largest data file accepted (the originals are under 10 kB).
pub const MAX_FILE_BYTES: u64 = 32 << 20;

/// Why Waters' model could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum WatersError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: file is larger than {MAX_FILE_BYTES} bytes", path.display())]
    TooLarge { path: PathBuf },
    #[error("{}: {source}", path.display())]
    Parse { path: PathBuf, source: ParseError },
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    #[error("the loaded model is inconsistent: {0}")]
    Model(#[from] ModelError),
}

/// The parsed contents of a geoface data directory.
#[derive(Clone, Debug)]
pub struct WatersData {
    pub nodes: Vec<Vec3>,
    pub rows: Vec<IndexRow>,
    pub muscles: Vec<parse::MuscleRecord>,
    pub expressions: Vec<(String, Vec<f32>)>,
}

fn read(path: &Path) -> Result<String, WatersError> {
    let io = |source| WatersError::Io {
        path: path.to_path_buf(),
        source,
    };
    let bytes = match crate::files::read_limited(path, MAX_FILE_BYTES) {
        Ok(bytes) => bytes,
        Err(LimitedReadError::Io(e)) => return Err(io(e)),
        Err(LimitedReadError::TooLarge { .. }) => {
            return Err(WatersError::TooLarge {
                path: path.to_path_buf(),
            })
        }
    };
    String::from_utf8(bytes).map_err(|e| WatersError::Invalid {
        path: path.to_path_buf(),
        message: format!(
            "not text (invalid UTF-8 at byte {})",
            e.utf8_error().valid_up_to()
        ),
    })
}

fn parsed<T>(path: &Path, r: Result<T, ParseError>) -> Result<T, WatersError> {
    r.map_err(|source| WatersError::Parse {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a geoface directory: `faceline.dat`, `index.dat`, `muscle.dat`, and
/// `expression-macros.dat` if it exists.
pub fn read_dir(dir: &Path) -> Result<WatersData, WatersError> {
    let macros = dir.join("expression-macros.dat");
    read_files(
        &dir.join("faceline.dat"),
        &dir.join("index.dat"),
        &dir.join("muscle.dat"),
        macros.exists().then_some(macros.as_path()),
    )
}

/// Reads the four files from explicit paths (expressions optional).
pub fn read_files(
    faceline: &Path,
    index: &Path,
    muscle: &Path,
    expressions: Option<&Path>,
) -> Result<WatersData, WatersError> {
    let nodes = parsed(faceline, parse::parse_faceline(&read(faceline)?))?;
    let rows = parsed(index, parse::parse_index(&read(index)?, nodes.len()))?;
    let muscles = parsed(muscle, parse::parse_muscles(&read(muscle)?))?;
    let expressions = match expressions {
        Some(p) => parsed(p, parse::parse_expression_macros(&read(p)?, muscles.len()))?,
        None => Vec::new(),
    };
    for (i, m) in muscles.iter().enumerate() {
        if !(m.fall_end >= m.fall_start && m.fall_start >= 0.0) {
            return Err(WatersError::Invalid {
                path: muscle.to_path_buf(),
                message: format!("muscle {} ({}): needs 0 <= fs <= fe", i + 1, m.name),
            });
        }
    }
    Ok(WatersData {
        nodes,
        rows,
        muscles,
        expressions,
    })
}

/// Loads Waters' model from a directory (see the module doc).
pub fn load(dir: &Path) -> Result<FaceModel, WatersError> {
    build(&read_dir(dir)?, dir)
}

/// Welded vertex layout: half nodes, then mirrors of non-midline nodes.
pub struct Welding {
    pub positions: Vec<Vec3>,
    /// Welded index of each node's mirror image (itself on the midline).
    pub mirror_of_node: Vec<u32>,
    /// Mirror map over all welded vertices.
    pub mirror: Vec<u32>,
}

/// Welds the half face and its mirror image, sharing midline nodes.
pub fn weld(nodes: &[Vec3]) -> Welding {
    let mut positions = nodes.to_vec();
    let mut mirror_of_node = Vec::with_capacity(nodes.len());
    for (i, p) in nodes.iter().enumerate() {
        if p.x == 0.0 {
            mirror_of_node.push(i as u32);
        } else {
            mirror_of_node.push(positions.len() as u32);
            positions.push(Vec3::new(-p.x, p.y, p.z));
        }
    }
    let mut mirror: Vec<u32> = (0..positions.len() as u32).collect();
    for (i, &m) in mirror_of_node.iter().enumerate() {
        mirror[i] = m;
        mirror[m as usize] = i as u32;
    }
    Welding {
        positions,
        mirror_of_node,
        mirror,
    }
}

/// The C's polygon list over welded vertices, in the C's clockwise corner
/// order: every half triangle followed by its mirror `(p1′, p0′, p2′)`.
pub fn c_polygons(rows: &[IndexRow], mirror_of_node: &[u32]) -> Vec<[u32; 3]> {
    let mut out = Vec::with_capacity(rows.len() * 4);
    let mut push = |t: [u32; 3]| {
        out.push(t);
        let m = |i: u32| mirror_of_node[i as usize];
        out.push([m(t[1]), m(t[0]), m(t[2])]);
    };
    for row in rows {
        match *row {
            IndexRow::Triangle(t) => push(t),
            IndexRow::Quad([a, b, c, d]) => {
                push([a, b, c]);
                push([a, c, d]);
            }
        }
    }
    out
}

/// Builds the face model from parsed data (`source` names it in errors).
pub fn build(data: &WatersData, source: &Path) -> Result<FaceModel, WatersError> {
    let welding = weld(&data.nodes);
    let triangles: Vec<[u32; 3]> = c_polygons(&data.rows, &welding.mirror_of_node)
        .into_iter()
        .map(|[a, b, c]| [a, c, b])
        .collect();
    if triangles.is_empty() {
        return Err(WatersError::Invalid {
            path: source.join("index.dat"),
            message: "no polygons".into(),
        });
    }
    let muscles: Vec<Muscle> = data
        .muscles
        .iter()
        .map(|m| {
            Muscle::Linear(LinearMuscle {
                name: m.name.clone(),
                head: m.head,
                tail: m.tail,
                fall_start: m.fall_start,
                fall_end: m.fall_end,
                zone_deg: m.zone_deg,
                spring_k: 1.0,
            })
        })
        .collect();
    let mut expressions = vec![Expression {
        name: "neutral".into(),
        contractions: vec![0.0; muscles.len()],
        jaw: 0.0,
    }];
    expressions.extend(data.expressions.iter().map(|(name, values)| Expression {
        name: name.to_ascii_lowercase(),
        contractions: values.clone(),
        jaw: 0.0,
    }));
    let rig = rig::derive(&welding.positions, &triangles);
    let model = FaceModel {
        name: "waters".into(),
        positions: welding.positions,
        triangles,
        regions: rig.regions,
        uvs: None,
        landmarks: rig.landmarks,
        muscles,
        falloff: FalloffLaw::Geoface,
        jaw: rig.jaw,
        eyes: rig.eyes,
        mirror: Some(welding.mirror),
        expressions,
        units: "geoface units (face 16.2 tall)".into(),
    };
    model.validate()?;
    Ok(model)
}

#[cfg(test)]
mod tests;
