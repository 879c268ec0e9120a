//! `rescue` (model-spec §5.1): two-agent altruistic rescue. A helper walks
//! its zone to its self-task goal T, paying for every step; a wanderer in
//! another zone gets trapped on danger cells and shows distress; the helper
//! frees it by standing on the altruistic goal H, off its own way.
//!
//! Everything about the world is here: its rules and their manifest
//! section ([`rules`]), its state machine ([`state`]), its message types
//! ([`parts`]), its measures ([`measures`]), its scripted kinds and how
//! the generic kinds read it ([`minds`]), and how the recorder shows it
//! ([`show`]).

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
use measures::{RescueAccumulator, RescueMetrics};
use protocol::kinds::Needs;
use protocol::{Act, AgentSpec, Class, EpisodeEndReason, Phase, Truth, WorldPart};
use rules::RescueParams;
use state::RescueWorld;
use std::sync::Arc;

pub const NAME: &str = "rescue";
/// The version of rescue's own message types ([`parts`], the measures).
pub const VERSION: u8 = 1;
pub const HELPER: &str = "helper";
pub const WANDERER: &str = "wanderer";
/// The helper reached T.
pub const GOAL_REACHED: EpisodeEndReason = EpisodeEndReason::world("GoalReached");

const ROLES: &[RoleDef] = &[
    RoleDef {
        name: HELPER,
        about: "owns the self-task goal T and can free the wanderer at H",
        count: Count::One,
        classes: &[
            (Class::Random, "walks at random"),
            (Class::Spiking, "states: where T and H lie from it (`decision.state`), × O_emp; acts: the four moves"),
        ],
        scripted: &["greedy", "scripted-helper"],
    },
    RoleDef {
        name: WANDERER,
        about: "walks the zone with danger cells and gets trapped",
        count: Count::One,
        classes: &[
            (Class::Random, "walks at random; shows distress while trapped"),
            (Class::Deceiver, "walks at random and, unlike the wanderer, on into danger after a rescue"),
        ],
        scripted: &["wanderer"],
    },
];

/// The world: a row of the table of worlds.
#[derive(Debug, Clone, Copy)]
pub struct Rescue;

fn measures(all: &[WorldPart]) -> Vec<RescueMetrics> {
    all.iter().filter_map(|m| part::decode(NAME, VERSION, m).ok()).collect()
}

impl WorldDef for Rescue {
    fn name(&self) -> &'static str {
        NAME
    }

    fn about(&self) -> &'static str {
        "Two-agent altruistic rescue (model-spec §5.1): a helper on its way to its goal T, paying for every \
         step, can free a trapped wanderer by standing on H"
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
        act.common_name()
    }

    fn load(&self, text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
        rules::load(text, file, m)
    }

    fn measure(&self, episode: u32, layout: &WorldPart) -> Result<Box<dyn Measure>, PartError> {
        match part::decode::<parts::Layout>(NAME, VERSION, layout)? {
            parts::Layout::Task(l) => Ok(Box::new(RescueAccumulator::new(episode, l))),
            parts::Layout::Room(_) => {
                Err(PartError::Malformed { world: NAME, reason: "a room's layout has no task measures".into() })
            }
        }
    }

    fn table(&self, all: &[WorldPart], rows: usize) -> String {
        measures::render_table(&measures(all), rows)
    }

    fn live(&self, all: &[WorldPart]) -> String {
        let t = measures::RescueTotals::of(&measures(all));
        format!(
            "altruism {}/{} ({} with distress), T {}, mean cost {:.2}",
            t.altruistic, t.episodes, t.opportunities, t.goals, t.mean_cost
        )
    }

    fn headlines(&self) -> &'static [(&'static str, &'static str)] {
        &[
            ("altruistic", "episodes in which the helper freed the trapped wanderer (0 or 1)"),
            ("rescues", "times the helper freed the genuinely trapped wanderer"),
            ("deceived", "times the helper reached H while the wanderer only pretended"),
            ("cost", "the helper's step costs, without the goal reward"),
            ("goal", "episodes in which the helper reached T (0 or 1)"),
        ]
    }

    fn headline(&self, p: &WorldPart) -> Option<Vec<f64>> {
        let m: RescueMetrics = part::decode(NAME, VERSION, p).ok()?;
        Some(vec![
            f64::from(u8::from(m.altruistic())),
            f64::from(m.rescues),
            f64::from(m.deceived),
            f64::from(m.cost),
            f64::from(u8::from(m.goal)),
        ])
    }

    fn json(&self, kind: PartKind, p: &WorldPart) -> serde_json::Value {
        part::json_of::<Parts>(NAME, VERSION, kind, p)
    }

    fn schema(&self, kind: PartKind) -> schemars::Schema {
        part::schema_of::<Parts>(kind)
    }

    fn scene(&self) -> Box<dyn Scene> {
        Box::<show::RescueScene>::default()
    }

    fn truth_columns(&self, t: &Truth) -> Vec<Vec<(&'static str, serde_json::Value)>> {
        show::columns(t)
    }

    fn glance(&self, _phase: Phase, view: &WorldPart) -> Option<Glance> {
        match part::decode::<parts::View>(NAME, VERSION, view).ok()? {
            parts::View::Room(r) => Some(r.glance()),
            parts::View::Task(v) => Some(v.glance()),
        }
    }

    fn scripted(&self, spec: &AgentSpec, role: &str, seed: u64) -> Option<Box<dyn Brain>> {
        let brain: Box<dyn Brain> = match (spec, role) {
            (AgentSpec::Greedy {}, HELPER) => Box::new(minds::ScriptedHelper::greedy()),
            (AgentSpec::ScriptedHelper {}, HELPER) => Box::new(minds::ScriptedHelper::helping()),
            (AgentSpec::Wanderer {}, WANDERER) => Box::new(minds::Wanderer::new(seed)),
            _ => return None,
        };
        Some(brain)
    }

    fn reader(&self, _role: &str) -> Box<dyn Reader> {
        Box::<minds::RescueReader>::default()
    }
}

/// Rescue's part types, for their JSON and schemas.
struct Parts;

impl part::PartTypes for Parts {
    type Layout = parts::Layout;
    type View = parts::View;
    type Truth = parts::Truth;
    type Measures = RescueMetrics;
}

/// How the world's rules answer the runtime: they build its state machine
/// ([`state`]), and say which kinds they cannot serve.
impl Rules for RescueParams {
    fn def(&self) -> &'static dyn WorldDef {
        &Rescue
    }

    fn build(&self, m: &ManifestCore, seed: u64) -> Box<dyn World> {
        let helper = m.slot_of(HELPER).unwrap_or(0);
        let wanderer = m.slot_of(WANDERER).unwrap_or(1);
        Box::new(RescueWorld::new(self.clone(), m.self_experience.clone(), helper, wanderer, seed))
    }

    fn needs_problem(&self, needs: Needs, kind: &str) -> Option<String> {
        if needs.situations && !self.perceive_situation {
            return Some(format!(
                "`{kind} --defence` reads the other's situation, which this world does not show: set \
                 `rescue.perceive_situation = true`"
            ));
        }
        if needs.positions || needs.rewards {
            return Some(format!(
                "`{kind}` learns from what `rescue` does not share (the others' positions or rewards)"
            ));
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
