//! `mimic-proto`: the wire types, codec and MPEG-4 FBA constants shared by the
//! Mimic server and every client.
//!
//! This crate is sans-IO: it encodes and decodes messages and tracks session
//! state, but it opens no sockets and depends on no async runtime. It does not
//! know how faces are deformed; it only names things (feature points, FAPs,
//! FAPUs) and carries numbers. The streaming protocol is specified in
//! `PROTOCOL.md` beside this crate.
#![forbid(unsafe_code)]

pub mod arkit;
pub mod codec;
pub mod fap;
pub mod fapu;
pub mod feature;
pub mod message;
pub mod quant;
pub mod session;
pub mod wsframe;

pub use feature::{FeatureId, ParseFeatureIdError};
pub use message::*;
