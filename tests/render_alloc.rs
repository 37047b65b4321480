//! The renderer and encoder (raw and JPEG) do not allocate per frame in the steady state
//! (issue 3, item 5): counted with a global allocator in this test binary
//! only, so it cannot disturb other tests.
#![forbid(unsafe_code)]

use mimic::face::generic::{builtin, Lod};
use mimic::pose::{FaceState, Poser};
use mimic::render::{FrameEncoder, ImageFormat, RenderMode, RenderOptions, Renderer, Texture};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;
use std::sync::Arc;

// The `stats_alloc` crate wraps the system allocator and counts calls, so this
// test needs no `unsafe` code of ours.
#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn steady_state_frames_do_not_allocate() {
    let model = builtin(Lod::Base);
    let mut poser = Poser::new(&model);
    let mut state = FaceState {
        contractions: vec![0.0; model.muscles.len()],
        ..Default::default()
    };
    let texture = Arc::new(Texture::from_rgba(2, 2, &[180; 16]).unwrap());
    let mut renderer = Renderer::new(128, 128);
    let mut encoder = FrameEncoder::new();
    let mut jpeg = FrameEncoder::new();
    for mode in RenderMode::ALL {
        let mut opts = RenderOptions::with_mode(mode);
        opts.texture = Some(texture.clone());
        let mut frame = |k: usize| {
            for c in state.contractions.iter_mut() {
                *c = (k % 7) as f32 * 0.1;
            }
            let posed = poser.pose(&model, &state).clone();
            let region = Region::new(GLOBAL);
            let f = renderer.render(&model, &posed, &opts);
            let n = encoder.encode(f, ImageFormat::Raw).unwrap().len();
            assert_eq!(n, 128 * 128 * 4);
            let n = jpeg
                .encode(f, ImageFormat::Jpeg { quality: 80 })
                .unwrap()
                .len();
            assert!(n > 100);
            let change = region.change();
            change.allocations + change.reallocations
        };
        for k in 0..7 {
            frame(k); // warm-up: buffers grow to size (each of the 7 poses once)
        }
        let during: usize = (7..24).map(&mut frame).sum();
        assert_eq!(during, 0, "{mode}: {during} allocations in 17 frames");
    }
}
