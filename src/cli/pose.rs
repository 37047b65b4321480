//! `mimic pose`: poses a model (muscles, expression, jaw, head) and writes
//! the posed mesh as JSON (`{"vertices": [...], "triangles": [...]}`) or OBJ.
//! Vertices are in the model's own order (for Waters' model the welded order
//! of its node file, as in golden/neutral.json).

use super::CliError;
use crate::face::external::obj::write_obj;
use crate::face::FaceModel;
use crate::pose::{FaceState, Poser};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// Largest `--muscles-json` file accepted.
const MAX_MUSCLES_JSON: u64 = 1 << 20;

#[derive(Debug, clap::Args)]
pub struct PoseArgs {
    /// Model: builtin[:base|2k|8k], waters:DIR, FILE.obj (with FILE.mimic.json),
    /// or a model built by `mimic build` (DIR/model.json or DIR).
    #[arg(long, default_value = "builtin")]
    pub model: String,
    /// Contractions by muscle name, e.g. `L_Zygomatic_Major=1.0,R_Zygomatic_Major=0.8`
    /// (applied on top of --expression / --muscles-json).
    #[arg(long)]
    pub muscles: Option<String>,
    /// JSON array of contractions in model muscle order.
    #[arg(long, conflicts_with = "expression")]
    pub muscles_json: Option<PathBuf>,
    /// A named expression of the model (neutral, happiness, surprise, …).
    #[arg(long)]
    pub expression: Option<String>,
    /// Jaw value, 0.00 (closed) … 4.00 (fully open, ≈22° of mandible rotation).
    #[arg(long, allow_negative_numbers = true)]
    pub jaw: Option<f32>,
    /// Head rotation in degrees: `rx,ry[,rz]` (x nods down, y turns to the subject's left).
    #[arg(long, allow_hyphen_values = true)]
    pub head: Option<String>,
    /// Output file, `.json` or `.obj`.
    #[arg(long)]
    pub out: PathBuf,
}

/// Parses `name=value,name=value` against the model's muscle names.
pub fn parse_muscle_list(model: &FaceModel, text: &str, into: &mut [f32]) -> Result<(), CliError> {
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("--muscles: {item:?} is not name=value"))?;
        let index = model.muscle_index(name.trim()).ok_or_else(|| {
            let names: Vec<&str> = model.muscles.iter().map(|m| m.name()).collect();
            format!(
                "--muscles: no muscle {name:?}; the model has: {}",
                names.join(", ")
            )
        })?;
        let v: f32 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f32| v.is_finite())
            .ok_or_else(|| format!("--muscles: {value:?} is not a finite number"))?;
        into[index] = v;
    }
    Ok(())
}

/// Reads a JSON array of contractions (at most one per muscle).
pub fn read_muscles_json(path: &Path, muscle_count: usize) -> Result<Vec<f32>, CliError> {
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.len() > MAX_MUSCLES_JSON {
        return Err(format!("{}: larger than {MAX_MUSCLES_JSON} bytes", path.display()).into());
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let values: Vec<f32> = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}: line {}, column {}: expected a JSON array of numbers ({e})",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    if values.len() > muscle_count {
        return Err(format!(
            "{}: {} values for a model with {muscle_count} muscles",
            path.display(),
            values.len()
        )
        .into());
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(format!("{}: value {i} is not finite", path.display()).into());
    }
    Ok(values)
}

/// Parses `rx,ry[,rz]` degrees.
pub fn parse_head(text: &str) -> Result<Vec3, CliError> {
    let parts: Vec<f32> = text
        .split(',')
        .map(|s| s.trim().parse::<f32>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("--head {text:?}: expected rx,ry[,rz] in degrees"))?;
    match parts[..] {
        [x, y] => Ok(Vec3::new(x, y, 0.0)),
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("--head {text:?}: expected 2 or 3 angles").into()),
    }
}

/// The face state the arguments describe.
pub fn state_from_args(model: &FaceModel, args: &PoseArgs) -> Result<FaceState, CliError> {
    let mut state = FaceState {
        contractions: vec![0.0; model.muscles.len()],
        ..Default::default()
    };
    if let Some(name) = &args.expression {
        let e = model.expression(name).ok_or_else(|| {
            let names: Vec<&str> = model.expressions.iter().map(|e| e.name.as_str()).collect();
            format!(
                "no expression {name:?}; the model has: {}",
                names.join(", ")
            )
        })?;
        state.contractions.copy_from_slice(&e.contractions);
        state.jaw = e.jaw;
    }
    if let Some(path) = &args.muscles_json {
        let values = read_muscles_json(path, model.muscles.len())?;
        state.contractions[..values.len()].copy_from_slice(&values);
    }
    if let Some(list) = &args.muscles {
        parse_muscle_list(model, list, &mut state.contractions)?;
    }
    if let Some(jaw) = args.jaw {
        if !jaw.is_finite() {
            return Err("--jaw must be a finite number".into());
        }
        state.jaw = jaw;
    }
    if let Some(head) = &args.head {
        state.head = parse_head(head)?;
    }
    Ok(state)
}

/// `{"vertices": [[x,y,z],...], "triangles": [[a,b,c],...]}`.
pub fn pose_json(positions: &[Vec3], triangles: &[[u32; 3]]) -> String {
    let doc = serde_json::json!({
        "vertices": positions.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
        "triangles": triangles,
    });
    serde_json::to_string(&doc).expect("pose JSON serialises")
}

pub fn run(args: PoseArgs) -> Result<(), CliError> {
    let model = crate::face::source::load_model(&args.model)?;
    let state = state_from_args(&model, &args)?;
    let mut poser = Poser::new(&model);
    let posed = poser.pose(&model, &state);
    let ext = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = match ext.as_deref() {
        Some("json") => pose_json(&posed.positions, &model.triangles).into_bytes(),
        Some("obj") => {
            let mut out = Vec::new();
            let header = format!("mimic pose --model {}", args.model);
            write_obj(
                &mut out,
                &header,
                &posed.positions,
                model.uvs.as_deref(),
                Some(&posed.normals),
                &model.triangles,
            )?;
            out
        }
        _ => return Err(format!("--out {}: use a .json or .obj file", args.out.display()).into()),
    };
    std::fs::write(&args.out, bytes).map_err(|e| format!("{}: {e}", args.out.display()))?;
    Ok(())
}
