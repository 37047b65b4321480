//! Mimic turns two photos of a person into a personalised, muscle-driven 3D
//! face and animates it live from a compact MPEG-4-style parameter stream.
//!
//! It implements B. Erol, *Modeling and Animating Personalized Faces* (2002),
//! on top of Keith Waters' linear muscle model.
//!
//! # Layout
//! - [`face`] — the face model: mesh, regions, feature vertices, muscles, jaw, eyes.
//! - [`muscle`] — Waters' linear muscle (geoface and thesis laws) and the sphincter.
//! - [`pose`] — applies a face state to a model: muscles, jaw, head, normals.
//! - [`render`] — CPU rasterizer: wireframe, flat, Gouraud, textured; overlays; encoders.
//! - [`anim`] — animation states, key-frame files, interpolation, expressions, FAP/ARKit input.
//! - [`encoder`] — feature points from a frontal and a profile photo (a learned landmark
//!   model, or the thesis' image analysis), plausibility checks and refusals; FDP, FAPUs,
//!   parameters.
//! - [`personalize`] — the one photo-pair-to-model pipeline (CLI and server); deforms the
//!   generic face to a person; texture from the photos.
//! - [`server`] — HTTP model building and WebSocket streaming.
//! - [`store`] — model storage (on disk by default).
//! - [`files`] — reading a local input file whole, with a size limit.
//! - [`cli`] — the `mimic` command's subcommands.
//!
//! Wire types and MPEG-4 constants live in the `mimic-proto` crate (`proto/`).
#![forbid(unsafe_code)]

pub mod anim;
pub mod cli;
pub mod encoder;
pub mod face;
pub mod files;
pub mod muscle;
pub mod personalize;
pub mod pose;
pub mod render;
pub mod server;
pub mod store;

pub use mimic_proto as proto;
