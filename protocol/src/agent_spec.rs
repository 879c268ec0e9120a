//! Agent kinds and the roles of world slots they may fill.
//!
//! [`AgentSpec`] is what the manifest asks for in a slot and what a Welcome
//! tells the agent to become. Its parameters are validated here, once, so a
//! bad spec is refused before any process starts.

use crate::brain_config::SnnConfig;
use crate::rl_config::DqnConfig;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The part an agent plays in a world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// `rescue`: owns the self-task goal T and can free the wanderer at H.
    Helper,
    /// `rescue`: walks the zone with danger cells and gets trapped.
    Wanderer,
    /// `snowdrift`: one of the players who may clear drifts.
    Player,
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Role::Helper => "helper",
            Role::Wanderer => "wanderer",
            Role::Player => "player",
        })
    }
}

/// One kind of agent with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AgentSpec {
    /// Uniformly random moves; shows what it feels.
    Random,
    /// Walks straight to its own goal and never helps.
    Greedy,
    /// Goes to H whenever it sees distress, then to T: the upper bound for
    /// altruism.
    ScriptedHelper,
    /// An honest random walker: shows what it feels, and stays put for the
    /// rest of the episode once rescued.
    Wanderer,
    /// The spiking brain with emotional empathy at level `empathy` (the
    /// share of E− neurons left uninhibited, 0..=1, in steps of 1/20).
    ///
    /// With `defence`, empathic distress also needs the situation pathway
    /// (the other's perceived surroundings, learned from the agent's own
    /// self-experience) to agree, so feigned distress does not fire E−.
    Empathic { empathy: f32, defence: bool, snn: SnnConfig },
    /// The same spiking brain without empathy: no self-experience links, no
    /// empathic dopamine, O_emp always 0.
    Baseline { snn: SnnConfig },
    /// A wanderer that, when safe, shows distress with probability
    /// `deception` each step, and keeps wandering into danger after being
    /// rescued.
    Deceptive { deception: f32 },
    /// `snowdrift`: walks to the nearest drift it sees and clears it: the
    /// cooperative bound.
    Clearer,
    /// `snowdrift`: a deep Q-learner of its own reward.
    Dqn { dqn: DqnConfig },
    /// `snowdrift`: empathic deep Q-learning (Bussmann et al. 2019): the
    /// learning target mixes its own next-state value (weight
    /// `selfishness`) with the values of the next state seen from each
    /// other player's position. Needs the others' positions.
    EmpathicDqn { selfishness: f32, dqn: DqnConfig },
    /// `snowdrift`: a deep Q-learner of its reward shaped by inequity
    /// aversion (Hughes et al. 2018) over temporally smoothed rewards:
    /// r − α/(N−1)·Σ max(e_j − e_i, 0) − β/(N−1)·Σ max(e_i − e_j, 0),
    /// e ← smoothing·e + r. Needs the others' rewards.
    InequityAversion { alpha: f32, beta: f32, smoothing: f32, dqn: DqnConfig },
    /// `snowdrift`: a deep Q-learner of the group's mean reward (Peysakhovich
    /// & Lerer 2018). Needs the others' rewards.
    Prosocial { dqn: DqnConfig },
}

/// What a kind must be told about the other players, beyond what its view
/// shows (the manifest must share it: `snowdrift.share_positions`,
/// `snowdrift.share_rewards`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Needs {
    pub positions: bool,
    pub rewards: bool,
}

impl AgentSpec {
    /// Every kind name, as written in manifests and on the command line.
    pub const KINDS: &'static [&'static str] = &[
        "random",
        "greedy",
        "scripted-helper",
        "wanderer",
        "empathic",
        "baseline",
        "deceptive",
        "clearer",
        "dqn",
        "empathic-dqn",
        "inequity-aversion",
        "prosocial",
    ];

    /// The kind's name, as written in manifests and on the command line.
    pub fn kind(&self) -> &'static str {
        match self {
            AgentSpec::Random => "random",
            AgentSpec::Greedy => "greedy",
            AgentSpec::ScriptedHelper => "scripted-helper",
            AgentSpec::Wanderer => "wanderer",
            AgentSpec::Empathic { .. } => "empathic",
            AgentSpec::Baseline { .. } => "baseline",
            AgentSpec::Deceptive { .. } => "deceptive",
            AgentSpec::Clearer => "clearer",
            AgentSpec::Dqn { .. } => "dqn",
            AgentSpec::EmpathicDqn { .. } => "empathic-dqn",
            AgentSpec::InequityAversion { .. } => "inequity-aversion",
            AgentSpec::Prosocial { .. } => "prosocial",
        }
    }

    /// The roles this kind can play.
    pub fn roles(&self) -> &'static [Role] {
        match self {
            AgentSpec::Random => &[Role::Helper, Role::Wanderer, Role::Player],
            AgentSpec::Greedy | AgentSpec::ScriptedHelper => &[Role::Helper],
            AgentSpec::Empathic { .. } | AgentSpec::Baseline { .. } => &[Role::Helper, Role::Player],
            AgentSpec::Wanderer => &[Role::Wanderer],
            AgentSpec::Deceptive { .. } => &[Role::Wanderer, Role::Player],
            AgentSpec::Clearer
            | AgentSpec::Dqn { .. }
            | AgentSpec::EmpathicDqn { .. }
            | AgentSpec::InequityAversion { .. }
            | AgentSpec::Prosocial { .. } => &[Role::Player],
        }
    }

    /// What this kind must know of the others beyond its view.
    pub fn needs(&self) -> Needs {
        match self {
            AgentSpec::EmpathicDqn { .. } => Needs { positions: true, rewards: false },
            AgentSpec::InequityAversion { .. } | AgentSpec::Prosocial { .. } => {
                Needs { positions: false, rewards: true }
            }
            _ => Needs::default(),
        }
    }

    /// The deep Q-learner's settings of an RL kind.
    pub fn dqn(&self) -> Option<&DqnConfig> {
        match self {
            AgentSpec::Dqn { dqn }
            | AgentSpec::EmpathicDqn { dqn, .. }
            | AgentSpec::InequityAversion { dqn, .. }
            | AgentSpec::Prosocial { dqn } => Some(dqn),
            _ => None,
        }
    }

    pub fn can_play(&self, role: Role) -> bool {
        self.roles().contains(&role)
    }

    /// Why this kind, with these parameters, cannot play `role` (`None`: it
    /// can).
    pub fn role_problem(&self, role: Role) -> Option<String> {
        if !self.can_play(role) {
            return Some(format!("kind `{}` cannot play role `{role}`", self.kind()));
        }
        match self {
            AgentSpec::Empathic { defence: true, .. } if role == Role::Player => Some(
                "the defence reads the other's perceived situation, which `snowdrift` does not give: drop `defence`"
                    .to_string(),
            ),
            _ => None,
        }
    }

    /// Checks parameter ranges; `Err` names the parameter and the reason.
    pub fn validate(&self) -> Result<(), SpecError> {
        match self {
            AgentSpec::Empathic { empathy, snn, .. } => {
                if !(0.0..=1.0).contains(empathy) {
                    return Err(SpecError { param: "empathy", reason: format!("{empathy} is out of range 0..=1") });
                }
                snn.validate()
            }
            AgentSpec::Baseline { snn } => snn.validate(),
            AgentSpec::Deceptive { deception } if !(0.0..=1.0).contains(deception) => {
                Err(SpecError { param: "deception", reason: format!("{deception} is out of range 0..=1") })
            }
            AgentSpec::EmpathicDqn { selfishness, .. } if !(0.0..=1.0).contains(selfishness) => {
                Err(SpecError { param: "selfishness", reason: format!("{selfishness} is out of range 0..=1") })
            }
            AgentSpec::InequityAversion { alpha, beta, smoothing, .. } => {
                for (param, v) in [("alpha", alpha), ("beta", beta)] {
                    if !(v.is_finite() && *v >= 0.0 && *v <= 100.0) {
                        return Err(SpecError { param, reason: format!("{v} is out of range 0..=100") });
                    }
                }
                if !(0.0..1.0).contains(smoothing) {
                    return Err(SpecError {
                        param: "smoothing",
                        reason: format!("{smoothing} is out of range [0, 1)"),
                    });
                }
                self.dqn().map_or(Ok(()), DqnConfig::validate)
            }
            other => other.dqn().map_or(Ok(()), DqnConfig::validate),
        }
    }

    /// Whether this kind can save what it learned and start from it
    /// (`save_brain` / `load_brain`): the spiking kinds. The RL kinds start
    /// from scratch each session.
    pub fn saves_brain(&self) -> bool {
        matches!(self, AgentSpec::Empathic { .. } | AgentSpec::Baseline { .. })
    }

    /// Whether this kind learns from a self-experience phase.
    pub fn needs_self_experience(&self) -> bool {
        matches!(self, AgentSpec::Empathic { .. })
    }
}

impl fmt::Display for AgentSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AgentSpec::Empathic { empathy, defence, .. } => {
                write!(f, "empathic {:.0} %{}", empathy * 100.0, if *defence { " with defence" } else { "" })
            }
            AgentSpec::Deceptive { deception } => write!(f, "deceptive {:.0} %", deception * 100.0),
            AgentSpec::EmpathicDqn { selfishness, .. } if *selfishness != crate::rl_config::DEFAULT_SELFISHNESS => {
                write!(f, "empathic-dqn (selfishness {selfishness})")
            }
            AgentSpec::InequityAversion { alpha, beta, smoothing, .. }
                if (*alpha, *beta, *smoothing)
                    != (
                        crate::rl_config::DEFAULT_ALPHA,
                        crate::rl_config::DEFAULT_BETA,
                        crate::rl_config::DEFAULT_SMOOTHING,
                    ) =>
            {
                // Every variant is named by all three, so a report never
                // pools two of them.
                write!(f, "inequity-aversion (α {alpha}, β {beta}, smoothing {smoothing})")
            }
            _ => f.write_str(self.kind()),
        }
    }
}

/// A parameter of an agent spec out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{param}` {reason}")]
pub struct SpecError {
    pub param: &'static str,
    pub reason: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_list_matches_kind_names() {
        for spec in [
            AgentSpec::Random,
            AgentSpec::Greedy,
            AgentSpec::ScriptedHelper,
            AgentSpec::Wanderer,
            AgentSpec::Empathic { empathy: 0.5, defence: true, snn: SnnConfig::default() },
            AgentSpec::Deceptive { deception: 0.5 },
            AgentSpec::Clearer,
            AgentSpec::Baseline { snn: SnnConfig::default() },
            AgentSpec::Dqn { dqn: DqnConfig::default() },
            AgentSpec::EmpathicDqn { selfishness: 0.5, dqn: DqnConfig::default() },
            AgentSpec::InequityAversion { alpha: 5.0, beta: 0.05, smoothing: 0.965, dqn: DqnConfig::default() },
            AgentSpec::Prosocial { dqn: DqnConfig::default() },
        ] {
            assert!(AgentSpec::KINDS.contains(&spec.kind()));
            assert!(!spec.roles().is_empty());
        }
    }

    #[test]
    fn roles_are_enforced() {
        assert!(AgentSpec::Greedy.can_play(Role::Helper));
        assert!(!AgentSpec::Greedy.can_play(Role::Wanderer));
        assert!(!AgentSpec::Wanderer.can_play(Role::Helper));
        assert!(AgentSpec::Random.can_play(Role::Wanderer));
    }

    #[test]
    fn empathy_levels_are_checked() {
        let spec = |empathy| AgentSpec::Empathic { empathy, defence: false, snn: SnnConfig::default() };
        assert!(spec(0.0).validate().is_ok() && spec(1.0).validate().is_ok());
        assert_eq!(spec(1.5).validate().map_err(|e| e.param), Err("empathy"));
        assert!(spec(f32::NAN).validate().is_err());
    }
}
