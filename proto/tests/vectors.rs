//! Test vectors of PROTOCOL.md: each example message must encode to exactly the
//! hex bytes and JSON printed in the document, and decode back. A JavaScript
//! decoder is tested against the same table.

use mimic_proto::codec::*;
use mimic_proto::*;

/// (name, message) pairs of client messages documented in PROTOCOL.md.
fn client_examples() -> Vec<(&'static str, ClientMessage)> {
    vec![
        (
            "hello-sender",
            ClientMessage::Hello(Hello {
                version_min: 1,
                version_max: 1,
                role: Role::Sender,
                room: "demo".into(),
                model: "builtin".into(),
                output: None,
            }),
        ),
        (
            "hello-receiver-vertices",
            ClientMessage::Hello(Hello {
                version_min: 1,
                version_max: 2,
                role: Role::Receiver,
                room: "demo".into(),
                model: String::new(),
                output: Some(Output::Vertices { delta: true }),
            }),
        ),
        (
            "hello-receiver-frames",
            ClientMessage::Hello(Hello {
                version_min: 1,
                version_max: 1,
                role: Role::Receiver,
                room: "demo".into(),
                model: String::new(),
                output: Some(Output::Frames {
                    width: 256,
                    height: 256,
                    mode: RenderMode::Gouraud,
                    format: ImageFormat::Jpeg { quality: 80 },
                }),
            }),
        ),
        (
            "frame-muscles",
            ClientMessage::Frame(SenderFrame {
                seq: 7,
                timestamp_us: 1_000_000,
                input: AnimInput::Muscles {
                    head: [0.0, 10.0, 0.0],
                    jaw: 0.5,
                    contractions: vec![1.0, 0.0],
                    gaze: None,
                },
            }),
        ),
        (
            "frame-fap",
            ClientMessage::Frame(SenderFrame {
                seq: 8,
                timestamp_us: 1_040_000,
                input: {
                    let (mask, values) = fap_mask_from(&[(3, 200), (12, -40)]);
                    AnimInput::Fap { mask, values }
                },
            }),
        ),
        (
            "frame-arkit",
            ClientMessage::Frame(SenderFrame {
                seq: 9,
                timestamp_us: 1_080_000,
                input: AnimInput::Arkit {
                    weights: vec![0.0, 0.25],
                },
            }),
        ),
        ("bye", ClientMessage::Bye),
    ]
}

/// (name, message) pairs of server messages documented in PROTOCOL.md.
fn server_examples() -> Vec<(&'static str, ServerMessage)> {
    vec![
        (
            "welcome",
            ServerMessage::Welcome(Welcome {
                version: 1,
                role: Role::Receiver,
                room: "demo".into(),
                model: "builtin".into(),
                sender_present: true,
            }),
        ),
        (
            "model-init",
            ServerMessage::ModelInit(ModelInit {
                model: "builtin".into(),
                vertex_count: 3,
                triangles: vec![0, 1, 2],
                uvs: Some(vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0]),
                texture_url: Some("/v1/models/builtin/texture.png".into()),
                muscles: vec!["zygomatic_major_r".into()],
                expressions: vec!["neutral".into()],
                quant_min: [-1.0, -1.0, -1.0],
                quant_max: [1.0, 1.0, 1.0],
            }),
        ),
        (
            "vertices-absolute",
            ServerMessage::Vertices(VertexFrame {
                seq: 7,
                timestamp_us: 1_000_000,
                frame: 1,
                data: VertexData::Absolute(quant::to_le_bytes(&[0, 32768, 65535])),
            }),
        ),
        (
            "vertices-delta",
            ServerMessage::Vertices(VertexFrame {
                seq: 8,
                timestamp_us: 1_040_000,
                frame: 2,
                data: VertexData::Delta {
                    base: 1,
                    deltas: quant::encode_delta(&[0, 32768, 65535], &[1, 32768, 65400]),
                },
            }),
        ),
        (
            "image",
            ServerMessage::Image(ImageFrame {
                seq: 7,
                timestamp_us: 1_000_000,
                frame: 1,
                width: 2,
                height: 2,
                format: ImageFormat::Png,
                data: vec![0x89, 0x50, 0x4e, 0x47],
            }),
        ),
        (
            "stats",
            ServerMessage::Stats(Stats {
                frames: 300,
                dropped: 2,
                receivers: 5,
            }),
        ),
        ("sender-left", ServerMessage::Sender { present: false }),
        (
            "error",
            ServerMessage::Error(ErrorMessage {
                code: ErrorCode::OutOfOrder,
                message: "hello sent twice".into(),
            }),
        ),
    ]
}

fn hex(bytes: &[u8]) -> String {
    bytes
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn protocol_md() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/PROTOCOL.md"))
        .expect("PROTOCOL.md next to proto/Cargo.toml")
}

/// The document's table row for a vector: `| name | hex | json |`.
fn row(name: &str, bin: &[u8], json: &str) -> String {
    format!("| `{name}` | `{}` | `{json}` |", hex(bin))
}

/// Asserts every example's table row is in PROTOCOL.md and that each
/// example decodes back from both its binary and its JSON form.
fn check_vectors<M: PartialEq + std::fmt::Debug, E: std::fmt::Debug>(
    examples: Vec<(&str, M)>,
    encode: impl Fn(&M) -> (Vec<u8>, String),
    decode_binary: impl Fn(&[u8]) -> Result<M, E>,
    decode_json: impl Fn(&str) -> Result<M, E>,
) {
    let md = protocol_md();
    let missing: Vec<String> = examples
        .iter()
        .map(|(name, msg)| {
            let (bin, json) = encode(msg);
            row(name, &bin, &json)
        })
        .filter(|l| !md.contains(l.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "PROTOCOL.md lacks or differs for these vectors:\n{}",
        missing.join("\n")
    );
    for (name, msg) in examples {
        let (bin, json) = encode(&msg);
        assert_eq!(decode_binary(&bin).unwrap(), msg, "{name} binary");
        assert_eq!(decode_json(&json).unwrap(), msg, "{name} json");
    }
}

#[test]
fn client_vectors_match_protocol_md_and_round_trip() {
    check_vectors(
        client_examples(),
        |m| (to_binary(m), to_json(m)),
        decode_client_binary,
        decode_client_json,
    );
}

#[test]
fn server_vectors_match_protocol_md_and_round_trip() {
    check_vectors(
        server_examples(),
        |m| (to_binary(m), to_json(m)),
        decode_server_binary,
        decode_server_json,
    );
}

#[test]
fn frame_header_peek_reads_vertex_and_image_vectors() {
    for (name, msg) in server_examples() {
        let bin = to_binary(&msg);
        let header = peek_frame_header(&bin);
        match &msg {
            ServerMessage::Vertices(v) => {
                let h = header.unwrap();
                assert_eq!(
                    (h.tag, h.seq, h.timestamp_us, h.frame),
                    (TAG_VERTICES, v.seq, v.timestamp_us, v.frame)
                );
            }
            ServerMessage::Image(i) => {
                let h = header.unwrap();
                assert_eq!(
                    (h.tag, h.seq, h.timestamp_us, h.frame),
                    (TAG_IMAGE, i.seq, i.timestamp_us, i.frame)
                );
            }
            _ => assert_eq!(header, None, "{name}"),
        }
    }
}

#[test]
fn documented_close_codes_match_error_codes() {
    let md = protocol_md();
    for code in [
        ErrorCode::Malformed,
        ErrorCode::TooLarge,
        ErrorCode::OutOfOrder,
        ErrorCode::UnsupportedVersion,
        ErrorCode::InvalidField,
        ErrorCode::UnknownModel,
        ErrorCode::SenderTaken,
        ErrorCode::RoomFull,
        ErrorCode::Busy,
        ErrorCode::Idle,
        ErrorCode::Gone,
        ErrorCode::Internal,
    ] {
        let name = to_json(&code);
        let line = format!("| {name} | {} |", code.close_code());
        assert!(
            md.contains(&line),
            "PROTOCOL.md close-code table lacks `{line}`"
        );
    }
}
