//! The world authority's runtime: the only authority on a world's ground
//! truth, as a zenoh shell around the pure session engine (crate `engine`).
//!
//! - [`server`]: the zenoh shell around the engine (`serve`), with
//!   [`admission`] (who may take a slot) and [`view_feed`] (what the
//!   watchers are shown);
//! - [`launch`]: the launcher that starts a whole population from a manifest;
//! - [`sweep`]: many sessions, over zenoh or in-process (`local-engine`);
//! - [`timing`]: tick latencies in bounded memory.
//!
//! Architecture invariants (CI checks them with `cargo tree`): this crate
//! reaches brains only through `local-engine`, never depends on `agent`,
//! and links neither the TLS stack (crate `deploy`) nor the benchmarks
//! (crate `bench`).

pub mod admission;
pub mod error;
pub mod launch;
pub mod server;
pub mod sweep;
pub mod timing;
pub mod view_feed;
