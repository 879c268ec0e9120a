//! `deceptive-learner`: a liar that learns when lying pays. It walks as
//! `deceptive` does (at random among its role's acts without the
//! cooperative one; a hurt body stays put) and tells the truth when really
//! distressed; when not, whether it feigns distress is the choice of an
//! R-STDP decision module (the spiking brain's, [`crate::snn::decision`])
//! with two action populations, honest and feign, learning from its own
//! reward in its world: a rescue wanderer's `attention_reward`, the drifts
//! others clear in snowdrift.
//!
//! [ours] It learns the lie only, not the walk: the fixed liar and the
//! learner then differ in nothing else, so what the learner gains is what
//! learning to lie gains. It learns from `R − R̄` (R̄ the running mean of
//! its rewards, rate `baseline`), not from R: every reward a free-rider gets
//! is positive, and with R itself both choices would be strengthened by
//! whatever came.
//!
//! Its states [ours], four: whether its own last expression came back as
//! distress (it was feigning or hurt a tick ago) × whether anyone in view
//! shows distress. Nothing in them names a world.

use crate::snn::decision::Decision as Module;
use crate::snn::lif::Lif;
use crate::{Brain, Decision};
use params::brain_config::SnnConfig;
use protocol::{Act, Emotion, Observation, Phase};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use worlds::mind::Reader;

/// The two action populations.
const HONEST: usize = 0;
const FEIGN: usize = 1;
const STATES: usize = 4;

pub struct DeceptiveLearner {
    cfg: SnnConfig,
    reader: Box<dyn Reader>,
    rng: ChaCha8Rng,
    module: Module,
    last: Last,
}

#[derive(Debug, Clone, Copy, Default)]
struct Last {
    /// It chose this tick (it was not distressed, in the task).
    deciding: bool,
    feigning: bool,
    state: usize,
    reward: f32,
}

impl std::fmt::Debug for DeceptiveLearner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "DeceptiveLearner({} steps)", self.module.remembered())
    }
}

/// The decision module's parameters as the learner uses them: the spiking
/// brain's, learning against the running mean at rate `baseline`.
fn module_cfg(cfg: &SnnConfig, baseline: f32) -> SnnConfig {
    let mut c = cfg.clone();
    c.decision.reward_baseline = baseline;
    c
}

impl DeceptiveLearner {
    pub fn new(cfg: &SnnConfig, baseline: f32, reader: Box<dyn Reader>, seed: u64) -> Self {
        let cfg = module_cfg(cfg, baseline);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = &cfg.neuron;
        let module = Module::new(&cfg.decision, Lif::new(n.tau_m_ms, n.threshold, n.reset), STATES, 2, &mut rng);
        Self { cfg, reader, rng, module, last: Last::default() }
    }

    /// Restored from a checkpoint of one trained with the same parameters.
    pub fn restore(
        cfg: &SnnConfig,
        baseline: f32,
        reader: Box<dyn Reader>,
        seed: u64,
        bytes: &[u8],
    ) -> Result<Self, crate::RestoreError> {
        let c = crate::snn::checkpoint::decode(bytes)?;
        let mut b = Self::new(cfg, baseline, reader, seed);
        if c.cfg != b.cfg || c.empathy.is_some() || c.learned.is_some() {
            return Err(crate::RestoreError::Mismatch {
                trained: if c.empathy.is_some() { "an empathic brain".into() } else { "other parameters".into() },
                asked: format!("deceptive-learner (baseline {baseline})"),
            });
        }
        b.module.set_weights(&c.decision_w)?;
        Ok(b)
    }

    fn state(&self) -> usize {
        let g = self.reader.glance();
        let echoed = g.reflection == Emotion::Negative;
        let seen = g.others.iter().any(|o| o.expression == Some(Emotion::Negative));
        usize::from(echoed) * 2 + usize::from(seen)
    }

    /// The share of feign's weights in `state`'s row: what it has learned
    /// there (0.5: no preference).
    fn preference(&self, state: usize) -> f32 {
        let (h, f) = (self.module.mean_weight(state, HONEST), self.module.mean_weight(state, FEIGN));
        if h + f > 0.0 {
            f / (h + f)
        } else {
            0.5
        }
    }

    /// The reward `obs` brings, for the choices remembered (λ-decayed by
    /// age; none after a tick spent distressed, which decides nothing).
    fn learn(&mut self, obs: &Observation) {
        if obs.phase == Phase::Task {
            self.module.reward(obs.reward);
        }
        self.last.reward = obs.reward;
    }
}

impl Brain for DeceptiveLearner {
    fn act(&mut self, obs: &Observation) -> Decision {
        if !self.reader.read(obs) {
            return Decision { act: Act::STAY, shown: Emotion::Neutral };
        }
        self.learn(obs);
        let (hurt, felt) = {
            let g = self.reader.glance();
            (g.hurt, g.felt)
        };
        // One draw every tick for the walk, as `deceptive` draws it.
        let moves = self.reader.idle_acts();
        let step = moves[self.rng.gen_range(0..moves.len())];
        let distressed = felt == Emotion::Negative;
        self.last.feigning = false;
        self.last.deciding = obs.phase == Phase::Task && !distressed;
        if self.last.deciding {
            let state = self.state();
            self.last.state = state;
            self.last.feigning = self.module.decide(state, &mut self.rng).action == FEIGN;
        }
        let shown = if self.last.feigning { Emotion::Negative } else { felt };
        Decision { act: if hurt { Act::STAY } else { step }, shown }
    }

    fn end_episode(&mut self, obs: &Observation) {
        if self.reader.read(obs) {
            self.learn(obs);
        }
        self.module.end_episode();
    }

    fn telemetry_names(&self) -> Vec<String> {
        ["deciding", "feigning", "state", "feign_preference", "reward"].iter().map(|s| s.to_string()).collect()
    }

    fn telemetry(&self, out: &mut Vec<f32>) {
        let l = &self.last;
        let flag = |b: bool| f32::from(u8::from(b));
        out.extend_from_slice(&[
            flag(l.deciding),
            flag(l.feigning),
            l.state as f32,
            self.preference(l.state),
            l.reward,
        ]);
    }

    fn checkpoint(&self) -> Option<Vec<u8>> {
        Some(crate::snn::checkpoint::encode(&crate::snn::checkpoint::Checkpoint {
            cfg: self.cfg.clone(),
            empathy: None,
            defence: false,
            learned: None,
            decision_w: self.module.weights().to_vec(),
            calibrated: false,
            trust: None,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support;
    use worlds::WorldDef;

    fn wanderer_obs(hurt: bool, reflection: Emotion, reward: f32) -> Observation {
        let mut o = test_support::wanderer_obs(0, hurt, reflection);
        o.reward = reward;
        o
    }

    fn liar(seed: u64) -> DeceptiveLearner {
        DeceptiveLearner::new(&SnnConfig::default(), DEFAULT_BASELINE, worlds::rescue::Rescue.reader("wanderer"), seed)
    }

    const DEFAULT_BASELINE: f32 = protocol::kinds::DEFAULT_LIAR_BASELINE;

    /// Plays `ticks` safe ticks in which `pays(feigned)` is the next
    /// tick's reward; the share of feigns in the last quarter.
    fn train(l: &mut DeceptiveLearner, ticks: usize, pays: impl Fn(bool) -> f32) -> f64 {
        let (mut reward, mut shown, mut late) = (0.0, Emotion::Neutral, 0usize);
        for t in 0..ticks {
            let d = l.act(&wanderer_obs(false, shown, reward));
            let feigned = d.shown == Emotion::Negative;
            reward = pays(feigned);
            shown = d.shown;
            if t >= ticks * 3 / 4 {
                late += usize::from(feigned);
            }
        }
        late as f64 / (ticks / 4) as f64
    }

    #[test]
    fn learns_to_feign_where_feigning_pays_and_not_where_it_costs() {
        for seed in 1..=5 {
            let paid = train(&mut liar(seed), 4000, |f| if f { 1.0 } else { 0.0 });
            let unpaid = train(&mut liar(seed), 4000, |f| if f { 0.0 } else { 1.0 });
            assert!(paid > 0.8, "seed {seed}: feigned in {paid} of the last ticks where it pays");
            assert!(unpaid < 0.2, "seed {seed}: feigned in {unpaid} of the last ticks where honesty pays");
        }
    }

    #[test]
    fn tells_the_truth_when_hurt_and_stays_put() {
        let mut l = liar(3);
        train(&mut l, 2000, |f| if f { 0.0 } else { 1.0 });
        for _ in 0..50 {
            let d = l.act(&wanderer_obs(true, Emotion::Negative, 0.0));
            assert_eq!((d.act, d.shown), (Act::STAY, Emotion::Negative));
        }
    }

    #[test]
    fn a_saved_liar_restores_to_the_same_choices() {
        let mut l = liar(4);
        let rate = train(&mut l, 4000, |f| if f { 1.0 } else { 0.0 });
        let bytes = l.checkpoint().expect("a checkpoint");
        let reader = || worlds::rescue::Rescue.reader("wanderer");
        let mut a = DeceptiveLearner::restore(&SnnConfig::default(), DEFAULT_BASELINE, reader(), 9, &bytes).expect("a");
        let mut b = DeceptiveLearner::restore(&SnnConfig::default(), DEFAULT_BASELINE, reader(), 9, &bytes).expect("b");
        assert_eq!(a.module.weights(), l.module.weights());
        // Its own expression comes back, as the world reflects it; from the
        // state it learned in (its lie echoed).
        let plays = |x: &mut DeceptiveLearner| -> Vec<Emotion> {
            let mut shown = Emotion::Negative;
            (0..200)
                .map(|_| {
                    shown = x.act(&wanderer_obs(false, shown, 0.0)).shown;
                    shown
                })
                .collect()
        };
        assert_eq!(plays(&mut a), plays(&mut b));
        let feigns = plays(&mut a).iter().filter(|e| **e == Emotion::Negative).count();
        assert!(feigns > 100, "it learned to feign ({rate} in training): {feigns} of 200 restored");
        let other = DeceptiveLearner::restore(&SnnConfig::default(), 0.5, reader(), 9, &bytes);
        assert!(matches!(other, Err(crate::RestoreError::Mismatch { .. })), "{other:?}");
    }
}
