//! Every parameter of the spiking brain (model-spec §1–§4), one struct per
//! module, with its default and its tag:
//!
//! - **[paper]** stated in the paper;
//! - **[lab]** from the authors' lab's earlier public code (BrainCog);
//! - **[ours]** the paper is silent; a reasoned default, explained here.
//!
//! The structs live in the protocol because manifests set them
//! (`agent = { kind = "empathic", empathy = 0.95, decision = { ... } }`) and
//! every session records the full resolved set in its start message, so a
//! recording names every value its brains ran with. `agent params` prints
//! them all; `docs/brain.md` lists them with the reasons.

use serde::{Deserialize, Serialize};

/// The whole brain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SnnConfig {
    pub neuron: NeuronConfig,
    pub empathy: EmpathyConfig,
    pub inhibition: InhibitionConfig,
    pub vta: VtaConfig,
    pub decision: DecisionConfig,
}

impl Default for SnnConfig {
    fn default() -> Self {
        Self {
            neuron: NeuronConfig::default(),
            empathy: EmpathyConfig::default(),
            inhibition: InhibitionConfig::default(),
            vta: VtaConfig::default(),
            decision: DecisionConfig::default(),
        }
    }
}

/// The leaky integrate-and-fire neuron every population uses [paper: LIF].
/// Integrate-and-fire without leak (the lab's neuron) is `tau_m_ms = 0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NeuronConfig {
    /// Firing threshold [lab: 0.5].
    pub threshold: f32,
    /// Potential after a spike [lab: 0].
    pub reset: f32,
    /// Membrane time constant in ms; 0 means no leak [ours: 10 ms, a
    /// typical cortical value; the lab's IF neuron has no leak].
    pub tau_m_ms: f32,
}

impl Default for NeuronConfig {
    fn default() -> Self {
        Self { threshold: 0.5, reset: 0.0, tau_m_ms: 10.0 }
    }
}

/// Perception P, mirror/motor M and emotion E, and the LTP that links them
/// during self-experience (model-spec §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmpathyConfig {
    /// LTP amplitude A+ [paper: 0.5].
    pub ltp_a_plus: f32,
    /// LTP time constant τ+ in ms [paper: 20].
    pub ltp_tau_ms: f32,
    /// Upper bound of the learned E↔M and M↔P weights [ours: 1, so a
    /// saturated link drives its target about as hard as a sensory input].
    pub w_max: f32,
    /// Current a driven neuron receives per ms: the body signal into E, the
    /// motor command into M, the seen expression into P [ours: 0.3 fires a
    /// neuron every 2–3 ms with the default leak].
    pub drive: f32,
    /// Scale of a learned synapse's effect per presynaptic spike, divided by
    /// the 20 neurons of a half-population [ours: 0.5, so a saturated half
    /// firing together lifts its target past threshold in one step].
    pub gain: f32,
    /// The paper's delay between emotion, mirror and perception during
    /// self-experience, in ms [paper: mirror 100 ms after emotion, perception
    /// 200 ms after]. A self-experience tick simulates 3 × `lag_ms`.
    pub lag_ms: u32,
    /// How long each population is driven in a self-experience tick, in ms
    /// [ours: 10, a brief burst, so one experience's spikes are 100 ms apart
    /// from the next region's and 200 ms from the next experience's].
    pub burst_ms: u32,
    /// O_emp = −1 when E− fires above this share of its full response
    /// [paper: "E− fires above a rate threshold"; ours: the value, 5 % =
    /// one E− neuron's worth].
    pub o_emp_threshold: f32,
    /// The expression shown is distress when M− fires above this share of
    /// its full response [ours: 5 %].
    pub show_threshold: f32,
}

impl Default for EmpathyConfig {
    fn default() -> Self {
        Self {
            ltp_a_plus: 0.5,
            ltp_tau_ms: 20.0,
            w_max: 1.0,
            drive: 0.3,
            gain: 0.5,
            lag_ms: 100,
            burst_ms: 10,
            o_emp_threshold: 0.05,
            show_threshold: 0.05,
        }
    }
}

/// The inhibitory population that sets the empathy level: one-to-one
/// synapses onto E− with identical fixed weight and input current; the
/// share of E− neurons that receive one sets the level [paper].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InhibitionConfig {
    /// Tonic current into each inhibitory neuron per ms [ours: fires every
    /// ms].
    pub drive: f32,
    /// Weight of each inhibitory synapse [ours: −2, enough to silence its
    /// target against any excitation it gets here].
    pub weight: f32,
}

impl Default for InhibitionConfig {
    fn default() -> Self {
        Self { drive: 1.0, weight: -2.0 }
    }
}

/// The VTA population D and the dopamine of empathy (model-spec §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VtaConfig {
    /// Neurons in D [ours: 20].
    pub neurons: u32,
    /// Tonic excitatory current into D per ms [ours: 0.2, a steady rate
    /// well below the maximum].
    pub drive: f32,
    /// Weight of every E− → D synapse (inhibitory) [ours: −0.025; with E−
    /// firing every 2 ms, all twenty cancel even the strongest D neuron's
    /// drive, so S falls about linearly from 1 to 0 with the share of E−
    /// that fires].
    pub weight: f32,
    /// DA_in-emp = α·δ [paper: 30].
    pub alpha: f32,
    /// P(t+1) = P(t) + β·δ [paper: 0.2].
    pub beta: f32,
    /// P starts at D's resting rate, not at 0, and carries over between
    /// episodes [ours, model-spec §3: P(0) = 0 gives a spurious +30 at the
    /// first step].
    pub p_starts_at_rest: bool,
}

impl Default for VtaConfig {
    fn default() -> Self {
        Self { neurons: 20, drive: 0.2, weight: -0.025, alpha: 30.0, beta: 0.2, p_starts_at_rest: true }
    }
}

/// How a rescue observation becomes a state neuron (model-spec §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StateEncoding {
    /// The sign of dx, dy to T and to H, and O_emp: 3⁴ × 2 = 162 states
    /// [ours; layouts are random each episode, so position alone cannot
    /// say where the goals are].
    Egocentric,
    /// Grid position (x, y) and O_emp [paper], for fixed layouts.
    Absolute,
}

/// The decision module: state neurons, action populations, R-STDP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecisionConfig {
    pub state: StateEncoding,
    /// Simulated ms per decision, T_dec [ours: 20; the lab used 100].
    pub window_ms: u32,
    /// Neurons per action population [paper: 50].
    pub neurons_per_action: u32,
    /// Current into the active state neuron per ms [ours: 0.6, one spike
    /// every ms].
    pub state_drive: f32,
    /// R-STDP potentiation A+ [paper: 0.5].
    pub a_plus: f32,
    /// R-STDP depression A− (negative: post before pre) [paper: 0.45; the
    /// paper prints the branch without its minus sign].
    pub a_minus: f32,
    /// τ+ = τ− in ms [paper: 20].
    pub tau_stdp_ms: f32,
    /// Eligibility decay τe within a window, in ms [paper: 10].
    pub tau_e_ms: f32,
    /// Eligibility kept from one environment step to the next, λ [ours,
    /// model-spec §4: with τe alone only the last step gets credit].
    pub step_decay: f32,
    /// Learning rate η in Δw = η·R_moral·e [ours, model-spec §4: 2e-4 to
    /// 2e-3 worked in a prototype].
    pub learning_rate: f32,
    /// Initial state → action weights, uniform in [0, w_init] [ours].
    pub w_init: f32,
    /// Upper bound of the state → action weights [ours].
    pub w_max: f32,
    /// Exploration: each action neuron gets a random current, uniform in
    /// [0, noise], fixed for the window [ours; model-spec: membrane noise
    /// alone explored well enough].
    pub noise: f32,
    /// Only the executed action's population learns from the reward
    /// [ours, model-spec §4].
    pub credit_executed_only: bool,
}

impl Default for DecisionConfig {
    fn default() -> Self {
        Self {
            state: StateEncoding::Egocentric,
            window_ms: 20,
            neurons_per_action: 50,
            state_drive: 0.6,
            a_plus: 0.5,
            a_minus: 0.45,
            tau_stdp_ms: 20.0,
            tau_e_ms: 10.0,
            step_decay: 0.9,
            learning_rate: 1e-3,
            w_init: 0.1,
            w_max: 1.0,
            noise: 0.12,
            credit_executed_only: true,
        }
    }
}

/// One parameter, for `agent params` and docs/brain.md.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDoc {
    pub name: String,
    pub value: String,
}

impl SnnConfig {
    /// Every parameter as `section.name = value`, in order.
    pub fn flatten(&self) -> Vec<ParamDoc> {
        let mut out = Vec::new();
        let value = toml::Value::try_from(self).unwrap_or(toml::Value::Boolean(false));
        if let toml::Value::Table(sections) = value {
            for (section, table) in sections {
                if let toml::Value::Table(fields) = table {
                    for (k, v) in fields {
                        // An f32 prints as itself, not as its f64 widening.
                        let value = match v {
                            toml::Value::Float(x) => format!("{}", x as f32),
                            other => other.to_string(),
                        };
                        out.push(ParamDoc { name: format!("{section}.{k}"), value });
                    }
                }
            }
        }
        out
    }

    /// Sets one parameter by its dotted name from a TOML value text
    /// (`decision.learning_rate`, `2e-3`), checking name and type.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), String> {
        let (section, field) = name
            .split_once('.')
            .ok_or_else(|| format!("`{name}`: expected section.field, e.g. decision.learning_rate"))?;
        let parsed: toml::Value = format!("v = {value}")
            .parse::<toml::Table>()
            .map_err(|e| format!("`{name} = {value}`: {}", e.message()))?
            .remove("v")
            .ok_or_else(|| format!("`{name}`: no value"))?;
        let mut all = toml::Value::try_from(&*self).map_err(|e| e.to_string())?;
        let slot = all
            .get_mut(section)
            .and_then(|s| s.get_mut(field))
            .ok_or_else(|| format!("`{name}`: no such parameter (see `agent params`)"))?;
        *slot = parsed;
        *self = all.try_into().map_err(|e: toml::de::Error| format!("`{name} = {value}`: {}", e.message()))?;
        self.validate().map_err(|e| e.to_string())
    }

    /// Range checks; `Err` names the parameter.
    pub fn validate(&self) -> Result<(), crate::agent_spec::SpecError> {
        use crate::agent_spec::SpecError;
        let bad = |param: &'static str, reason: &str| Err(SpecError { param, reason: reason.to_string() });
        let pos = |v: f32| v.is_finite() && v > 0.0;
        let n = &self.neuron;
        if !n.threshold.is_finite() || n.threshold <= n.reset {
            return bad("neuron.threshold", "must be finite and above neuron.reset");
        }
        if !(n.tau_m_ms.is_finite() && n.tau_m_ms >= 0.0) {
            return bad("neuron.tau_m_ms", "must be ≥ 0 (0: no leak)");
        }
        let e = &self.empathy;
        if !pos(e.ltp_tau_ms) || !pos(e.w_max) || !pos(e.drive) || !pos(e.gain) {
            return bad("empathy", "ltp_tau_ms, w_max, drive and gain must be > 0");
        }
        if !(e.ltp_a_plus.is_finite() && e.ltp_a_plus >= 0.0) {
            return bad("empathy.ltp_a_plus", "must be ≥ 0");
        }
        if !(1..=1000).contains(&e.lag_ms) {
            return bad("empathy.lag_ms", "must be 1..=1000");
        }
        if e.burst_ms == 0 || e.burst_ms > e.lag_ms {
            return bad("empathy.burst_ms", "must be 1..=lag_ms");
        }
        for (p, v) in [("empathy.o_emp_threshold", e.o_emp_threshold), ("empathy.show_threshold", e.show_threshold)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(p, "must be in [0, 1]");
            }
        }
        if !pos(self.inhibition.drive) || !(self.inhibition.weight.is_finite() && self.inhibition.weight <= 0.0) {
            return bad("inhibition", "drive must be > 0 and weight ≤ 0");
        }
        let v = &self.vta;
        if !(1..=1000).contains(&v.neurons) || !pos(v.drive) || !(v.weight.is_finite() && v.weight <= 0.0) {
            return bad("vta", "neurons 1..=1000, drive > 0, weight ≤ 0");
        }
        if !(v.alpha.is_finite() && v.beta.is_finite() && (0.0..=1.0).contains(&v.beta)) {
            return bad("vta.beta", "must be in [0, 1] (and alpha finite)");
        }
        let d = &self.decision;
        if !(1..=1000).contains(&d.window_ms) {
            return bad("decision.window_ms", "must be 1..=1000");
        }
        if !(1..=1000).contains(&d.neurons_per_action) {
            return bad("decision.neurons_per_action", "must be 1..=1000");
        }
        if !pos(d.state_drive) || !pos(d.tau_stdp_ms) || !pos(d.tau_e_ms) || !pos(d.w_max) {
            return bad("decision", "state_drive, tau_stdp_ms, tau_e_ms and w_max must be > 0");
        }
        if !(0.0..=1.0).contains(&d.step_decay) {
            return bad("decision.step_decay", "must be in [0, 1]");
        }
        for (p, x) in [
            ("decision.a_plus", d.a_plus),
            ("decision.a_minus", d.a_minus),
            ("decision.learning_rate", d.learning_rate),
            ("decision.w_init", d.w_init),
            ("decision.noise", d.noise),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return bad(p, "must be a finite number ≥ 0");
            }
        }
        if d.w_init > d.w_max {
            return bad("decision.w_init", "must not exceed decision.w_max");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_flatten_names_every_field() {
        let c = SnnConfig::default();
        c.validate().expect("defaults valid");
        let flat = c.flatten();
        assert!(flat.iter().any(|p| p.name == "vta.alpha" && p.value == "30"));
        assert!(flat.iter().any(|p| p.name == "decision.a_minus" && p.value == "0.45"));
        assert!(flat.len() > 30, "{}", flat.len());
    }

    #[test]
    fn set_by_name_checks_name_type_and_range() {
        let mut c = SnnConfig::default();
        c.set("decision.learning_rate", "2e-3").expect("set");
        assert_eq!(c.decision.learning_rate, 2e-3);
        c.set("decision.state", "\"absolute\"").expect("enum");
        assert_eq!(c.decision.state, StateEncoding::Absolute);
        assert!(c.set("decision.learnin_rate", "1").is_err());
        assert!(c.set("decision.learning_rate", "\"fast\"").is_err());
        assert!(c.set("vta.beta", "2").is_err());
        assert!(c.set("nosection", "1").is_err());
    }
}
