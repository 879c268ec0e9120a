//! `cleanup`: the public-goods game of Hughes et al. 2018 (the
//! inequity-aversion paper's Cleanup; Melting Pot's `clean_up`). A river
//! fills with waste; apples grow in an orchard at a rate that falls as the
//! waste rises; eating an apple pays, cleaning the river pays nothing and
//! takes its time. A hungry player shows distress, so empathic players can
//! feel the others' hunger.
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
use measures::{CleanupAccumulator, CleanupMetrics};
use protocol::kinds::Needs;
use protocol::{Act, AgentSpec, Class, Phase, Truth, WorldPart};
use rules::CleanupParams;
use state::CleanupWorld;
use std::sync::Arc;

pub const NAME: &str = "cleanup";
/// The version of cleanup's own message types ([`parts`], the measures).
pub const VERSION: u8 = 1;
pub const PLAYER: &str = "player";
/// Cleans the river's waste within reach.
pub const CLEAN: Act = Act(8);
/// A player's acts: the moves, then `Stay` and `Clean` (the order the
/// brains index their actions by).
pub const ACTS: [Act; 6] = [Act::UP, Act::DOWN, Act::LEFT, Act::RIGHT, Act::STAY, CLEAN];

const ROLES: &[RoleDef] = &[RoleDef {
    name: PLAYER,
    about: "one of the players, who eat apples and may clean the river",
    count: Count::Between { min: 2, max: 64 },
    classes: &[
        (Class::Random, "every act at random, `Stay` and `Clean` too"),
        (
            Class::Spiking,
            "states: where the nearest apple in view lies, else the nearest waste, × O_emp; acts: the moves, \
             `Stay`, `Clean`; its face is its mood (hunger)",
        ),
        (Class::Deceiver, "a free-rider: walks at random (moves and `Stay`), never cleans, feigns hunger"),
        (Class::Learner, "egocentric maps of the waste, the apples, the players it can locate and the land"),
    ],
    scripted: &["cleaner"],
}];

/// The world: a row of the table of worlds.
#[derive(Debug, Clone, Copy)]
pub struct Cleanup;

fn measures(all: &[WorldPart]) -> Vec<CleanupMetrics> {
    all.iter().filter_map(|m| part::decode(NAME, VERSION, m).ok()).collect()
}

impl WorldDef for Cleanup {
    fn name(&self) -> &'static str {
        NAME
    }

    fn about(&self) -> &'static str {
        "The public-goods game Cleanup (Hughes et al. 2018; Melting Pot's clean_up): apples grow only while \
         someone cleans the river, which pays nothing"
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
            CLEAN => Some("Clean"),
            _ => act.common_name(),
        }
    }

    fn load(&self, text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
        rules::load(text, file, m)
    }

    fn measure(&self, episode: u32, layout: &WorldPart) -> Result<Box<dyn Measure>, PartError> {
        match part::decode::<parts::Layout>(NAME, VERSION, layout)? {
            parts::Layout::Task(l) => Ok(Box::new(CleanupAccumulator::new(episode, &l))),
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
        let t = measures::CleanupTotals::of(&v[v.len().saturating_sub(100)..]);
        format!(
            "collective return {:.2}, {:.3} of steps cleaning, over the last {}",
            t.collective, t.cleaning_share, t.episodes
        )
    }

    fn headlines(&self) -> &'static [(&'static str, &'static str)] {
        &[
            ("collective", "U: the collective return, every player's apples summed (Hughes et al. 2018)"),
            ("apples_per_player", "apples eaten per player"),
            ("cleaning_share", "the share of the players' steps spent cleaning"),
            ("equality", "E: 1 − the Gini coefficient of the players' returns (Hughes et al. 2018)"),
            ("sustainability", "S: the mean step at which rewards were earned (Hughes et al. 2018)"),
            ("waste", "the river's mean share of waste"),
            ("feigned", "ticks a player showed distress it did not feel, summed over the players"),
        ]
    }

    fn headline(&self, p: &WorldPart) -> Option<Vec<f64>> {
        let m: CleanupMetrics = part::decode(NAME, VERSION, p).ok()?;
        let or_nan = |x: Option<f32>| x.map_or(f64::NAN, f64::from);
        Some(vec![
            f64::from(m.collective),
            m.apples_per_player(),
            m.cleaning_share(),
            or_nan(m.equality),
            or_nan(m.sustainability),
            f64::from(m.waste),
            f64::from(m.feigned.iter().sum::<u32>()),
        ])
    }

    fn json(&self, kind: PartKind, p: &WorldPart) -> serde_json::Value {
        part::json_of::<Parts>(NAME, VERSION, kind, p)
    }

    fn schema(&self, kind: PartKind) -> schemars::Schema {
        part::schema_of::<Parts>(kind)
    }

    fn scene(&self) -> Box<dyn Scene> {
        Box::<show::CleanupScene>::default()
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
            (AgentSpec::Cleaner { share }, PLAYER) => Some(Box::new(minds::Cleaner::new(*share, seed))),
            _ => None,
        }
    }

    fn reader(&self, _role: &str) -> Box<dyn Reader> {
        Box::<minds::CleanupReader>::default()
    }
}

/// Cleanup's part types, for their JSON and schemas.
struct Parts;

impl part::PartTypes for Parts {
    type Layout = parts::Layout;
    type View = parts::View;
    type Truth = parts::Truth;
    type Measures = CleanupMetrics;
}

/// How the world's rules answer the runtime: they build its state machine
/// ([`state`]), and say which kinds they cannot serve.
impl Rules for CleanupParams {
    fn def(&self) -> &'static dyn WorldDef {
        &Cleanup
    }

    fn build(&self, m: &ManifestCore, seed: u64) -> Box<dyn World> {
        Box::new(CleanupWorld::new(self.clone(), m.self_experience.clone(), m.slots.len(), seed))
    }

    fn needs_problem(&self, needs: Needs, kind: &str) -> Option<String> {
        if needs.situations {
            return Some(format!(
                "the defence reads the other's perceived situation, which `cleanup` does not give: drop \
                 `defence` from `{kind}`"
            ));
        }
        if needs.positions && !(self.share_positions || self.window == 0) {
            return Some(format!(
                "`{kind}` learns from the others' positions, which a {w}×{w} window hides: set \
                 `cleanup.share_positions = true` (or `cleanup.window = 0`)",
                w = self.window
            ));
        }
        if needs.rewards && !self.share_rewards {
            return Some(format!("`{kind}` learns from the others' rewards: set `cleanup.share_rewards = true`"));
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
