//! The reinforcement-learning baselines of the snowdrift game (model-spec
//! §5.3, the paper's Fig. 12b): one deep Q-learner ([`dqn`]) on egocentric
//! maps of the view ([`features`]), and what each kind changes about it —
//!
//! - `dqn`: learns its own reward;
//! - `empathic-dqn` (Bussmann et al. 2019): its target mixes its own
//!   next-state value (weight `selfishness`) with the mean value of the next
//!   state seen from each other player's position — "what would I get if I
//!   were them" — so it needs the others' positions;
//! - `inequity-aversion` (Hughes et al. 2018): learns its reward minus the
//!   inequity penalties over smoothed rewards ([`shaping`]); needs the
//!   others' rewards;
//! - `prosocial` (Peysakhovich & Lerer 2018): learns the group's mean
//!   reward; needs the others' rewards.
//!
//! Everything an agent learns from arrives in its observation (the world
//! shares positions and rewards only when its manifest says so). They show
//! what they feel (their mood), like every honest kind; they never read
//! anyone's expression.

pub mod dqn;
mod rows;
pub mod shaping;

use crate::{Brain, Decision};
use dqn::{Batch, QNet, Replay};
use params::rl_config::DqnConfig;
use protocol::{Act, AgentSpec, Emotion, Observation, Phase};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shaping::Smoothed;
use worlds::mind::Reader;

/// What a kind learns from, beyond the Q-learner.
#[derive(Debug, Clone)]
enum Kind {
    Own,
    Empathic { selfishness: f32 },
    InequityAverse { alpha: f32, beta: f32, smoothed: Smoothed },
    Prosocial,
}

/// Built on the first task observation, when the shape of the inputs is
/// known.
struct Learner {
    /// Inputs per state, and the key of their shape.
    shape: (usize, u64),
    acts: &'static [Act],
    net: QNet,
    replay: Replay,
    batch: Batch,
    /// The other players whose positions the target is computed from
    /// (empathic DQN only).
    perspectives: Vec<u8>,
    state: Vec<f32>,
    next_views: Vec<f32>,
    valid: Vec<bool>,
    prev: Option<Prev>,
}

struct Prev {
    episode: u32,
    state: Vec<f32>,
    action: u32,
}

/// One RL agent.
pub struct RlBrain {
    cfg: DqnConfig,
    kind: Kind,
    reader: Box<dyn Reader>,
    rng: ChaCha8Rng,
    learner: Option<Learner>,
    acts: u64,
    grad_steps: u64,
    last: Telemetry,
}

#[derive(Debug, Clone, Copy, Default)]
struct Telemetry {
    epsilon: f32,
    q_max: f32,
    loss: f32,
    reward: f32,
    learned: f32,
}

impl std::fmt::Debug for RlBrain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RlBrain({:?}, {} acts)", self.kind, self.acts)
    }
}

impl RlBrain {
    /// The RL brain of `spec` (`None` for other kinds).
    pub fn new(spec: &AgentSpec, reader: Box<dyn Reader>, seed: u64) -> Option<RlBrain> {
        let kind = match spec {
            AgentSpec::Dqn { .. } => Kind::Own,
            AgentSpec::EmpathicDqn { selfishness, .. } => Kind::Empathic { selfishness: *selfishness },
            AgentSpec::InequityAversion { alpha, beta, smoothing, .. } => {
                Kind::InequityAverse { alpha: *alpha, beta: *beta, smoothed: Smoothed::new(*smoothing) }
            }
            AgentSpec::Prosocial { .. } => Kind::Prosocial,
            _ => return None,
        };
        Some(RlBrain {
            cfg: spec.dqn()?.clone(),
            kind,
            reader,
            rng: ChaCha8Rng::seed_from_u64(seed),
            learner: None,
            acts: 0,
            grad_steps: 0,
            last: Telemetry::default(),
        })
    }

    /// The reward this kind learns from, for one observation (read).
    fn learned_reward(&mut self, r: f32) -> f32 {
        let glance = self.reader.glance();
        let others = || glance.others.iter().filter_map(|o| o.reward.map(|r| (o.slot, r)));
        match &mut self.kind {
            Kind::Own | Kind::Empathic { .. } => r,
            Kind::Prosocial => {
                let rs: Vec<f32> = others().map(|(_, r)| r).collect();
                shaping::prosocial(r, &rs)
            }
            Kind::InequityAverse { alpha, beta, smoothed } => {
                smoothed.update(r, others());
                let es: Vec<f32> = smoothed.others().collect();
                shaping::inequity_averse(r, smoothed.own(), &es, *alpha, *beta)
            }
        }
    }

    /// Builds the learner for this view's inputs if it has none yet (or
    /// their shape changed: a new world).
    fn ensure_learner(&mut self) {
        let Some(features) = self.reader.features() else { return };
        let shape = features.shape();
        if self.learner.as_ref().is_some_and(|l| l.shape != shape) {
            self.learner = None;
        }
        if self.learner.is_none() {
            let perspectives: Vec<u8> = match self.kind {
                Kind::Empathic { .. } => self.reader.glance().others.iter().map(|o| o.slot).collect(),
                _ => Vec::new(),
            };
            let views = 1 + perspectives.len();
            let acts = features.acts();
            let n = shape.0;
            let net = QNet::new(&self.cfg, n, acts.len(), &mut self.rng);
            self.learner = Some(Learner {
                shape,
                acts,
                net,
                replay: Replay::new(self.cfg.replay as usize, views),
                batch: Batch::default(),
                perspectives,
                state: vec![0.0; n],
                next_views: vec![0.0; views * n],
                valid: vec![true; views],
                prev: None,
            });
        }
    }

    /// Stores the transition that ends in `obs` (read) and learns; then
    /// (unless `done`) chooses the next act.
    fn step(&mut self, obs: &Observation, done: bool) -> Option<Act> {
        let r = self.learned_reward(obs.reward);
        self.last.reward = obs.reward;
        self.last.learned = r;
        let own_weight = match self.kind {
            Kind::Empathic { selfishness } => selfishness,
            _ => 1.0,
        };
        let gamma = self.cfg.gamma;
        self.ensure_learner();
        let features = self.reader.features()?;
        let learner = self.learner.as_mut()?;
        let n = learner.shape.0;
        features.own(&mut learner.state);
        learner.next_views[..n].copy_from_slice(&learner.state);
        learner.valid[0] = true;
        features.perspectives(&learner.perspectives, &mut learner.next_views[n..], &mut learner.valid[1..]);
        if let Some(prev) = learner.prev.take() {
            if prev.episode == obs.episode {
                learner.replay.push(&prev.state, prev.action, r, &learner.next_views, &learner.valid, done);
            }
        }
        // learn
        let cfg = &self.cfg;
        if self.acts.is_multiple_of(u64::from(cfg.train_every)) && learner.replay.len() >= cfg.learn_start as usize {
            learner.replay.sample(cfg.batch as usize, &mut self.rng, &mut learner.batch);
            let y = dqn::targets(&learner.net, &learner.replay, &learner.batch, gamma, own_weight);
            self.last.loss = learner.net.train(&learner.replay, &learner.batch, &y);
            self.grad_steps += 1;
            if self.grad_steps.is_multiple_of(u64::from(cfg.target_update)) {
                learner.net.update_target();
            }
        }
        if done {
            return None;
        }
        // act, ε-greedy
        let eps = cfg.epsilon(self.acts);
        self.last.epsilon = eps;
        self.acts += 1;
        let q = learner.net.q_one(&learner.state);
        let best = (0..q.len()).fold(0, |b, i| if q[i] > q[b] { i } else { b });
        self.last.q_max = q[best];
        let a = if self.rng.gen::<f32>() < eps { self.rng.gen_range(0..q.len()) } else { best };
        let state = std::mem::replace(&mut learner.state, vec![0.0; n]);
        learner.prev = Some(Prev { episode: obs.episode, state, action: a as u32 });
        Some(learner.acts[a])
    }
}

impl Brain for RlBrain {
    fn act(&mut self, obs: &Observation) -> Decision {
        if !self.reader.read(obs) {
            return Decision { act: Act::STAY, shown: Emotion::Neutral };
        }
        let shown = self.reader.glance().felt;
        if obs.phase != Phase::Task || self.reader.features().is_none() {
            return Decision { act: Act::STAY, shown };
        }
        // `None` only before the first task view builds the learner.
        let act = self.step(obs, false).unwrap_or(Act::STAY);
        Decision { act, shown }
    }

    fn end_episode(&mut self, obs: &Observation) {
        if obs.phase == Phase::Task && self.reader.read(obs) && self.reader.features().is_some() {
            self.step(obs, true);
        }
        if let Kind::InequityAverse { smoothed, .. } = &mut self.kind {
            smoothed.reset();
        }
        if let Some(l) = &mut self.learner {
            l.prev = None;
        }
    }

    fn telemetry_names(&self) -> Vec<String> {
        ["epsilon", "q_max", "loss", "reward", "learned_reward", "grad_steps"].iter().map(|s| s.to_string()).collect()
    }

    fn telemetry(&self, out: &mut Vec<f32>) {
        let t = &self.last;
        out.extend_from_slice(&[t.epsilon, t.q_max, t.loss, t.reward, t.learned, self.grad_steps as f32]);
    }
}

#[cfg(test)]
mod tests;
