//! The HTTP API over real loopback sockets: model upload and download, bad
//! uploads rejected quickly with problem+json, limits (body, pixels, per-IP
//! uploads, busy pool), the OpenAPI document matching the routes, and models
//! surviving a server restart.

mod server_util;

use server_util::*;
use std::time::{Duration, Instant};

fn is_problem(headers: &str, body: &[u8], status: u16) {
    assert!(
        headers
            .to_ascii_lowercase()
            .contains("content-type: application/problem+json"),
        "{headers}"
    );
    let v: serde_json::Value = serde_json::from_slice(body).expect("problem JSON");
    assert_eq!(v["status"], status, "{v}");
    assert!(v["detail"].as_str().is_some_and(|d| !d.is_empty()), "{v}");
}

/// GETs `path` and asserts a 400 problem+json answer; its body.
async fn bad_request(addr: std::net::SocketAddr, path: &str) -> Vec<u8> {
    let (status, headers, body) = http(addr, "GET", path, "", b"").await;
    assert_eq!(status, 400, "{path}");
    is_problem(&headers, &body, 400);
    body
}

fn png(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_pixel(width, height, image::Rgb([200, 150, 120]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn jpeg(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| {
        image::Rgb([(x * 7) as u8, (y * 5) as u8, 90])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Jpeg).unwrap();
    out.into_inner()
}

/// A PNG whose header claims 30000×30000 pixels (the pixel data is absent:
/// the server must refuse from the header alone).
fn huge_png_header() -> Vec<u8> {
    fn crc32(data: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for &b in data {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&30000u32.to_be_bytes());
    ihdr.extend_from_slice(&30000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    out.extend_from_slice(&13u32.to_be_bytes());
    out.extend_from_slice(&ihdr);
    out.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_uploads_are_refused_quickly_with_problem_json() {
    let mut cfg = config("bad-uploads");
    cfg.max_body = 1024 * 1024;
    cfg.upload_burst = 100;
    let server = TestServer::start(cfg).await;
    let good = png(64, 64);
    let truncated = {
        let j = jpeg(256, 256);
        j[..j.len() / 2].to_vec()
    };
    let huge = huge_png_header();
    type Case<'a> = (&'a str, Vec<(&'a str, &'a [u8])>, u16);
    let cases: Vec<Case> = vec![
        (
            "not an image",
            vec![("front", b"hello, I am text"), ("profile", &good)],
            415,
        ),
        (
            "truncated JPEG",
            vec![("front", &truncated), ("profile", &good)],
            422,
        ),
        (
            "30000x30000 PNG",
            vec![("front", &huge), ("profile", &good)],
            413,
        ),
        ("missing profile", vec![("front", &good)], 422),
    ];
    for path in ["/v1/models", "/v1/encode"] {
        for (what, fields, status) in &cases {
            let (ctype, body) = multipart(fields);
            let t = Instant::now();
            let (got, headers, resp) = http(server.addr, "POST", path, &ctype, &body).await;
            assert_eq!(
                got,
                *status,
                "{path} {what}: {}",
                String::from_utf8_lossy(&resp)
            );
            is_problem(&headers, &resp, *status);
            assert!(
                t.elapsed() < Duration::from_secs(2),
                "{what} took {:?}",
                t.elapsed()
            );
        }
    }
    // A body over the limit.
    let big = vec![7u8; 2 * 1024 * 1024];
    let (ctype, body) = multipart(&[("front", &big), ("profile", &good)]);
    let (got, headers, resp) = http(server.addr, "POST", "/v1/models", &ctype, &body).await;
    assert_eq!(got, 413, "{}", String::from_utf8_lossy(&resp));
    is_problem(&headers, &resp, 413);
    let (got, headers, resp) =
        http(server.addr, "POST", "/v1/models", "application/json", &big).await;
    assert_eq!(got, 413);
    is_problem(&headers, &resp, 413);
    // Malformed JSON names the position.
    let (got, headers, resp) = http(
        server.addr,
        "POST",
        "/v1/models",
        "application/json",
        b"{\n \"model\": [1,",
    )
    .await;
    assert_eq!(got, 400);
    is_problem(&headers, &resp, 400);
    assert!(
        String::from_utf8_lossy(&resp).contains("line 2"),
        "{}",
        String::from_utf8_lossy(&resp)
    );
    // An invalid model (triangle index out of range).
    let mut broken = test_face();
    broken.triangles.push([0, 1, 9999]);
    let body = serde_json::to_vec(&serde_json::json!({"model": broken})).unwrap();
    let (got, headers, resp) =
        http(server.addr, "POST", "/v1/models", "application/json", &body).await;
    assert_eq!(got, 422);
    is_problem(&headers, &resp, 422);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn models_round_trip_and_survive_a_restart() {
    let cfg = config("restart");
    let data = cfg.data_dir.clone();
    let server = TestServer::start(cfg.clone()).await;
    let id = upload_model(server.addr, &test_face()).await;
    assert_eq!(id.len(), 26);
    let (status, _, body) = http(server.addr, "GET", &format!("/v1/models/{id}"), "", b"").await;
    assert_eq!(status, 200);
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(v["vertex_count"], 121);
    assert_eq!(v["muscles"][0], "test_zygomatic");

    // Mesh downloads.
    let (status, headers, obj) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh.obj?expression=happiness"),
        "",
        b"",
    )
    .await;
    assert_eq!(status, 200, "{headers}");
    let obj = String::from_utf8(obj).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), 121);
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), 200);
    let (status, _, glb) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh.glb"),
        "",
        b"",
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(&glb[..4], b"glTF");
    assert_eq!(
        u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
        glb.len()
    );
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(doc["accessors"][0]["count"], 121);
    let (status, _, mesh) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh?jaw=3"),
        "",
        b"",
    )
    .await;
    assert_eq!(status, 200);
    let mesh: serde_json::Value = serde_json::from_slice(&mesh).unwrap();
    let chin_y_open = mesh["positions"][5 * 3 + 1].as_f64().unwrap();
    assert!(
        (chin_y_open - -5.0).abs() > 1e-3,
        "jaw moved the chin: {chin_y_open}"
    );

    // Rendering.
    let (status, headers, img) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/render?width=96&height=64&format=jpeg:80&expression=happiness"),
        "",
        b"",
    )
    .await;
    assert_eq!(status, 200);
    assert!(headers.contains("image/jpeg"), "{headers}");
    let decoded = image::load_from_memory(&img).unwrap();
    assert_eq!((decoded.width(), decoded.height()), (96, 64));
    bad_request(server.addr, &format!("/v1/models/{id}/render?width=99999")).await;
    // Unlit textured frames are brighter than lit ones (no shading on top of
    // the model's colour), and an unknown lighting is refused.
    let mut means = Vec::new();
    for lighting in ["portrait", "unlit"] {
        let (status, _, img) = http(
            server.addr,
            "GET",
            &format!("/v1/models/{id}/render?width=64&height=64&mode=textured&lighting={lighting}"),
            "",
            b"",
        )
        .await;
        assert_eq!(status, 200, "lighting={lighting}");
        let px = image::load_from_memory(&img).unwrap().to_rgba8();
        let centre: u32 = [px.get_pixel(32, 30).0, px.get_pixel(28, 36).0]
            .iter()
            .map(|p| p[0] as u32 + p[1] as u32 + p[2] as u32)
            .sum();
        means.push(centre);
    }
    assert!(means[1] > means[0], "unlit is brighter: {means:?}");
    let body = bad_request(
        server.addr,
        &format!("/v1/models/{id}/render?lighting=disco"),
    )
    .await;
    assert!(String::from_utf8_lossy(&body).contains("unlit"));
    let body = bad_request(
        server.addr,
        &format!("/v1/models/{id}/render?expression=nope"),
    )
    .await;
    // The error names the expressions the model does have.
    let detail = String::from_utf8_lossy(&body);
    assert!(
        detail.contains("nope") && detail.contains("this model has: neutral, happiness"),
        "{detail}"
    );

    // Restart on the same data folder: the model is still there.
    server.shutdown().await;
    let mut cfg2 = config("restart-2");
    cfg2.data_dir = data;
    let server = TestServer::start(cfg2).await;
    let (status, _, body) = http(server.addr, "GET", &format!("/v1/models/{id}"), "", b"").await;
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
    // Deleting works once.
    let (status, _, _) = http(server.addr, "DELETE", &format!("/v1/models/{id}"), "", b"").await;
    assert_eq!(status, 204);
    let (status, headers, body) =
        http(server.addr, "GET", &format!("/v1/models/{id}"), "", b"").await;
    assert_eq!(status, 404);
    is_problem(&headers, &body, 404);
    // Ids that are not ids, including path tricks, are 404.
    for bad in ["..%2F..%2Fetc", "AAAAAAAAAAAAAAAAAAAAAAAAAA", "x"] {
        let (status, _, _) = http(server.addr, "GET", &format!("/v1/models/{bad}"), "", b"").await;
        assert_eq!(status, 404, "{bad}");
    }
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn framework_errors_are_problem_json_too() {
    let server = TestServer::start(config("framework-errors")).await;
    // A query value of the wrong type, a path that is not UTF-8, a wrong method.
    for (method, path, status) in [
        ("GET", "/v1/models/builtin/render?jaw=abc", 400),
        ("GET", "/v1/models/%FF", 400),
        ("PATCH", "/v1/models/builtin", 405),
    ] {
        let (got, headers, body) = http(server.addr, method, path, "", b"").await;
        assert_eq!(got, status, "{method} {path}");
        is_problem(&headers, &body, status);
        if status == 405 {
            let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
            assert!(
                headers.to_ascii_lowercase().contains("allow: get"),
                "{headers}"
            );
            assert!(
                v["detail"]
                    .as_str()
                    .unwrap()
                    .contains("PATCH is not allowed"),
                "{v}"
            );
        }
    }
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn limits_answer_429_and_503_with_retry_after() {
    let mut cfg = config("limits");
    cfg.upload_burst = 2;
    cfg.uploads_per_minute = 1;
    cfg.workers = 1;
    cfg.queue_wait = Duration::from_millis(1);
    let server = TestServer::start(cfg).await;
    let id = upload_model(server.addr, &test_face()).await;
    let _ = upload_model(server.addr, &test_face()).await;
    let body = serde_json::to_vec(&serde_json::json!({"model": test_face()})).unwrap();
    let (status, headers, resp) =
        http(server.addr, "POST", "/v1/models", "application/json", &body).await;
    assert_eq!(status, 429);
    is_problem(&headers, &resp, 429);
    assert!(
        headers.to_ascii_lowercase().contains("retry-after:"),
        "{headers}"
    );

    // Many large renders at once on one worker with no queueing: some are refused.
    let mut tasks = Vec::new();
    for _ in 0..8 {
        let addr = server.addr;
        let path = format!("/v1/models/{id}/render?width=2048&height=2048");
        tasks.push(tokio::spawn(async move {
            http(addr, "GET", &path, "", b"").await
        }));
    }
    let mut busy = 0;
    for t in tasks {
        let (status, headers, body) = t.await.unwrap();
        if status == 503 {
            busy += 1;
            is_problem(&headers, &body, 503);
            assert!(
                headers.to_ascii_lowercase().contains("retry-after:"),
                "{headers}"
            );
        } else {
            assert_eq!(status, 200);
        }
    }
    assert!(busy > 0, "no request was refused");
    let (_, _, metrics) = http(server.addr, "GET", "/metrics", "", b"").await;
    let metrics = String::from_utf8(metrics).unwrap();
    assert!(metrics.contains("mimic_busy_rejections_total"), "{metrics}");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_documented_path_is_routed_and_index_is_served() {
    let server = TestServer::start(config("openapi")).await;
    let id = upload_model(server.addr, &test_face()).await;
    let (status, headers, body) = http(server.addr, "GET", "/openapi.json", "", b"").await;
    assert_eq!(status, 200, "{headers}");
    let doc: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(doc["openapi"], "3.1.0");
    let paths = doc["paths"].as_object().unwrap();
    assert!(paths.len() >= 12);
    for (path, ops) in paths {
        for method in ops.as_object().unwrap().keys() {
            let concrete = path.replace("{id}", &id);
            let m = method.to_ascii_uppercase();
            if m == "DELETE" {
                continue; // checked in models_round_trip_and_survive_a_restart
            }
            let (status, _, body) =
                http(server.addr, &m, &concrete, "application/json", b"{}").await;
            let unrouted = String::from_utf8_lossy(&body).contains("no resource at");
            assert!(!unrouted && status != 405, "{m} {path} answered {status}");
        }
    }
    let (status, headers, body) = http(server.addr, "GET", "/", "", b"").await;
    assert_eq!(status, 200);
    assert!(headers.contains("text/html"), "{headers}");
    assert!(String::from_utf8_lossy(&body).contains("<html"));
    let (status, _, body) = http(server.addr, "GET", "/healthz", "", b"").await;
    assert_eq!(status, 200);
    assert_eq!(
        serde_json::from_slice::<serde_json::Value>(&body).unwrap()["status"],
        "ok"
    );
    server.shutdown().await;
}

/// The models in a test server's data folder.
fn stored_models(data: &std::path::Path) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(data.join("models"))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_photo_without_a_face_is_refused_with_422_naming_the_photo() {
    let mut cfg = config("no-face");
    cfg.upload_burst = 100;
    let data = cfg.data_dir.clone();
    let server = TestServer::start(cfg).await;
    // A flat grey pair: valid images in which nothing stands out.
    let grey = png(256, 256);
    let opts = mimic::encoder::EncodeOptions::default();
    let expected = mimic::encoder::encode_pair(&grey, &grey, &opts)
        .unwrap_err()
        .to_string();
    let (ctype, body) = multipart(&[("front", &grey), ("profile", &grey)]);
    for path in ["/v1/encode", "/v1/models"] {
        let (status, headers, resp) = http(server.addr, "POST", path, &ctype, &body).await;
        assert_eq!(status, 422, "{path}: {}", String::from_utf8_lossy(&resp));
        is_problem(&headers, &resp, 422);
        let p: serde_json::Value = serde_json::from_slice(&resp).unwrap();
        assert_eq!(
            p["detail"],
            expected.as_str(),
            "{path}: the encoder's words"
        );
        assert!(expected.contains("no face found"), "{expected}");
        assert_eq!(p["refusal"], "no_face", "{p}");
        assert_eq!(p["view"], "front", "{p}");
    }
    assert!(
        stored_models(&data).is_empty(),
        "a refused build stores nothing"
    );
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_refused_rebuild_keeps_the_previous_model() {
    let cfg = config("refused-put");
    let data = cfg.data_dir.clone();
    let server = TestServer::start(cfg).await;
    let id = upload_model(server.addr, &test_face()).await;
    // Give the stored model photos in which no face can be found.
    let dir = data.join("models").join(&id);
    std::fs::write(dir.join("front.img"), png(256, 256)).unwrap();
    std::fs::write(dir.join("profile.img"), png(256, 256)).unwrap();
    let before = std::fs::read(dir.join("model.json")).unwrap();
    let (_, _, mesh0) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh"),
        "",
        b"",
    )
    .await;
    let fix = br#"{"front": {"2.1": [128, 200]}}"#;
    let path = format!("/v1/models/{id}/features");
    let (status, headers, resp) = http(server.addr, "PUT", &path, "application/json", fix).await;
    assert_eq!(status, 422, "{}", String::from_utf8_lossy(&resp));
    is_problem(&headers, &resp, 422);
    let p: serde_json::Value = serde_json::from_slice(&resp).unwrap();
    assert_eq!(p["refusal"], "no_face", "{p}");
    assert_eq!(std::fs::read(dir.join("model.json")).unwrap(), before);
    assert!(!dir.join("texture.png").exists());
    let (status, _, mesh1) = http(
        server.addr,
        "GET",
        &format!("/v1/models/{id}/mesh"),
        "",
        b"",
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(mesh0, mesh1, "the served model is unchanged");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_unknown_method_or_texture_size_is_a_400_naming_the_allowed_values() {
    let mut cfg = config("bad-method");
    cfg.upload_burst = 100;
    let server = TestServer::start(cfg).await;
    let good = png(64, 64);
    for (field, value, allowed) in [
        ("method", &b"magic"[..], "learned, thesis"),
        ("texture_size", &b"100000"[..], "16 to 2048"),
    ] {
        let (ctype, body) = multipart(&[("front", &good), ("profile", &good), (field, value)]);
        for path in ["/v1/encode", "/v1/models"] {
            let (status, headers, resp) = http(server.addr, "POST", path, &ctype, &body).await;
            assert_eq!(status, 400, "{path} {field}");
            is_problem(&headers, &resp, 400);
            let detail = String::from_utf8_lossy(&resp);
            assert!(detail.contains(allowed), "{path}: {detail}");
        }
    }
    server.shutdown().await;
}
