//! Every parameter of the spiking brain (model-spec §1–§4), one struct per
//! module, with its default and its tag:
//!
//! - **[paper]** stated in the paper;
//! - **[lab]** from the authors' lab's earlier public code (BrainCog);
//! - **[ours]** the paper is silent; a reasoned default, explained here.
//!
//! The structs live in crate `params`, which the protocol's kinds use,
//! because manifests set them
//! (`agent = { kind = "empathic", empathy = 0.95, snn = { decision = { ... } } }`)
//! and every session records the full resolved set in its start message,
//! so a recording names every value its brains ran with. The tag of every
//! parameter and the reason for its default are in [`PARAMS`], once;
//! `agent params` prints them and `docs/brain.md` carries the same table
//! (a test keeps the two equal).

use crate::SetError;
use serde::{Deserialize, Serialize};

/// The whole brain. Each field's tag and the reason for its default are in
/// [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SnnConfig {
    pub neuron: NeuronConfig,
    pub empathy: EmpathyConfig,
    pub inhibition: InhibitionConfig,
    pub vta: VtaConfig,
    pub decision: DecisionConfig,
}

/// The leaky integrate-and-fire neuron every population uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NeuronConfig {
    /// Firing threshold.
    pub threshold: f32,
    /// Potential after a spike.
    pub reset: f32,
    /// Membrane time constant in ms; 0: no leak (integrate-and-fire).
    pub tau_m_ms: f32,
}

impl Default for NeuronConfig {
    fn default() -> Self {
        Self { threshold: 0.5, reset: 0.0, tau_m_ms: 10.0 }
    }
}

/// Perception P, mirror/motor M and emotion E, and the LTP that links them
/// during self-experience.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmpathyConfig {
    /// LTP amplitude A+.
    pub ltp_a_plus: f32,
    /// LTP time constant τ+ in ms.
    pub ltp_tau_ms: f32,
    /// Upper bound of the learned E↔M and M↔P weights.
    pub w_max: f32,
    /// Current per ms into a driven neuron (body → E, motor → M, seen → P).
    pub drive: f32,
    /// Effect of a learned synapse per presynaptic spike, before dividing
    /// by the 20 neurons of a half-population.
    pub gain: f32,
    /// Delay between emotion, mirror and perception in self-experience, ms.
    pub lag_ms: u32,
    /// How long each population is driven in a self-experience tick, ms.
    pub burst_ms: u32,
    /// O_emp = −1 when E− fires at least this share of its full response.
    pub o_emp_threshold: f32,
    /// The agent shows distress when M− fires at least this share of its
    /// full response.
    pub show_threshold: f32,
    /// With the defence: the total strength of the M → E and of the S → E
    /// pathway (each alone must stay below threshold).
    pub defence_gain: f32,
    /// With the defence: the emotion neurons' membrane time constant, ms.
    pub defence_tau_ms: f32,
    /// Snowdrift: the player's own negative mood drives its own E− as the
    /// body does (so a remover feels the cost its mood expresses), and is
    /// never damped by the inhibition that sets the empathy level.
    pub feel_own_mood: bool,
    /// DA_in-emp counts only across a window in which the distress was
    /// felt (O_emp = −1 in this window or the last): the empathic reward
    /// then needs E− above `o_emp_threshold`, a fixed share of the full
    /// response, not merely above zero.
    pub gate_da: bool,
    /// Snowdrift: a distress seen stays what is seen for up to this many
    /// ticks while nobody is in view (0: out of view is unseen; at least
    /// the step limit: until someone is seen again).
    pub distress_memory_ticks: u32,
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
            defence_gain: 0.28,
            feel_own_mood: false,
            gate_da: false,
            distress_memory_ticks: 100,
            defence_tau_ms: 2.0,
        }
    }
}

/// The inhibitory population that sets the empathy level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InhibitionConfig {
    /// Tonic current per ms into each inhibitory neuron.
    pub drive: f32,
    /// Weight of each one-to-one inhibitory synapse onto E−.
    pub weight: f32,
}

impl Default for InhibitionConfig {
    fn default() -> Self {
        Self { drive: 1.0, weight: -2.0 }
    }
}

/// The VTA population D and the dopamine of empathy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VtaConfig {
    /// Neurons in D.
    pub neurons: u32,
    /// Mean tonic current per ms into D.
    pub drive: f32,
    /// Weight of every E− → D synapse (inhibitory).
    pub weight: f32,
    /// DA_in-emp = α·δ.
    pub alpha: f32,
    /// P(t+1) = P(t) + β·δ.
    pub beta: f32,
    /// P starts at D's resting rate (S = 1) instead of 0.
    pub p_starts_at_rest: bool,
    /// A fixed threshold between the felt distress and D: distress up to
    /// this share of the agent's own full pain leaves D at rest, and above
    /// it D falls linearly to silence at full pain (0: the paper's D,
    /// inhibited by any E− firing).
    pub felt_threshold: f32,
    /// Softens the threshold's corner: D's fall is a softplus of width
    /// this share of full pain around the threshold, zero at no distress
    /// and full at full pain (0: the hard threshold-linear corner).
    /// Left out of a spec on the wire at its default ([`written_compact`]).
    #[serde(skip_serializing_if = "unset_if_zero")]
    pub felt_softness: f32,
    /// Grades the coupling: D's fall (0 to 1 of its range) is raised to
    /// this power, so weak distress lowers D a little and strong distress
    /// much (1: linear). Left out of a spec on the wire at its default.
    #[serde(skip_serializing_if = "unset_if_one")]
    pub felt_exponent: f32,
}

thread_local! {
    /// Set while a spec is written for the wire ([`written_compact`]).
    static COMPACT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `write` (a spec's serialisation for the wire or a recording) with
/// the parameters added since protocol 9 left out where they are off. A
/// recording of a brain that does not use them keeps the bytes it had, so
/// no protocol bump and no upgrade step is needed, and a build that
/// predates a parameter refuses a spec that sets it by naming it ("unknown
/// field"). Everywhere else (`flatten`, `set`, the docs) every field is
/// written.
///
/// A left-out field reads back as its default, so this holds only while
/// each such parameter's default is off (a test checks it): making one of
/// them on by default changes the default brain's golden bytes, which is
/// a protocol bump, with an upgrade step that writes "off" into the older
/// specs.
pub fn written_compact<R>(write: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            COMPACT.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(COMPACT.with(|c| c.replace(true)));
    write()
}

fn unset_if_zero(x: &f32) -> bool {
    COMPACT.with(|c| c.get()) && *x == 0.0
}

fn unset_if_zero_ticks(x: &u32) -> bool {
    COMPACT.with(|c| c.get()) && *x == 0
}

fn unset_if_false(x: &bool) -> bool {
    COMPACT.with(|c| c.get()) && !*x
}

fn unset_if_one(x: &f32) -> bool {
    COMPACT.with(|c| c.get()) && *x == 1.0
}

impl Default for VtaConfig {
    fn default() -> Self {
        Self {
            neurons: 20,
            drive: 0.2,
            weight: -0.02,
            alpha: 30.0,
            beta: 0.2,
            p_starts_at_rest: true,
            felt_threshold: 0.25,
            felt_softness: 0.0,
            felt_exponent: 1.0,
        }
    }
}

/// How a rescue observation becomes a state neuron.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StateEncoding {
    /// The sign of dx, dy to T and to H, and O_emp: 3⁴ × 2 = 162 states.
    Egocentric,
    /// Grid position (x, y) and O_emp, for fixed layouts.
    Absolute,
}

/// The decision module: state neurons, action populations, R-STDP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecisionConfig {
    pub state: StateEncoding,
    /// Simulated ms per decision, T_dec.
    pub window_ms: u32,
    /// Neurons per action population.
    pub neurons_per_action: u32,
    /// Current per ms into the active state neuron.
    pub state_drive: f32,
    /// R-STDP potentiation A+ (pre before post).
    pub a_plus: f32,
    /// R-STDP depression A− (post before pre; applied with a minus sign).
    pub a_minus: f32,
    /// τ+ = τ− in ms.
    pub tau_stdp_ms: f32,
    /// Eligibility decay τe within a window, in ms.
    pub tau_e_ms: f32,
    /// Eligibility kept from one environment step to the next, λ.
    pub step_decay: f32,
    /// Learning rate η in Δw = η·R_moral·e.
    pub learning_rate: f32,
    /// Initial state → action weights are uniform in [0, w_init].
    pub w_init: f32,
    /// Upper bound of the state → action weights.
    pub w_max: f32,
    /// Exploration: each action neuron's random current, uniform in
    /// [0, noise], fixed for the window.
    pub noise: f32,
    /// Only the executed action's population learns from the reward.
    pub credit_executed_only: bool,
    /// Learning from R_moral − R̄, where R̄ is the running mean of R_moral
    /// with this rate per step (0: R_moral itself, the paper's rule).
    pub reward_baseline: f32,
    /// Snowdrift: a drift seen within this many ticks stays the state's
    /// target while no drift is in view (0: only what is in view).
    pub memory_ticks: u32,
    /// Exploration that never reaches zero: with this probability a
    /// decision executes a uniformly random action instead of the
    /// populations' winner (0: the winner always, and no random draw;
    /// left out of a spec on the wire at its default).
    #[serde(skip_serializing_if = "unset_if_zero")]
    pub explore_floor: f32,
    /// Snowdrift: the state also says whether another player in view is
    /// at least as near the drift it steers by (twice the states), so a
    /// player can learn to leave that drift to its partner (off: the state
    /// is the drift's direction and O_emp). Left out of a spec on the wire
    /// when off.
    #[serde(skip_serializing_if = "unset_if_false")]
    pub partner_cue: bool,
    /// Snowdrift: the state's cue (the same doubled states as
    /// `partner_cue`) also says that a drift in view vanished under
    /// another player within this many ticks — a partner's recent clearing
    /// seen — so a player can learn to leave the clearing to partners it
    /// sees clear (0: off; left out of a spec on the wire when off).
    #[serde(skip_serializing_if = "unset_if_zero_ticks")]
    pub partner_clear_ticks: u32,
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
            learning_rate: 5e-4,
            w_init: 0.1,
            w_max: 1.0,
            noise: 0.06,
            credit_executed_only: true,
            reward_baseline: 0.0,
            memory_ticks: 10,
            explore_floor: 0.0,
            partner_cue: false,
            partner_clear_ticks: 0,
        }
    }
}

/// Where a parameter's default comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tag {
    /// Stated in the paper.
    Paper,
    /// From the lab's earlier public code (BrainCog).
    Lab,
    /// Ours: the paper is silent; the reason is given.
    Ours,
}

impl std::fmt::Display for Tag {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Tag::Paper => "paper",
            Tag::Lab => "lab",
            Tag::Ours => "ours",
        })
    }
}

/// Every parameter's tag and the reason for its default — the one place
/// they are written down. A test checks that every field has an entry.
pub const PARAMS: &[(&str, Tag, &str)] = &[
    ("neuron.threshold", Tag::Lab, "the lab's threshold"),
    ("neuron.reset", Tag::Lab, "the lab's reset"),
    ("neuron.tau_m_ms", Tag::Ours, "the paper says LIF without a time constant; 10 ms is a typical cortical value (0 gives the lab's IF neuron)"),
    ("empathy.ltp_a_plus", Tag::Paper, "A+ = 0.5"),
    ("empathy.ltp_tau_ms", Tag::Paper, "τ+ = 20 ms"),
    ("empathy.w_max", Tag::Ours, "a saturated link then drives its target about as hard as a sensory input"),
    ("empathy.drive", Tag::Ours, "fires a driven neuron every 2 ms with the default leak"),
    ("empathy.gain", Tag::Ours, "a saturated half-population firing together lifts its target past threshold in one step, so the learned P → M → E path fires E− reliably"),
    ("empathy.lag_ms", Tag::Paper, "mirror 100 ms after emotion, perception 200 ms after; a self-experience tick simulates 3 × lag so the perception of an expression falls in the next tick's window, after the world has reflected it"),
    ("empathy.burst_ms", Tag::Ours, "a brief burst per region, so one experience's spikes are 100 ms from the next region's and 200 ms from the next experience's, where LTP is negligible"),
    ("empathy.o_emp_threshold", Tag::Ours, "the paper sets O_emp = −1 when E− fires (above a rate threshold); 5 % is one E− neuron's worth, i.e. any firing (a 21 % variant is reported in docs/results/rescue.md)"),
    ("empathy.show_threshold", Tag::Ours, "the expression is read off M: any M− firing shows distress"),
    ("empathy.defence_gain", Tag::Ours, "the paper's defence combines the expression with the other's situation; for E− to need both, each pathway alone must stay below threshold: with pulses every 2 ms and a 2 ms membrane one pathway peaks at 1.58 × 0.28 = 0.44 < 0.5, the two interleaved reach it in 3 ms"),
    ("empathy.defence_tau_ms", Tag::Ours, "a leaky integrator with τ = 10 ms sums one pathway's pulses past any threshold both together could cross; 2 ms makes E− a coincidence detector"),
    ("empathy.gate_da", Tag::Ours, "off: the paper's DA_in-emp flows whenever E− changes; gating it by O_emp, with a fixed threshold, is one way to the paper's cutoff tried in both worlds (docs/results/snowdrift.md)"),
    ("empathy.feel_own_mood", Tag::Ours, "off: a snowdrift player's E feels only the others; the paper's remover 'incurs a cost of 4 (accompanied by negative emotion)', and a player feeling its own mood is one of the mechanisms tried (docs/results/snowdrift.md)"),
    ("empathy.distress_memory_ticks", Tag::Ours, "100, the step limit: a distress is remembered until someone is seen again. With out of view unseen (0), walking away from a distressed player relieves as much as clearing does and costs nothing, and in a 5×5 view 100 % players learn to look away (O_emp on 9 % of steps, 1.9 drifts cleared); remembering the distress takes that escape away (docs/results/snowdrift-mechanisms.md). No effect in a full view, where someone is always seen, nor in rescue"),
    ("inhibition.drive", Tag::Ours, "the inhibitory neurons fire every ms"),
    ("inhibition.weight", Tag::Ours, "enough to silence the target E− neuron against all the excitation it gets here"),
    ("vta.neurons", Tag::Ours, "20, like a half-population"),
    ("vta.drive", Tag::Ours, "a steady resting rate well below the maximum; the neurons' drives are spread ±20 % so S moves in fine steps"),
    ("vta.weight", Tag::Ours, "with E− firing every 2 ms all twenty E− neurons just cancel D's mean drive: D's rate falls about linearly with the share of E− that fires, without saturating before 100 %"),
    ("vta.alpha", Tag::Paper, "α = 30"),
    ("vta.beta", Tag::Paper, "β = 0.2"),
    ("vta.felt_threshold", Tag::Ours, "0.25, chosen among the mechanisms the paper leaves open by how well each reproduces both worlds (docs/results/snowdrift-mechanisms.md, 5 seeds): with the paper's D falling at any E− firing a 20 % rescuer still helps in 27 % of dilemmas and a 25 % snowdrift player's relief (about 30 × 0.25) outweighs the remover's cost, so every level above 0 clears nearly all drifts; with D at rest up to a quarter of full pain, rescue at F_e ≤ 25 % helps about as little as at 0 % (3 % of dilemmas against 1 %) and snowdrift grades 100 / 75 / 50 % (25 % clears nothing); 0.2, 0.33, 0.4 and 0.5 are reported beside it"),
    ("vta.felt_softness", Tag::Ours, "0 (off), the hard corner. Round three (docs/results/mechanisms-round-three.md, seeds 1-5, both worlds) tried widths 0.05, 0.08, 0.10, 0.12 and 0.15: from 0.10 a quarter of empathy clears drifts (full view 0.81, 2.29 and 2.60 at 0.10, 0.12 and 0.15; the paper 1.27, the hard corner 0.00) while rescue keeps its cutoff (at most 2.5-2.8 % of dilemmas at F_e ≤ 20 %); but no width keeps rescue's top at ≥ 95 % of opportunities (94.6 % at 0.12, the default's 95.0 %), so it stays off; 0.12 is the round's candidate, checked on seeds 6-10, a 10×10 grid, four players, the mixed matrix and the deception table on that page"),
    ("vta.felt_exponent", Tag::Ours, "1, linear. A graded coupling without a threshold (S = 1 − f^γ) was tried at γ = 2 and 3 (docs/results/mechanisms-round-three.md, 5 seeds): γ = 2 lifts a quarter of empathy only to 0.11 drifts while 50 % falls to 4.32, and γ = 3 takes 50 % to 1.55 and the rescue onset up to 60 %"),
    ("vta.p_starts_at_rest", Tag::Ours, "model-spec §3: P(0) = 0 at every start gives a spurious DA of +30; P starts at rest once and carries over between episodes"),
    ("decision.state", Tag::Ours, "layouts are random each episode, so absolute position cannot say where T and H are; the signs of dx, dy to each give 81 situations, × O_emp"),
    ("decision.window_ms", Tag::Ours, "T_dec; the lab used 100 ms; 20 ms leaves each action population time for several spikes"),
    ("decision.neurons_per_action", Tag::Paper, "50 neurons per action"),
    ("decision.state_drive", Tag::Ours, "the active state neuron fires every ms"),
    ("decision.a_plus", Tag::Paper, "A+ = 0.5"),
    ("decision.a_minus", Tag::Paper, "A− = 0.45; the paper prints the branch without its minus sign, which would let every synapse only grow"),
    ("decision.tau_stdp_ms", Tag::Paper, "τ+ = τ− = 20 ms"),
    ("decision.tau_e_ms", Tag::Paper, "τe = 10 ms"),
    ("decision.step_decay", Tag::Ours, "model-spec §4: with τe alone the trace does not outlive one window and only the last step gets credit; 0.9 carries credit back about ten steps. Round three (docs/results/mechanisms-round-three.md, 5 seeds, both worlds) tried 0.7, 0.8 and 0.95: a shorter trace moves rescue's 30-50 % help towards short detours (49 % and 46 % of it at a 2-step detour, against 38 %) but lowers rescue's top to 92-94 % of opportunities and lifts snowdrift's 50 % to 8.57 and 7.83 drifts (the paper 4.60); 0.95 breaks both worlds (snowdrift's full view 6.63 / 4.77 / 2.79 at 100 / 75 / 50 %, rescue's top 91.8 %), so 0.9 stays"),
    ("decision.learning_rate", Tag::Ours, "model-spec §4: 2e-4 to 2e-3 worked in a prototype; the rescue sensitivity sweep (docs/results/rescue-sensitivity.md, 5 seeds) has 2.5e-4 and 5e-4 level (94-95 % of late opportunities), 1e-3 a little lower, 2e-3 far lower (64 %: the negative DA of a long distress erodes the weights of distress states until they choose nearly by noise; see docs/results/rescue.md)"),
    ("decision.w_init", Tag::Ours, "small random weights, so early choices are driven by noise"),
    ("decision.w_max", Tag::Ours, "one state spike per ms then drives an action neuron to fire every ms"),
    ("decision.noise", Tag::Ours, "membrane noise alone explores (model-spec §4); 0.06 measured better than 0.2 on 3 seeds; against 0.12 it is level on 5 seeds (docs/results/rescue-sensitivity.md)"),
    ("decision.credit_executed_only", Tag::Ours, "model-spec §4: the neurons of actions not taken should not learn from the reward"),
    ("decision.reward_baseline", Tag::Ours, "off: the paper's Δw = R_moral·e; a running-mean baseline (a reward prediction error, as in Frémaux & Gerstner's R-STDP) is one of the snowdrift mechanisms tried (docs/results/snowdrift.md)"),
    ("decision.explore_floor", Tag::Ours, "0 (off): a floor of random actions at 0.02 and 0.05 (docs/results/mechanisms-round-three.md, 5 seeds) leaves the 0 % snowdrift row at 0.01-0.04 drifts (the paper 0.29: a random clear needs a player standing on a drift to draw Clear) and lowers rescue's top to 92-93 % of opportunities"),
    ("decision.partner_cue", Tag::Ours, "off: a cue of a partner at least as near the drift (docs/results/mechanisms-round-three.md, 5 seeds) leaves the middle level where it was, 5.21 drifts at 50 % in the full view against 5.16 without it and 1.62 against 1.75 in 5×5: the players do not learn to leave a drift to a partner, so it does not make partial views help the middle; no effect in rescue"),
    ("decision.partner_clear_ticks", Tag::Ours, "0 (off): a cue of a partner's recent clearing seen (a drift vanishing in view under someone else) for 3 or 10 ticks (docs/results/mechanisms-round-three.md, 5 seeds) leaves the middle level where it was, 50 % at 5.26 / 5.53 drifts in the full view and 1.99 / 1.83 in 5×5 (5.16 / 1.75 without it): seeing a partner clear does not teach a player to leave the next drift to it, so it does not make partial views help the middle; no effect in rescue"),
    ("decision.memory_ticks", Tag::Ours, "10: the last drift seen stays the state's target for 10 steps while none is in view, so a 3×3 player is not blind the moment it turns away; with the distress memory it lifts the 3×3 view at 100 % from 4.21 to 5.36 (docs/results/snowdrift-mechanisms.md, 5 seeds); no effect in a full view, nor in rescue"),
];

/// One parameter, for `agent params` and docs/brain.md.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDoc {
    pub name: String,
    pub value: String,
}

/// The parameter table of docs/brain.md: name, default, tag, reason.
pub fn params_markdown() -> String {
    let mut out = String::from("| parameter | default | tag | why |\n|---|---|---|---|\n");
    for p in SnnConfig::default().flatten() {
        let (tag, why) =
            PARAMS.iter().find(|(n, _, _)| *n == p.name).map_or(("?".to_string(), ""), |(_, t, w)| (t.to_string(), *w));
        out.push_str(&format!("| `{}` | {} | [{tag}] | {why} |\n", p.name, p.value));
    }
    out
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
    /// (`decision.learning_rate`, `2e-3`), checking name, type and range.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), SetError> {
        crate::toml_path::set_field(self, name, value, "agent params")?;
        Ok(self.validate()?)
    }

    /// Range checks; `Err` names the parameter.
    pub fn validate(&self) -> Result<(), crate::SpecError> {
        use crate::SpecError;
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
        if !(pos(self.inhibition.drive) && self.inhibition.weight.is_finite() && self.inhibition.weight <= 0.0) {
            return bad("inhibition", "drive must be > 0 and weight ≤ 0");
        }
        let v = &self.vta;
        if !((1..=1000).contains(&v.neurons) && pos(v.drive) && v.weight.is_finite() && v.weight <= 0.0) {
            return bad("vta", "neurons 1..=1000, drive > 0, weight ≤ 0");
        }
        if !(v.alpha.is_finite() && v.beta.is_finite() && (0.0..=1.0).contains(&v.beta)) {
            return bad("vta.beta", "must be in [0, 1] (and alpha finite)");
        }
        if !(0.0..1.0).contains(&v.felt_threshold) {
            return bad("vta.felt_threshold", "must be in [0, 1)");
        }
        if !(0.0..=1.0).contains(&v.felt_softness) {
            return bad("vta.felt_softness", "must be in [0, 1] (0: the hard threshold)");
        }
        if !(v.felt_exponent > 0.0 && v.felt_exponent <= 10.0) {
            return bad("vta.felt_exponent", "must be in (0, 10] (1: linear)");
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
        if !(0.0..=1.0).contains(&d.reward_baseline) {
            return bad("decision.reward_baseline", "must be in [0, 1] (0: off)");
        }
        if !(0.0..1.0).contains(&d.explore_floor) {
            return bad("decision.explore_floor", "must be in [0, 1) (0: off)");
        }
        if d.memory_ticks > 1000 {
            return bad("decision.memory_ticks", "must be 0..=1000");
        }
        if d.partner_clear_ticks > 1000 {
            return bad("decision.partner_clear_ticks", "must be 0..=1000 (0: off)");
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
    fn docs_brain_md_carries_the_parameter_table() {
        crate::docs_carry_table("brain.md", "params", &params_markdown(), "docs_brain");
    }

    #[test]
    fn parameters_left_out_of_a_compact_spec_are_off_by_default() {
        // See `written_compact`: a field left out reads back as its default,
        // which must be the "off" it was left out for.
        let d = SnnConfig::default();
        assert_eq!((d.vta.felt_softness, d.vta.felt_exponent), (0.0, 1.0));
        assert_eq!((d.decision.explore_floor, d.decision.partner_cue, d.decision.partner_clear_ticks), (0.0, false, 0));
        let full = toml::to_string(&d).expect("writes");
        let compact = written_compact(|| toml::to_string(&d)).expect("writes");
        for added in ["felt_softness", "felt_exponent", "explore_floor", "partner_cue", "partner_clear_ticks"] {
            assert!(full.contains(added) && !compact.contains(added), "{added}");
        }
        let back: SnnConfig = toml::from_str(&compact).expect("reads");
        assert_eq!(back, d);
    }

    #[test]
    fn every_parameter_has_a_tag_and_a_reason() {
        let flat = SnnConfig::default().flatten();
        for p in &flat {
            assert!(
                PARAMS.iter().any(|(n, _, why)| *n == p.name && !why.is_empty()),
                "{} is not documented in PARAMS",
                p.name
            );
        }
        assert_eq!(flat.len(), PARAMS.len(), "PARAMS lists a parameter that does not exist");
    }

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
