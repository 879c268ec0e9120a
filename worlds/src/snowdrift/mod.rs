//! `snowdrift` (model-spec §5.3): the Markov Snowdrift Game with emotional
//! contagion. N players on a grid with drifts; removing one pays every
//! other player and costs its remover; the players' moods follow the
//! world's emotion rules.
//!
//! Everything about the world is here: its rules and their manifest
//! section ([`rules`]), its state machine ([`state`]), its message types
//! ([`parts`]), its measures ([`measures`]), its scripted kind and how the
//! generic kinds read it ([`minds`], [`features`]), and how the recorder
//! shows it ([`show`]).

pub mod features;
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
use measures::{SnowdriftAccumulator, SnowdriftMetrics};
use protocol::kinds::Needs;
use protocol::{Act, AgentSpec, Class, EpisodeEndReason, Phase, Truth, WorldPart};
use rules::SnowdriftParams;
use state::SnowdriftWorld;
use std::sync::Arc;

pub const NAME: &str = "snowdrift";
/// The version of snowdrift's own message types ([`parts`], the measures).
pub const VERSION: u8 = 1;
pub const PLAYER: &str = "player";
/// Clears the drift on the player's own cell.
pub const CLEAR: Act = Act(5);
/// A player's acts: the moves, then `Stay` and `Clear` (the order the
/// brains index their actions by).
pub const ACTS: [Act; 6] = [Act::UP, Act::DOWN, Act::LEFT, Act::RIGHT, Act::STAY, CLEAR];
/// No drift is left.
pub const ALL_CLEARED: EpisodeEndReason = EpisodeEndReason::world("AllCleared");

const ROLES: &[RoleDef] = &[RoleDef {
    name: PLAYER,
    about: "one of the players, who may clear drifts",
    count: Count::Between { min: 2, max: 255 },
    classes: &[
        (Class::Random, "every act at random, `Stay` and `Clear` too"),
        (
            Class::Spiking,
            "states: where the nearest drift in view lies (or the last one seen, `decision.memory_ticks`), × O_emp \
             (× a partner cue with `decision.partner_cue` or `decision.partner_clear_ticks`); \
             acts: the moves, `Stay`, `Clear`; its face is its mood",
        ),
        (Class::Deceiver, "a free-rider: walks at random (moves and `Stay`), never clears, feigns distress"),
        (Class::Learner, "egocentric maps of the drifts, the players it can locate and the grid"),
    ],
    scripted: &["clearer"],
}];

/// The world: a row of the table of worlds.
#[derive(Debug, Clone, Copy)]
pub struct Snowdrift;

fn measures(all: &[WorldPart]) -> Vec<SnowdriftMetrics> {
    all.iter().filter_map(|m| part::decode(NAME, VERSION, m).ok()).collect()
}

impl WorldDef for Snowdrift {
    fn name(&self) -> &'static str {
        NAME
    }

    fn about(&self) -> &'static str {
        "The Markov Snowdrift Game with emotional contagion (model-spec §5.3): clearing a drift pays every \
         other player and costs its remover"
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
            CLEAR => Some("Clear"),
            _ => act.common_name(),
        }
    }

    fn load(&self, text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
        rules::load(text, file, m)
    }

    fn measure(&self, episode: u32, layout: &WorldPart) -> Result<Box<dyn Measure>, PartError> {
        match part::decode::<parts::Layout>(NAME, VERSION, layout)? {
            parts::Layout::Task(l) => Ok(Box::new(SnowdriftAccumulator::new(episode, &l))),
            parts::Layout::Room(_) => {
                Err(PartError::Malformed { world: NAME, reason: "a room's layout has no task measures".into() })
            }
        }
    }

    fn table(&self, all: &[WorldPart], rows: usize) -> String {
        measures::render_table(&measures(all), rows)
    }

    fn live(&self, all: &[WorldPart]) -> String {
        let v = measures(all);
        let last = &v[v.len().saturating_sub(100)..];
        let (mean, sd) = measures::cleared_mean_sd(last);
        format!("drifts cleared per episode {mean:.2} (sd {sd:.2}) over the last {}", last.len())
    }

    fn headlines(&self) -> &'static [(&'static str, &'static str)] {
        &[
            ("cleared", "drifts removed"),
            ("steps", "steps the episode lasted"),
            ("feigned", "ticks a player showed distress it did not feel, summed over the players"),
        ]
    }

    fn headline(&self, p: &WorldPart) -> Option<Vec<f64>> {
        let m: SnowdriftMetrics = part::decode(NAME, VERSION, p).ok()?;
        Some(vec![f64::from(m.cleared), f64::from(m.steps), f64::from(m.feigned.iter().sum::<u32>())])
    }

    fn json(&self, kind: PartKind, p: &WorldPart) -> serde_json::Value {
        part::json_of::<Parts>(NAME, VERSION, kind, p)
    }

    fn schema(&self, kind: PartKind) -> schemars::Schema {
        part::schema_of::<Parts>(kind)
    }

    fn scene(&self) -> Box<dyn Scene> {
        Box::<show::SnowdriftScene>::default()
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
        match (spec, role) {
            (AgentSpec::Clearer {}, PLAYER) => Some(Box::new(minds::Clearer::new(seed))),
            _ => None,
        }
    }

    fn reader(&self, _role: &str) -> Box<dyn Reader> {
        Box::<minds::SnowdriftReader>::default()
    }
}

/// Snowdrift's part types, for their JSON and schemas.
struct Parts;

impl part::PartTypes for Parts {
    type Layout = parts::Layout;
    type View = parts::View;
    type Truth = parts::Truth;
    type Measures = SnowdriftMetrics;
}

/// How the world's rules answer the runtime: they build its state machine
/// ([`state`]), and say which kinds they cannot serve.
impl Rules for SnowdriftParams {
    fn def(&self) -> &'static dyn WorldDef {
        &Snowdrift
    }

    fn build(&self, m: &ManifestCore, seed: u64) -> Box<dyn World> {
        Box::new(SnowdriftWorld::new(self.clone(), m.self_experience.clone(), m.slots.len(), seed))
    }

    fn needs_problem(&self, needs: Needs, kind: &str) -> Option<String> {
        if needs.situations {
            return Some(format!(
                "the defence reads the other's perceived situation, which `snowdrift` does not give: drop \
                 `defence` from `{kind}`"
            ));
        }
        if needs.positions && !(self.share_positions || self.window == 0) {
            return Some(format!(
                "`{kind}` learns from the others' positions, which a {w}×{w} window hides: set \
                 `snowdrift.share_positions = true` (or `snowdrift.window = 0`)",
                w = self.window
            ));
        }
        if needs.rewards && !self.share_rewards {
            return Some(format!("`{kind}` learns from the others' rewards: set `snowdrift.share_rewards = true`"));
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
