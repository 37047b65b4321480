//! Criterion benchmarks of the animation path: reading a 108-frame FAP file
//! (generated here in the Xface layout), resolving one FAP frame on the
//! built-in face's rig, and a full frame (resolve + pose + displacements +
//! normals). Results go in BENCHMARKS.md, "Animation".

use criterion::{criterion_group, criterion_main, Criterion};
use mimic::anim::clip::ClipSample;
use mimic::anim::fapfile::{parse_fap, write_fap, FapFile, FapFileFrame, Timing};
use mimic::anim::FapRig;
use mimic::cli::play::pose_frame;
use mimic::face::generic::{builtin, Lod};
use mimic::pose::{PosedFace, Poser};
use mimic_proto::fap::FapFrame;
use std::hint::black_box;

/// A joy-like clip: 42 low-level FAPs per frame, 108 frames at 25 fps.
fn clip() -> FapFile {
    let faps: Vec<u8> = (3..=26).chain(39..=42).chain(48..=61).collect();
    let frames = (0..108u32)
        .map(|i| {
            let t = i as f32 / 107.0;
            let s = (t * std::f32::consts::PI).sin();
            FapFileFrame {
                number: i,
                fap: FapFrame {
                    values: faps
                        .iter()
                        .map(|&n| (n, (s * 150.0 * (n as f32 % 7.0 - 3.0)).round()))
                        .collect(),
                    ..FapFrame::default()
                },
            }
        })
        .collect();
    FapFile {
        version: Some("2.1".into()),
        name: Some("bench".into()),
        fps: 25.0,
        declared_frames: Some(108),
        chunk: None,
        frames,
        timing: Timing::FrameNumbers,
        warnings: Vec::new(),
    }
}

fn benches(c: &mut Criterion) {
    let file = clip();
    let text = write_fap(&file);
    c.bench_function("anim/parse_fap_108_frames", |b| {
        b.iter(|| parse_fap(black_box(&text)).unwrap())
    });
    let model = builtin(Lod::Base);
    let rig = FapRig::new(&model).unwrap();
    let frame = file.frames[54].fap.clone();
    c.bench_function("anim/fap_rig_apply_builtin_base", |b| {
        b.iter(|| rig.apply(black_box(&frame)))
    });
    c.bench_function("anim/fap_rig_new_builtin_base", |b| {
        b.iter(|| FapRig::new(black_box(&model)).unwrap())
    });
    let mut poser = Poser::new(&model);
    let mut scratch = PosedFace::default();
    c.bench_function("anim/full_fap_frame_builtin_base", |b| {
        b.iter(|| {
            let (posed, _) = pose_frame(
                &model,
                &mut poser,
                Some(&rig),
                ClipSample::Fap(frame.clone()),
                &mut scratch,
            );
            black_box(posed.positions[0]);
        })
    });
}

criterion_group!(anim, benches);
criterion_main!(anim);
