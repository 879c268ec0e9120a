//! The runtime's benchmarks (`env-server bench*`, results in
//! docs/benchmarks.md), apart from the runtime they measure:
//!
//! - [`zenoh`]: round trips and ticks over zenoh, against the raw round
//!   trip measured in the same run; scale (many player processes);
//! - [`engines`]: the in-process engine beside its zenoh twin;
//! - [`routers`]: one world through router topologies (star, chain,
//!   tunnelled links).

pub mod engines;
pub mod routers;
pub mod zenoh;
