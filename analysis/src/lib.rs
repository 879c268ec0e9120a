//! Recordings into results, apart from the process that records them:
//!
//! - [`report`]: the paper's tables and figures from recordings
//!   (`recorder report`);
//! - [`export`]: tidy tables (Parquet, CSV) and viewer-readable copies
//!   (`recorder export`);
//! - [`watch`]: the live (or replayed) terminal view (`recorder watch`);
//! - [`cli`]: those three commands, as the binary `recorder-analysis` that
//!   `recorder` hands them to.
//!
//! Each recording is read and checked by crate `recorder`'s summary; this
//! crate adds the plots, Parquet, the terminal UI and the brain (the
//! resonance raster replays a saved brain), none of which the recording
//! process links.

pub mod cli;
pub mod export;
pub mod report;
pub mod watch;
