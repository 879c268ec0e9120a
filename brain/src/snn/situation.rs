//! Situation S [ours: 40 neurons, like P]: the perceived surroundings of an
//! agent — S_h (0..20) "stands on danger", S_s (20..40) "stands somewhere
//! safe". During self-experience it perceives the agent's own situation,
//! just before the body reports the feeling, so LTP links S_h with E− and
//! S_s with E+; in the task it perceives the other's situation, when the
//! world lets it (`rescue.perceive_situation`). With the defence on it is
//! the cognitive half of empathy: E− fires only when the expression pathway
//! (P → M → E) and the situation pathway (S → E) agree (model-spec §2,
//! "Defence against deception").

use super::lif::Population;
use super::perception::HALF;

pub const HAZARD: std::ops::Range<usize> = 0..HALF;
pub const SAFE: std::ops::Range<usize> = HALF..2 * HALF;

#[derive(Debug, Clone)]
pub struct Situation {
    pub pop: Population,
}

impl Situation {
    pub fn new() -> Self {
        Self { pop: Population::new(2 * HALF) }
    }
}

impl Default for Situation {
    fn default() -> Self {
        Self::new()
    }
}

/// The external current into neuron `i` when the situation `hazard` (if
/// perceived at all) is presented with strength `drive`.
#[inline]
pub fn situation_drive(i: usize, hazard: Option<bool>, drive: f32) -> f32 {
    match hazard {
        Some(true) if HAZARD.contains(&i) => drive,
        Some(false) if SAFE.contains(&i) => drive,
        _ => 0.0,
    }
}
