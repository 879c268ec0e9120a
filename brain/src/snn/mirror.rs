//! Mirror / motor M [ours: 40 neurons, like P and E]: the neurons that
//! produce the outward expression — M− a distressed face, M+ a calm one.
//! What the agent shows is read off M, so an agent that feels another's
//! distress strongly enough shows it too (emotional contagion).

use super::lif::Population;
use super::perception::{HALF, NEG};
use protocol::Emotion;

#[derive(Debug, Clone)]
pub struct Mirror {
    pub pop: Population,
}

impl Mirror {
    pub fn new() -> Self {
        Self { pop: Population::new(2 * HALF) }
    }

    /// The expression M produced in the window.
    pub fn expression(&self, full: u32, threshold: f32) -> Emotion {
        expression(self.pop.spikes(NEG), full, threshold)
    }
}

/// The expression for `m_neg` M− spikes: distress when M− fired at least
/// `threshold` of `full` spikes.
pub fn expression(m_neg: u32, full: u32, threshold: f32) -> Emotion {
    if m_neg > 0 && m_neg as f32 >= threshold * full.max(1) as f32 {
        Emotion::Negative
    } else {
        Emotion::Neutral
    }
}

impl Default for Mirror {
    fn default() -> Self {
        Self::new()
    }
}
