//! Per-episode measures, defined once and computed from the recorded
//! streams alone (episode layouts and ground truth). The env-server runs the
//! same accumulator over its own truth as it publishes it, so a recording
//! that lost a message shows up as a disagreement.

pub mod rescue;
