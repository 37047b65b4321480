//! `mimic build` end to end on synthetic photos (no reference data): the
//! built-in face projected orthographically gives a frontal and a profile
//! "photo" and their feature points; the command must write every output,
//! and `model.json` must hold a valid, still animatable model. A pair in which
//! no face can be found is refused by `mimic build` and `mimic features` with
//! the encoder's words (the server's 422 detail) and exit code 1.
//! The built model then loads in `mimic render`, `pose` and `play` (and a bare
//! `FaceModel` JSON, the server's stored layout, loads the same way).

use image::{Rgba, RgbaImage};
use mimic::face::generic::{builtin, Lod};
use mimic::face::FaceModel;
use serde_json::json;
use std::path::PathBuf;
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mimic-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_inputs(dir: &std::path::Path) {
    let g = builtin(Lod::Base);
    // 30 px per cm, a slightly wider face than the generic one.
    let front = |p: glam::Vec3| [675.0 + 30.0 * 1.05 * p.x, 600.0 - 30.0 * p.y];
    let side = |p: glam::Vec3| [500.0 + 30.0 * p.z, 600.0 - 30.0 * p.y];
    let mut fpts = serde_json::Map::new();
    let mut ppts = serde_json::Map::new();
    for id in g.landmarks.keys() {
        let p = g.landmark(*id).unwrap();
        fpts.insert(id.to_string(), json!(front(p)));
        if p.x <= 0.0 {
            ppts.insert(id.to_string(), json!(side(p)));
        }
    }
    let doc = json!({"front": {"points": fpts}, "profile": {"points": ppts}});
    std::fs::write(dir.join("features.json"), doc.to_string()).unwrap();
    RgbaImage::from_fn(1350, 1350, |x, y| {
        Rgba([(x / 6) as u8, (y / 6) as u8, 140, 255])
    })
    .save(dir.join("front.png"))
    .unwrap();
    RgbaImage::from_pixel(1350, 1350, Rgba([90, 110, 160, 255]))
        .save(dir.join("profile.png"))
        .unwrap();
}

#[test]
fn build_writes_every_output_and_a_loadable_model() {
    let dir = temp_dir("build");
    write_inputs(&dir);
    let out = dir.join("person");
    let run = Command::new(env!("CARGO_BIN_EXE_mimic"))
        .args(["build", "--texture-size", "256", "--front"])
        .arg(dir.join("front.png"))
        .arg("--profile")
        .arg(dir.join("profile.png"))
        .arg("--features")
        .arg(dir.join("features.json"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("[1] loading the generic model") && stderr.contains("done"),
        "{stderr}"
    );
    for f in [
        "model.json",
        "mesh.obj",
        "mesh.mtl",
        "texture.png",
        "face.glb",
        "preview_gouraud.png",
        "preview_textured.png",
        "preview_smile.png",
        "preview_sheet.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    let model: FaceModel = serde_json::from_value(doc["model"].clone()).unwrap();
    model.validate().unwrap();
    assert_eq!(model.muscles.len(), 18);
    assert!(model.uvs.is_some());
    assert!(doc["fdp"]["8.3"].is_array());
    let g = builtin(Lod::Base);
    let w = |m: &FaceModel| {
        let a = m.landmark(mimic::face::FeatureId::of(8, 3)).unwrap();
        let b = m.landmark(mimic::face::FeatureId::of(8, 4)).unwrap();
        (a.x - b.x)
            / m.landmark(mimic::face::FeatureId::of(9, 12))
                .unwrap()
                .distance(m.landmark(mimic::face::FeatureId::of(2, 1)).unwrap())
    };
    assert!(
        w(&model) > w(&g) * 1.02,
        "the wider person has a wider mouth"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_broken_features_file_is_reported_with_its_line_and_column() {
    let dir = temp_dir("build-bad");
    write_inputs(&dir);
    std::fs::write(
        dir.join("bad.json"),
        "{\n  \"front\": {\"points\": {\"8.3\": [1, }\n}",
    )
    .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_mimic"))
        .arg("build")
        .arg("--front")
        .arg(dir.join("front.png"))
        .arg("--profile")
        .arg(dir.join("profile.png"))
        .arg("--features")
        .arg(dir.join("bad.json"))
        .arg("--out")
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("line 2"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_pair_without_a_face_is_refused_with_the_encoders_words_and_exit_code_1() {
    let dir = temp_dir("build-refused");
    let grey = RgbaImage::from_pixel(256, 256, Rgba([128, 128, 128, 255]));
    let photo = dir.join("grey.png");
    grey.save(&photo).unwrap();
    let bytes = std::fs::read(&photo).unwrap();
    let words = |method| {
        let opts = mimic::encoder::EncodeOptions {
            method,
            ..Default::default()
        };
        mimic::encoder::encode_pair(&bytes, &bytes, &opts)
            .unwrap_err()
            .to_string()
    };
    let (learned, thesis) = (
        words(mimic::encoder::EncodeMethod::Learned),
        words(mimic::encoder::EncodeMethod::Thesis),
    );
    assert!(
        learned.contains("no face found in the front photo"),
        "{learned}"
    );
    assert!(thesis.contains("no head found"), "{thesis}");
    let runs: [(&[&str], &str); 3] = [
        (&["build", "--out", "x"], &learned),
        (&["build", "--method", "thesis", "--out", "x"], &thesis),
        (&["features", "--json", "f.json"], &learned),
    ];
    for (args, words) in runs {
        let run = Command::new(env!("CARGO_BIN_EXE_mimic"))
            .current_dir(&dir)
            .args(args)
            .args(["--front", "grey.png", "--profile", "grey.png"])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("error: {words}")),
            "{args:?}: {stderr}"
        );
        assert!(!dir.join("x").exists() && !dir.join("f.json").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn mimic(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mimic"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(out: &std::process::Output) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
}

fn os(s: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(s)
}

#[test]
fn render_pose_and_play_take_a_built_model_with_its_texture() {
    let dir = temp_dir("build-use");
    write_inputs(&dir);
    let person = dir.join("person");
    ok(&mimic(&[
        os("build"),
        os("--texture-size"),
        os("128"),
        os("--front"),
        dir.join("front.png").as_os_str(),
        os("--profile"),
        dir.join("profile.png").as_os_str(),
        os("--features"),
        dir.join("features.json").as_os_str(),
        os("--out"),
        person.as_os_str(),
    ]));
    let json = person.join("model.json");
    let render = |model: &std::ffi::OsStr, out: &str| {
        let out = dir.join(out);
        let base = ["render", "--mode", "textured", "--size", "96x96", "--out"];
        let mut args: Vec<&std::ffi::OsStr> = base.iter().map(|a| os(a)).collect();
        args.extend([out.as_os_str(), os("--model"), model]);
        ok(&mimic(&args));
        image::open(&out).unwrap().to_rgba8()
    };
    let built = render(json.as_os_str(), "built.png");
    let generic = render(os("builtin"), "generic.png");
    let differing = built
        .pixels()
        .zip(generic.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(differing > 500, "only {differing} pixels differ");
    // The synthetic frontal photo is bluish where the face is; skin is not.
    let bluish = |img: &image::RgbaImage| -> u32 {
        img.pixels()
            .map(|p| u32::from(p[2] > p[0].saturating_add(10) && p[2] > p[1].saturating_add(10)))
            .sum()
    };
    assert!(
        bluish(&built) > 300 && bluish(&generic) < 30,
        "the photo texture shows: {} vs {}",
        bluish(&built),
        bluish(&generic)
    );
    assert_eq!(
        render(person.as_os_str(), "dir.png"),
        built,
        "DIR = DIR/model.json"
    );

    let posed = dir.join("posed.json");
    ok(&mimic(&[
        os("pose"),
        os("--model"),
        json.as_os_str(),
        os("--expression"),
        os("happiness"),
        os("--out"),
        posed.as_os_str(),
    ]));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&posed).unwrap()).unwrap();
    let model: FaceModel = serde_json::from_value(
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&json).unwrap())
            .unwrap()["model"]
            .clone(),
    )
    .unwrap();
    assert_eq!(
        doc["vertices"].as_array().unwrap().len(),
        model.positions.len()
    );

    let chunk = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/semaine_chunk.fap");
    let gif = dir.join("chunk.gif");
    ok(&mimic(&[
        os("play"),
        os("--model"),
        json.as_os_str(),
        os("--anim"),
        os(chunk),
        os("--mode"),
        os("textured"),
        os("--size"),
        os("48x48"),
        os("--out"),
        gif.as_os_str(),
    ]));
    assert!(std::fs::metadata(&gif).unwrap().len() > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_or_broken_built_model_is_named_in_the_error() {
    let dir = temp_dir("build-badmodel");
    let broken = dir.join("model.json");
    std::fs::write(&broken, "{\"model\": {\"positions\": 3}}").unwrap();
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let missing = dir.join("nobody").join("model.json");
    let out = dir.join("x.png");
    for (cmd, model) in [
        ("render", &missing),
        ("render", &broken),
        ("pose", &empty),
        ("play", &missing),
    ] {
        let mut args = vec![os(cmd), os("--model"), model.as_os_str()];
        args.extend([os("--out"), out.as_os_str()]);
        if cmd == "play" {
            args.extend([os("--anim"), broken.as_os_str()]);
        }
        let run = mimic(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{cmd} {model:?}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        let named = if model == &empty {
            empty.join("model.json")
        } else {
            model.clone()
        };
        assert!(
            stderr.contains(&*named.to_string_lossy()),
            "{cmd}: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bare_model_json_as_the_server_stores_it_loads_too() {
    let dir = temp_dir("build-bare");
    let g = builtin(Lod::Base);
    let path = dir.join("model.json");
    std::fs::write(&path, serde_json::to_string(&g).unwrap()).unwrap();
    let loaded = mimic::face::source::load_model(path.to_str().unwrap()).unwrap();
    assert_eq!(loaded.positions, g.positions);
    assert_eq!(loaded.muscles.len(), g.muscles.len());
    assert_eq!(
        mimic::face::source::built_texture(dir.to_str().unwrap()),
        None
    );
    let _ = std::fs::remove_dir_all(&dir);
}
