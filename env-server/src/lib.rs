//! The env-server: the only authority on a world's ground truth, as a zenoh
//! shell around the pure session engine of the `worlds` crate.
//!
//! - [`server`]: the zenoh shell around the engine (`serve`);
//! - [`launch`]: the launcher that starts a whole population from a manifest;
//! - [`sweep`]: many sessions, over zenoh or in-process (`local-engine`);
//! - [`router`], [`tunnel`] (with [`tls`]): zenoh's router, and mutual TLS
//!   between hosts, for worlds across machines;
//! - [`bench`], [`bench_engines`]: the benchmarks.
//!
//! Architecture invariant: the worlds and the engine live in `worlds`, the
//! brains in `brain`; this crate reaches brains only through `local-engine`
//! and never depends on `agent` (CI checks both with `cargo tree`).

pub mod acl;
pub mod admission;
pub mod bench;
pub mod bench_engines;
pub mod bench_routers;
pub mod cli;
pub mod error;
pub mod launch;
pub mod new_file;
pub mod router;
pub mod server;
pub mod sweep;
pub mod timing;
pub mod tls;
pub mod tunnel;
pub mod view_feed;
