//! The recorder: it taps a world's whole key space and writes one MCAP file
//! per session.
//!
//! - [`record`]: the zenoh shell that feeds a session's file (the file
//!   itself, its reader and `diff` are the `recording` crate, which the
//!   in-process engine shares);
//! - [`summary`]: per-episode measures computed from a recording alone,
//!   checked against the env-server's own;
//! - [`cli`]: `record`, `summary`, `diff`, `dump`; `report`, `export` and
//!   `watch` are handed to `recorder-analysis` (crate `analysis`), so this
//!   process links no plots, Parquet, terminal UI or brain.

pub mod cli;
pub mod error;
pub mod record;
pub mod summary;
