//! The contract of a world's module: everything the runtime, the brains and
//! the recorder ask of a world, in one trait ([`WorldDef`], one row of the
//! table in `lib.rs`), and the rules one manifest gave it ([`Rules`]).
//!
//! Generic code (the engine, the recorder, the generic brains) goes
//! through these and never names a world; a world's module answers them
//! with its own types.

use crate::manifest_core::{Invalid, ManifestCore, ManifestError};
use crate::mind::{Brain, Glance, Reader};
use crate::part::{PartError, PartKind};
use crate::world::World;
use protocol::kinds::Needs;
use protocol::{Act, AgentSpec, Applied, Cell, Class, Phase, Size, Truth, WorldPart};
use std::sync::Arc;

/// How many slots of a role a manifest must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Count {
    /// Exactly one.
    One,
    /// Between `min` and `max` (the only role of its world, then).
    Between { min: usize, max: usize },
}

/// One role of a world: its name, what it is, how many slots play it, and
/// who may fill them.
#[derive(Debug, Clone, Copy)]
pub struct RoleDef {
    /// As written in manifests (`role = "helper"`).
    pub name: &'static str,
    pub about: &'static str,
    pub count: Count,
    /// The generic classes that play it, each with how it plays here.
    pub classes: &'static [(Class, &'static str)],
    /// The scripted kinds its module writes for it, by name.
    pub scripted: &'static [&'static str],
}

impl RoleDef {
    /// Whether `spec`'s kind may fill this role.
    pub fn takes(&self, spec: &AgentSpec) -> bool {
        match spec.class() {
            Class::Scripted => self.scripted.contains(&spec.kind()),
            class if class.plays_every_role() => true,
            class => self.classes.iter().any(|(c, _)| *c == class),
        }
    }
}

/// One world: a row of the table of worlds. Everything about the world —
/// its manifest section, its state machine, what its agents are shown, its
/// measures, its scripted kinds and how generic kinds read it, how the
/// recorder shows it — is answered by its module through this trait.
pub trait WorldDef: Send + Sync {
    /// As written in manifests (`scenario = "rescue"`) and in Welcomes.
    fn name(&self) -> &'static str;

    /// One paragraph: what the world is and where it comes from.
    fn about(&self) -> &'static str;

    /// The version of its own message types ([`WorldPart`]s carry it; its
    /// golden vectors pin it).
    fn version(&self) -> u8;

    fn roles(&self) -> &'static [RoleDef];

    /// The role called `name`.
    fn role(&self, name: &str) -> Option<&'static RoleDef> {
        self.roles().iter().find(|r| r.name == name)
    }

    /// The manifest sections it reads besides the shared ones.
    fn sections(&self) -> &'static [&'static str];

    /// The name of an act it allows (`None`: not one of its acts).
    fn act_name(&self, act: Act) -> Option<&'static str>;

    /// Reads its sections from a manifest's text (`file` names it in
    /// errors) and checks them against the shared part `m`.
    fn load(&self, text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError>;

    // ---- measures ------------------------------------------------------

    /// The accumulator of one task episode's measures, from its layout.
    fn measure(&self, episode: u32, layout: &WorldPart) -> Result<Box<dyn Measure>, PartError>;

    /// The results table of task episodes' measures, as the env-server and
    /// `recorder summary` both print it (up to `rows` rows; longer runs in
    /// blocks).
    fn table(&self, measures: &[WorldPart], rows: usize) -> String;

    /// One line of running totals, for progress output.
    fn live(&self, measures: &[WorldPart]) -> String;

    /// The scalar measures of a task episode a generic report tabulates
    /// (`recorder report measures`): each one's name and what it is.
    fn headlines(&self) -> &'static [(&'static str, &'static str)];

    /// One task episode's [`WorldDef::headlines`], in their order (NaN
    /// where a measure is undefined; `None`: the part does not read).
    fn headline(&self, measures: &WorldPart) -> Option<Vec<f64>>;

    /// Task episodes' measures as a JSON array (`--results-json`).
    fn measures_json(&self, measures: &[WorldPart]) -> serde_json::Value {
        serde_json::Value::Array(measures.iter().map(|m| self.json(PartKind::Measures, m)).collect())
    }

    // ---- what the recorder shows ---------------------------------------

    /// A part of its messages as JSON (`{"undecodable": why}` when it does
    /// not read).
    fn json(&self, kind: PartKind, part: &WorldPart) -> serde_json::Value;

    /// The JSON Schema of a part's type.
    fn schema(&self, kind: PartKind) -> schemars::Schema;

    /// What `recorder watch` draws, folded from an episode's layout and
    /// each tick's truth.
    fn scene(&self) -> Box<dyn Scene>;

    /// The world's own columns of each slot's row at one tick (`recorder
    /// export`'s steps table), from the tick's truth part, in slot order.
    fn truth_columns(&self, truth: &Truth) -> Vec<Vec<(&'static str, serde_json::Value)>>;

    /// What a view shows in shared terms (`None`: it does not read as this
    /// world's view in `phase`).
    fn glance(&self, phase: Phase, view: &WorldPart) -> Option<Glance>;

    // ---- the kinds -----------------------------------------------------

    /// The brain of one of its scripted kinds for `role` (`None`: it
    /// writes no such kind for that role).
    fn scripted(&self, spec: &AgentSpec, role: &str, seed: u64) -> Option<Box<dyn Brain>>;

    /// How the generic kinds read its views in `role`.
    fn reader(&self, role: &str) -> Box<dyn Reader>;
}

impl std::fmt::Debug for dyn WorldDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "world `{}`", self.name())
    }
}

/// One world's rules as one manifest gave them, read and checked.
pub trait Rules: std::fmt::Debug + Send + Sync {
    /// The world they are the rules of.
    fn def(&self) -> &'static dyn WorldDef;

    /// The world's state machine for `m` (whose rules these are), seeded.
    fn build(&self, m: &ManifestCore, seed: u64) -> Box<dyn World>;

    /// Why a kind that needs `needs` of the others cannot play here with
    /// these rules (`None`: it can), naming the field that would share it.
    fn needs_problem(&self, needs: Needs, kind: &str) -> Option<String>;

    /// The rules as TOML, every field with its value (`env-server check`).
    fn describe(&self) -> String;

    /// Ticks after which a task episode ends whatever happens (its
    /// `step_limit`): the bound on a session's length.
    fn step_limit(&self) -> u32;
}

/// The shared checks of a world's slots, once: exactly the roles the world
/// has in the counts it wants, unique names, kinds that can play their
/// role with the manifest's rules.
pub fn check_slots(def: &dyn WorldDef, rules: &dyn Rules, m: &ManifestCore) -> Result<(), Invalid> {
    let world = def.name();
    let mut names = std::collections::HashSet::with_capacity(m.slots.len());
    for (i, s) in m.slots.iter().enumerate() {
        let field = format!("slots[{i}]");
        if !names.insert(&s.name) {
            return Err(Invalid::new(format!("{field}.name"), format!("slot name `{}` is used twice", s.name)));
        }
        let Some(role) = def.role(s.role.as_str()) else {
            let roles: Vec<&str> = def.roles().iter().map(|r| r.name).collect();
            return Err(Invalid::new(
                format!("{field}.role"),
                format!("`{world}` has no role `{}` (its roles: {})", s.role, roles.join(", ")),
            ));
        };
        if !role.takes(&s.agent) {
            return Err(Invalid::new(
                format!("{field}.agent.kind"),
                format!("kind `{}` cannot play role `{}` in `{world}`", s.agent.kind(), s.role),
            ));
        }
        if let Some(problem) = rules.needs_problem(s.agent.needs(), s.agent.kind()) {
            return Err(Invalid::new(format!("{field}.agent"), problem));
        }
        if let Err(e) = s.agent.validate() {
            return Err(Invalid::new(format!("{field}.agent.{}", e.param), e.reason));
        }
    }
    for role in def.roles() {
        let n = m.slots.iter().filter(|s| s.role == role.name).count();
        let ok = match role.count {
            Count::One => n == 1,
            Count::Between { min, max } => (min..=max).contains(&n),
        };
        if !ok {
            let wanted = match role.count {
                Count::One => "exactly one slot".to_string(),
                Count::Between { min, max } => format!("{min}..={max} slots"),
            };
            return Err(Invalid::new(
                "slots",
                format!("`{world}` needs {wanted} with role `{}`, the manifest has {n}", role.name),
            ));
        }
    }
    Ok(())
}

/// One task episode's measures, folded from the recorded streams alone:
/// the env-server runs it over its own truth as it publishes, `recorder
/// summary` over the recording, and the two must agree.
pub trait Measure: Send {
    /// Folds one tick's truth in (in tick order).
    fn observe(&mut self, t: &Truth);

    /// Folds one applied action in (in tick order, after its tick's truth).
    fn observe_applied(&mut self, _a: &Applied) {}

    /// The episode's measures.
    fn finish(self: Box<Self>) -> WorldPart;
}

/// What `recorder watch` draws of a world.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Picture {
    /// A grid, when the world is one.
    pub size: Option<Size>,
    /// Cells and the letter each shows (a legend the world gives).
    pub marks: Vec<(Cell, char)>,
    /// Where each slot stands on the grid, in slot order.
    pub at: Vec<Option<Cell>>,
    /// Each slot's gauge (an arm's angle): the slot, the value in degrees,
    /// and whether it is strained.
    pub gauges: Vec<(u8, i16, bool)>,
}

/// A world's picture, folded from an episode's start and its ticks.
pub trait Scene: Send {
    /// A new episode began (its phase and layout).
    fn layout(&mut self, phase: Phase, layout: &WorldPart);

    /// One tick's truth.
    fn truth(&mut self, t: &Truth);

    fn picture(&self) -> &Picture;
}
