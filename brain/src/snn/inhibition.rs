//! The inhibitory population that sets the empathy level [paper]: one
//! neuron per E− neuron, each with the same tonic input, and one-to-one
//! synapses of the same fixed weight onto E−. Only the first `k` E− neurons
//! receive their synapse; the share left free is the level. With 20 E−
//! neurons the level moves in 5 % steps [ours, model-spec §2].
//!
//! F_e itself is *measured*: E−'s firing to a seen distress relative to
//! its firing with no inhibition (see `Empathy::calibrate`).

use super::lif::Population;
use super::perception::HALF;

#[derive(Debug, Clone)]
pub struct Inhibition {
    pub pop: Population,
    /// `connected[i]`: E− neuron `i` receives an inhibitory synapse.
    pub connected: Vec<bool>,
}

impl Inhibition {
    /// The inhibition for empathy level `level` in [0, 1].
    pub fn for_level(level: f32) -> Self {
        let inhibited = inhibited_count(level);
        Self { pop: Population::new(HALF), connected: (0..HALF).map(|i| i < inhibited).collect() }
    }

    /// How many E− neurons are inhibited.
    pub fn inhibited(&self) -> usize {
        self.connected.iter().filter(|c| **c).count()
    }
}

/// E− neurons to inhibit for an empathy level: the nearest multiple of 5 %.
pub fn inhibited_count(level: f32) -> usize {
    let free = (level.clamp(0.0, 1.0) * HALF as f32).round() as usize;
    HALF - free
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_map_to_whole_neurons() {
        assert_eq!(inhibited_count(1.0), 0);
        assert_eq!(inhibited_count(0.95), 1);
        assert_eq!(inhibited_count(0.45), 11);
        assert_eq!(inhibited_count(0.0), 20);
        assert_eq!(Inhibition::for_level(0.7).inhibited(), 6);
    }
}
