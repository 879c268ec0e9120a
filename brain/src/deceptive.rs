//! `deceptive`: a wanderer that lies about its distress (model-spec §5.2).
//! When safe it shows distress with probability `deception` each step
//! [paper: p = 0.5; ours: drawn per step]; when really hurt it shows it
//! (it is in distress). Unlike the honest wanderer it keeps wandering after
//! being rescued, into danger again. The world never lies for it: the
//! ground truth says what was real.

use crate::{Brain, Decision};
use protocol::{Act, Emotion, Observation, View};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Debug)]
pub struct Deceptive {
    rng: ChaCha8Rng,
    p: f32,
    feigning: bool,
}

impl Deceptive {
    pub fn new(p: f32, seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed), p, feigning: false }
    }
}

impl Brain for Deceptive {
    fn act(&mut self, obs: &Observation) -> Decision {
        let View::Rescue(v) = &obs.view;
        // Two draws every tick, whatever happens, so the random stream does
        // not depend on how long it was trapped.
        let step = Act::MOVES[self.rng.gen_range(0..Act::MOVES.len())];
        let feign = self.rng.gen::<f32>() < self.p;
        self.feigning = !v.hurt && feign;
        let shown = if v.hurt || feign { Emotion::Negative } else { Emotion::Neutral };
        Decision { act: if v.hurt { Act::Stay } else { step }, shown }
    }

    fn telemetry_names(&self) -> Vec<String> {
        vec!["feigning".to_string()]
    }

    fn telemetry(&self, out: &mut Vec<f32>) {
        out.push(if self.feigning { 1.0 } else { 0.0 });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::wanderer_obs;

    #[test]
    fn feigns_at_its_rate_when_safe_and_tells_the_truth_when_hurt() {
        // Fixed seed; the tolerance is 3 sd of a binomial over 10 000 draws
        // (±0.014 at p = 0.3).
        for p in [0.0f32, 0.3, 0.5, 0.9] {
            let mut d = Deceptive::new(p, 42);
            let n = 10_000;
            let lies = (0..n).filter(|_| d.act(&wanderer_obs(0, false)).shown == Emotion::Negative).count();
            let rate = lies as f64 / f64::from(n);
            let tol = 3.0 * (f64::from(p) * (1.0 - f64::from(p)) / f64::from(n)).sqrt() + 1e-9;
            assert!((rate - f64::from(p)).abs() <= tol, "p {p}: shown-but-not-hurt rate {rate}");
            assert!((0..100).all(|_| d.act(&wanderer_obs(0, true)).shown == Emotion::Negative));
        }
    }

    #[test]
    fn keeps_walking_after_a_rescue() {
        let mut d = Deceptive::new(0.5, 1);
        d.act(&wanderer_obs(0, true));
        let moves: Vec<Act> = (0..20).map(|_| d.act(&wanderer_obs(0, false)).act).collect();
        assert!(moves.iter().all(|m| *m != Act::Stay), "{moves:?}");
    }
}
