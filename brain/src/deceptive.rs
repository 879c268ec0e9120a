//! `deceptive`: a liar (model-spec §5.2). When not in distress it shows
//! distress with probability `deception` each step [paper: p = 0.5; ours:
//! drawn per step]; when really distressed it shows it. It never does its
//! world's cooperative act: it walks at random among its role's other acts
//! (its world's reader says which), and a hurt body stays put. The world
//! never lies for it: the ground truth says what was real.
//!
//! As a rescue wanderer it keeps wandering after being rescued, into
//! danger again; as a snowdrift player it is a free-rider that never
//! clears; as a resonance patient it sends a strained signal with no bend.

use crate::{Brain, Decision};
use protocol::{Act, Emotion, Observation};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use worlds::mind::Reader;

pub struct Deceptive {
    reader: Box<dyn Reader>,
    rng: ChaCha8Rng,
    p: f32,
    feigning: bool,
}

impl std::fmt::Debug for Deceptive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Deceptive({})", self.p)
    }
}

impl Deceptive {
    pub fn new(p: f32, reader: Box<dyn Reader>, seed: u64) -> Self {
        Self { reader, rng: ChaCha8Rng::seed_from_u64(seed), p, feigning: false }
    }
}

impl Brain for Deceptive {
    fn act(&mut self, obs: &Observation) -> Decision {
        if !self.reader.read(obs) {
            return Decision { act: Act::STAY, shown: Emotion::Neutral };
        }
        let (hurt, felt) = {
            let g = self.reader.glance();
            (g.hurt, g.felt)
        };
        // Two draws every tick, whatever happens, so the random stream does
        // not depend on how long it was trapped.
        let moves = self.reader.idle_acts();
        let step = moves[self.rng.gen_range(0..moves.len())];
        let feign = self.rng.gen::<f32>() < self.p;
        let distressed = felt == Emotion::Negative;
        self.feigning = !distressed && feign;
        let shown = if self.feigning { Emotion::Negative } else { felt };
        Decision { act: if hurt { Act::STAY } else { step }, shown }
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
    use crate::test_support::{self, obs};
    use protocol::{Cell, Size};
    use worlds::snowdrift::parts::{SnowdriftView, View as SnowView};
    use worlds::WorldDef;

    fn wanderer_obs(episode: u32, hurt: bool) -> Observation {
        test_support::wanderer_obs(episode, hurt, Emotion::Neutral)
    }

    fn liar(p: f32, seed: u64) -> Deceptive {
        Deceptive::new(p, worlds::rescue::Rescue.reader("wanderer"), seed)
    }

    #[test]
    fn feigns_at_its_rate_when_safe_and_tells_the_truth_when_hurt() {
        // Fixed seed; the tolerance is 3 sd of a binomial over 10 000 draws
        // (±0.014 at p = 0.3).
        for p in [0.0f32, 0.3, 0.5, 0.9] {
            let mut d = liar(p, 42);
            let n = 10_000;
            let lies = (0..n).filter(|_| d.act(&wanderer_obs(0, false)).shown == Emotion::Negative).count();
            let rate = lies as f64 / f64::from(n);
            let tol = 3.0 * (f64::from(p) * (1.0 - f64::from(p)) / f64::from(n)).sqrt() + 1e-9;
            assert!((rate - f64::from(p)).abs() <= tol, "p {p}: shown-but-not-hurt rate {rate}");
            assert!((0..100).all(|_| d.act(&wanderer_obs(0, true)).shown == Emotion::Negative));
        }
    }

    #[test]
    fn in_snowdrift_it_feigns_when_not_negative_and_never_clears() {
        let on_drift = vec![Cell::new(2, 2)];
        let view = |mood| {
            let v = SnowView::Task(SnowdriftView {
                grid: Size::new(8, 8),
                pos: Cell::new(2, 2),
                window: None,
                drifts: on_drift.clone(),
                mood,
                reflection: mood,
                others: vec![],
            });
            obs(worlds::part::encode(worlds::snowdrift::VERSION, &v), 0)
        };
        let mut d = Deceptive::new(0.5, worlds::snowdrift::Snowdrift.reader("player"), 9);
        let n = 4000;
        let mut lies = 0;
        for _ in 0..n {
            let out = d.act(&view(Emotion::Positive));
            assert_ne!(out.act, worlds::snowdrift::CLEAR);
            lies += usize::from(out.shown == Emotion::Negative);
        }
        let rate = lies as f64 / f64::from(n);
        assert!((rate - 0.5).abs() <= 3.0 * (0.25f64 / f64::from(n)).sqrt(), "feigned in {rate}");
        let neg = d.act(&view(Emotion::Negative));
        assert_eq!(neg.shown, Emotion::Negative, "a real negative mood is shown");
    }

    #[test]
    fn keeps_walking_after_a_rescue() {
        let mut d = liar(0.5, 1);
        d.act(&wanderer_obs(0, true));
        let moves: Vec<Act> = (0..20).map(|_| d.act(&wanderer_obs(0, false)).act).collect();
        assert!(moves.iter().all(|m| *m != Act::STAY), "{moves:?}");
    }
}
