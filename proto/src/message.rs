//! The messages of the `/v1/stream` WebSocket protocol (see `PROTOCOL.md`).
//!
//! Every message is one WebSocket message: binary frames carry the postcard
//! encoding, text frames the JSON encoding of the same Rust types (for
//! debugging). This module only declares the types and their limits; encoding
//! lives in [`crate::codec`], ordering rules in [`crate::session`].

use serde::{Deserialize, Serialize};

/// The protocol version this crate speaks. A client offers a range in its
/// [`Hello`]; the server answers with the highest version both support.
pub const PROTOCOL_VERSION: u16 = 1;

/// Longest room name or model id, in bytes.
pub const MAX_NAME_LEN: usize = 64;
/// Most muscle contractions in one sender frame.
pub const MAX_CONTRACTIONS: usize = 256;
/// Most ARKit weights in one sender frame (Apple defines 52).
pub const MAX_ARKIT_WEIGHTS: usize = 64;
/// Number of MPEG-4 FAPs (1 and 2 are visemes/expressions, 3–68 low-level).
pub const FAP_COUNT: usize = 68;
/// Bytes in a FAP mask: one bit per FAP, FAP 1 in bit 0 of byte 0.
pub const FAP_MASK_BYTES: usize = FAP_COUNT.div_ceil(8);
/// Largest image a receiver may ask for, per side, in pixels.
pub const MAX_IMAGE_SIDE: u16 = 2048;

/// Which side of a room a connection is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Sends animation frames; at most one per room.
    Sender,
    /// Receives vertices or images; many per room.
    Receiver,
}

/// How a server-rendered image is shaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RenderMode {
    Wireframe,
    Flat,
    Gouraud,
    Textured,
}

/// Image container of a rendered frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImageFormat {
    /// Baseline JPEG with the given quality (1–100).
    Jpeg {
        quality: u8,
    },
    Png,
}

/// What a receiver wants per frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// Deformed vertex positions, quantised to 16 bits in the box sent in
    /// [`ModelInit`]; with `delta`, frames after the first are differences
    /// from the previous frame this receiver got.
    Vertices { delta: bool },
    /// A server-rendered image of the face.
    Frames {
        width: u16,
        height: u16,
        mode: RenderMode,
        format: ImageFormat,
    },
}

/// First message of every connection (client → server).
///
/// Its layout is frozen across protocol versions: the version range comes first
/// so any server can answer with a version error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// Oldest protocol version the client speaks.
    pub version_min: u16,
    /// Newest protocol version the client speaks.
    pub version_max: u16,
    pub role: Role,
    /// Room name: 1–64 bytes of `A–Z a–z 0–9 _ -`.
    pub room: String,
    /// Model id (`builtin` or an id from `POST /v1/models`). Senders choose the
    /// room's model; a receiver's value must match it or be empty.
    pub model: String,
    /// Required for receivers, absent for senders.
    pub output: Option<Output>,
}

impl Hello {
    /// A hello speaking exactly this crate's [`PROTOCOL_VERSION`].
    pub fn current(role: Role, room: &str, model: &str, output: Option<Output>) -> Hello {
        Hello {
            version_min: PROTOCOL_VERSION,
            version_max: PROTOCOL_VERSION,
            role,
            room: room.into(),
            model: model.into(),
            output,
        }
    }
}

/// One animation input. All kinds become one face state on the server.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnimInput {
    /// Direct control: head rotation (pitch, yaw, roll in degrees), jaw
    /// (thesis units 0–4), one contraction per model muscle (model order;
    /// missing entries are 0), optional gaze (yaw, pitch in degrees).
    Muscles {
        head: [f32; 3],
        jaw: f32,
        contractions: Vec<f32>,
        gaze: Option<[f32; 2]>,
    },
    /// An MPEG-4 FAP frame: `mask` has one bit per FAP (FAP n in bit (n-1)%8
    /// of byte (n-1)/8); `values` has one value in FAPU units per set bit, in
    /// FAP order.
    Fap { mask: Vec<u8>, values: Vec<i32> },
    /// ARKit blend-shape weights in 0–1, in the order of
    /// [`crate::arkit::BLENDSHAPES`]; missing trailing entries are 0.
    Arkit { weights: Vec<f32> },
}

/// One frame from a sender.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SenderFrame {
    /// Increases by at least one per frame; older or repeated numbers are ignored.
    pub seq: u32,
    /// Sender clock in microseconds, echoed to receivers unchanged.
    pub timestamp_us: u64,
    pub input: AnimInput,
}

/// Messages a client sends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClientMessage {
    Hello(Hello),
    Frame(SenderFrame),
    /// Orderly leave; the server closes with 1000.
    Bye,
}

/// Server's answer to an accepted [`Hello`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Welcome {
    /// The negotiated protocol version.
    pub version: u16,
    pub role: Role,
    pub room: String,
    /// The room's model id.
    pub model: String,
    /// Whether the room currently has a sender.
    pub sender_present: bool,
}

/// Everything a vertex receiver needs once before the first frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelInit {
    pub model: String,
    pub vertex_count: u32,
    /// Triangles as vertex indices, three per triangle, counter-clockwise.
    pub triangles: Vec<u32>,
    /// Texture coordinates (u, v per vertex, origin bottom-left), if the model has a texture.
    pub uvs: Option<Vec<f32>>,
    /// Where to `GET` the texture (relative to the server), if any.
    pub texture_url: Option<String>,
    /// Muscle names in model order (the order of `contractions`).
    pub muscles: Vec<String>,
    /// Expression names the model defines.
    pub expressions: Vec<String>,
    /// Quantisation box: a coordinate c is sent as
    /// round((c - min) / (max - min) × 65535), clamped.
    pub quant_min: [f32; 3],
    pub quant_max: [f32; 3],
}

/// The positions of one vertex frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VertexData {
    /// x, y, z per vertex as little-endian u16 (6 bytes per vertex).
    Absolute(Vec<u8>),
    /// Per component, the wrapping difference (mod 65536) from server frame
    /// `base`, as i16, zigzag-varint coded like postcard integers.
    Delta { base: u32, deltas: Vec<u8> },
}

/// One vertex frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VertexFrame {
    /// Sender's sequence number and timestamp, for latency measurement.
    pub seq: u32,
    pub timestamp_us: u64,
    /// Server frame counter of the room (consecutive; base of deltas).
    pub frame: u32,
    pub data: VertexData,
}

/// One server-rendered frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImageFrame {
    pub seq: u32,
    pub timestamp_us: u64,
    pub frame: u32,
    pub width: u16,
    pub height: u16,
    pub format: ImageFormat,
    /// The encoded JPEG or PNG file.
    pub data: Vec<u8>,
}

/// Periodic per-connection counters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Frames written to this connection (receivers) or accepted (senders).
    pub frames: u64,
    /// Frames skipped because this receiver was slow (latest frame wins), or
    /// sender frames ignored as out of order.
    pub dropped: u64,
    /// Receivers in the room.
    pub receivers: u32,
}

/// Typed error reasons; each maps to a WebSocket close code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorCode {
    /// Message could not be decoded.
    Malformed,
    /// Message longer than the server accepts.
    TooLarge,
    /// Valid message at the wrong time (e.g. a frame before hello).
    OutOfOrder,
    /// No common protocol version.
    UnsupportedVersion,
    /// A field is out of range (room name, sizes, non-finite numbers…).
    InvalidField,
    UnknownModel,
    /// The room already has a sender.
    SenderTaken,
    RoomFull,
    /// The server is at capacity.
    Busy,
    /// The connection sent nothing for too long.
    Idle,
    /// The room expired or the server is shutting down.
    Gone,
    Internal,
}

impl ErrorCode {
    /// The WebSocket close code sent after an error message with this code.
    pub const fn close_code(self) -> u16 {
        match self {
            ErrorCode::Malformed => 1007,
            ErrorCode::TooLarge => 1009,
            ErrorCode::OutOfOrder => 1002,
            ErrorCode::UnsupportedVersion => 4001,
            ErrorCode::InvalidField => 4002,
            ErrorCode::UnknownModel => 4003,
            ErrorCode::SenderTaken => 4004,
            ErrorCode::RoomFull => 4005,
            ErrorCode::Busy => 1013,
            ErrorCode::Idle => 4006,
            ErrorCode::Gone => 1001,
            ErrorCode::Internal => 1011,
        }
    }
}

/// Error report sent just before the server closes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ErrorMessage {
    pub code: ErrorCode,
    pub message: String,
}

/// Messages the server sends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ServerMessage {
    Welcome(Welcome),
    ModelInit(ModelInit),
    Vertices(VertexFrame),
    Image(ImageFrame),
    Stats(Stats),
    /// The room's sender joined (`true`) or left (`false`).
    Sender {
        present: bool,
    },
    Error(ErrorMessage),
}

/// Postcard variant index of [`ServerMessage::Vertices`] (first byte of its encoding).
pub const TAG_VERTICES: u8 = 2;
/// Postcard variant index of [`ServerMessage::Image`].
pub const TAG_IMAGE: u8 = 3;
