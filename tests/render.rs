//! Renderer behaviour on the built-in face: golden images per mode (small
//! PNGs in tests/golden, compared with a tolerance), depth ordering seen from
//! the side, texture orientation, frame reuse and parallel renderers.
//!
//! Set `MIMIC_UPDATE_GOLDEN=1` to rewrite the golden images after an
//! intended change (then look at them before committing).

use glam::Vec3;
use mimic::face::generic::{builtin, Lod};
use mimic::face::{FaceModel, Region};
use mimic::pose::{FaceState, PosedFace, Poser};
use mimic::render::camera::ViewTransform;
use mimic::render::{
    Camera, Frame, Framing, Lighting, RenderMode, RenderOptions, Renderer, Texture,
};
use std::path::PathBuf;
use std::sync::Arc;

const SIDE: u32 = 96;

fn face() -> FaceModel {
    builtin(Lod::Base)
}

fn pose(model: &FaceModel, expression: Option<&str>) -> PosedFace {
    let mut state = FaceState {
        contractions: vec![0.0; model.muscles.len()],
        ..Default::default()
    };
    if let Some(name) = expression {
        let e = model.expression(name).expect("built-in expression");
        state.contractions.copy_from_slice(&e.contractions);
        state.jaw = e.jaw;
    }
    Poser::new(model).pose(model, &state).clone()
}

/// Four quadrants: top-left red, top-right green, bottom-left blue, bottom-right yellow.
fn quadrant_texture() -> Arc<Texture> {
    let n = 64u32;
    let mut rgba = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let c = match (x < n / 2, y < n / 2) {
                (true, true) => [230, 40, 40, 255],
                (false, true) => [40, 200, 40, 255],
                (true, false) => [40, 60, 230, 255],
                (false, false) => [230, 220, 40, 255],
            };
            rgba.extend_from_slice(&c);
        }
    }
    Arc::new(Texture::from_rgba(n, n, &rgba).unwrap())
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

/// Compares with the golden image: mean absolute difference per channel at
/// most 1.5/255, and at most 1% of pixels off by more than 48 in any channel.
fn check_golden(name: &str, frame: &Frame) {
    let path = golden_path(name);
    if std::env::var("MIMIC_UPDATE_GOLDEN").as_deref() == Ok("1") {
        frame.to_image().save(&path).unwrap();
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (MIMIC_UPDATE_GOLDEN=1 writes it)", path.display()))
        .to_rgba8();
    assert_eq!(
        (golden.width(), golden.height()),
        (frame.width, frame.height)
    );
    let (mut sum, mut bad) = (0u64, 0usize);
    for (a, b) in golden.as_raw().chunks(4).zip(frame.rgba.chunks(4)) {
        let d: Vec<u32> = (0..3)
            .map(|k| (a[k] as i32 - b[k] as i32).unsigned_abs())
            .collect();
        sum += d.iter().map(|&v| v as u64).sum::<u64>();
        if d.iter().any(|&v| v > 48) {
            bad += 1;
        }
    }
    let pixels = (frame.width * frame.height) as usize;
    let mean = sum as f64 / (pixels * 3) as f64;
    assert!(
        mean <= 1.5 && bad * 100 <= pixels,
        "{name}: mean difference {mean:.2}, {bad} of {pixels} pixels off (golden {})",
        path.display()
    );
}

fn options(mode: RenderMode) -> RenderOptions {
    let mut o = RenderOptions::with_mode(mode);
    o.texture = Some(quadrant_texture());
    o
}

#[test]
fn golden_images_of_each_mode() {
    let model = face();
    let posed = pose(&model, Some("happiness"));
    let mut r = Renderer::new(SIDE, SIDE);
    for mode in RenderMode::ALL {
        let frame = r.render(&model, &posed, &options(mode));
        check_golden(&format!("render_{mode}"), frame);
    }
    let mut o = options(RenderMode::Gouraud);
    o.camera = o.camera.with_yaw(35.0);
    o.overlays.wireframe = Some([20, 20, 20, 200]);
    o.overlays.muscles = true;
    check_golden("render_overlays_34", r.render(&model, &posed, &o));
}

/// The share of pixels that differ from the background.
fn coverage(frame: &Frame, background: [u8; 4]) -> f64 {
    let covered = frame
        .rgba
        .chunks(4)
        .filter(|p| p[..3] != background[..3])
        .count();
    covered as f64 / (frame.width * frame.height) as f64
}

#[test]
fn every_mode_draws_the_face_in_the_middle() {
    let model = face();
    let posed = pose(&model, None);
    let mut r = Renderer::new(128, 128);
    for mode in RenderMode::ALL {
        let o = options(mode);
        let f = r.render(&model, &posed, &o).clone();
        let c = coverage(&f, o.background);
        let lo = if mode == RenderMode::Wireframe {
            0.08
        } else {
            0.3
        };
        assert!(c > lo && c < 0.9, "{mode}: coverage {c}");
        assert_ne!(
            f.pixel(64, 64).unwrap(),
            o.background,
            "{mode}: centre empty"
        );
        assert_eq!(f.pixel(1, 1).unwrap(), o.background, "{mode}: corner drawn");
    }
}

#[test]
fn a_face_larger_than_the_frame_or_beside_it_is_clipped_in_every_mode() {
    // Zoomed in until the face overflows the frame on every side, and
    // framed off-centre so that it lies partly or wholly outside.
    let model = face();
    let posed = pose(&model, None);
    let mut r = Renderer::new(64, 48);
    let (lo, hi) = model.bounds();
    let size = (hi - lo).length();
    for mode in RenderMode::ALL {
        for (fill, shift) in [
            (6.0, Vec3::ZERO),
            (1.0, Vec3::Y * size),
            (1.0, Vec3::X * -size),
        ] {
            let mut o = options(mode);
            o.camera.fill = fill;
            let mut framing = Framing::from_bounds(lo, hi);
            framing.center += shift;
            o.camera.framing = Some(framing);
            let f = r.render(&model, &posed, &o);
            let c = coverage(f, o.background);
            if shift == Vec3::ZERO && mode != RenderMode::Wireframe {
                assert!(c > 0.95, "{mode} zoomed in: coverage {c}");
            }
        }
    }
}

fn view(model: &FaceModel, camera: &Camera, side: u32) -> ViewTransform {
    ViewTransform::new(camera, Framing::for_model(model), side, side)
}

#[test]
fn nose_hides_the_far_cheek_from_the_side() {
    let model = face();
    let posed = pose(&model, None);
    let side = 160;
    let mut opts = RenderOptions::with_mode(RenderMode::Flat);
    opts.draw_eyes = false;
    // Viewed from the subject's left, 35° round: the nose tip lies over the
    // right cheek.
    opts.camera = Camera::default().with_yaw(35.0);
    let v = view(&model, &opts.camera, side);
    let is_nose = |r: Region| {
        matches!(
            r,
            Region::NoseBottom | Region::NoseMiddle | Region::NoseUpper
        )
    };
    // The centre of the nose triangle that sticks out furthest.
    let tip = model
        .triangles
        .iter()
        .filter(|t| t.iter().all(|&i| is_nose(model.regions[i as usize])))
        .map(|t| t.iter().map(|&i| model.positions[i as usize]).sum::<Vec3>() / 3.0)
        .max_by(|a, b| a.z.total_cmp(&b.z))
        .expect("nose triangles");
    let p = v.project(tip);
    let (px, py) = (p.x as u32, p.y as u32);
    let (lo, hi) = model.bounds();
    let far_x = lo.x + 0.45 * (hi.x - lo.x);

    let subset = |keep: &dyn Fn(Region) -> bool| {
        let mut m = model.clone();
        m.triangles
            .retain(|t| t.iter().all(|&i| keep(model.regions[i as usize])));
        m
    };
    let nose = subset(&is_nose);
    let far_cheek = {
        let mut m = model.clone();
        m.triangles
            .retain(|t| t.iter().all(|&i| model.positions[i as usize].x < far_x));
        m
    };
    let mut r = Renderer::new(side, side);
    let nose_only = r.render(&nose, &posed, &opts).pixel(px, py).unwrap();
    let cheek_only = r.render(&far_cheek, &posed, &opts).pixel(px, py).unwrap();
    assert_ne!(nose_only, opts.background, "the nose covers the test pixel");
    assert_ne!(
        cheek_only, opts.background,
        "the far cheek covers the test pixel too"
    );
    assert_ne!(nose_only, cheek_only);
    // Whatever order the triangles come in, the nearer nose wins.
    let mut reversed = model.clone();
    reversed.triangles.reverse();
    for m in [&model, &reversed] {
        assert_eq!(r.render(m, &posed, &opts).pixel(px, py).unwrap(), nose_only);
    }
}

#[test]
fn texture_is_upright_and_not_mirrored() {
    let model = face();
    let posed = pose(&model, None);
    let side = 128;
    let opts = options(RenderMode::Textured);
    let v = view(&model, &opts.camera, side);
    let mut r = Renderer::new(side, side);
    let f = r.render(&model, &posed, &opts).clone();
    let (lo, hi) = model.bounds();
    let at = |fx: f32, fy: f32| {
        // The front-most vertex nearest (fx, fy) of the way across the bounds.
        let target = lo.truncate() + (hi - lo).truncate() * glam::Vec2::new(fx, fy);
        let i = (0..model.positions.len())
            .filter(|&i| model.positions[i].z > 0.5 * (lo.z + hi.z))
            .min_by(|&a, &b| {
                let da = model.positions[a].truncate().distance(target);
                let db = model.positions[b].truncate().distance(target);
                da.total_cmp(&db)
            })
            .unwrap();
        let p = v.project(model.positions[i]);
        f.pixel(p.x as u32, p.y as u32).unwrap()
    };
    let dominant = |c: [u8; 4]| {
        let (r, g, b) = (c[0] as i32, c[1] as i32, c[2] as i32);
        if r > 2 * b && g > 2 * b {
            "yellow"
        } else if r > g && r > b {
            "red"
        } else if g > r && g > b {
            "green"
        } else {
            "blue"
        }
    };
    // Image top = texture top (v = 1 at the top of the mesh); the subject's
    // left (+x, image right in a frontal view) = texture right (u = 1).
    assert_eq!(dominant(at(0.3, 0.8)), "red", "upper image-left");
    assert_eq!(dominant(at(0.7, 0.8)), "green", "upper image-right");
    assert_eq!(dominant(at(0.3, 0.2)), "blue", "lower image-left");
    assert_eq!(dominant(at(0.7, 0.2)), "yellow", "lower image-right");
}

#[test]
fn unlit_textured_faces_show_the_texture_unchanged() {
    let model = face();
    let posed = pose(&model, Some("surprise"));
    let colour = [200, 120, 60, 255];
    let mut o = options(RenderMode::Textured);
    o.texture = Some(Arc::new(Texture::solid(colour)));
    o.draw_eyes = false;
    let mut r = Renderer::new(128, 128);
    for yaw in [0.0, 35.0, -70.0] {
        o.camera = Camera::default().with_yaw(yaw);
        o.lighting = Lighting::unlit();
        let face_pixels: Vec<[u8; 4]> = r
            .render(&model, &posed, &o)
            .rgba
            .chunks(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .filter(|p| *p != o.background)
            .collect();
        assert!(face_pixels.len() > 2000, "yaw {yaw}: the face is drawn");
        let off = face_pixels.iter().filter(|p| **p != colour).count();
        assert_eq!(off, 0, "yaw {yaw}: unlit pixels equal the texel");
        // Lit, the same face is shaded: darker than the texel, never brighter.
        o.lighting = Lighting::portrait();
        let lit = r.render(&model, &posed, &o);
        let mut darker = 0;
        for p in lit.rgba.chunks(4).filter(|p| p[..3] != o.background[..3]) {
            assert!((0..3).all(|c| p[c] <= colour[c]), "yaw {yaw}: {p:?}");
            darker += usize::from(p[0] < colour[0] - 20);
        }
        assert!(darker > 1000, "yaw {yaw}: lit pixels are shaded ({darker})");
    }
}

#[test]
fn frames_are_identical_when_rendered_again_and_in_parallel() {
    let model = Arc::new(face());
    let posed = Arc::new(pose(&model, Some("surprise")));
    let mut r = Renderer::new(80, 64);
    let opts = options(RenderMode::Gouraud);
    let first = r.render(&model, &posed, &opts).clone();
    // A different frame in between must leave nothing behind.
    let mut wire = options(RenderMode::Wireframe);
    wire.overlays.muscles = true;
    r.render(&model, &posed, &wire);
    r.render(&model, &posed, &options(RenderMode::Textured));
    for _ in 0..300 {
        // Past the depth buffer's 255-frame epoch wrap.
        r.render(&model, &posed, &opts);
    }
    assert_eq!(r.render(&model, &posed, &opts), &first);
    let threads: Vec<_> = (0..2)
        .map(|_| {
            let (model, posed, opts) = (model.clone(), posed.clone(), opts.clone());
            std::thread::spawn(move || {
                let mut r = Renderer::new(80, 64);
                (0..20)
                    .map(|_| r.render(&model, &posed, &opts).clone())
                    .last()
                    .unwrap()
            })
        })
        .collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), first);
    }
}

#[test]
fn expressions_change_the_picture() {
    let model = face();
    let neutral = pose(&model, None);
    let mut r = Renderer::new(SIDE, SIDE);
    let opts = RenderOptions::default();
    let base = r.render(&model, &neutral, &opts).clone();
    for e in [
        "happiness",
        "surprise",
        "fear",
        "anger",
        "sadness",
        "disgust",
    ] {
        let f = r.render(&model, &pose(&model, Some(e)), &opts);
        let changed = base
            .rgba
            .chunks(4)
            .zip(f.rgba.chunks(4))
            .filter(|(a, b)| a != b)
            .count();
        assert!(changed > 50, "{e}: only {changed} pixels changed");
    }
}
