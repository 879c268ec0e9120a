//! Perception P [lab: 40 neurons]: P− (0..20) sees a distressed expression,
//! P+ (20..40) a calm one. It is driven by what the eyes report — another
//! agent's expression, or the agent's own, reflected back by the world.

use super::lif::Population;
use protocol::Emotion;

/// Neurons per valence half, in P, M and E.
pub const HALF: usize = 20;
pub const NEG: std::ops::Range<usize> = 0..HALF;
pub const POS: std::ops::Range<usize> = HALF..2 * HALF;

#[derive(Debug, Clone)]
pub struct Perception {
    pub pop: Population,
}

impl Perception {
    pub fn new() -> Self {
        Self { pop: Population::new(2 * HALF) }
    }
}

impl Default for Perception {
    fn default() -> Self {
        Self::new()
    }
}

/// Which half of a valence-split population an emotion drives: distress
/// drives the negative half; calm and positive drive the positive half.
pub fn half(e: Emotion) -> std::ops::Range<usize> {
    match e {
        Emotion::Negative => NEG,
        Emotion::Neutral | Emotion::Positive => POS,
    }
}

/// The external current into neuron `i` of a valence-split population
/// when `seen` (if any) is presented with strength `drive`.
#[inline]
pub fn valence_drive(i: usize, seen: Option<Emotion>, drive: f32) -> f32 {
    match seen {
        Some(e) if half(e).contains(&i) => drive,
        _ => 0.0,
    }
}
