//! Agent kinds and the roles of world slots they may fill.
//!
//! [`AgentSpec`] is what the manifest asks for in a slot and what a Welcome
//! tells the agent to become. Its parameters are validated here, once, so a
//! bad spec is refused before any process starts.

use crate::brain_config::SnnConfig;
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
}

impl AgentSpec {
    /// Every kind name, as written in manifests and on the command line.
    pub const KINDS: &'static [&'static str] =
        &["random", "greedy", "scripted-helper", "wanderer", "empathic", "baseline", "deceptive", "clearer"];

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
            AgentSpec::Clearer => &[Role::Player],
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
            _ => Ok(()),
        }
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
