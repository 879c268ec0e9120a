//! Per-episode measures, defined once and computed from the recorded
//! streams alone (episode layouts and ground truth). The env-server runs the
//! same accumulator over its own truth as it publishes it, so a recording
//! that lost a message shows up as a disagreement.

pub mod rescue;

use crate::{EpisodeSummary, Layout, Truth};

/// The accumulator for whichever world an episode's layout belongs to.
#[derive(Debug, Clone)]
pub enum EpisodeAccumulator {
    Rescue(rescue::RescueAccumulator),
}

impl EpisodeAccumulator {
    pub fn new(episode: u32, layout: &Layout) -> Self {
        match layout {
            Layout::Rescue(l) => Self::Rescue(rescue::RescueAccumulator::new(episode, l.clone())),
        }
    }

    /// Folds one tick's truth in (in tick order).
    pub fn observe(&mut self, t: &Truth) {
        match self {
            Self::Rescue(a) => a.observe(t),
        }
    }

    pub fn finish(self) -> EpisodeSummary {
        match self {
            Self::Rescue(a) => EpisodeSummary::Rescue(a.finish()),
        }
    }
}
