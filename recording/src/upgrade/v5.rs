//! Protocol 5 → 6, frozen: protocol 5 (commits bb62e03 to 7a7725a) carried
//! an agent's spec as a Rust enum of kinds, each with its parameters as
//! structs; protocol 6 carries it as the TOML text of its kind and
//! parameters. A spec appears in the session's start (every slot's, and its
//! holder's) and in every roster event; each is rewritten as the TOML text
//! of the same kind and values, read back by today's table of kinds
//! (`protocol::kinds`), and everything else keeps its bytes.
//!
//! The brain's and the deep Q-learner's parameters were the same fields
//! under the same names in protocols 5 and 6 (only their methods moved), so
//! the TOML text is theirs; a parameter added since takes its default, as
//! it does for a protocol-6 spec.
//!
//! Protocol 5 had two layouts of the brain's parameters: its first twelve
//! minutes (commits bb62e03 to 7d36315^) had no `empathy.distress_memory_ticks`,
//! which arrived without a bump of its own. A spec that reads only without
//! it gets the value that brain ran with: 0, no memory of a distress out
//! of view.
//!
//! The types are generic over the parts of the brain's parameters that
//! protocols 3 to 5 changed ([`super::v3`], [`super::v4`] reuse them).

use super::{v6, v8};
use protocol::keys::Stream;
use protocol::{AgentId, SlotName};
use serde::{Deserialize, Serialize};

/// The protocol version this module reads.
pub const VERSION: u8 = 5;

// ---- the frozen types -------------------------------------------------------

/// `protocol::AgentSpec` of protocols 3 to 5, its brain's parameters `S`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AgentSpec<S = SnnConfig> {
    Random,
    Greedy,
    ScriptedHelper,
    Wanderer,
    Empathic { empathy: f32, defence: bool, snn: S },
    Baseline { snn: S },
    Deceptive { deception: f32 },
    Clearer,
    Dqn { dqn: DqnConfig },
    EmpathicDqn { selfishness: f32, dqn: DqnConfig },
    InequityAversion { alpha: f32, beta: f32, smoothing: f32, dqn: DqnConfig },
    Prosocial { dqn: DqnConfig },
}

/// The brain's parameters, the empathy module's `E` and the VTA's `V` as
/// each protocol laid them out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnnConfig<E = EmpathyConfig, V = VtaConfig> {
    pub neuron: NeuronConfig,
    pub empathy: E,
    pub inhibition: InhibitionConfig,
    pub vta: V,
    pub decision: DecisionConfig,
}

/// Protocol 4's and early protocol 5's empathy module: no distress memory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EarlyEmpathyConfig {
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
    pub gate_da: bool,
}

impl From<EarlyEmpathyConfig> for EmpathyConfig {
    /// The brain ran without a memory of a distress out of view.
    fn from(e: EarlyEmpathyConfig) -> Self {
        EmpathyConfig {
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
            gate_da: e.gate_da,
            distress_memory_ticks: 0,
        }
    }
}

impl<E, V> SnnConfig<E, V> {
    /// The same parameters, the empathy module's and the VTA's converted.
    pub fn map<E2, V2>(self, e: impl FnOnce(E) -> E2, v: impl FnOnce(V) -> V2) -> SnnConfig<E2, V2> {
        SnnConfig {
            neuron: self.neuron,
            empathy: e(self.empathy),
            inhibition: self.inhibition,
            vta: v(self.vta),
            decision: self.decision,
        }
    }
}

impl<S> AgentSpec<S> {
    /// The same kind and values, the brain's parameters converted by `f`.
    pub fn map<T>(self, f: impl Fn(S) -> T) -> AgentSpec<T> {
        match self {
            AgentSpec::Random => AgentSpec::Random,
            AgentSpec::Greedy => AgentSpec::Greedy,
            AgentSpec::ScriptedHelper => AgentSpec::ScriptedHelper,
            AgentSpec::Wanderer => AgentSpec::Wanderer,
            AgentSpec::Empathic { empathy, defence, snn } => AgentSpec::Empathic { empathy, defence, snn: f(snn) },
            AgentSpec::Baseline { snn } => AgentSpec::Baseline { snn: f(snn) },
            AgentSpec::Deceptive { deception } => AgentSpec::Deceptive { deception },
            AgentSpec::Clearer => AgentSpec::Clearer,
            AgentSpec::Dqn { dqn } => AgentSpec::Dqn { dqn },
            AgentSpec::EmpathicDqn { selfishness, dqn } => AgentSpec::EmpathicDqn { selfishness, dqn },
            AgentSpec::InequityAversion { alpha, beta, smoothing, dqn } => {
                AgentSpec::InequityAversion { alpha, beta, smoothing, dqn }
            }
            AgentSpec::Prosocial { dqn } => AgentSpec::Prosocial { dqn },
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NeuronConfig {
    pub threshold: f32,
    pub reset: f32,
    pub tau_m_ms: f32,
}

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
    pub gate_da: bool,
    pub distress_memory_ticks: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InhibitionConfig {
    pub drive: f32,
    pub weight: f32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VtaConfig {
    pub neurons: u32,
    pub drive: f32,
    pub weight: f32,
    pub alpha: f32,
    pub beta: f32,
    pub p_starts_at_rest: bool,
    pub felt_threshold: f32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StateEncoding {
    Egocentric,
    Absolute,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecisionConfig {
    pub state: StateEncoding,
    pub window_ms: u32,
    pub neurons_per_action: u32,
    pub state_drive: f32,
    pub a_plus: f32,
    pub a_minus: f32,
    pub tau_stdp_ms: f32,
    pub tau_e_ms: f32,
    pub step_decay: f32,
    pub learning_rate: f32,
    pub w_init: f32,
    pub w_max: f32,
    pub noise: f32,
    pub credit_executed_only: bool,
    pub reward_baseline: f32,
    pub memory_ticks: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DqnConfig {
    pub layers: u32,
    pub hidden: u32,
    pub learning_rate: f32,
    pub gamma: f32,
    pub batch: u32,
    pub replay: u32,
    pub learn_start: u32,
    pub train_every: u32,
    pub target_update: u32,
    pub epsilon_start: f32,
    pub epsilon_end: f32,
    pub epsilon_steps: u32,
}

/// A session event of protocols 3 to 5, its specs `S`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SessionEvent<S = AgentSpec> {
    Start(SessionStart<S>),
    End(v6::SessionEnd),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionStart<S = AgentSpec> {
    pub session: u64,
    pub world: protocol::WorldId,
    pub scenario: v8::Scenario,
    pub manifest: String,
    pub manifest_path: String,
    pub root_seed: u64,
    pub protocol: u8,
    pub software: String,
    pub slots: Vec<SlotInfo<S>>,
    pub started_unix_ms: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlotInfo<S = AgentSpec> {
    pub index: u8,
    pub name: SlotName,
    pub role: v8::Role,
    pub spec: S,
    pub holder: Option<Holding<S>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Holding<S = AgentSpec> {
    pub agent: AgentId,
    pub spec: S,
    pub telemetry: Vec<String>,
}

/// A roster event, as protocols 3 to 6 laid it out around its spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RosterEvent<S = AgentSpec> {
    pub tick: u64,
    pub slot: u8,
    pub slot_name: SlotName,
    pub agent: AgentId,
    pub spec: S,
    pub change: RosterChange,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RosterChange {
    Joined { telemetry: Vec<String> },
    Left(LeaveReason),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LeaveReason {
    Left,
    Vanished,
    Unresponsive,
    Replaced,
    Restarted,
}

// ---- what each becomes ----------------------------------------------------------

impl<S> SessionEvent<S> {
    /// The same event, every spec converted by `f` (`None`: one could not be).
    pub fn map<T>(self, f: impl Fn(S) -> Option<T>) -> Option<SessionEvent<T>> {
        let s = match self {
            SessionEvent::End(e) => return Some(SessionEvent::End(e)),
            SessionEvent::Start(s) => s,
        };
        let slots = s
            .slots
            .into_iter()
            .map(|i| {
                let holder = match i.holder {
                    Some(h) => Some(Holding { agent: h.agent, spec: f(h.spec)?, telemetry: h.telemetry }),
                    None => None,
                };
                Some(SlotInfo { index: i.index, name: i.name, role: i.role, spec: f(i.spec)?, holder })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(SessionEvent::Start(SessionStart {
            session: s.session,
            world: s.world,
            scenario: s.scenario,
            manifest: s.manifest,
            manifest_path: s.manifest_path,
            root_seed: s.root_seed,
            protocol: s.protocol,
            software: s.software,
            slots,
            started_unix_ms: s.started_unix_ms,
        }))
    }
}

impl<S> RosterEvent<S> {
    /// The same event, its spec converted by `f`.
    pub fn map<T>(self, f: impl Fn(S) -> Option<T>) -> Option<RosterEvent<T>> {
        Some(RosterEvent {
            tick: self.tick,
            slot: self.slot,
            slot_name: self.slot_name,
            agent: self.agent,
            spec: f(self.spec)?,
            change: self.change,
        })
    }
}

/// A message of protocol `from` whose specs (of type `S`) become type `T`
/// by `f`, encoded as protocol `to` writes them: the step of every protocol
/// from 3 to 5, whose changes were all inside the spec. `None`: not such a
/// message.
pub fn with_specs<S, T>(
    from: u8,
    to: u8,
    stream: Option<&Stream>,
    bytes: &[u8],
    f: impl Fn(S) -> Option<T>,
) -> Option<Vec<u8>>
where
    S: serde::de::DeserializeOwned,
    T: Serialize,
{
    match stream? {
        Stream::Session => Some(super::encode(to, &super::decode::<SessionEvent<S>>(from, bytes)?.map(f)?)),
        Stream::Roster => Some(super::encode(to, &super::decode::<RosterEvent<S>>(from, bytes)?.map(f)?)),
        Stream::Notice(_) => None,
        _ => super::same_bytes(from, to, bytes),
    }
}

impl AgentSpec {
    /// The same kind and values as the TOML table protocol 6 carries.
    pub fn toml(&self) -> Option<toml::Table> {
        fn table<T: Serialize>(v: &T) -> Option<toml::Value> {
            toml::Value::try_from(v).ok()
        }
        let f = |x: f32| toml::Value::Float(f64::from(x));
        let (kind, fields): (&str, Vec<(&str, toml::Value)>) = match self {
            AgentSpec::Random => ("random", vec![]),
            AgentSpec::Greedy => ("greedy", vec![]),
            AgentSpec::ScriptedHelper => ("scripted-helper", vec![]),
            AgentSpec::Wanderer => ("wanderer", vec![]),
            AgentSpec::Clearer => ("clearer", vec![]),
            AgentSpec::Empathic { empathy, defence, snn } => (
                "empathic",
                vec![("empathy", f(*empathy)), ("defence", toml::Value::Boolean(*defence)), ("snn", table(snn)?)],
            ),
            AgentSpec::Baseline { snn } => ("baseline", vec![("snn", table(snn)?)]),
            AgentSpec::Deceptive { deception } => ("deceptive", vec![("deception", f(*deception))]),
            AgentSpec::Dqn { dqn } => ("dqn", vec![("dqn", table(dqn)?)]),
            AgentSpec::EmpathicDqn { selfishness, dqn } => {
                ("empathic-dqn", vec![("selfishness", f(*selfishness)), ("dqn", table(dqn)?)])
            }
            AgentSpec::InequityAversion { alpha, beta, smoothing, dqn } => (
                "inequity-aversion",
                vec![("alpha", f(*alpha)), ("beta", f(*beta)), ("smoothing", f(*smoothing)), ("dqn", table(dqn)?)],
            ),
            AgentSpec::Prosocial { dqn } => ("prosocial", vec![("dqn", table(dqn)?)]),
        };
        let mut t = toml::Table::new();
        t.insert("kind".to_string(), toml::Value::String(kind.to_string()));
        t.extend(fields.into_iter().map(|(k, v)| (k.to_string(), v)));
        Some(t)
    }

    /// Today's spec of the same kind and values (`None`: today's table of
    /// kinds refuses it, which no protocol-5 spec should be).
    pub fn upgraded(&self) -> Option<protocol::AgentSpec> {
        protocol::kinds::parse_agent_spec(&toml::to_string(&self.toml()?).ok()?).ok()
    }
}

/// `bytes` (protocol 5) as protocol 6 writes them; `None`: not a message
/// protocol 5 could have written.
pub fn upgrade(stream: Option<&Stream>, bytes: &[u8]) -> Option<Vec<u8>> {
    let today = |s: AgentSpec| s.upgraded();
    with_specs(VERSION, v6::VERSION, stream, bytes, today).or_else(|| {
        // Protocol 5's first twelve minutes: no distress memory.
        let early =
            |s: AgentSpec<SnnConfig<EarlyEmpathyConfig>>| s.map(|snn| snn.map(EmpathyConfig::from, |v| v)).upgraded();
        with_specs(VERSION, v6::VERSION, stream, bytes, early)
    })
}
