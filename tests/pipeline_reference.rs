//! One build pipeline for the library (`mimic build`) and the server, on a
//! London-set photo pair whose files are stored turned by 90° with an EXIF
//! Orientation tag saying how to turn them upright (as phones write them):
//! the library and `POST /v1/models` give the same points and texture, the
//! points lie where the upright photo's are, and the server records and
//! reuses the encoder method. Skips without `../shared` (fails under
//! MIMIC_REQUIRE_REFERENCE=1).

mod common;
mod server_util;

use image::codecs::jpeg::JpegEncoder;
use image::{ImageEncoder, RgbImage};
use mimic::encoder::intake::decode_oriented;
use mimic::encoder::View;
use mimic::face::generic::{builtin, Lod};
use mimic::personalize::build::{build, BuildOptions, Built};
use server_util::*;

/// A TIFF structure (the payload of a JPEG APP1 `Exif` segment) holding one
/// IFD entry: Orientation (tag 0x0112, SHORT) = `value` (6 = "rotate 90°
/// clockwise to display").
fn exif_orientation(value: u16) -> Vec<u8> {
    let mut t = b"MM\x00\x2a".to_vec(); // big-endian TIFF header
    t.extend_from_slice(&8u32.to_be_bytes()); // IFD0 right after the header
    t.extend_from_slice(&1u16.to_be_bytes()); // one entry
    t.extend_from_slice(&0x0112u16.to_be_bytes());
    t.extend_from_slice(&3u16.to_be_bytes()); // SHORT
    t.extend_from_slice(&1u32.to_be_bytes()); // count
    t.extend_from_slice(&value.to_be_bytes());
    t.extend_from_slice(&[0, 0]); // value padding
    t.extend_from_slice(&0u32.to_be_bytes()); // no next IFD
    t
}

/// `upright` stored turned 90° counter-clockwise, with the EXIF tag that
/// turns it back (Orientation 6), as a quality-100 JPEG.
fn turned_with_exif(upright: &RgbImage) -> Vec<u8> {
    let stored = image::imageops::rotate270(upright);
    let mut out = Vec::new();
    let mut enc = JpegEncoder::new_with_quality(&mut out, 100);
    enc.set_exif_metadata(exif_orientation(6)).unwrap();
    enc.write_image(
        stored.as_raw(),
        stored.width(),
        stored.height(),
        image::ExtendedColorType::Rgb8,
    )
    .unwrap();
    out
}

fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x as f64 - *y as f64).abs())
        .sum::<f64>()
        / a.len() as f64
}

fn library_build(front: &[u8], profile: &[u8]) -> Built {
    build(
        &builtin(Lod::Base),
        front,
        profile,
        None,
        &BuildOptions::default(),
        &mut |_| {},
    )
    .unwrap()
}

/// How many frontal points of `a` are within `tol` pixels of `b`'s, of how many.
fn near_points(a: &Built, b: &Built, tol: f32) -> (usize, usize) {
    let pairs = [(&a.features.front, &b.features.front)];
    let d: Vec<f32> = pairs
        .iter()
        .flat_map(|(va, vb)| va.iter().map(|(id, p)| p.distance(vb[id])))
        .collect();
    (d.iter().filter(|&&x| x <= tol).count(), d.len())
}

/// The largest distance between the same point in two builds' views.
fn max_point_distance(a: &Built, b: &Built) -> (f32, String) {
    let mut worst = (0.0f32, String::new());
    for (va, vb, view) in [
        (&a.features.front, &b.features.front, "front"),
        (&a.features.profile, &b.features.profile, "profile"),
    ] {
        assert_eq!(va.len(), vb.len(), "{view}: the same points are found");
        for (id, p) in va {
            let d = p.distance(vb[id]);
            if d > worst.0 {
                worst = (d, format!("{view} {id}"));
            }
        }
    }
    worst
}

/// Asserts that the server's stored encoding has the library's points.
fn assert_same_points(served: &serde_json::Value, built: &Built) {
    for (view, points) in [
        ("front", &built.features.front),
        ("profile", &built.features.profile),
    ] {
        let got = served[view]["points"].as_object().unwrap();
        assert_eq!(got.len(), points.len(), "{view}");
        for (id, p) in points {
            let q = &got[&id.to_string()];
            let q = [q[0].as_f64().unwrap() as f32, q[1].as_f64().unwrap() as f32];
            assert!(
                (q[0] - p.x).abs() < 1e-3 && (q[1] - p.y).abs() < 1e-3,
                "{view} {id}: server {q:?}, library {p}"
            );
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_turned_phone_photo_builds_the_same_face_in_the_library_and_over_http() {
    let Some(faces) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let front = std::fs::read(faces.join("001_03.jpg")).unwrap();
    let profile = std::fs::read(faces.join("001_05.jpg")).unwrap();
    let up_front = image::load_from_memory(&front).unwrap().to_rgb8();
    let up_profile = image::load_from_memory(&profile).unwrap().to_rgb8();
    let (t_front, t_profile) = (turned_with_exif(&up_front), turned_with_exif(&up_profile));

    // The files hold turned pixels; decoding applies the tag and gives the upright photo.
    let raw = image::load_from_memory(&t_front).unwrap().to_rgb8();
    assert!(mean_abs_diff(raw.as_raw(), up_front.as_raw()) > 20.0);
    let oriented = decode_oriented(&t_front, View::Front, 40_000_000).unwrap();
    assert!(mean_abs_diff(oriented.as_raw(), up_front.as_raw()) < 2.0);

    let turned = library_build(&t_front, &t_profile);
    let upright = library_build(&front, &profile);
    // The points lie on the face in the oriented frame: where the upright photo's are.
    let (worst, at) = max_point_distance(&turned, &upright);
    // (JPEG re-encoding moves a few weak outline points by a few pixels; a
    // photo turned against its points would put them hundreds of pixels off.)
    assert!(
        worst < 15.0,
        "{at} is {worst:.1} px from the upright photo's"
    );
    // The frontal landmarks hardly move with re-encoding (≤ 0.3 px); the
    // profile's silhouette points move by up to about 10 px (the bound above).
    let (near, all) = near_points(&turned, &upright, 0.5);
    assert!(
        near * 10 >= all * 9,
        "only {near} of {all} points where the upright photo's are"
    );

    let server = TestServer::start(config("pipeline-exif")).await;
    let (ctype, body) = multipart(&[("front", &t_front), ("profile", &t_profile)]);
    let (status, _, resp) = http(server.addr, "POST", "/v1/models", &ctype, &body).await;
    assert_eq!(status, 201, "{}", String::from_utf8_lossy(&resp));
    let meta: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    let id = meta["id"].as_str().unwrap();
    assert_eq!(meta["has_texture"], true);
    let (status, _, info) = http(server.addr, "GET", &format!("/v1/models/{id}"), "", b"").await;
    assert_eq!(status, 200);
    let info: serde_json::Value = serde_json::from_slice(&info).unwrap();
    assert_same_points(&info["features"], &turned);
    let path = format!("/v1/models/{id}/texture.png");
    let (status, _, png) = http(server.addr, "GET", &path, "", b"").await;
    assert_eq!(status, 200);
    let texture = image::load_from_memory(&png).unwrap().to_rgba8();
    assert_eq!(texture.dimensions(), turned.texture.dimensions());
    assert_eq!(texture.dimensions(), (1024, 1024), "the CLI's texture size");
    let off = texture
        .as_raw()
        .iter()
        .zip(turned.texture.as_raw())
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap();
    assert!(off <= 1, "texture differs by {off} levels");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_method_is_answered_stored_and_kept_by_a_rebuild() {
    let Some(faces) = common::reference("reference/faces/london_frll") else {
        return;
    };
    let front = std::fs::read(faces.join("002_03.jpg")).unwrap();
    let profile = std::fs::read(faces.join("002_05.jpg")).unwrap();
    let server = TestServer::start(config("pipeline-method")).await;
    let fields: [(&str, &[u8]); 4] = [
        ("front", &front),
        ("profile", &profile),
        ("method", b"thesis"),
        ("texture_size", b"256"),
    ];
    let (ctype, body) = multipart(&fields);
    let (status, _, resp) = http(server.addr, "POST", "/v1/encode", &ctype, &body).await;
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&resp));
    let enc: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    assert_eq!(enc["method"], "thesis");
    assert!(
        enc["checks"]["front"]["score"].is_number(),
        "{}",
        enc["checks"]
    );

    let (status, _, resp) = http(server.addr, "POST", "/v1/models", &ctype, &body).await;
    assert_eq!(status, 201, "{}", String::from_utf8_lossy(&resp));
    let made: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    assert_eq!(made["method"], "thesis", "{made}");
    assert_eq!(made["encoding"]["method"], "thesis", "{made}");
    assert!(
        made["encoding"]["checks"]["profile"]["score"].is_number(),
        "{made}"
    );
    assert_eq!(made["texture_size"], 256);
    let id = made["id"].as_str().unwrap();
    let (_, _, png) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/texture.png"),
        "",
        b"",
    )
    .await;
    assert_eq!(image::load_from_memory(&png).unwrap().width(), 256);

    // A rebuild after a correction uses the stored method and texture size.
    let chin = &enc["front"]["points"]["2.1"];
    let fix = serde_json::json!({"front": {"2.1": [chin[0], chin[1].as_f64().unwrap() + 10.0]}});
    let path = format!("/v1/models/{id}/features");
    let (status, _, resp) = http(
        server.addr,
        "PUT",
        &path,
        "application/json",
        fix.to_string().as_bytes(),
    )
    .await;
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&resp));
    let rebuilt: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    assert_eq!(rebuilt["meta"]["method"], "thesis", "{rebuilt}");
    assert_eq!(rebuilt["encoding"]["method"], "thesis", "{rebuilt}");
    assert!(rebuilt["encoding"]["checks"].is_object(), "{rebuilt}");
    let (_, _, png) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/texture.png"),
        "",
        b"",
    )
    .await;
    assert_eq!(image::load_from_memory(&png).unwrap().width(), 256);
    server.shutdown().await;
}
