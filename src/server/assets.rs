//! The browser client's files, embedded at build time from `clients/web/`
//! (see `build.rs`; the client's own tests under `clients/web/test/` are left
//! out), or read from a folder given by `--static-dir`. When no `index.html`
//! exists, `/` serves a small placeholder page that links the API documents.
//!
//! Caching: every asset carries a strong `ETag` (a SHA-1 of its bytes) and
//! `Cache-Control: no-cache`, so a browser keeps its copy but revalidates it
//! on each load; a `GET`/`HEAD` whose `If-None-Match` names the current tag is
//! answered `304 Not Modified` with no body. The file names carry no content
//! hash, so a long `max-age` would keep serving an old client after an
//! upgrade; revalidation costs one small round trip instead. This module does
//! not compress, and serves no byte ranges.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use std::path::Path;

include!(concat!(env!("OUT_DIR"), "/web_assets.rs"));

/// Served at `/` when the build has no `clients/web/index.html`.
pub const PLACEHOLDER_INDEX: &str = r#"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Mimic</title></head>
<body style="font-family: sans-serif; max-width: 40em; margin: 2em auto">
<h1>Mimic server</h1>
<p>The browser client is not part of this build. The server is running:</p>
<ul>
<li><a href="/openapi.json">/openapi.json</a> — the HTTP API</li>
<li><a href="/healthz">/healthz</a>, <a href="/metrics">/metrics</a></li>
<li><a href="/v1/models/builtin">/v1/models/builtin</a> — the built-in face</li>
<li><a href="/v1/models/builtin/render?expression=happiness">a rendered frame</a></li>
<li><code>ws://…/v1/stream</code> — the streaming protocol (<code>proto/PROTOCOL.md</code>)</li>
</ul></body></html>
"#;

/// Content type by file extension.
pub fn mime(path: &str) -> &'static str {
    match path.rsplit('.').next().unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" => "application/json",
        "png" => "image/png",
        "jpg" | "jpeg" => "image/jpeg",
        "svg" => "image/svg+xml",
        "wasm" => "application/wasm",
        "fap" | "txt" | "md" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// The `Cache-Control` value of every asset: keep, but revalidate.
pub const CACHE_CONTROL: &str = "no-cache";

/// Strong entity tag of `bytes`: the first 16 hex digits of their SHA-1, quoted.
pub fn etag_of(bytes: &[u8]) -> String {
    use sha1::{Digest, Sha1};
    let digest = Sha1::digest(bytes);
    let mut tag = String::with_capacity(18);
    tag.push('"');
    for b in &digest[..8] {
        tag.push_str(&format!("{b:02x}"));
    }
    tag.push('"');
    tag
}

/// Whether an `If-None-Match` header value matches `etag` (RFC 9110 §13.1.2:
/// `*`, or a comma-separated list compared weakly, so `W/"x"` matches `"x"`).
pub fn none_match(header: &str, etag: &str) -> bool {
    header.split(',').map(str::trim).any(|candidate| {
        candidate == "*" || candidate.strip_prefix("W/").unwrap_or(candidate) == etag
    })
}

/// How a request asks for an asset: whether it may be answered 304, and the
/// `If-None-Match` it sent.
#[derive(Clone, Copy, Debug, Default)]
pub struct Conditional<'a> {
    /// `GET` or `HEAD` (only those are answered 304).
    pub safe: bool,
    pub if_none_match: Option<&'a str>,
}

impl<'a> Conditional<'a> {
    /// From a request's method and headers.
    pub fn of(method: &axum::http::Method, headers: &'a axum::http::HeaderMap) -> Self {
        Conditional {
            safe: method == axum::http::Method::GET || method == axum::http::Method::HEAD,
            if_none_match: headers
                .get(header::IF_NONE_MATCH)
                .and_then(|v| v.to_str().ok()),
        }
    }
}

fn respond(path: &str, body: &[u8], etag: &str, cond: Conditional<'_>) -> Response {
    let not_modified = cond.safe && cond.if_none_match.is_some_and(|h| none_match(h, etag));
    let mut r = if not_modified {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        let mut r = (StatusCode::OK, body.to_vec()).into_response();
        r.headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(mime(path)));
        r
    };
    let h = r.headers_mut();
    h.insert(
        header::CACHE_CONTROL,
        HeaderValue::from_static(CACHE_CONTROL),
    );
    if let Ok(v) = HeaderValue::from_str(etag) {
        h.insert(header::ETAG, v);
    }
    r
}

/// Entity tags of the embedded assets, in `WEB_ASSETS` order, computed once.
fn embedded_etags() -> &'static [String] {
    static TAGS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    TAGS.get_or_init(|| WEB_ASSETS.iter().map(|(_, b)| etag_of(b)).collect())
}

/// The asset at URL `path` (`/` means `/index.html`), if any, answered
/// `304` when `cond` names its current entity tag.
pub fn lookup(path: &str, static_dir: Option<&Path>, cond: Conditional<'_>) -> Option<Response> {
    let path = if path == "/" || path.is_empty() {
        "/index.html"
    } else {
        path
    };
    if let Some(dir) = static_dir {
        // Only plain relative components: no `..`, no absolute paths.
        let rel = path.trim_start_matches('/');
        let safe = rel
            .split('/')
            .all(|c| !c.is_empty() && c != ".." && c != "." && !c.contains('\\'));
        if safe {
            if let Ok(bytes) = std::fs::read(dir.join(rel)) {
                return Some(respond(path, &bytes, &etag_of(&bytes), cond));
            }
        }
    }
    if let Some(i) = WEB_ASSETS.iter().position(|(p, _)| *p == path) {
        return Some(respond(path, WEB_ASSETS[i].1, &embedded_etags()[i], cond));
    }
    if path == "/index.html" {
        static PLACEHOLDER_TAG: std::sync::OnceLock<String> = std::sync::OnceLock::new();
        let tag = PLACEHOLDER_TAG.get_or_init(|| etag_of(PLACEHOLDER_INDEX.as_bytes()));
        return Some(respond(path, PLACEHOLDER_INDEX.as_bytes(), tag, cond));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn get(path: &str, if_none_match: Option<&str>) -> Response {
        let cond = Conditional {
            safe: true,
            if_none_match,
        };
        lookup(path, None, cond).expect("asset exists")
    }

    fn etag(r: &Response) -> String {
        r.headers()[header::ETAG].to_str().unwrap().to_owned()
    }

    #[test]
    fn entity_tags_are_quoted_content_hashes() {
        let a = etag_of(b"one");
        assert_eq!(a.len(), 18);
        assert!(a.starts_with('"') && a.ends_with('"'));
        assert_eq!(a, etag_of(b"one"));
        assert_ne!(a, etag_of(b"two"));
    }

    #[test]
    fn if_none_match_compares_weakly_and_takes_lists_and_star() {
        assert!(none_match("\"abc\"", "\"abc\""));
        assert!(none_match("W/\"abc\"", "\"abc\""));
        assert!(none_match("\"x\", \"abc\"", "\"abc\""));
        assert!(none_match("*", "\"abc\""));
        assert!(!none_match("\"abd\"", "\"abc\""));
        assert!(!none_match("abc", "\"abc\""));
    }

    #[test]
    fn index_revalidates_to_304_with_its_tag_and_200_otherwise() {
        let first = get("/", None);
        assert_eq!(first.status(), StatusCode::OK);
        assert_eq!(first.headers()[header::CACHE_CONTROL], CACHE_CONTROL);
        let tag = etag(&first);
        let again = get("/index.html", Some(&tag));
        assert_eq!(again.status(), StatusCode::NOT_MODIFIED);
        assert_eq!(etag(&again), tag);
        assert!(again.headers().get(header::CONTENT_TYPE).is_none());
        let stale = get("/", Some("\"0000000000000000\""));
        assert_eq!(stale.status(), StatusCode::OK);
    }

    #[test]
    fn unsafe_methods_are_never_answered_304() {
        let tag = etag(&get("/", None));
        let cond = Conditional {
            safe: false,
            if_none_match: Some(&tag),
        };
        assert_eq!(lookup("/", None, cond).unwrap().status(), StatusCode::OK);
    }

    #[test]
    fn static_dir_files_get_tags_of_their_current_bytes() {
        let dir = std::env::temp_dir().join(format!("mimic-assets-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("a.js");
        std::fs::write(&file, "let a = 1;").unwrap();
        let cond = Conditional::default();
        let r1 = lookup("/a.js", Some(&dir), cond).unwrap();
        assert_eq!(etag(&r1), etag_of(b"let a = 1;"));
        std::fs::write(&file, "let a = 2;").unwrap();
        let stale = Conditional {
            safe: true,
            if_none_match: Some(r1.headers()[header::ETAG].to_str().unwrap()),
        };
        let r2 = lookup("/a.js", Some(&dir), stale).unwrap();
        assert_eq!(r2.status(), StatusCode::OK, "changed file: full answer");
        assert_eq!(etag(&r2), etag_of(b"let a = 2;"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_clients_tests_are_not_embedded() {
        assert!(WEB_ASSETS.iter().any(|(p, _)| *p == "/app.js"));
        assert!(WEB_ASSETS.iter().all(|(p, _)| !p.starts_with("/test/")));
    }
}
