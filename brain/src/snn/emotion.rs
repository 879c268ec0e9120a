//! Emotion E [lab: 40 neurons]: E− (0..20) negative, E+ (20..40) calm. The
//! agent's own body drives it (hurt → E−, unhurt → E+), and so does the
//! mirror pathway when it perceives another's expression: the same E−
//! neurons fire for the agent's own pain and for empathised pain [paper].

use super::lif::Population;
use super::perception::{HALF, NEG};

#[derive(Debug, Clone)]
pub struct Emotion {
    pub pop: Population,
}

impl Emotion {
    pub fn new() -> Self {
        Self { pop: Population::new(2 * HALF) }
    }

    /// E− spikes in the window.
    pub fn negative(&self) -> u32 {
        self.pop.spikes(NEG)
    }
}

impl Default for Emotion {
    fn default() -> Self {
        Self::new()
    }
}
