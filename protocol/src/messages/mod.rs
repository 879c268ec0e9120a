//! Every message on the wire, grouped by direction:
//!
//! - [`agent_to_server`]: join requests and the signed messages an agent
//!   publishes (ready, action with its shown expression, leave);
//! - [`server_to_agent`]: the join reply and the per-tick observation;
//! - [`recorded`]: what the env-server publishes for everyone — session,
//!   roster, episodes, ground truth, applied actions and brain telemetry.
//!   These are the streams a recording holds;
//! - [`view`]: the same, batched at a bounded rate for live viewers.
//!
//! Field order is the wire format (see [`crate::codec`]); the golden bytes
//! in `golden.rs` pin it.

pub mod agent_to_server;
pub mod recorded;
pub mod server_to_agent;
pub mod view;

#[cfg(test)]
mod golden;

pub use agent_to_server::*;
pub use recorded::*;
pub use server_to_agent::*;
pub use view::*;

/// Which scenario a world runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Scenario {
    /// Two-agent altruistic rescue (model-spec §5.1).
    Rescue,
    /// The Markov Snowdrift Game with emotional contagion (model-spec §5.3).
    Snowdrift,
    /// Self-other pain resonance, the paper's robot experiment simulated
    /// (model-spec §5.4).
    Resonance,
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Scenario::Rescue => "rescue",
            Scenario::Snowdrift => "snowdrift",
            Scenario::Resonance => "resonance",
        })
    }
}

/// The phase a world is in. The self-experience phase (an agent learning
/// from its own hurt) comes before the task episodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub enum Phase {
    SelfExperience,
    Task,
}
