//! BlazeFace short-range face detection: the 896 SSD anchors, decoding of the
//! regressors (box and six key points as offsets / 128 from the anchor
//! centre), the sigmoid score threshold, weighted non-maximum suppression and
//! the mapping from the letterbox square back to photo pixels. The letterbox
//! itself is in `letterbox.rs`, the model call in `runtime.rs`; no landmarks here.

use image::RgbImage;

use super::letterbox::{letterbox, Placement};
use super::{runtime, FaceDetection, LearnedError};

/// Side of the detector's input square.
pub(super) const INPUT: usize = 128;
/// Number of anchors (and of regressor rows).
pub(super) const ANCHORS: usize = 896;
/// Minimum sigmoid score of a raw detection.
const SCORE: f32 = 0.5;
/// Boxes overlapping more than this are merged.
const NMS_IOU: f32 = 0.3;

/// Anchor centres in 0..1 of the input square: SSD layers with strides 8, 16,
/// 16, 16, two anchors per cell and layer, layers of equal stride sharing one
/// feature map (so 16²·2 + 8²·6 = 896). Sizes are fixed (1), so only centres.
pub(super) fn anchors() -> Vec<[f32; 2]> {
    let strides = [8usize, 16, 16, 16];
    let mut out = Vec::with_capacity(ANCHORS);
    let mut i = 0;
    while i < strides.len() {
        let mut j = i;
        while j < strides.len() && strides[j] == strides[i] {
            j += 1;
        }
        let per_cell = 2 * (j - i);
        let fm = INPUT.div_ceil(strides[i]);
        for y in 0..fm {
            for x in 0..fm {
                let c = [(x as f32 + 0.5) / fm as f32, (y as f32 + 0.5) / fm as f32];
                out.extend(std::iter::repeat_n(c, per_cell));
            }
        }
        i = j;
    }
    out
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x.clamp(-100.0, 100.0)).exp())
}

/// Raw decoded detections (0..1 square coordinates) with score > 0.5, best first.
pub(super) fn decode(
    regressors: &[f32],
    logits: &[f32],
    anchors: &[[f32; 2]],
) -> Vec<FaceDetection> {
    let mut out: Vec<FaceDetection> = anchors
        .iter()
        .zip(regressors.chunks_exact(16))
        .zip(logits)
        .filter_map(|((a, r), &logit)| {
            let score = sigmoid(logit);
            if score <= SCORE {
                return None;
            }
            let at = |k: usize| [a[0] + r[2 * k] / 128.0, a[1] + r[2 * k + 1] / 128.0];
            let mut keypoints = [[0.0; 2]; 6];
            for (j, kp) in keypoints.iter_mut().enumerate() {
                *kp = at(j + 2);
            }
            Some(FaceDetection {
                score,
                center: at(0),
                size: [r[2] / 128.0, r[3] / 128.0],
                keypoints,
            })
        })
        .collect();
    out.sort_by(|a, b| b.score.total_cmp(&a.score));
    out
}

fn iou(a: &FaceDetection, b: &FaceDetection) -> f32 {
    let lo = |d: &FaceDetection, k: usize| d.center[k] - d.size[k] / 2.0;
    let hi = |d: &FaceDetection, k: usize| d.center[k] + d.size[k] / 2.0;
    let overlap = |k| (hi(a, k).min(hi(b, k)) - lo(a, k).max(lo(b, k))).max(0.0);
    let inter = overlap(0) * overlap(1);
    inter / (a.size[0] * a.size[1] + b.size[0] * b.size[1] - inter + 1e-9)
}

/// Weighted NMS over detections sorted best first: each unused detection
/// gathers every later unused one overlapping it by IoU > 0.3; the group
/// becomes one detection with its best score and the score-weighted mean of
/// the centres, sizes and key points.
pub(super) fn weighted_nms(sorted: &[FaceDetection]) -> Vec<FaceDetection> {
    let mut used = vec![false; sorted.len()];
    let mut out = Vec::new();
    for (i, d) in sorted.iter().enumerate() {
        if used[i] {
            continue;
        }
        let group: Vec<usize> = (i..sorted.len())
            .filter(|&j| !used[j] && iou(d, &sorted[j]) > NMS_IOU)
            .collect();
        let total: f32 = group.iter().map(|&j| sorted[j].score).sum();
        let mean = |f: &dyn Fn(&FaceDetection) -> f32| {
            group
                .iter()
                .map(|&j| sorted[j].score * f(&sorted[j]))
                .sum::<f32>()
                / total
        };
        let mut merged = d.clone();
        for k in 0..2 {
            merged.center[k] = mean(&|q| q.center[k]);
            merged.size[k] = mean(&|q| q.size[k]);
            for m in 0..6 {
                merged.keypoints[m][k] = mean(&|q| q.keypoints[m][k]);
            }
        }
        for &j in &group {
            used[j] = true;
        }
        // A degenerate (zero-area) box overlaps nothing, itself included.
        used[i] = true;
        if !group.is_empty() {
            out.push(merged);
        }
    }
    out
}

/// Square (0..1) coordinates → photo pixels.
fn to_photo(d: &FaceDetection, place: &Placement) -> FaceDetection {
    let s = place.side as f32;
    let mut keypoints = d.keypoints;
    for kp in &mut keypoints {
        *kp = place.to_photo(*kp);
    }
    FaceDetection {
        score: d.score,
        center: place.to_photo(d.center),
        size: [d.size[0] * s, d.size[1] * s],
        keypoints,
    }
}

/// Every face BlazeFace finds in `photo`, best first, in photo pixels.
pub(super) fn detect(photo: &RgbImage) -> Result<Vec<FaceDetection>, LearnedError> {
    let (square, place) = letterbox(photo, INPUT);
    let input: Vec<f32> = square.iter().map(|&v| v as f32 / 127.5 - 1.0).collect();
    let [regressors, logits] = runtime::run(&runtime::DETECTOR, &input)?;
    let raw = decode(&regressors, &logits, &anchors());
    Ok(weighted_nms(&raw)
        .iter()
        .map(|d| to_photo(d, &place))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(score: f32, cx: f32, cy: f32, side: f32) -> FaceDetection {
        FaceDetection {
            score,
            center: [cx, cy],
            size: [side, side],
            keypoints: [[cx, cy]; 6],
        }
    }

    #[test]
    fn anchors_are_896_from_the_fine_grid_to_the_coarse_one() {
        let a = anchors();
        assert_eq!(a.len(), ANCHORS);
        assert_eq!(a[0], [0.5 / 16.0, 0.5 / 16.0]);
        assert_eq!(a[1], a[0]);
        assert_eq!(a[2], [1.5 / 16.0, 0.5 / 16.0]);
        assert_eq!(a[511], [15.5 / 16.0, 15.5 / 16.0]);
        assert_eq!(a[512], [0.5 / 8.0, 0.5 / 8.0]);
        assert_eq!(a[517], a[512]);
        assert_eq!(a[518], [1.5 / 8.0, 0.5 / 8.0]);
        assert_eq!(a[895], [7.5 / 8.0, 7.5 / 8.0]);
    }

    #[test]
    fn decode_adds_offsets_over_128_to_the_anchor_and_thresholds() {
        let a = anchors();
        let mut reg = vec![0.0; ANCHORS * 16];
        let mut logits = vec![-5.0; ANCHORS];
        // Anchor 895 (centre 0.9375, 0.9375): box 12.8 px right, 32 × 64 px.
        reg[895 * 16..895 * 16 + 6].copy_from_slice(&[12.8, -6.4, 32.0, 64.0, 0.0, 12.8]);
        logits[895] = 2.0;
        logits[0] = 0.0; // sigmoid exactly 0.5: not above the threshold
        let d = decode(&reg, &logits, &a);
        assert_eq!(d.len(), 1);
        let d = &d[0];
        assert!((d.score - sigmoid(2.0)).abs() < 1e-6);
        assert!((d.center[0] - 1.0375).abs() < 1e-6);
        assert!((d.center[1] - 0.8875).abs() < 1e-6);
        assert_eq!(d.size, [0.25, 0.5]);
        assert!((d.keypoints[0][0] - 0.9375).abs() < 1e-6);
        assert!((d.keypoints[0][1] - 1.0375).abs() < 1e-6);
        assert_eq!(d.keypoints[5], [0.9375, 0.9375]);
    }

    #[test]
    fn nms_merges_overlapping_boxes_and_keeps_distant_ones() {
        let sorted = [
            boxed(0.9, 0.30, 0.30, 0.2),
            boxed(0.8, 0.70, 0.70, 0.2),
            boxed(0.6, 0.32, 0.30, 0.2), // IoU with the first ≈ 0.82
        ];
        let out = weighted_nms(&sorted);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].score, 0.9);
        let cx = (0.9 * 0.30 + 0.6 * 0.32) / 1.5;
        assert!((out[0].center[0] - cx).abs() < 1e-6);
        assert!((out[0].keypoints[3][0] - cx).abs() < 1e-6);
        assert_eq!(out[1].center, [0.70, 0.70]);
        assert_eq!(out[1].score, 0.8);
    }

    #[test]
    fn nms_keeps_boxes_overlapping_at_most_the_threshold() {
        // Side 0.2, shifted by 0.12: IoU = 0.08 / 0.32 = 0.25.
        let sorted = [boxed(0.9, 0.3, 0.3, 0.2), boxed(0.8, 0.42, 0.3, 0.2)];
        assert!((iou(&sorted[0], &sorted[1]) - 0.25).abs() < 1e-5);
        assert_eq!(weighted_nms(&sorted).len(), 2);
    }

    #[test]
    fn photo_coordinates_undo_the_letterbox() {
        let place = Placement {
            side: 1000,
            offset: [0, 200],
        };
        let d = to_photo(&boxed(0.9, 0.5, 0.5, 0.1), &place);
        assert_eq!(d.center, [500.0, 300.0]);
        assert_eq!(d.size, [100.0, 100.0]);
        assert_eq!(d.keypoints[0], [500.0, 300.0]);
    }
}
