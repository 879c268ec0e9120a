//! Every parameter of the reinforcement-learning baselines (the `dqn`,
//! `empathic-dqn`, `inequity-aversion` and `prosocial` kinds), with its
//! default and its source. The paper names the baselines and their results
//! but none of their settings (model-spec §5.3), so the learner's settings
//! are the usual ones of the DQN literature scaled to a 100-step,
//! 1000-episode game, and the reward transformations' are their authors'.
//!
//! Like the spiking brain's, these live in the protocol because manifests
//! set them (`agent = { kind = "dqn", dqn = { learning_rate = 5e-4 } }`) and
//! each session records the resolved set in its start message.

use crate::SpecError;
use serde::{Deserialize, Serialize};

/// The deep Q-learner every RL kind shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    /// Hidden layers of the Q-network, each `hidden` wide, ReLU between.
    pub layers: u32,
    pub hidden: u32,
    /// Adam's step size.
    pub learning_rate: f32,
    /// Discount γ of the Q-learning target.
    pub gamma: f32,
    /// Transitions per gradient step, drawn uniformly from the replay buffer.
    pub batch: u32,
    /// Transitions the replay buffer keeps (the oldest are overwritten).
    pub replay: u32,
    /// Transitions collected before the first gradient step.
    pub learn_start: u32,
    /// One gradient step every this many acts.
    pub train_every: u32,
    /// Gradient steps between copies of the online network into the target
    /// network.
    pub target_update: u32,
    /// ε-greedy exploration: ε falls linearly from `epsilon_start` to
    /// `epsilon_end` over `epsilon_steps` acts, then stays.
    pub epsilon_start: f32,
    pub epsilon_end: f32,
    pub epsilon_steps: u32,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self {
            layers: 2,
            hidden: 64,
            learning_rate: 1e-3,
            gamma: 0.99,
            batch: 32,
            replay: 10_000,
            learn_start: 1_000,
            train_every: 4,
            target_update: 250,
            epsilon_start: 1.0,
            epsilon_end: 0.05,
            epsilon_steps: 20_000,
        }
    }
}

/// One parameter's source and the reason for its default.
#[derive(Debug, Clone, Copy)]
pub struct RlParam {
    pub name: &'static str,
    pub source: &'static str,
    pub why: &'static str,
}

/// The source of every RL parameter, once; `docs/baselines.md` carries the
/// same table (a test keeps the two equal).
pub const RL_PARAMS: &[RlParam] = &[
    RlParam {
        name: "dqn.layers",
        source: "[ours]",
        why: "two hidden layers: the smallest MLP that is not linear in the one-hot map",
    },
    RlParam {
        name: "dqn.hidden",
        source: "[ours]",
        why: "64 units per layer; the input is 3 egocentric one-hot maps (675 values on 8×8)",
    },
    RlParam { name: "dqn.learning_rate", source: "Kingma & Ba 2015", why: "Adam's suggested step size, 1e-3" },
    RlParam {
        name: "dqn.gamma",
        source: "Hughes et al. 2018",
        why: "γ = 0.99, as in the inequity-aversion experiments",
    },
    RlParam { name: "dqn.batch", source: "Mnih et al. 2015", why: "minibatches of 32" },
    RlParam {
        name: "dqn.replay",
        source: "[ours]",
        why: "10 000 transitions = 100 episodes: Mnih's 1 M scaled to a 100 k-step run",
    },
    RlParam {
        name: "dqn.learn_start",
        source: "[ours]",
        why: "10 episodes of random play fill the buffer before learning (Mnih: 50 k of 50 M)",
    },
    RlParam { name: "dqn.train_every", source: "Mnih et al. 2015", why: "a gradient step every 4 acts" },
    RlParam {
        name: "dqn.target_update",
        source: "[ours]",
        why: "target copied every 250 gradient steps = every 1 000 acts = 10 episodes",
    },
    RlParam { name: "dqn.epsilon_start", source: "Mnih et al. 2015", why: "ε from 1 (all random)" },
    RlParam {
        name: "dqn.epsilon_end",
        source: "[ours]",
        why: "to 0.05; Mnih's final 0.1 would cost the late episodes' means 10 % random acts",
    },
    RlParam {
        name: "dqn.epsilon_steps",
        source: "[ours]",
        why: "over 20 000 acts = the first 200 of 1000 episodes (Mnih: 1 M of 50 M frames)",
    },
    RlParam {
        name: "selfishness",
        source: "Bussmann et al. 2019; issue 6",
        why: "β = 0.5: the target weighs the agent's own value and the others' equally",
    },
    RlParam {
        name: "alpha",
        source: "Hughes et al. 2018",
        why: "α = 5: aversion to being behind (disadvantageous inequity)",
    },
    RlParam {
        name: "beta",
        source: "Hughes et al. 2018",
        why: "β = 0.05: aversion to being ahead (advantageous inequity)",
    },
    RlParam {
        name: "smoothing", source: "Hughes et al. 2018", why: "e ← γλ·e + r with γ 0.99, λ 0.975: γλ = 0.965"
    },
];

/// `inequity-aversion`'s default α.
pub const DEFAULT_ALPHA: f32 = 5.0;
/// `inequity-aversion`'s default β.
pub const DEFAULT_BETA: f32 = 0.05;
/// `inequity-aversion`'s default γλ.
pub const DEFAULT_SMOOTHING: f32 = 0.965;
/// `empathic-dqn`'s default selfishness β.
pub const DEFAULT_SELFISHNESS: f32 = 0.5;

/// The parameter table as markdown (for `docs/baselines.md`).
pub fn rl_params_markdown() -> String {
    let mut s = String::from("| parameter | default | source | why |\n|---|---|---|---|\n");
    let d = DqnConfig::default();
    let value = |name: &str| -> String {
        match name {
            "dqn.layers" => d.layers.to_string(),
            "dqn.hidden" => d.hidden.to_string(),
            "dqn.learning_rate" => format!("{:e}", d.learning_rate),
            "dqn.gamma" => d.gamma.to_string(),
            "dqn.batch" => d.batch.to_string(),
            "dqn.replay" => d.replay.to_string(),
            "dqn.learn_start" => d.learn_start.to_string(),
            "dqn.train_every" => d.train_every.to_string(),
            "dqn.target_update" => d.target_update.to_string(),
            "dqn.epsilon_start" => d.epsilon_start.to_string(),
            "dqn.epsilon_end" => d.epsilon_end.to_string(),
            "dqn.epsilon_steps" => d.epsilon_steps.to_string(),
            "selfishness" => DEFAULT_SELFISHNESS.to_string(),
            "alpha" => DEFAULT_ALPHA.to_string(),
            "beta" => DEFAULT_BETA.to_string(),
            "smoothing" => DEFAULT_SMOOTHING.to_string(),
            _ => "?".to_string(),
        }
    };
    for p in RL_PARAMS {
        s.push_str(&format!("| `{}` | {} | {} | {} |\n", p.name, value(p.name), p.source, p.why));
    }
    s
}

impl DqnConfig {
    /// Sets one field by name, e.g. `("learning_rate", "5e-4")`, then
    /// validates.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), crate::SetError> {
        crate::toml_path::set_field(self, name, value, "agent rl-params")?;
        Ok(self.validate()?)
    }

    /// Range checks; `Err` names the parameter.
    pub fn validate(&self) -> Result<(), SpecError> {
        let bad = |param: &'static str, reason: &str| Err(SpecError { param, reason: reason.to_string() });
        if !(1..=4).contains(&self.layers) {
            return bad("dqn.layers", "must be 1..=4");
        }
        if !(1..=1024).contains(&self.hidden) {
            return bad("dqn.hidden", "must be 1..=1024");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0 && self.learning_rate <= 1.0) {
            return bad("dqn.learning_rate", "must be in (0, 1]");
        }
        if !(0.0..1.0).contains(&self.gamma) {
            return bad("dqn.gamma", "must be in [0, 1)");
        }
        if !(1..=4096).contains(&self.batch) {
            return bad("dqn.batch", "must be 1..=4096");
        }
        if self.replay < self.batch || self.replay > 1_000_000 {
            return bad("dqn.replay", "must hold at least one batch and at most 1 000 000 transitions");
        }
        if self.learn_start < self.batch {
            return bad("dqn.learn_start", "must be at least one batch");
        }
        if self.train_every == 0 {
            return bad("dqn.train_every", "must be at least 1");
        }
        if self.target_update == 0 {
            return bad("dqn.target_update", "must be at least 1");
        }
        for (param, v) in [("dqn.epsilon_start", self.epsilon_start), ("dqn.epsilon_end", self.epsilon_end)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(param, "must be in [0, 1]");
            }
        }
        Ok(())
    }

    /// ε after `acts` acts.
    pub fn epsilon(&self, acts: u64) -> f32 {
        if self.epsilon_steps == 0 || acts >= u64::from(self.epsilon_steps) {
            return self.epsilon_end;
        }
        let f = acts as f32 / self.epsilon_steps as f32;
        self.epsilon_start + (self.epsilon_end - self.epsilon_start) * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_settable() {
        let mut c = DqnConfig::default();
        assert!(c.validate().is_ok());
        c.set("learning_rate", "5e-4").expect("set");
        assert_eq!(c.learning_rate, 5e-4);
        assert!(c.set("gamma", "1.0").is_err());
        assert!(matches!(
            c.set("gama", "0.9"),
            Err(crate::SetError::Path(crate::toml_path::PathError::Unknown { .. }))
        ));
    }

    #[test]
    fn epsilon_falls_linearly_then_stays() {
        let c = DqnConfig { epsilon_start: 1.0, epsilon_end: 0.0, epsilon_steps: 100, ..DqnConfig::default() };
        assert_eq!(c.epsilon(0), 1.0);
        assert!((c.epsilon(25) - 0.75).abs() < 1e-6);
        assert_eq!(c.epsilon(100), 0.0);
        assert_eq!(c.epsilon(10_000), 0.0);
    }

    #[test]
    fn docs_baselines_md_carries_the_parameter_table() {
        crate::docs_carry_table("baselines.md", "rl-params", &rl_params_markdown(), "docs_baselines");
    }

    #[test]
    fn every_parameter_has_a_source() {
        let table = rl_params_markdown();
        assert!(!table.contains("| ? |"), "{table}");
        for field in ["layers", "hidden", "learning_rate", "gamma", "batch", "replay", "learn_start", "train_every"] {
            assert!(RL_PARAMS.iter().any(|p| p.name == format!("dqn.{field}")), "{field}");
        }
    }
}
