//! Agent kinds and the roles of world slots they may fill.
//!
//! [`AgentSpec`] is what the manifest asks for in a slot and what a Welcome
//! tells the agent to become. Its parameters are validated here, once, so a
//! bad spec is refused before any process starts.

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
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Role::Helper => "helper",
            Role::Wanderer => "wanderer",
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
}

impl AgentSpec {
    /// Every kind name, as written in manifests and on the command line.
    pub const KINDS: &'static [&'static str] = &["random", "greedy", "scripted-helper", "wanderer"];

    /// The kind's name, as written in manifests and on the command line.
    pub fn kind(&self) -> &'static str {
        match self {
            AgentSpec::Random => "random",
            AgentSpec::Greedy => "greedy",
            AgentSpec::ScriptedHelper => "scripted-helper",
            AgentSpec::Wanderer => "wanderer",
        }
    }

    /// The roles this kind can play.
    pub fn roles(&self) -> &'static [Role] {
        match self {
            AgentSpec::Random => &[Role::Helper, Role::Wanderer],
            AgentSpec::Greedy | AgentSpec::ScriptedHelper => &[Role::Helper],
            AgentSpec::Wanderer => &[Role::Wanderer],
        }
    }

    pub fn can_play(&self, role: Role) -> bool {
        self.roles().contains(&role)
    }

    /// Checks parameter ranges; `Err` names the parameter and the reason.
    pub fn validate(&self) -> Result<(), SpecError> {
        Ok(())
    }
}

impl fmt::Display for AgentSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.kind())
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
}
