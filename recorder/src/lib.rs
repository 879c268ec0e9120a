//! The recorder: it taps a world's whole key space and writes one MCAP file
//! per session, then turns recordings into the paper's tables.
//!
//! - [`writer`]: the MCAP file of one session (a channel per key);
//! - [`reader`]: reads a recording back, also one cut short by `kill -9`;
//! - [`record`]: the zenoh shell that feeds the writer;
//! - [`summary`]: per-episode measures computed from a recording alone.

pub mod reader;
pub mod record;
pub mod report;
pub mod summary;
pub mod writer;
