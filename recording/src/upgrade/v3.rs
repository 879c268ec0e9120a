//! Protocol 3 → 4, frozen: protocol 3 (commit 4c82e85, the first with the
//! snowdrift mechanisms as parameters) had no gate on the empathic
//! dopamine (`empathy.gate_da`, added off by protocol 4): its specs become
//! protocol 4's with the gate off, as the brain ran; every other message
//! keeps its bytes.

use super::v4;
use super::v5::{self, AgentSpec, EarlyEmpathyConfig, SnnConfig};
use protocol::keys::Stream;
use serde::{Deserialize, Serialize};

/// The protocol version this module reads.
pub const VERSION: u8 = 3;

/// The empathy module of protocol 3: no gate on its dopamine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmpathyConfig {
    pub ltp_a_plus: f32,
    pub ltp_tau_ms: f32,
    pub w_max: f32,
    pub drive: f32,
    pub gain: f32,
    pub lag_ms: u32,
    pub burst_ms: u32,
    pub o_emp_threshold: f32,
    pub show_threshold: f32,
    pub defence_gain: f32,
    pub defence_tau_ms: f32,
    pub feel_own_mood: bool,
}

impl From<EmpathyConfig> for EarlyEmpathyConfig {
    /// The empathic dopamine flowed whenever E− changed: no gate.
    fn from(e: EmpathyConfig) -> Self {
        EarlyEmpathyConfig {
            ltp_a_plus: e.ltp_a_plus,
            ltp_tau_ms: e.ltp_tau_ms,
            w_max: e.w_max,
            drive: e.drive,
            gain: e.gain,
            lag_ms: e.lag_ms,
            burst_ms: e.burst_ms,
            o_emp_threshold: e.o_emp_threshold,
            show_threshold: e.show_threshold,
            defence_gain: e.defence_gain,
            defence_tau_ms: e.defence_tau_ms,
            feel_own_mood: e.feel_own_mood,
            gate_da: false,
        }
    }
}

/// `bytes` (protocol 3) as protocol 4 wrote them; `None`: not a message
/// protocol 3 could have written.
pub fn upgrade(stream: Option<&Stream>, bytes: &[u8]) -> Option<Vec<u8>> {
    let step = |s: AgentSpec<SnnConfig<EmpathyConfig, v4::VtaConfig>>| {
        Some(s.map(|snn| snn.map(EarlyEmpathyConfig::from, |v| v)))
    };
    v5::with_specs(VERSION, v4::VERSION, stream, bytes, step)
}
