//! Recordings: one session per MCAP file, written the same way whichever
//! engine ran the session, and read back by every analysis.
//!
//! - [`writer`]: the MCAP file (a channel per key, zstd chunks, metadata);
//! - [`session_file`]: what a session's file holds and when it is flushed —
//!   the one policy the zenoh recorder and the in-process engine share;
//! - [`reader`]: reads a recording back, also one cut short by `kill -9`;
//! - [`diff`]: whether two recordings hold the same session;
//! - [`sweep_dir`]: a sweep's directory (its plan, and how it went);
//! - [`json`]: any recorded payload as JSON;
//! - [`error`]: what can go wrong, by kind.
//!
//! Architecture invariant: no zenoh, no tokio (`cargo tree -p recording`),
//! so the in-process engine writes recordings without the transport.

pub mod diff;
pub mod error;
pub mod json;
pub mod reader;
pub mod recorded;
pub mod session_file;
pub mod sweep_dir;
pub mod upgrade;
pub mod writer;
