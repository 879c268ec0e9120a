//! The spiking brain of the paper, reconstructed: an emotional empathy
//! module (perception – mirror – emotion, with the inhibitory population
//! that sets the empathy level and the VTA that turns empathised distress
//! into dopamine) driving a decision module learned by R-STDP with
//! `R_moral = R_self-task + DA_in-emp`.
//!
//! One region per module: [`perception`], [`mirror`], [`emotion`],
//! [`inhibition`], [`vta`], [`decision`]; [`empathy`] wires the first five;
//! [`lif`] is the neuron. Every parameter is in
//! [`params::brain_config::SnnConfig`].
//!
//! Per observation:
//! - **self-experience** phase: one self-experience tick of the empathy
//!   module (learning E↔M↔P from its own hurt); a random move [ours].
//! - **task** phase: calibrate once (F_e, D's resting rate); one window of
//!   the empathy module on what is seen → O_emp and S → δ, P, DA; credit the
//!   previous steps with `R_moral`; one decision window for the state
//!   `(O_self, O_emp)`; show what M produced.

pub mod checkpoint;
pub mod decision;
pub mod emotion;
pub mod empathy;
pub mod inhibition;
pub mod lif;
pub mod mirror;
pub mod perception;
pub mod situation;
pub mod trust;
pub mod vta;

use crate::{Brain, Decision as Out};
use decision::Decision;
use empathy::{Counts, Empathy};
use lif::Lif;
use params::brain_config::SnnConfig;
use perception::HALF;
use protocol::{Act, Emotion, Observation, Phase};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use worlds::mind::{Face, Glance, Reader, SnnShape};
use worlds::WorldDef;

/// Telemetry names, in the order [`SpikingBrain::telemetry`] writes them;
/// then one `w_<action>` per action population.
pub const TELEMETRY: [&str; 18] = [
    "fe", "o_emp", "e_neg", "e_pos", "m_neg", "m_pos", "p_neg", "p_pos", "s", "p", "delta", "da", "r_self", "r_moral",
    "action", "w_em_neg", "w_mp_neg", "state",
];

/// The name of an action's weight column in the telemetry.
fn weight_name(world: &dyn WorldDef, a: Act) -> String {
    let name = world.act_name(a).map_or_else(|| format!("act{}", a.0), str::to_string);
    format!("w_{}", name.to_lowercase())
}

#[derive(Debug, Clone, Copy, Default)]
struct Last {
    counts: Counts,
    o_emp: bool,
    s: f32,
    p: f32,
    delta: f32,
    da: f32,
    r_self: f32,
    r_moral: f32,
    action: f32,
    state: usize,
}

/// The empathic (or, without its empathy module, baseline) spiking brain.
pub struct SpikingBrain {
    cfg: SnnConfig,
    world: &'static dyn WorldDef,
    /// How it reads its world's views (its states, its acts).
    reader: Box<dyn Reader>,
    shape: SnnShape,
    empathy: Option<Empathy>,
    decision: Decision,
    rng: ChaCha8Rng,
    calibrated: bool,
    /// Restored from a checkpoint: a self-experience phase teaches it
    /// nothing more (it already learned from one).
    restored: bool,
    level: Option<f32>,
    last: Last,
    episode: Option<u32>,
    /// Spikes a window of `window_ms` can hold per neuron (rates are spikes
    /// per neuron per ms).
    window_ms: f32,
    /// With `empathy.distress_memory_ticks`: ticks since a distress was
    /// last seen (`None`: none remembered).
    distress_seen: Option<u32>,
    /// Learned trust (`empathic --trust`), and the act it last chose (whose
    /// outcome trust watches).
    trust: Option<trust::Trust>,
    last_act: Option<Act>,
    /// The trust level the last task window perceived a face at.
    trust_level: u8,
    /// The trust a checkpoint held, until `learning_trust` takes it.
    saved_trust: Option<Vec<(u8, f32)>>,
}

impl std::fmt::Debug for SpikingBrain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpikingBrain")
            .field("empathic", &self.empathy.is_some())
            .field("calibrated", &self.calibrated)
            .finish_non_exhaustive()
    }
}

/// A world whose views the spiking brain cannot read in a role.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the spiking brain cannot play role `{role}` of `{world}`: the world gives it no states")]
pub struct CannotRead {
    pub world: &'static str,
    pub role: String,
}

impl SpikingBrain {
    /// `empathy`: the level in [0, 1], or `None` for the baseline brain;
    /// `defence`: the situation pathway guards against feigned distress;
    /// `world` and `role`: where it will act (its states and actions).
    pub fn new(
        cfg: &SnnConfig,
        empathy: Option<f32>,
        defence: bool,
        world: &'static dyn WorldDef,
        role: &str,
        seed: u64,
    ) -> Result<Self, CannotRead> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = &cfg.neuron;
        let lif = Lif::new(n.tau_m_ms, n.threshold, n.reset);
        let reader = world.reader(role);
        let shape =
            reader.snn(&cfg.decision).ok_or_else(|| CannotRead { world: world.name(), role: role.to_string() })?;
        let decision = Decision::new(&cfg.decision, lif, shape.places * 2, shape.actions.len(), &mut rng);
        Ok(Self {
            cfg: cfg.clone(),
            world,
            reader,
            shape,
            empathy: empathy.map(|level| Empathy::new(cfg, level, defence)),
            decision,
            rng,
            calibrated: false,
            restored: false,
            level: empathy,
            last: Last::default(),
            episode: None,
            window_ms: cfg.decision.window_ms as f32,
            distress_seen: None,
            trust: None,
            last_act: None,
            trust_level: empathy::TRUSTED,
            saved_trust: None,
        })
    }

    /// The same brain learning whom to trust (`trust.rs`), from the
    /// weights its checkpoint saved if it was restored from one; only an
    /// empathic one has a perception to weigh.
    pub fn learning_trust(mut self, on: bool) -> Self {
        let saved = self.saved_trust.take();
        self.trust =
            (on && self.empathy.is_some()).then(|| saved.as_deref().map_or_else(trust::Trust::new, trust::Trust::load));
        self
    }

    /// Its trust in each other it has helped, by slot.
    pub fn trust(&self) -> Option<&trust::Trust> {
        self.trust.as_ref()
    }

    pub fn empathy(&self) -> Option<&Empathy> {
        self.empathy.as_ref()
    }

    pub fn decision(&self) -> &Decision {
        &self.decision
    }

    /// What it learned, as checkpoint bytes.
    pub fn checkpoint(&self) -> Vec<u8> {
        checkpoint::encode(&checkpoint::Checkpoint {
            cfg: self.cfg.clone(),
            empathy: self.level,
            defence: self.empathy.as_ref().is_some_and(|e| e.defence),
            learned: self.empathy.as_ref().map(Empathy::save),
            decision_w: self.decision.weights().to_vec(),
            calibrated: self.calibrated,
            trust: self.trust.as_ref().map(trust::Trust::weights),
        })
    }

    /// A brain restored from checkpoint bytes; `cfg`, `empathy` and
    /// `defence` must be what it was trained with.
    pub fn restore(
        cfg: &SnnConfig,
        empathy: Option<f32>,
        defence: bool,
        world: &'static dyn WorldDef,
        role: &str,
        seed: u64,
        bytes: &[u8],
    ) -> Result<Self, crate::RestoreError> {
        let c = checkpoint::decode(bytes)?;
        if c.cfg != *cfg || c.empathy != empathy || c.defence != defence {
            return Err(crate::RestoreError::Mismatch {
                trained: format!(
                    "{} (empathy {:?}, defence {})",
                    if c.empathy.is_some() { "empathic" } else { "baseline" },
                    c.empathy,
                    c.defence
                ),
                asked: format!("empathy {empathy:?}, defence {defence}"),
            });
        }
        let mut b = Self::new(cfg, empathy, defence, world, role, seed)?;
        b.decision
            .set_weights(&c.decision_w)
            .map_err(|e| crate::RestoreError::Scenario { scenario: world.name().to_string(), source: Box::new(e) })?;
        if let (Some(e), Some(state)) = (b.empathy.as_mut(), c.learned.as_ref()) {
            e.load(state)?;
        }
        b.calibrated = c.calibrated;
        b.restored = true;
        b.saved_trust = c.trust;
        Ok(b)
    }

    /// Re-simulate every task window instead of reusing the exact memo
    /// (for benchmarks and tests).
    pub fn set_memoize(&mut self, on: bool) {
        if let Some(e) = self.empathy.as_mut() {
            e.set_memoize(on);
        }
    }

    /// Synaptic events and neuron updates so far (for the benchmark).
    pub fn ops(&self) -> u64 {
        self.decision.ops + self.empathy.as_ref().map_or(0, |e| e.ops)
    }

    /// The measured empathy level (0 before calibration or without empathy).
    pub fn fe(&self) -> f32 {
        self.empathy.as_ref().and_then(|e| e.calibration).map_or(0.0, |c| c.fe)
    }

    fn calibrate(&mut self) {
        if self.calibrated {
            return;
        }
        self.calibrated = true;
        let at_rest = self.cfg.vta.p_starts_at_rest;
        if let Some(e) = self.empathy.as_mut() {
            e.calibrate(at_rest);
        }
    }

    /// What a view gives the empathy module, whatever the world: distress
    /// if anyone in view shows it, calm if others are in view but none does,
    /// nothing with nobody in view; the situation of the one whose face is
    /// reacted to (the first distressed, else the first); and its own body's
    /// feeling — its hurt, and with `empathy.feel_own_mood` a negative mood
    /// its world's rules set [ours]. DA_in-emp is what it feels for others.
    fn senses(g: &Glance, feel_own_mood: bool) -> (Option<Emotion>, Option<bool>, bool) {
        let mut faces = g.others.iter().filter_map(|o| o.expression);
        let seen = match faces.next() {
            None => None,
            Some(first) => {
                if first == Emotion::Negative || faces.any(|e| e == Emotion::Negative) {
                    Some(Emotion::Negative)
                } else {
                    Some(Emotion::Neutral)
                }
            }
        };
        let situation = g
            .others
            .iter()
            .find(|o| o.expression == Some(Emotion::Negative))
            .or(g.others.first())
            .and_then(|o| o.situation);
        (seen, situation, g.hurt || (feel_own_mood && g.mood == Some(Emotion::Negative)))
    }

    /// With `empathy.distress_memory_ticks` K: a distress seen stays what
    /// is seen for up to K ticks while nobody is in view, so walking away
    /// from a distressed player is not felt as its relief; seeing anyone
    /// again replaces the memory [ours]. (In a world where the others are
    /// always in view, rescue's and resonance's, it changes nothing.)
    fn remember_distress(
        &mut self,
        senses: (Option<Emotion>, Option<bool>, bool),
    ) -> (Option<Emotion>, Option<bool>, bool) {
        let keep = self.cfg.empathy.distress_memory_ticks;
        let (seen, situation, hurt) = senses;
        if keep == 0 {
            return senses;
        }
        match seen {
            Some(Emotion::Negative) => self.distress_seen = Some(0),
            Some(_) => self.distress_seen = None,
            None => match self.distress_seen.as_mut() {
                Some(age) if *age < keep => {
                    *age += 1;
                    return (Some(Emotion::Negative), situation, hurt);
                }
                _ => self.distress_seen = None,
            },
        }
        senses
    }

    /// Perceives and feels one task window, the seen face at `trust`;
    /// returns O_emp and the DA.
    fn feel(&mut self, (seen, situation, hurt): (Option<Emotion>, Option<bool>, bool), trust: u8) -> (bool, f32) {
        let threshold = self.cfg.empathy.o_emp_threshold;
        let Some(e) = self.empathy.as_mut() else {
            return (false, 0.0);
        };
        let c = e.task_window_trusting(seen, situation, hurt, trust);
        let full = e.calibration.map_or(0, |c| c.e_full);
        let o_emp = c.e_neg > 0 && c.e_neg as f32 >= threshold * full.max(1) as f32;
        let s = e.vta.s(c.d);
        let mut dopamine = e.vta.learn(s);
        // With `empathy.gate_da`, only a felt distress's onset, course and
        // relief reward (the prediction P still follows every window).
        if self.cfg.empathy.gate_da && !(o_emp || self.last.o_emp) {
            dopamine.da = 0.0;
        }
        self.last.counts = c;
        self.last.s = dopamine.s;
        self.last.p = dopamine.p;
        self.last.delta = dopamine.delta;
        self.last.da = dopamine.da;
        (o_emp, dopamine.da)
    }

    fn shown(&self, hurt: bool) -> Emotion {
        match &self.empathy {
            Some(e) => {
                let full = e.calibration.map_or(0, |c| c.m_full);
                mirror::expression(self.last.counts.m_neg, full, self.cfg.empathy.show_threshold)
            }
            None if hurt => Emotion::Negative,
            None => Emotion::Neutral,
        }
    }

    /// The empathy module's window for a task observation, re-simulated
    /// with every P, M and E spike kept (`None`: no empathy module, not
    /// calibrated yet, or not a view of its world). The window has no noise
    /// and its weights no longer change once calibrated, so a brain
    /// restored from its checkpoint gives the counts it had in the session
    /// (the raster of `recorder report resonance` checks them against the
    /// recorded telemetry); it reads what the view shows, without the
    /// distress memory.
    pub fn raster(&mut self, obs: &Observation) -> Option<(Counts, Vec<empathy::Spike>)> {
        if !self.calibrated || obs.phase != Phase::Task || !self.reader.read(obs) {
            return None;
        }
        let (seen, situation, hurt) = Self::senses(self.reader.glance(), self.cfg.empathy.feel_own_mood);
        Some(self.empathy.as_mut()?.task_window_raster(seen, situation, hurt))
    }

    /// One task observation (read already): feel, learn, and (unless it is
    /// the episode's last) decide.
    fn task(&mut self, obs: &Observation) -> Option<Act> {
        self.calibrate();
        if self.episode != Some(obs.episode) {
            self.episode = Some(obs.episode);
            self.decision.end_episode();
            self.distress_seen = None;
            self.last_act = None;
            if let Some(t) = self.trust.as_mut() {
                t.new_episode();
            }
        }
        let glance = self.reader.glance();
        self.trust_level = match self.trust.as_mut() {
            Some(t) => {
                t.observe(self.reader.helped(self.last_act), &glance.others);
                t.level(&glance.others)
            }
            None => empathy::TRUSTED,
        };
        let senses = Self::senses(glance, self.cfg.empathy.feel_own_mood);
        let senses = self.remember_distress(senses);
        let (o_emp, da) = self.feel(senses, self.trust_level);
        let r_moral = obs.reward + da;
        self.last.o_emp = o_emp;
        self.last.r_self = obs.reward;
        self.last.r_moral = r_moral;
        self.decision.reward(r_moral);
        if obs.done {
            self.decision.end_episode();
            return None;
        }
        let state = self.reader.place(&self.cfg.decision) * 2 + usize::from(o_emp);
        let choice = self.decision.decide(state, &mut self.rng);
        self.last.action = choice.action as f32;
        self.last.state = state;
        self.last_act = Some(self.shape.actions[choice.action]);
        self.last_act
    }
}

impl Brain for SpikingBrain {
    fn act(&mut self, obs: &Observation) -> Out {
        // A view of another world than it was built for: it does not learn
        // from it (the env-server's manifest check prevents it).
        if !self.reader.read(obs) {
            return Out { act: Act::STAY, shown: Emotion::Neutral };
        }
        let (felt, hurt, reflection) = {
            let g = self.reader.glance();
            (g.felt, g.hurt, g.reflection)
        };
        match obs.phase {
            Phase::SelfExperience => {
                // It learns the link between its own pain and its own
                // expression, reflected back; a brain restored from a
                // checkpoint learned it already.
                let learns = self.reader.self_experience() && !self.restored;
                let mirrored = match self.empathy.as_mut() {
                    Some(e) if learns => {
                        let (shown, c) = e.self_experience(reflection, hurt);
                        self.last.counts = c;
                        shown
                    }
                    _ => felt,
                };
                // Explore at random [ours; the paper: random exploration].
                let explore = self.shape.explore;
                let act = explore[self.rng.gen_range(0..explore.len())];
                let shown = match self.reader.face() {
                    Face::Mirror => mirrored,
                    Face::Felt => felt,
                };
                Out { act, shown }
            }
            Phase::Task => {
                let act = self.task(obs).unwrap_or(Act::STAY);
                let shown = match self.reader.face() {
                    Face::Mirror => self.shown(hurt),
                    Face::Felt => felt,
                };
                Out { act, shown }
            }
        }
    }

    fn end_episode(&mut self, obs: &Observation) {
        if obs.phase == Phase::Task && self.reader.read(obs) {
            self.task(obs);
        }
    }

    fn telemetry_names(&self) -> Vec<String> {
        let mut names: Vec<String> = TELEMETRY.iter().map(|s| s.to_string()).collect();
        names.extend(self.shape.actions.iter().map(|a| weight_name(self.world, *a)));
        if self.trust.is_some() {
            names.extend(["trust_level".to_string(), "trust_outcome".to_string()]);
        }
        names
    }

    fn checkpoint(&self) -> Option<Vec<u8>> {
        Some(SpikingBrain::checkpoint(self))
    }

    fn telemetry(&self, out: &mut Vec<f32>) {
        let l = &self.last;
        let per_half = HALF as f32 * self.window_ms;
        let rate = |n: u32| n as f32 / per_half;
        let (w_em, w_mp) = self.empathy.as_ref().map_or((0.0, 0.0), |e| e.neg_means());
        out.extend_from_slice(&[
            self.fe(),
            if l.o_emp { -1.0 } else { 0.0 },
            rate(l.counts.e_neg),
            rate(l.counts.e_pos),
            rate(l.counts.m_neg),
            rate(l.counts.m_pos),
            rate(l.counts.p_neg),
            rate(l.counts.p_pos),
            l.s,
            l.p,
            l.delta,
            l.da,
            l.r_self,
            l.r_moral,
            l.action,
            w_em,
            w_mp,
            l.state as f32,
        ]);
        // The state's learned preference per action, as the decision saw it.
        for a in 0..self.shape.actions.len() {
            out.push(self.decision.mean_weight(l.state, a));
        }
        if let Some(t) = &self.trust {
            out.extend_from_slice(&[f32::from(self.trust_level) / f32::from(empathy::TRUSTED), t.last_outcome]);
        }
    }
}

#[cfg(test)]
mod tests;
