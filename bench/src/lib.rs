//! The runtime's benchmarks (`env-server bench*`, results in
//! docs/benchmarks.md), apart from the runtime they measure:
//!
//! - [`zenoh`]: round trips and ticks over zenoh, against the raw round
//!   trip measured in the same run; scale (many player processes);
//! - [`engines`]: the in-process engine beside its zenoh twin;
//! - [`floor`]: the machine's floor, a raw TCP ping-pong of our own;
//! - [`pong`]: the echo side of the bare zenoh round trips, and the keys;
//! - [`procfs`]: what a process has cost (CPU seconds, from /proc);
//! - [`star`]: a bare zenoh star of N pong processes, what zenoh alone
//!   lets N players reach (beside `bench-scale`'s worlds);
//! - [`routers`]: one world through router topologies (star, chain,
//!   tunnelled links).

pub mod engines;
pub mod floor;
pub mod pong;
pub mod procfs;
pub mod routers;
pub mod star;
pub mod zenoh;
