//! The OpenAPI 3.1 document served at `/openapi.json`.
//!
//! Written by hand as a `serde_json` value rather than generated with utoipa:
//! the API is small, the document stays next to one file of handlers, and it
//! avoids a proc-macro dependency tree on a build machine with two shared
//! cores. `tests/server_http.rs` checks that every documented path is routed
//! (none answers 404/405), so the document cannot silently drift.

use serde_json::{json, Value};

fn problem_responses() -> Value {
    json!({
        "400": {"$ref": "#/components/responses/Problem"},
        "404": {"$ref": "#/components/responses/Problem"},
        "413": {"$ref": "#/components/responses/Problem"},
        "415": {"$ref": "#/components/responses/Problem"},
        "422": {"$ref": "#/components/responses/Problem"},
        "429": {"$ref": "#/components/responses/Busy"},
        "503": {"$ref": "#/components/responses/Busy"}
    })
}

fn with_problems(ok: Value) -> Value {
    let mut r = problem_responses();
    if let (Some(map), Some(ok)) = (r.as_object_mut(), ok.as_object()) {
        for (k, v) in ok {
            map.insert(k.clone(), v.clone());
        }
    }
    r
}

fn id_param() -> Value {
    json!({"name": "id", "in": "path", "required": true,
           "description": "`builtin` or a model id from POST /v1/models (26 characters a-z, 2-7)",
           "schema": {"type": "string"}})
}

fn pose_params() -> Vec<Value> {
    let q = |name: &str, ty: &str, desc: &str| json!({"name": name, "in": "query", "required": false, "description": desc, "schema": {"type": ty}});
    vec![
        id_param(),
        q("expression", "string", "expression name, e.g. happiness"),
        q(
            "muscles",
            "string",
            "NAME=VALUE or INDEX=VALUE pairs, comma separated (override the expression)",
        ),
        q("jaw", "number", "jaw value, thesis units 0–4"),
        q("head", "string", "pitch,yaw,roll in degrees"),
    ]
}

/// The whole document.
pub fn document() -> Value {
    let photos = json!({"multipart/form-data": {"schema": {"type": "object", "required": ["front", "profile"],
        "properties": {"front": {"type": "string", "format": "binary", "description": "frontal photo (PNG/JPEG/WebP)"},
                       "profile": {"type": "string", "format": "binary", "description": "profile photo facing right"},
                       "name": {"type": "string"},
                       "method": {"enum": ["learned", "thesis"], "description": "how the encoder finds the points (default learned)"},
                       "texture_size": {"type": "integer", "minimum": 16, "maximum": 2048,
                                        "description": "texture side of a built model (default 1024, as `mimic build`)"}}}}});
    let mut render_params = pose_params();
    let q = |name: &str, schema: Value, desc: &str| json!({"name": name, "in": "query", "required": false, "description": desc, "schema": schema});
    render_params.push(q(
        "mode",
        json!({"enum": ["wireframe", "flat", "gouraud", "textured"]}),
        "render mode (default gouraud)",
    ));
    render_params.push(q(
        "lighting",
        json!({"enum": ["portrait", "unlit"]}),
        "portrait (default) or unlit: no lights, the texture as it is",
    ));
    render_params.push(q(
        "width",
        json!({"type": "integer", "minimum": 1, "maximum": 2048}),
        "default 512",
    ));
    render_params.push(q(
        "height",
        json!({"type": "integer", "minimum": 1, "maximum": 2048}),
        "default 512",
    ));
    render_params.push(q(
        "format",
        json!({"type": "string"}),
        "png (default), jpeg or jpeg:QUALITY",
    ));
    json!({
        "openapi": "3.1.0",
        "info": {"title": "Mimic", "version": env!("CARGO_PKG_VERSION"),
                 "description": "Personalised muscle-driven faces from two photos, animated live. The streaming protocol on /v1/stream is specified in proto/PROTOCOL.md."},
        "paths": {
            "/healthz": {"get": {"summary": "Liveness", "responses": {"200": {"description": "ok",
                "content": {"application/json": {"schema": {"type": "object"}}}}}}},
            "/metrics": {"get": {"summary": "Prometheus metrics", "responses": {"200": {"description": "text exposition format",
                "content": {"text/plain": {"schema": {"type": "string"}}}}}}},
            "/openapi.json": {"get": {"summary": "This document", "responses": {"200": {"description": "OpenAPI 3.1"}}}},
            "/v1/stream": {"get": {"summary": "WebSocket animation stream (proto/PROTOCOL.md)",
                "responses": {"101": {"description": "switching protocols"}, "426": {"$ref": "#/components/responses/Problem"}}}},
            "/v1/encode": {"post": {"summary": "Feature points, FDP, FAPUs, §5.2 parameters, method and checks of a photo pair",
                "requestBody": {"required": true, "content": photos},
                "responses": with_problems(json!({"200": {"description": "encoder result", "content": {"application/json": {"schema": {"type": "object"}}}}}))}},
            "/v1/models": {"post": {"summary": "Build a model from photos, from features (JSON) or upload a complete model (JSON)",
                "requestBody": {"required": true, "content": {
                    "multipart/form-data": photos["multipart/form-data"],
                    "application/json": {"schema": {"type": "object", "properties": {
                        "name": {"type": "string"},
                        "model": {"type": "object", "description": "a complete face model"},
                        "features": {"type": "object", "description": "feature points / FDP to personalise the generic face"}}}}}},
                "responses": with_problems(json!({"201": {"description": "created; Location names the model. A photo build also answers `encoding` (the encoder's `method`, `checks`, `profile_mirrored`) and the personalisation `warnings`",
                    "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ModelMeta"}}}}}))}},
            "/v1/models/{id}": {
                "get": {"summary": "Model description", "parameters": [id_param()],
                    "responses": with_problems(json!({"200": {"description": "model", "content": {"application/json": {"schema": {"type": "object"}}}}}))},
                "delete": {"summary": "Delete a stored model", "parameters": [id_param()],
                    "responses": with_problems(json!({"204": {"description": "deleted"}, "409": {"$ref": "#/components/responses/Problem"}}))}},
            "/v1/models/{id}/features": {"put": {"summary": "Correct feature points and rebuild",
                "parameters": [id_param()],
                "requestBody": {"required": true, "content": {"application/json": {"schema": {"type": "object"}}}},
                "responses": with_problems(json!({"200": {"description": "rebuilt: `meta`, `encoding` (method, checks, profile_mirrored) and `warnings`; a failed or refused rebuild keeps the previous model"}}))}},
            "/v1/models/{id}/mesh": {"get": {"summary": "Posed mesh as JSON", "parameters": pose_params(),
                "responses": with_problems(json!({"200": {"description": "positions, normals, triangles, uvs", "content": {"application/json": {"schema": {"type": "object"}}}}}))}},
            "/v1/models/{id}/mesh.obj": {"get": {"summary": "Posed mesh as Wavefront OBJ", "parameters": pose_params(),
                "responses": with_problems(json!({"200": {"description": "OBJ text", "content": {"model/obj": {"schema": {"type": "string"}}}}}))}},
            "/v1/models/{id}/mesh.glb": {"get": {"summary": "Posed mesh as binary glTF 2.0 with texture", "parameters": pose_params(),
                "responses": with_problems(json!({"200": {"description": "GLB", "content": {"model/gltf-binary": {"schema": {"type": "string", "format": "binary"}}}}}))}},
            "/v1/models/{id}/texture.png": {"get": {"summary": "The model's texture", "parameters": [id_param()],
                "responses": with_problems(json!({"200": {"description": "PNG", "content": {"image/png": {"schema": {"type": "string", "format": "binary"}}}}}))}},
            "/v1/models/{id}/render": {"get": {"summary": "Render the model posed", "parameters": render_params,
                "responses": with_problems(json!({"200": {"description": "image", "content": {
                    "image/png": {"schema": {"type": "string", "format": "binary"}},
                    "image/jpeg": {"schema": {"type": "string", "format": "binary"}}}}}))}}
        },
        "components": {
            "schemas": {
                "Problem": {"type": "object", "description": "RFC 9457 problem details. A refused photo pair (422) also has `refusal` (the kind, e.g. no_face) and `view` (front, profile or null for the pair).",
                    "properties": {"type": {"type": "string"}, "title": {"type": "string"},
                                   "status": {"type": "integer"}, "detail": {"type": "string"},
                                   "refusal": {"type": "string"}, "view": {"enum": ["front", "profile", null]}}},
                "ModelMeta": {"type": "object", "properties": {
                    "id": {"type": "string"}, "name": {"type": "string"}, "source": {"type": "string"},
                    "created": {"type": "integer"}, "has_texture": {"type": "boolean"},
                    "vertex_count": {"type": "integer"}, "muscle_count": {"type": "integer"},
                    "method": {"enum": ["learned", "thesis"], "description": "encoder method of a photo build (rebuilds reuse it)"},
                    "texture_size": {"type": "integer"}}}
            },
            "responses": {
                "Problem": {"description": "error", "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}},
                "Busy": {"description": "refused for now; see Retry-After",
                    "headers": {"Retry-After": {"schema": {"type": "integer"}, "description": "seconds"}},
                    "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}}
            }
        }
    })
}
