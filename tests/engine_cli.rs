//! `mimic pose`, `mimic export-generic` and `mimic bench pose` on the
//! built-in face (no reference data needed).

mod common;

use common::cli::{mimic, ok};
use std::path::{Path, PathBuf};

fn vertices(path: &Path) -> Vec<[f32; 3]> {
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::from_value(doc["vertices"].clone()).unwrap()
}

#[test]
fn pose_builtin_expression_jaw_and_head() {
    let model = mimic::face::generic::builtin(mimic::face::generic::Lod::Base);
    let neutral = tmp("neutral.json");
    ok(&mimic(&[
        "pose",
        "--model",
        "builtin",
        "--out",
        neutral.to_str().unwrap(),
    ]));
    let v = vertices(&neutral);
    assert_eq!(v.len(), model.positions.len());
    for (a, b) in v.iter().zip(&model.positions) {
        assert_eq!(*a, b.to_array(), "neutral pose = neutral mesh");
    }
    let happy = tmp("happy.json");
    ok(&mimic(&[
        "pose",
        "--model",
        "builtin:base",
        "--expression",
        "happiness",
        "--out",
        happy.to_str().unwrap(),
    ]));
    assert_ne!(vertices(&happy), v);
    // The same contractions given by name reproduce the expression.
    let e = model.expression("happiness").unwrap();
    let list: Vec<String> = model
        .muscles
        .iter()
        .zip(&e.contractions)
        .map(|(m, c)| format!("{}={c}", m.name()))
        .collect();
    let by_name = tmp("by_name.json");
    let mut args = vec!["pose", "--model", "builtin", "--muscles"];
    let joined = list.join(",");
    args.push(&joined);
    let jaw = e.jaw.to_string();
    args.extend(["--jaw", &jaw, "--out", by_name.to_str().unwrap()]);
    ok(&mimic(&args));
    assert_eq!(vertices(&by_name), vertices(&happy));
    // Jaw 4 opens the mouth: the chin moves down.
    let open = tmp("open.json");
    ok(&mimic(&[
        "pose",
        "--model",
        "builtin",
        "--jaw",
        "4",
        "--out",
        open.to_str().unwrap(),
    ]));
    let chin = model.landmarks[&"2.1".parse().unwrap()] as usize;
    assert!(vertices(&open)[chin][1] < v[chin][1] - 0.1);
    // Head yaw turns the nose tip toward +x; OBJ output.
    let turned = tmp("turned.obj");
    ok(&mimic(&[
        "pose",
        "--model",
        "builtin",
        "--head",
        "0,25",
        "--out",
        turned.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&turned).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("v ")).count(),
        model.positions.len()
    );
    assert_eq!(
        text.lines().filter(|l| l.starts_with("f ")).count(),
        model.triangles.len()
    );
}

#[test]
fn pose_rejects_bad_input_with_clear_errors() {
    let out = tmp("bad.json");
    // `mimic pose --model MODEL ARGS… --out bad.json`
    let pose = |model: &str, args: &[&str]| {
        let mut all = vec!["pose", "--model", model];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out.to_str().unwrap()]);
        mimic(&all)
    };
    let o = pose("builtin", &["--expression", "glee"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("happiness"));
    let json = tmp("too_many.json");
    std::fs::write(&json, format!("{:?}", vec![0.5f32; 40])).unwrap();
    let o = pose("builtin", &["--muscles-json", json.to_str().unwrap()]);
    assert!(!o.status.success());
    std::fs::write(&json, "[0.5,\n oops]").unwrap();
    let o = pose("builtin", &["--muscles-json", json.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("line 2"));
    let o = pose("builtin:9k", &[]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("level of detail"));
    let o = pose("builtin", &["--head", "1"]);
    assert!(!o.status.success());
    let o = pose("nonsense", &[]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("waters:DIR"));
}

#[test]
fn exported_generic_face_loads_back_identically() {
    let obj = tmp("generic.obj");
    ok(&mimic(&[
        "export-generic",
        "--lod",
        "2k",
        "--out",
        obj.to_str().unwrap(),
    ]));
    let loaded = mimic::face::source::load_model(obj.to_str().unwrap()).unwrap();
    let model = mimic::face::generic::builtin(mimic::face::generic::Lod::Medium);
    assert_eq!(loaded.positions, model.positions);
    assert_eq!(loaded.triangles, model.triangles);
    assert_eq!(loaded.muscles, model.muscles);
    assert_eq!(loaded.landmarks, model.landmarks);
    assert_eq!(loaded.regions, model.regions);
    assert_eq!(loaded.expressions, model.expressions);
    assert_eq!(loaded.uvs, model.uvs);
    // Posing the loaded copy gives the same face.
    let state = mimic::pose::FaceState {
        contractions: model.expression("surprise").unwrap().contractions.clone(),
        jaw: 2.0,
        ..Default::default()
    };
    let a = mimic::pose::Poser::new(&model)
        .pose(&model, &state)
        .positions
        .clone();
    let b = mimic::pose::Poser::new(&loaded)
        .pose(&loaded, &state)
        .positions
        .clone();
    assert_eq!(a, b);
}

#[test]
fn bench_pose_prints_medians() {
    let o = mimic(&["bench", "pose", "--model", "builtin", "--iterations", "5"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("normal update") && text.contains("µs"),
        "{text}"
    );
}

fn tmp(name: &str) -> PathBuf {
    common::cli::tmp("engine-cli", name)
}

#[test]
fn play_takes_a_semaine_chunk() {
    let states = tmp("semaine_states.json");
    let chunk = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/semaine_chunk.fap");
    let out = mimic(&[
        "play",
        "--anim",
        chunk,
        "--dump-states",
        states.to_str().unwrap(),
    ]);
    ok(&out);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&states).unwrap()).unwrap();
    assert_eq!(doc["fps"], 25.0);
    let faps = doc["faps"].as_array().unwrap();
    assert_eq!(faps.len(), 5, "five frames, 40 ms apart");
    let open_jaw: Vec<f64> = faps
        .iter()
        .map(|f| f["values"]["3"].as_f64().unwrap())
        .collect();
    assert_eq!(open_jaw, [120.0, 240.0, 360.0, 240.0, 120.0]);
}
