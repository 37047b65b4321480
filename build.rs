//! Embeds every file under `clients/web/` except its unit tests
//! (`clients/web/test/`) into the binary (see `src/server/assets.rs`), so
//! `cargo run -- serve` serves the browser client with no extra step. Files
//! are listed at build time; editing or adding one triggers a rebuild.

use std::fmt::Write;
use std::path::{Path, PathBuf};

fn walk(dir: &Path, skip: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with('.') || name == "node_modules" || p == skip {
            continue;
        }
        if p.is_dir() {
            walk(&p, skip, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let web = root.join("clients").join("web");
    println!("cargo:rerun-if-changed=clients/web");
    let mut files = Vec::new();
    // The client's unit tests run under node (tests/web_client_js.rs); a browser never needs them.
    walk(&web, &web.join("test"), &mut files);
    let mut code = String::from("/// (URL path, file bytes) of every embedded web asset.\npub static WEB_ASSETS: &[(&str, &[u8])] = &[\n");
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        let Ok(rel) = f.strip_prefix(&web) else {
            continue;
        };
        let url = rel.to_string_lossy().replace('\\', "/");
        let _ = writeln!(
            code,
            "    ({:?}, include_bytes!({:?})),",
            format!("/{url}"),
            f.display().to_string()
        );
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default()).join("web_assets.rs");
    if let Err(e) = std::fs::write(&out, code) {
        panic!("cannot write {}: {e}", out.display());
    }
}
