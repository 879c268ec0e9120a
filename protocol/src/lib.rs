//! The contract every process of the runtime shares: wire types, the codec,
//! every key expression, validated ids, seeds, action authentication, the
//! scenario manifest and the per-episode metrics computed from recordings.
//!
//! Architecture invariant: the core of this crate knows nothing of zenoh or
//! tokio. The zenoh glue the binaries share lives behind the `net` feature.

pub mod auth;
pub mod brain_config;
pub mod codec;
pub mod durable;
pub mod endpoint;
pub mod exit;
pub mod grid;
pub mod ids;
pub mod keys;
pub mod kinds;
pub mod limits;
pub mod manifest;
pub mod messages;
pub mod metrics;
pub mod rl_config;
pub mod seed;
pub mod stamp;
pub mod stats;
pub mod toml_path;
pub mod world_key;

#[cfg(feature = "net")]
pub mod log;
#[cfg(feature = "net")]
pub mod net;

pub use codec::{decode, encode, DecodeError, PROTOCOL_VERSION};
pub use grid::{Act, Cell, Emotion, Size};
pub use ids::{AgentId, IdError, SlotName, WorldId};
pub use kinds::{AgentSpec, KindDef, Role, KINDS};
pub use messages::*;

/// The version of the software, as recorded in sessions and recordings.
pub const SOFTWARE_VERSION: &str = env!("CARGO_PKG_VERSION");
