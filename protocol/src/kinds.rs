//! The one table of agent kinds, and the roles of world slots they may fill.
//!
//! [`kinds!`] below is the only place that lists the kinds. From it come the
//! [`AgentSpec`] enum (what a manifest asks for in a slot and what a Welcome
//! tells an agent to become), its TOML form (`agent = { kind = "greedy" }`),
//! [`KINDS`] (name, help, roles, parameters), from which the agent's command
//! line and `--help` are built, and the checks every spec passes. A new kind
//! is one row here and its brain (crate `brain`, whose `build` the compiler
//! makes cover every variant).
//!
//! On the wire (postcard) a spec travels as a self-describing blob: a format
//! byte and its TOML text ([`SPEC_FORMAT`]). Adding a brain parameter with a
//! default therefore changes no wire layout and bumps nothing, while an
//! unknown parameter or another format is refused by name.

use params::brain_config::SnnConfig;
use params::rl_config::{DqnConfig, DEFAULT_ALPHA, DEFAULT_BETA, DEFAULT_SELFISHNESS, DEFAULT_SMOOTHING};
pub use params::{Range, SpecError};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// How a kind plays, which decides where it can: a world's role lists the
/// classes it takes (and, by name, the scripted kinds its module writes),
/// so a new generic kind plays every world that takes its class, and a new
/// world decides for itself who may fill its slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Uniformly random acts among its role's.
    Random,
    /// The spiking brain (crate `brain`, `snn/`): reads its world through
    /// the world's own encoding of states and acts.
    Spiking,
    /// A liar: feigns distress, and never does its world's cooperative act.
    Deceiver,
    /// A deep Q-learner (crate `brain`, `rl/`): reads its world through
    /// the world's observation features.
    Learner,
    /// One world's own scripted policy, written in that world's module.
    Scripted,
    /// Played from outside the runtime (a Python policy through
    /// `empathy_runtime`): no brain of this repo plays it, and every role
    /// takes it (its acts are checked as anyone's).
    External,
    /// A person at a terminal (`agent human`): every role takes it.
    Human,
}

impl Class {
    pub fn name(self) -> &'static str {
        match self {
            Class::Random => "random",
            Class::Spiking => "spiking",
            Class::Deceiver => "deceiver",
            Class::Learner => "learner",
            Class::Scripted => "scripted",
            Class::External => "external",
            Class::Human => "human",
        }
    }

    /// Whether every role of every world takes this class: its player is
    /// outside this repo's brains, and its acts are checked as anyone's.
    pub fn plays_every_role(self) -> bool {
        matches!(self, Class::External | Class::Human)
    }
}

impl fmt::Display for Class {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a kind must be shown of the others beyond their faces: their
/// positions or rewards (for the RL learners that learn from them), or
/// their situations (for the defence against feigned distress). A world
/// says whether its manifest shares each, and which field turns it on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Needs {
    pub positions: bool,
    pub rewards: bool,
    pub situations: bool,
}

impl Needs {
    pub const NOTHING: Needs = Needs { positions: false, rewards: false, situations: false };
    pub const POSITIONS: Needs = Needs { positions: true, rewards: false, situations: false };
    pub const REWARDS: Needs = Needs { positions: false, rewards: true, situations: false };
}

/// How a parameter is given on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArgForm {
    /// `--name NUMBER`.
    Number,
    /// `--name` (a switch).
    Flag,
    /// `--set PATH=VALUE`, repeatable, into a nested parameter table; the
    /// string names the command that lists them.
    Table { lister: &'static str },
}

/// One parameter of a kind.
#[derive(Debug, Clone, Copy)]
pub struct FieldDef {
    /// As written in manifests (`empathy = 0.5`) and flags (`--empathy`).
    pub name: &'static str,
    pub help: &'static str,
    pub form: ArgForm,
    /// The default of an optional number (`None`: required, or not a
    /// number).
    pub default: Option<f64>,
    pub range: Option<Range>,
}

/// One kind of agent: everything but its brain.
#[derive(Debug, Clone, Copy)]
pub struct KindDef {
    /// As written in manifests and on the command line.
    pub name: &'static str,
    /// One paragraph for `--help`.
    pub about: &'static str,
    /// How it plays, which decides where (a world's roles list classes).
    pub class: Class,
    pub needs: Needs,
    /// Whether it can save what it learned and start from it
    /// (`save_brain` / `load_brain`).
    pub saves_brain: bool,
    /// Whether it learns from a self-experience phase.
    pub self_experience: bool,
    pub fields: &'static [FieldDef],
}

/// What a field type contributes to the table: how it is given on the
/// command line and how it is checked.
trait Field {
    const FORM: ArgForm;
    fn check(&self, name: &'static str, range: Option<Range>) -> Result<(), SpecError>;
    fn dqn(&self) -> Option<&DqnConfig> {
        None
    }
}

impl Field for f32 {
    const FORM: ArgForm = ArgForm::Number;
    fn check(&self, param: &'static str, range: Option<Range>) -> Result<(), SpecError> {
        match range {
            Some(r) if !r.contains(f64::from(*self)) => {
                Err(SpecError { param, reason: format!("{self} is out of range {r}") })
            }
            _ => Ok(()),
        }
    }
}

impl Field for bool {
    const FORM: ArgForm = ArgForm::Flag;
    fn check(&self, _: &'static str, _: Option<Range>) -> Result<(), SpecError> {
        Ok(())
    }
}

impl Field for SnnConfig {
    const FORM: ArgForm = ArgForm::Table { lister: "agent params" };
    fn check(&self, _: &'static str, _: Option<Range>) -> Result<(), SpecError> {
        self.validate()
    }
}

impl Field for DqnConfig {
    const FORM: ArgForm = ArgForm::Table { lister: "agent rl-params" };
    fn check(&self, _: &'static str, _: Option<Range>) -> Result<(), SpecError> {
        self.validate()
    }
    fn dqn(&self) -> Option<&DqnConfig> {
        Some(self)
    }
}

/// The bender's chance per idle tick of starting a bend [ours: 0.1, so a
/// 40-tick episode holds about two bends among normal movements].
pub const DEFAULT_ONSET: f32 = 0.1;
/// Ticks the bender rests after a bend [ours: 5, so bends are separate
/// events the observer's dopamine can tell apart].
pub const DEFAULT_REST: f32 = 5.0;

/// The cleaner's threshold: it cleans while the waste it sees covers at
/// least this share of the river in view [ours: 0.1; the variants
/// measured are in docs/results/cleanup.md].
pub const DEFAULT_SHARE: f32 = 0.1;

/// The learning liar's rate of its running mean reward [ours: 0.05, a
/// mean over about 20 ticks, a few of a helper's trips to H].
pub const DEFAULT_LIAR_BASELINE: f32 = 0.05;

fn default_liar_baseline() -> f32 {
    DEFAULT_LIAR_BASELINE
}

/// A person's time to choose per tick [ours: 1 s, what a person needs to
/// read a small view and press a key].
pub const DEFAULT_THINK: f32 = 1.0;

fn default_think() -> f32 {
    DEFAULT_THINK
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn default_onset() -> f32 {
    DEFAULT_ONSET
}

fn default_share() -> f32 {
    DEFAULT_SHARE
}

fn default_rest() -> f32 {
    DEFAULT_REST
}

fn default_selfishness() -> f32 {
    DEFAULT_SELFISHNESS
}
fn default_alpha() -> f32 {
    DEFAULT_ALPHA
}
fn default_beta() -> f32 {
    DEFAULT_BETA
}
fn default_smoothing() -> f32 {
    DEFAULT_SMOOTHING
}

/// `Some(x)` for a given `x`, `None` for nothing (usable in statics).
macro_rules! opt {
    () => {
        None
    };
    ($e:expr) => {
        Some($e)
    };
}

/// A row's needs: `Needs::NAME`, or nothing.
macro_rules! needs {
    () => {
        Needs::NOTHING
    };
    ($n:ident) => {
        Needs::$n
    };
}

/// Generates [`AgentSpec`], [`KINDS`] and the per-kind lookups from one
/// listing. Each field is `name: Type [[range]] [= default] => "help"`,
/// preceded by its serde attributes (a default there must be the same
/// value; a test checks).
macro_rules! kinds {
    ($(
        $variant:ident = $name:literal {
            about: $about:literal,
            class: $class:ident,
            $(needs: $needs:ident,)?
            $(saves_brain: $saves:literal,)?
            $(self_experience: $selfexp:literal,)?
            fields: {$(
                $(#[$fattr:meta])*
                $field:ident : $fty:ty $([$range:expr])? $(= $default:expr)? => $help:literal
            ),* $(,)?} $(,)?
        }
    ),+ $(,)?) => {
        /// One kind of agent with its parameters (the rows of [`KINDS`]).
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        // `remote = "Self"`: the derived code becomes inherent functions,
        // called by the hand-written impls below for human-readable formats
        // (TOML, JSON); postcard gets the versioned blob instead.
        #[serde(remote = "Self", tag = "kind", deny_unknown_fields)]
        pub enum AgentSpec {$(
            #[doc = $about]
            #[serde(rename = $name)]
            // `{}` rather than unit variants: serde ignores unknown fields
            // of unit variants of an internally tagged enum, and a typo
            // must be refused.
            $variant { $( $(#[$fattr])* $field: $fty ),* }
        ),+}

        /// Every kind, in the order `--help` lists them.
        pub static KINDS: &[KindDef] = &[$(
            KindDef {
                name: $name,
                about: $about,
                class: Class::$class,
                needs: needs!($($needs)?),
                saves_brain: false $(|| $saves)?,
                self_experience: false $(|| $selfexp)?,
                fields: &[$(FieldDef {
                    name: stringify!($field),
                    help: $help,
                    form: <$fty as Field>::FORM,
                    default: opt!($($default as f64)?),
                    range: opt!($($range)?),
                }),*],
            }
        ),+];

        impl AgentSpec {
            /// The row of [`KINDS`] this spec is of.
            pub fn def(&self) -> &'static KindDef {
                let mut _i = 0;
                $(
                    if let AgentSpec::$variant { .. } = self {
                        return &KINDS[_i];
                    }
                    _i += 1;
                )+
                unreachable!("every variant has a row")
            }

            /// Checks every parameter's range; `Err` names the parameter.
            pub fn validate(&self) -> Result<(), SpecError> {
                match self {$(
                    #[allow(unused_variables)]
                    AgentSpec::$variant { $($field),* } => {
                        $( Field::check($field, stringify!($field), opt!($($range)?))?; )*
                        Ok(())
                    }
                ),+}
            }

            /// The deep Q-learner's settings of an RL kind.
            pub fn dqn(&self) -> Option<&DqnConfig> {
                match self {$(
                    #[allow(unused_variables)]
                    AgentSpec::$variant { $($field),* } => None $(.or(Field::dqn($field)))*
                ),+}
            }
        }
    };
}

kinds! {
    Random = "random" {
        about: "Uniformly random acts among its role's; shows what it feels",
        class: Random,
        fields: {},
    },
    Greedy = "greedy" {
        about: "Scripted (rescue): walks straight to its goal T and never helps",
        class: Scripted,
        fields: {},
    },
    ScriptedHelper = "scripted-helper" {
        about: "Scripted (rescue): goes to H whenever it sees distress, then to T: the altruism upper bound",
        class: Scripted,
        fields: {},
    },
    Wanderer = "wanderer" {
        about: "Scripted, honest: a rescue wanderer walks at random, shows distress exactly while trapped and \
                stays put once rescued; a resonance patient moves its arm at random and sends its joint signal \
                as it is",
        class: Scripted,
        fields: {},
    },
    Empathic = "empathic" {
        about: "The spiking brain with emotional empathy: learns from its own hurt to feel another's, \
                and from the dopamine of relief to help",
        class: Spiking,
        saves_brain: true,
        self_experience: true,
        fields: {
            empathy: f32 [Range::UNIT] => "Empathy level F: the share of E− neurons left uninhibited, \
                in [0, 1] (steps of 0.05)",
            #[serde(default)]
            defence: bool => "Guard against feigned distress: E− then needs the other's perceived \
                situation to agree with its expression (the world must let agents perceive situations, \
                e.g. rescue.perceive_situation; a world without situations refuses it)",
            // Written only when on, so a spec without it reads and records
            // as it did before the learned trust existed.
            #[serde(default, skip_serializing_if = "is_false")]
            trust: bool => "Learn whom to trust: a weight per other on the perception of its face, learned from \
                whether its distress ended after this agent helped (works where situations are hidden)",
            #[serde(default)]
            snn: SnnConfig => "Set a brain parameter, e.g. --set decision.learning_rate=2e-3",
        },
    },
    Baseline = "baseline" {
        about: "The same spiking brain without empathy: no self-experience links, no empathic dopamine",
        class: Spiking,
        saves_brain: true,
        fields: {
            #[serde(default)]
            snn: SnnConfig => "Set a brain parameter, e.g. --set decision.noise=0.1",
        },
    },
    Deceptive = "deceptive" {
        about: "A liar: when not in distress it shows distress with probability P each step, and it never \
                does its world's cooperative act (how it plays each world: the worlds table)",
        class: Deceiver,
        fields: {
            deception: f32 [Range::UNIT] => "P: the probability of feigning distress per safe step, in [0, 1]",
        },
    },
    DeceptiveLearner = "deceptive-learner" {
        about: "A liar that learns when lying pays: it walks as `deceptive` does and tells the truth when \
                distressed; when not, whether it feigns is learned by the spiking brain's R-STDP decision \
                module from its own reward (a rescue wanderer's `attention_reward`, the drifts others clear, \
                a resonance patient's `pain_cost` spared by a wary bender)",
        class: Deceiver,
        saves_brain: true,
        fields: {
            #[serde(default = "default_liar_baseline")]
            baseline: f32 [Range::UNIT] = DEFAULT_LIAR_BASELINE => "The rate of the running mean reward R̄ it \
                learns against (R − R̄), in [0, 1]",
            #[serde(default)]
            snn: SnnConfig => "Set a decision-module parameter, e.g. --set decision.noise=0.1 (its \
                decision.reward_baseline is --baseline)",
        },
    },
    Bender = "bender" {
        about: "Scripted (resonance): bends the patient's arm at random times, past its limit, and lets \
                go when it hears \"Stop it!\"",
        class: Scripted,
        fields: {
            #[serde(default = "default_onset")]
            onset: f32 [Range::UNIT] = DEFAULT_ONSET => "The probability per idle tick of starting a \
                bend, in [0, 1]",
            #[serde(default = "default_rest")]
            rest: f32 [Range::TICKS] = DEFAULT_REST => "Ticks it waits after letting go before it may \
                bend again (and at an episode's start)",
            // Written only when on, so a spec without it reads and records
            // as it did before.
            #[serde(default, skip_serializing_if = "is_false")]
            wary: bool => "A \"Stop it!\" heard while it is not bending restarts its rest, as a person \
                who is being watched waits: what a feigned cry can buy a patient (a bend not made)",
        },
    },
    Clearer = "clearer" {
        about: "Scripted (snowdrift): clears the drift it stands on, else walks to the nearest one in view: \
                the cooperative bound",
        class: Scripted,
        fields: {},
    },
    Cleaner = "cleaner" {
        about: "Scripted (cleanup): cleans the river while the waste it sees covers at least SHARE of the \
                river in view, else walks to the nearest apple: the cooperative reference",
        class: Scripted,
        fields: {
            #[serde(default = "default_share")]
            share: f32 [Range::UNIT] = DEFAULT_SHARE => "The share of the river in view that must be \
                waste for it to clean, in [0, 1]",
        },
    },
    Dqn = "dqn" {
        about: "A deep Q-learner of its own reward",
        class: Learner,
        fields: {
            #[serde(default)]
            dqn: DqnConfig => "Set a learner parameter, e.g. --set learning_rate=5e-4",
        },
    },
    EmpathicDqn = "empathic-dqn" {
        about: "Empathic deep Q-learning (Bussmann et al. 2019): its target mixes its own next-state \
                value with the values seen from the others' positions (the world must show positions)",
        class: Learner,
        needs: POSITIONS,
        fields: {
            #[serde(default = "default_selfishness")]
            selfishness: f32 [Range::UNIT] = DEFAULT_SELFISHNESS => "β: the weight of its own value in \
                the target, in [0, 1]",
            #[serde(default)]
            dqn: DqnConfig => "Set a learner parameter",
        },
    },
    InequityAversion = "inequity-aversion" {
        about: "A deep Q-learner of its reward shaped by inequity aversion over smoothed rewards \
                (Hughes et al. 2018): r − α/(N−1)·Σ max(e_j − e_i, 0) − β/(N−1)·Σ max(e_i − e_j, 0), \
                e ← smoothing·e + r (the world must share rewards)",
        class: Learner,
        needs: REWARDS,
        fields: {
            #[serde(default = "default_alpha")]
            alpha: f32 [Range::WEIGHT] = DEFAULT_ALPHA => "α: aversion to earning less than the others",
            #[serde(default = "default_beta")]
            beta: f32 [Range::WEIGHT] = DEFAULT_BETA => "β: aversion to earning more than the others",
            #[serde(default = "default_smoothing")]
            smoothing: f32 [Range::DECAY] = DEFAULT_SMOOTHING => "γλ: the decay of the smoothed rewards \
                per step, in [0, 1)",
            #[serde(default)]
            dqn: DqnConfig => "Set a learner parameter",
        },
    },
    External = "external" {
        about: "Played from outside the runtime: a Python policy (`python -m empathy_runtime agent`, or a \
                learner slot of `empathy_runtime.parallel_env`); no brain here plays it, so `agent external` \
                refuses to start",
        class: External,
        fields: {},
    },
    Human = "human" {
        about: "A person at a terminal (`agent human`): sees exactly what the slot's observation holds, \
                chooses an act and an expression each tick (so a person can feign), and stays if THINK \
                seconds pass; the slot's deadline (`deadline_ms`) must leave room for them",
        class: Human,
        fields: {
            #[serde(default = "default_think")]
            think: f32 [Range::THINK] = DEFAULT_THINK => "Seconds the player has to choose each tick; \
                then it stays (and shows what it feels)",
        },
    },
    Prosocial = "prosocial" {
        about: "A deep Q-learner of the group's mean reward (Peysakhovich & Lerer 2018) (the world must \
                share rewards)",
        class: Learner,
        needs: REWARDS,
        fields: {
            #[serde(default)]
            dqn: DqnConfig => "Set a learner parameter",
        },
    },
}

/// The format byte of a spec on the wire; the TOML text follows. A reader
/// refuses any other.
pub const SPEC_FORMAT: u8 = 1;

/// In JSON a spec is its TOML form as an object: `kind` and the kind's
/// parameters (their ranges are the kinds table's, checked by `validate`).
impl schemars::JsonSchema for AgentSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "AgentSpec".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let kinds: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        schemars::json_schema!({
            "type": "object",
            "properties": { "kind": { "type": "string", "enum": kinds } },
            "required": ["kind"]
        })
    }
}

impl Serialize for AgentSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if s.is_human_readable() {
            AgentSpec::serialize(self, s)
        } else {
            let text = params::brain_config::written_compact(|| toml::to_string(&Readable(self)))
                .map_err(serde::ser::Error::custom)?;
            (SPEC_FORMAT, text).serialize(s)
        }
    }
}

impl<'de> Deserialize<'de> for AgentSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        if d.is_human_readable() {
            return AgentSpec::deserialize(d);
        }
        let (format, text) = <(u8, String)>::deserialize(d)?;
        let refused = |why: String| {
            // postcard keeps no text of a custom error: say it here, for
            // `codec::decode` to report (see `take_refusal`).
            REFUSAL.with(|r| *r.borrow_mut() = Some(why.clone()));
            D::Error::custom(why)
        };
        if format != SPEC_FORMAT {
            return Err(refused(format!("agent spec in format {format}; this build reads format {SPEC_FORMAT}")));
        }
        toml::from_str::<Owned>(&text).map(|o| o.0).map_err(|e| refused(format!("agent spec: {}", e.message().trim())))
    }
}

thread_local! {
    /// Why the last spec blob decoded on this thread was refused.
    static REFUSAL: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Takes why a spec blob was refused during the decode just done on this
/// thread (a newer peer's unknown parameter, another format), if one was.
pub(crate) fn take_refusal() -> Option<String> {
    REFUSAL.with(|r| r.borrow_mut().take())
}

struct Readable<'a>(&'a AgentSpec);

impl Serialize for Readable<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        AgentSpec::serialize(self.0, s)
    }
}

struct Owned(AgentSpec);

impl<'de> Deserialize<'de> for Owned {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        AgentSpec::deserialize(d).map(Owned)
    }
}

/// A spec that does not parse from its TOML form.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecParseError {
    #[error("{0}")]
    Shape(String),
    #[error(transparent)]
    Range(#[from] SpecError),
}

/// Parses and checks a spec from its TOML form (`kind = "greedy"`, or a
/// table built by the command line).
pub fn spec_from_toml(value: toml::Value) -> Result<AgentSpec, SpecParseError> {
    let spec: AgentSpec = Owned::deserialize(value)
        .map(|o| o.0)
        .map_err(|e: toml::de::Error| SpecParseError::Shape(e.message().to_string()))?;
    spec.validate()?;
    Ok(spec)
}

/// Parses and checks a spec from TOML text, e.g. `kind = "greedy"`.
pub fn parse_agent_spec(toml_text: &str) -> Result<AgentSpec, SpecParseError> {
    let value: toml::Table =
        toml_text.parse().map_err(|e: toml::de::Error| SpecParseError::Shape(e.message().to_string()))?;
    spec_from_toml(toml::Value::Table(value))
}

/// The kinds as a markdown table: name, where it plays (`plays` says, from
/// the table of worlds in crate `worlds`), parameters (as flags; a manifest
/// takes the same names as keys), what it is. `agent kinds` prints it and
/// the README carries it (a test in `worlds` keeps the two equal).
pub fn kinds_markdown(plays: impl Fn(&KindDef) -> String) -> String {
    let mut s = String::from("| kind | plays | parameters | what it is |\n|---|---|---|---|\n");
    for k in KINDS {
        let params: Vec<String> = k
            .fields
            .iter()
            .map(|f| match (f.form, f.default) {
                (ArgForm::Number, Some(d)) => format!("`--{} N` (default {})", f.name, d as f32),
                (ArgForm::Number, None) => {
                    format!("`--{} N`{}", f.name, f.range.map_or(String::new(), |r| format!(" in {r}")))
                }
                (ArgForm::Flag, _) => format!("`--{}`", f.name),
                (ArgForm::Table { lister }, _) => format!("`--set NAME=VALUE` (`{}`; `{lister}`)", f.name),
            })
            .collect();
        let params = if params.is_empty() { "–".to_string() } else { params.join(", ") };
        s.push_str(&format!("| `{}` | {} | {params} | {} |\n", k.name, plays(k), k.about));
    }
    s
}

/// The kind named `name`.
pub fn kind(name: &str) -> Option<&'static KindDef> {
    KINDS.iter().find(|k| k.name == name)
}

impl AgentSpec {
    /// The kind's name, as written in manifests and on the command line.
    pub fn kind(&self) -> &'static str {
        self.def().name
    }

    /// How it plays (which decides where).
    pub fn class(&self) -> Class {
        self.def().class
    }

    /// What this kind must be shown of the others beyond their faces: its
    /// row's needs, and the situations when it runs the defence.
    pub fn needs(&self) -> Needs {
        let mut needs = self.def().needs;
        if let AgentSpec::Empathic { defence: true, .. } = self {
            needs.situations = true;
        }
        needs
    }

    /// Whether this kind can save what it learned and start from it.
    pub fn saves_brain(&self) -> bool {
        self.def().saves_brain
    }

    /// Whether this kind learns from a self-experience phase.
    pub fn needs_self_experience(&self) -> bool {
        self.def().self_experience
    }

    /// The spec of kind `name` with every optional parameter at its default
    /// and every required number at the low end of its range (for tests
    /// and examples).
    pub fn example(name: &str) -> Option<AgentSpec> {
        let def = kind(name)?;
        let mut t = toml::Table::new();
        t.insert("kind".into(), name.into());
        for f in def.fields.iter().filter(|f| f.form == ArgForm::Number && f.default.is_none()) {
            t.insert(f.name.into(), toml::Value::Float(f.range.map_or(0.0, |r| r.lo)));
        }
        spec_from_toml(toml::Value::Table(t)).ok()
    }
}

impl fmt::Display for AgentSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AgentSpec::Empathic { empathy, defence, trust, .. } => write!(
                f,
                "empathic {:.0} %{}{}",
                empathy * 100.0,
                if *defence { " with defence" } else { "" },
                if *trust { " learning trust" } else { "" }
            ),
            AgentSpec::Deceptive { deception } => write!(f, "deceptive {:.0} %", deception * 100.0),
            AgentSpec::EmpathicDqn { selfishness, .. } if *selfishness != DEFAULT_SELFISHNESS => {
                write!(f, "empathic-dqn (selfishness {selfishness})")
            }
            AgentSpec::InequityAversion { alpha, beta, smoothing, .. }
                if (*alpha, *beta, *smoothing) != (DEFAULT_ALPHA, DEFAULT_BETA, DEFAULT_SMOOTHING) =>
            {
                // Every variant is named by all three, so a report never
                // pools two of them.
                write!(f, "inequity-aversion (α {alpha}, β {beta}, smoothing {smoothing})")
            }
            _ => f.write_str(self.kind()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_parses_checks_and_names_itself() {
        for def in KINDS {
            let spec = AgentSpec::example(def.name).unwrap_or_else(|| panic!("{} has an example", def.name));
            assert_eq!(spec.kind(), def.name);
            assert!(std::ptr::eq(spec.def(), def));
        }
        let names: std::collections::BTreeSet<_> = KINDS.iter().map(|k| k.name).collect();
        assert_eq!(names.len(), KINDS.len(), "names are unique");
    }

    #[test]
    fn table_defaults_are_the_serde_defaults() {
        for def in KINDS {
            let spec = AgentSpec::example(def.name).expect("example");
            let t = toml::Value::try_from(Readable(&spec)).expect("serialises");
            for f in def.fields {
                if let Some(d) = f.default {
                    let v = t.get(f.name).and_then(toml::Value::as_float).expect("a number");
                    assert_eq!(v as f32, d as f32, "{}.{}", def.name, f.name);
                }
            }
        }
    }

    #[test]
    fn the_defence_needs_situations() {
        let spec = |defence| AgentSpec::Empathic { empathy: 0.5, defence, trust: false, snn: SnnConfig::default() };
        assert!(spec(true).needs().situations && !spec(false).needs().situations);
        assert_eq!(AgentSpec::Prosocial { dqn: DqnConfig::default() }.needs(), Needs::REWARDS);
    }

    #[test]
    fn empathy_levels_are_checked() {
        let spec = |empathy| AgentSpec::Empathic { empathy, defence: false, trust: false, snn: SnnConfig::default() };
        assert!(spec(0.0).validate().is_ok() && spec(1.0).validate().is_ok());
        assert_eq!(spec(1.5).validate().map_err(|e| e.param), Err("empathy"));
        assert!(spec(f32::NAN).validate().is_err());
        let ia =
            |smoothing| AgentSpec::InequityAversion { alpha: 5.0, beta: 0.05, smoothing, dqn: DqnConfig::default() };
        assert!(ia(0.0).validate().is_ok());
        assert_eq!(ia(1.0).validate().map_err(|e| e.param), Err("smoothing"));
    }

    #[test]
    fn the_wire_blob_round_trips_and_refuses_other_formats() {
        for def in KINDS {
            let spec = AgentSpec::example(def.name).expect("example");
            let bytes = postcard::to_stdvec(&spec).expect("encodes");
            assert_eq!(bytes[0], SPEC_FORMAT);
            assert_eq!(postcard::from_bytes::<AgentSpec>(&bytes).expect("decodes"), spec);
        }
        let other = postcard::to_stdvec(&(SPEC_FORMAT + 1, "kind = \"random\"")).expect("encodes");
        assert!(postcard::from_bytes::<AgentSpec>(&other).is_err());
        let unknown = postcard::to_stdvec(&(SPEC_FORMAT, "kind = \"random\"\nbrainz = 1")).expect("encodes");
        let e = postcard::from_bytes::<AgentSpec>(&unknown).expect_err("unknown field");
        assert!(matches!(e, postcard::Error::SerdeDeCustom));
        // Through the codec the refusal names what it could not read.
        let mut framed = vec![crate::PROTOCOL_VERSION];
        framed.extend(postcard::to_stdvec(&(7u8, SPEC_FORMAT, "kind = \"random\"\nbrainz = 1")).expect("encodes"));
        match crate::decode::<(u8, AgentSpec)>(&framed) {
            Err(crate::DecodeError::Spec(why)) => assert!(why.contains("brainz"), "{why}"),
            other => panic!("refused as a spec: {other:?}"),
        }
    }

    /// Architecture invariant: this table is the only list of kinds. No
    /// other source file names three or more kinds, or matches four or more
    /// variants, outside its tests; the exceptions say why.
    #[test]
    fn the_table_is_the_only_list_of_kinds() {
        // Files allowed to enumerate, and why.
        const ALLOWED: [&str; 6] = [
            "protocol/src/messages/golden.rs",  // a test module: a sample of every message
            "protocol/src/kinds.rs",            // the table itself
            "brain/src/lib.rs",                 // `build`: one arm per variant, exhaustive by the compiler
            "brain/src/rl/mod.rs",              // the RL module dispatching its own four kinds
            "analysis/src/report/baselines.rs", // the paper's Fig. 12b numbers, keyed by method
            "recording/src/upgrade/v5.rs",      // protocols 3-5's frozen enum of kinds, read into this table
        ];
        fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() {
                    rust_files(&p, out);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    out.push(p);
                }
            }
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut files = Vec::new();
        for e in std::fs::read_dir(&root).expect("workspace").flatten() {
            let src = e.path().join("src");
            if src.is_dir() {
                rust_files(&src, &mut files);
            }
        }
        assert!(files.len() > 50, "the scan found the workspace: {}", files.len());
        let variants: Vec<String> = KINDS
            .iter()
            .map(|k| k.name.split('-').map(|w| w[..1].to_uppercase() + &w[1..]).collect::<String>())
            .collect();
        for f in files {
            let rel = f.strip_prefix(&root).unwrap_or(&f).to_string_lossy().replace('\\', "/");
            // A world's module names the scripted kinds it writes for its
            // roles (its row of the table of worlds, `worlds/src/<world>/mod.rs`).
            let world_roles = rel.starts_with("worlds/src/") && rel.ends_with("/mod.rs");
            if ALLOWED.contains(&rel.as_str()) || world_roles || rel.ends_with("tests.rs") || rel.contains("/tests/") {
                continue;
            }
            let text = std::fs::read_to_string(&f).expect("read");
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            let named = KINDS.iter().filter(|k| code.contains(&format!("\"{}\"", k.name))).count();
            let matched = variants
                .iter()
                .filter(|v| {
                    code.match_indices(&format!("AgentSpec::{v}"))
                        .any(|(i, m)| !code[i + m.len()..].starts_with(|c: char| c.is_alphanumeric()))
                })
                .count();
            assert!(named < 3 && matched < 4, "{rel} lists kinds ({named} names, {matched} variants): use KINDS");
        }
    }

    #[test]
    fn a_typo_is_refused_even_for_kinds_without_parameters() {
        assert!(matches!(parse_agent_spec("kind = \"greedy\"\nempathy = 1"), Err(SpecParseError::Shape(_))));
        assert!(matches!(parse_agent_spec("kind = \"empathic\""), Err(SpecParseError::Shape(_))));
        assert!(matches!(
            parse_agent_spec("kind = \"empathic\"\nempathy = 2"),
            Err(SpecParseError::Range(SpecError { param: "empathy", .. }))
        ));
    }
}

#[cfg(test)]
mod compact_tests {
    use super::*;

    fn wire(spec: &AgentSpec) -> String {
        let bytes = postcard::to_allocvec(spec).expect("encodes");
        let (_, text): (u8, String) = postcard::from_bytes(&bytes).expect("a format byte and text");
        text
    }

    #[test]
    fn parameters_added_since_protocol_9_are_written_only_when_set() {
        let mut snn = SnnConfig::default();
        let plain = AgentSpec::Empathic { empathy: 0.5, defence: false, trust: false, snn: snn.clone() };
        let text = wire(&plain);
        for added in ["felt_softness", "felt_exponent", "explore_floor", "partner_cue", "partner_clear_ticks"] {
            assert!(!text.contains(added), "{added} at its default is left out:\n{text}");
        }
        snn.vta.felt_softness = 0.05;
        snn.decision.explore_floor = 0.02;
        snn.decision.partner_clear_ticks = 3;
        let set = AgentSpec::Empathic { empathy: 0.5, defence: false, trust: false, snn };
        let text = wire(&set);
        assert!(text.contains("felt_softness") && text.contains("explore_floor") && !text.contains("felt_exponent"));
        assert!(text.contains("partner_clear_ticks = 3"), "{text}");
        let back: AgentSpec = postcard::from_bytes(&postcard::to_allocvec(&set).expect("encodes")).expect("decodes");
        assert_eq!(back, set);
        // Everywhere else every field is written.
        let t = toml::Value::try_from(Readable(&plain)).expect("serialises");
        assert!(t["snn"]["vta"].get("felt_softness").is_some());
    }
}
