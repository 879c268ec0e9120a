//! The contract every process of the runtime shares: wire types, the codec,
//! every key expression, validated ids, seeds, action authentication and
//! the one table of agent kinds. What is a world's own (its rules, its
//! views, its measures) is its module's, in crate `worlds`; here it
//! travels as bytes ([`WorldPart`]).
//!
//! Architecture invariant: the core of this crate knows nothing of zenoh or
//! tokio. The zenoh glue the binaries share lives behind the `net` feature.

pub mod auth;
pub mod codec;
pub mod durable;
pub mod endpoint;
pub mod exit;
pub mod grid;
pub mod ids;
pub mod join_chain;
pub mod keys;
pub mod kinds;
pub mod limits;
pub mod messages;
pub mod seed;
pub mod stamp;
pub mod stats;
pub mod world_key;

#[cfg(feature = "net")]
pub mod log;
#[cfg(feature = "net")]
pub mod net;
#[cfg(feature = "net")]
pub mod zenoh_threads;

pub use codec::{decode, encode, DecodeError, PROTOCOL_VERSION};
pub use grid::{Act, Cell, Emotion, Size};
pub use ids::{AgentId, IdError, Role, Scenario, SlotName, WorldId};
pub use kinds::{AgentSpec, Class, KindDef, KINDS};
pub use messages::*;

/// The version of the software, as recorded in sessions and recordings.
pub const SOFTWARE_VERSION: &str = env!("CARGO_PKG_VERSION");
