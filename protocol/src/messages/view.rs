//! The live viewers' feed: what `recorder watch` shows, batched.
//!
//! A world publishes about one message per slot per tick on the streams a
//! view shows (truth, applied actions, telemetry); delivered one by one to
//! a viewer they cost the world's tick loop a publication each, and a
//! 64-player world 10 % of its ticks/s. The env-server instead copies those
//! messages, in publication order, into a [`ViewBatch`] it sends at most ten
//! times a second, and only while a viewer listens (`keys::view`, outside
//! the world's own key space, so recorders never receive it). The items
//! are the world's own messages, byte for byte: a viewer folds them exactly
//! as it folds a recording.

use serde::{Deserialize, Serialize};

/// One message of the world, as published on its own key.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ViewItem {
    /// Its key (`empathy/W/truth`, `empathy/W/shown/<slot>`, …).
    pub key: String,
    /// Milliseconds between its publication and the batch's, by the
    /// env-server's clock (so a viewer knows when each tick happened
    /// without sharing a clock with it).
    pub ago_ms: u32,
    pub data: Vec<u8>,
}

/// The watched messages published since the last batch.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ViewBatch {
    pub items: Vec<ViewItem>,
}
