//! Per-episode measures, defined once and computed from the recorded
//! streams alone (episode layouts and ground truth). The env-server runs the
//! same accumulator over its own truth as it publishes it, so a recording
//! that lost a message shows up as a disagreement.

pub mod rescue;

use crate::{Applied, EpisodeSummary, Layout, SelfExperienceMetrics, Truth};

/// The accumulator for whichever world an episode's layout belongs to.
#[derive(Debug, Clone)]
pub enum EpisodeAccumulator {
    Rescue(rescue::RescueAccumulator),
    SelfExperience(SelfExperienceMetrics),
}

impl EpisodeAccumulator {
    pub fn new(episode: u32, layout: &Layout) -> Self {
        match layout {
            Layout::Rescue(l) => Self::Rescue(rescue::RescueAccumulator::new(episode, l.clone())),
            Layout::SelfExperience(l) => {
                Self::SelfExperience(SelfExperienceMetrics { steps: 0, hurt_ticks: vec![0; l.starts.len()] })
            }
        }
    }

    /// Folds one tick's truth in (in tick order).
    pub fn observe(&mut self, t: &Truth) {
        match self {
            Self::Rescue(a) => a.observe(t),
            Self::SelfExperience(m) => {
                m.steps = m.steps.max(t.step);
                for a in &t.agents {
                    if a.hurt {
                        if let Some(h) = m.hurt_ticks.get_mut(usize::from(a.slot)) {
                            *h += 1;
                        }
                    }
                }
            }
        }
    }

    /// Folds in one applied action (in tick order, after its tick's truth).
    pub fn observe_applied(&mut self, a: &Applied) {
        if let Self::Rescue(acc) = self {
            acc.observe_applied(a);
        }
    }

    pub fn finish(self) -> EpisodeSummary {
        match self {
            Self::Rescue(a) => EpisodeSummary::Rescue(a.finish()),
            Self::SelfExperience(m) => EpisodeSummary::SelfExperience(m),
        }
    }
}
