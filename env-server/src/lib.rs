//! The env-server: the only authority on a world's ground truth.
//!
//! - [`world`]: pure scenario state machines;
//! - [`engine`]: the pure session core (slots, joins, signatures, deadlines,
//!   ticks, what to publish) — no I/O;
//! - [`server`]: the zenoh shell around the engine;
//! - [`launch`]: the launcher that starts a whole population from a manifest.

pub mod bench;
pub mod engine;
pub mod launch;
pub mod local;
pub mod progress;
pub mod server;
pub mod sweep;
pub mod timing;
pub mod world;
