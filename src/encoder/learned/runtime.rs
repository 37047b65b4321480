//! The two embedded ONNX models and their tract plans: each is parsed,
//! typed and optimised once per process (a `OnceLock`, load failures cached
//! too) and then run single-threaded from any thread. Outputs are looked up
//! by name and their sizes checked. No pre- or post-processing here.

use std::sync::{Arc, OnceLock};

use tract_onnx::prelude::*;

use super::LearnedError;

/// One embedded model: its bytes, input shape, named outputs (name, values)
/// and, once loaded, its plan.
pub(super) struct Spec {
    pub name: &'static str,
    bytes: &'static [u8],
    input: [usize; 4],
    outputs: [(&'static str, usize); 2],
    plan: OnceLock<Result<Loaded, LearnedError>>,
}

/// BlazeFace short range: 1×128×128×3 in −1..1 → box/key-point regressors, logits.
pub(super) static DETECTOR: Spec = Spec {
    name: "BlazeFace detector",
    bytes: include_bytes!("../../../models/face_detection_short_range.onnx"),
    input: [1, 128, 128, 3],
    outputs: [("regressors", 896 * 16), ("classificators", 896)],
    plan: OnceLock::new(),
};

/// Face Mesh: 1×192×192×3 in 0..1 → 468 × (x, y, z) crop pixels, presence logit.
pub(super) static MESH: Spec = Spec {
    name: "Face Mesh",
    bytes: include_bytes!("../../../models/face_landmark.onnx"),
    input: [1, 192, 192, 3],
    outputs: [("conv2d_21", 468 * 3), ("conv2d_31", 1)],
    plan: OnceLock::new(),
};

/// An optimised plan and, for each of the spec's outputs, its index among the
/// plan's outputs.
struct Loaded {
    plan: Arc<TypedRunnableModel>,
    order: [usize; 2],
}

fn load(spec: &Spec) -> Result<Loaded, LearnedError> {
    let fail = |e: TractError| LearnedError::ModelLoad {
        model: spec.name,
        message: format!("{e:#}"),
    };
    let model = tract_onnx::onnx()
        .model_for_read(&mut &spec.bytes[..])
        .map_err(fail)?
        .with_input_fact(0, f32::fact(spec.input).into())
        .map_err(fail)?;
    let outlets = model.output_outlets().map_err(fail)?.to_vec();
    let label = |o: OutletId| {
        model
            .outlet_label(o)
            .unwrap_or(&model.node(o.node).name)
            .to_string()
    };
    let labels: Vec<String> = outlets.iter().map(|&o| label(o)).collect();
    let mut order = [0; 2];
    for (slot, (name, _)) in order.iter_mut().zip(spec.outputs) {
        *slot = labels
            .iter()
            .position(|l| l == name)
            .ok_or_else(|| LearnedError::ModelLoad {
                model: spec.name,
                message: format!("no output named {name} (outputs: {labels:?})"),
            })?;
    }
    let plan = model
        .into_optimized()
        .map_err(fail)?
        .into_runnable()
        .map_err(fail)?;
    Ok(Loaded { plan, order })
}

fn loaded(spec: &'static Spec) -> Result<&'static Loaded, LearnedError> {
    spec.plan
        .get_or_init(|| load(spec))
        .as_ref()
        .map_err(Clone::clone)
}

/// Parses and optimises `spec`'s model now unless it already is.
pub(super) fn prepare(spec: &'static Spec) -> Result<(), LearnedError> {
    loaded(spec).map(|_| ())
}

/// Runs `spec`'s model on `input` (NHWC, the spec's shape) and returns its
/// outputs in the spec's order, each checked for its number of values.
pub(super) fn run(spec: &'static Spec, input: &[f32]) -> Result<[Vec<f32>; 2], LearnedError> {
    let model = loaded(spec)?;
    let fail = |e: TractError| LearnedError::Inference {
        model: spec.name,
        message: format!("{e:#}"),
    };
    let tensor = Tensor::from_shape(&spec.input, input).map_err(fail)?;
    let outputs = model.plan.run(tvec!(tensor.into())).map_err(fail)?;
    let take = |k: usize| -> Result<Vec<f32>, LearnedError> {
        let (name, expected) = spec.outputs[k];
        let values = outputs
            .get(model.order[k])
            .ok_or(LearnedError::OutputShape {
                model: spec.name,
                output: name,
                expected,
                got: 0,
            })?
            .to_plain_array_view::<f32>()
            .map_err(fail)?;
        if values.len() != expected {
            return Err(LearnedError::OutputShape {
                model: spec.name,
                output: name,
                expected,
                got: values.len(),
            });
        }
        Ok(values.iter().copied().collect())
    };
    Ok([take(0)?, take(1)?])
}
