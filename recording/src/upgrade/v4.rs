//! Protocol 4 → 5, frozen: protocol 4 (commits 32f651d to 2316fbb) had no
//! felt threshold between E− and the dopamine (`vta.felt_threshold`): its
//! D fell at any E− firing, the paper's D, which is a threshold of 0. Its
//! specs become protocol 5's (its first layout, without the distress
//! memory) with that 0; every other message keeps its bytes.

use super::v5::{self, AgentSpec, EarlyEmpathyConfig, SnnConfig};
use protocol::keys::Stream;
use serde::{Deserialize, Serialize};

/// The protocol version this module reads.
pub const VERSION: u8 = 4;

/// The VTA of protocols 3 and 4: no felt threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VtaConfig {
    pub neurons: u32,
    pub drive: f32,
    pub weight: f32,
    pub alpha: f32,
    pub beta: f32,
    pub p_starts_at_rest: bool,
}

impl From<VtaConfig> for v5::VtaConfig {
    /// The paper's D, as the brain ran: a threshold of 0.
    fn from(v: VtaConfig) -> Self {
        v5::VtaConfig {
            neurons: v.neurons,
            drive: v.drive,
            weight: v.weight,
            alpha: v.alpha,
            beta: v.beta,
            p_starts_at_rest: v.p_starts_at_rest,
            felt_threshold: 0.0,
        }
    }
}

/// `bytes` (protocol 4) as protocol 5 first wrote them; `None`: not a
/// message protocol 4 could have written.
pub fn upgrade(stream: Option<&Stream>, bytes: &[u8]) -> Option<Vec<u8>> {
    let step =
        |s: AgentSpec<SnnConfig<EarlyEmpathyConfig, VtaConfig>>| Some(s.map(|snn| snn.map(|e| e, v5::VtaConfig::from)));
    v5::with_specs(VERSION, v5::VERSION, stream, bytes, step)
}
