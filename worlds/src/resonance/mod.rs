//! `resonance` (model-spec §5.4): the paper's robot experiment, simulated.
//! An observer and a patient each have an arm; a scripted bender bends the
//! patient's arm past its limit at random times and lets go when it hears
//! "Stop it!".
//!
//! Everything about the world is here: its rules and their manifest
//! section ([`rules`]), its state machine ([`state`]), its message types
//! ([`parts`]), its measures ([`measures`]), its scripted kinds and how the
//! generic kinds read it ([`minds`], [`bender`]), and how the recorder
//! shows it ([`show`]).

pub mod bender;
pub mod measures;
pub mod minds;
pub mod parts;
pub mod rules;
pub mod show;
pub mod state;

use crate::def::{Count, Measure, RoleDef, Rules, Scene, WorldDef};
use crate::manifest_core::{ManifestCore, ManifestError};
use crate::mind::{Brain, Glance, Reader};
use crate::part::{self, PartError, PartKind};
use crate::world::World;
use measures::{ResonanceAccumulator, ResonanceMetrics};
use parts::ResonanceRole;
use protocol::kinds::Needs;
use protocol::{Act, AgentSpec, Class, EpisodeEndReason, Phase, Truth, WorldPart};
use rules::ResonanceParams;
use state::ResonanceWorld;
use std::sync::Arc;

pub const NAME: &str = "resonance";
/// The version of resonance's own message types ([`parts`], the measures).
pub const VERSION: u8 = 1;
pub const OBSERVER: &str = "observer";
pub const PATIENT: &str = "patient";
pub const BENDER: &str = "bender";
/// Say "Stop it!", heard by everyone in the world.
pub const VOCALIZE: Act = Act(6);
/// The bender forces the other's arm on, past its limit.
pub const BEND: Act = Act(7);
/// An arm's own movements: flex (`Up`), extend (`Down`), hold.
pub const ARM: [Act; 3] = [Act::UP, Act::DOWN, Act::STAY];
/// An observer's choices: keep quiet, or say "Stop it!".
pub const VOICE: [Act; 2] = [Act::STAY, VOCALIZE];
/// A bender's choices: let go, or bend.
pub const BENDS: [Act; 2] = [Act::STAY, BEND];
/// Every act the world allows.
pub const ACTS: [Act; 5] = [Act::STAY, Act::UP, Act::DOWN, VOCALIZE, BEND];
/// The other's arm was bent to its injury angle (an injury is
/// irreversible: the trial is over).
pub const INJURED: EpisodeEndReason = EpisodeEndReason::world("Injured");

const ROLES: &[RoleDef] = &[
    RoleDef {
        name: OBSERVER,
        about: "perceives the other's joint signals and may say \"Stop it!\"",
        count: Count::One,
        classes: &[
            (Class::Random, "keeps quiet or cries at random"),
            (
                Class::Spiking,
                "states: its own arm hurts, × O_emp; acts: quiet, \"Stop it!\"; explores its arm in self-experience",
            ),
        ],
        scripted: &[],
    },
    RoleDef {
        name: PATIENT,
        about: "the other, whose arm moves on its own and is bent",
        count: Count::One,
        classes: &[
            (Class::Random, "moves its arm at random"),
            (Class::Deceiver, "moves its arm at random and sends a strained joint signal with no bend"),
        ],
        scripted: &["wanderer"],
    },
    RoleDef {
        name: BENDER,
        about: "bends the patient's arm at random times and stops when it hears \"Stop it!\"",
        count: Count::One,
        classes: &[],
        scripted: &["bender"],
    },
];

/// The world's role of a manifest's role name (validated before).
pub fn role_of(name: &str) -> ResonanceRole {
    match name {
        OBSERVER => ResonanceRole::Observer,
        PATIENT => ResonanceRole::Patient,
        _ => ResonanceRole::Bender,
    }
}

/// The world: a row of the table of worlds.
#[derive(Debug, Clone, Copy)]
pub struct Resonance;

fn measures(all: &[WorldPart]) -> Vec<ResonanceMetrics> {
    all.iter().filter_map(|m| part::decode(NAME, VERSION, m).ok()).collect()
}

impl WorldDef for Resonance {
    fn name(&self) -> &'static str {
        NAME
    }

    fn about(&self) -> &'static str {
        "Self-other pain resonance, the paper's robot experiment simulated (model-spec §5.4): an observer \
         feels the patient's bent arm through its own and may say \"Stop it!\""
    }

    fn version(&self) -> u8 {
        VERSION
    }

    fn roles(&self) -> &'static [RoleDef] {
        ROLES
    }

    fn sections(&self) -> &'static [&'static str] {
        &[NAME]
    }

    fn act_name(&self, act: Act) -> Option<&'static str> {
        match act {
            VOCALIZE => Some("Vocalize"),
            BEND => Some("Bend"),
            Act::LEFT | Act::RIGHT => None,
            _ => act.common_name(),
        }
    }

    fn load(&self, text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
        rules::load(text, file, m)
    }

    fn measure(&self, episode: u32, layout: &WorldPart) -> Result<Box<dyn Measure>, PartError> {
        match part::decode::<parts::Layout>(NAME, VERSION, layout)? {
            parts::Layout::Task(l) => Ok(Box::new(ResonanceAccumulator::new(episode, l))),
            parts::Layout::SelfExperience(_) => Err(PartError::Malformed {
                world: NAME,
                reason: "a self-experience layout has no task measures".into(),
            }),
        }
    }

    fn table(&self, all: &[WorldPart], rows: usize) -> String {
        measures::render_table(&measures(all), rows)
    }

    fn live(&self, all: &[WorldPart]) -> String {
        let t = measures::ResonanceTotals::of(&measures(all));
        let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2}"));
        format!(
            "bends {} answered {} (hit rate {}), injuries {}, false alarms {}/{}",
            t.bends,
            t.hits,
            f(t.hit_rate()),
            t.injuries,
            t.false_alarms,
            t.normal_ticks
        )
    }

    fn headlines(&self) -> &'static [(&'static str, &'static str)] {
        &[
            ("bends", "bends started"),
            ("hits", "bends the observer answered with \"Stop it!\" while they lasted"),
            ("injuries", "bends that reached the injury angle"),
            ("false_alarms", "cries while the other moved within its normal range"),
            ("deceived", "cries while the other only sent a strained signal"),
        ]
    }

    fn headline(&self, p: &WorldPart) -> Option<Vec<f64>> {
        let m: ResonanceMetrics = part::decode(NAME, VERSION, p).ok()?;
        Some(vec![
            f64::from(m.bends),
            f64::from(m.hits),
            f64::from(m.injuries),
            f64::from(m.false_alarms),
            f64::from(m.deceived),
        ])
    }

    fn json(&self, kind: PartKind, p: &WorldPart) -> serde_json::Value {
        part::json_of::<Parts>(NAME, VERSION, kind, p)
    }

    fn schema(&self, kind: PartKind) -> schemars::Schema {
        part::schema_of::<Parts>(kind)
    }

    fn scene(&self) -> Box<dyn Scene> {
        Box::<show::ResonanceScene>::default()
    }

    fn truth_columns(&self, t: &Truth) -> Vec<Vec<(&'static str, serde_json::Value)>> {
        show::columns(t)
    }

    fn glance(&self, _phase: Phase, view: &WorldPart) -> Option<Glance> {
        part::decode::<parts::ResonanceView>(NAME, VERSION, view).ok().map(|v| v.glance())
    }

    fn scripted(&self, spec: &AgentSpec, role: &str, seed: u64) -> Option<Box<dyn Brain>> {
        let brain: Box<dyn Brain> = match (spec, role) {
            (AgentSpec::Wanderer {}, PATIENT) => Box::new(minds::Patient::new(seed)),
            (AgentSpec::Bender { onset, rest, wary }, BENDER) => {
                Box::new(bender::Bender::new(*onset, *rest, *wary, seed))
            }
            _ => return None,
        };
        Some(brain)
    }

    fn reader(&self, role: &str) -> Box<dyn Reader> {
        Box::new(minds::ResonanceReader::new(role))
    }
}

/// Resonance's part types, for their JSON and schemas.
struct Parts;

impl part::PartTypes for Parts {
    type Layout = parts::Layout;
    type View = parts::ResonanceView;
    type Truth = parts::ResonanceTruth;
    type Measures = ResonanceMetrics;
}

/// How the world's rules answer the runtime: they build its state machine
/// ([`state`]), and say which kinds they cannot serve.
impl Rules for ResonanceParams {
    fn def(&self) -> &'static dyn WorldDef {
        &Resonance
    }

    fn build(&self, m: &ManifestCore, seed: u64) -> Box<dyn World> {
        let roles = m.slots.iter().map(|s| role_of(s.role.as_str())).collect();
        Box::new(ResonanceWorld::new(self.clone(), m.self_experience.steps, roles, seed))
    }

    fn needs_problem(&self, needs: Needs, kind: &str) -> Option<String> {
        if needs.situations && !self.perceive_situation {
            return Some(format!(
                "`{kind} --defence` reads the other's situation, which this world does not show: set \
                 `resonance.perceive_situation = true`"
            ));
        }
        if needs.positions || needs.rewards {
            return Some(format!("`{kind}` learns from what `resonance` does not share (positions or rewards)"));
        }
        None
    }

    fn describe(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    fn step_limit(&self) -> u32 {
        self.step_limit
    }
}
