//! What every manifest holds, whatever its world: the shared sections
//! (`world`, `network`, `timing`, `recorder`, `self_experience`, `slots`)
//! with their defaults and checks, and the errors that name a refused
//! manifest's file, field and reason. A world's own section is read by its
//! module into its rules; [`crate::manifest`] joins the two.

use protocol::{AgentSpec, Role, Scenario, Size, SlotName, WorldId};
use serde::Deserialize;
use std::fmt;
use std::path::PathBuf;

pub use protocol::endpoint::DEFAULT_ENDPOINT;
pub use protocol::ids::DEFAULT_WORLD;

/// The sections every manifest may hold, whatever its world.
pub const SHARED_SECTIONS: [&str; 6] = ["world", "network", "timing", "recorder", "self_experience", "slots"];

/// What every manifest holds, whatever its world.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestCore {
    pub world: WorldSection,
    pub network: NetworkSection,
    pub timing: TimingSection,
    pub recorder: RecorderSection,
    pub self_experience: SelfExperienceParams,
    pub slots: Vec<SlotSpec>,
    /// The file it came from and its text, verbatim (recorded with every
    /// session).
    pub path: PathBuf,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// The world's name: its key space is `empathy/<id>/**`.
    #[serde(default = "default_world")]
    pub id: WorldId,
    /// Which world it runs: a row of the table of worlds.
    pub scenario: Scenario,
    /// The root seed every other seed is derived from.
    #[serde(default)]
    pub seed: u64,
    /// Task episodes to run.
    pub episodes: u32,
}

fn default_world() -> WorldId {
    match WorldId::new(DEFAULT_WORLD) {
        Ok(w) => w,
        Err(e) => unreachable!("the default world id is valid: {e}"),
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkSection {
    /// Where the env-server listens (zenoh endpoint, TCP only).
    #[serde(default = "default_endpoint")]
    pub endpoint: String,
}

fn default_endpoint() -> String {
    DEFAULT_ENDPOINT.to_string()
}

impl Default for NetworkSection {
    fn default() -> Self {
        Self { endpoint: default_endpoint() }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingSection {
    /// How long the world waits for a tick's actions before filling the
    /// missing ones with `Stay`.
    pub action_deadline_ms: u64,
    /// Minimum wall time per tick (0: as fast as the agents answer).
    pub pace_ms: u64,
    /// Consecutive missed deadlines after which a silent agent loses its
    /// slot (it may join again).
    pub missed_limit: u32,
}

impl Default for TimingSection {
    fn default() -> Self {
        Self { action_deadline_ms: 2000, pace_ms: 0, missed_limit: 3 }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecorderSection {
    /// The world does not start until a recorder is present.
    pub required: bool,
    /// Where the launcher's recorder writes its files.
    pub dir: String,
}

impl Default for RecorderSection {
    fn default() -> Self {
        Self { required: true, dir: "recordings".to_string() }
    }
}

/// The self-experience phase that opens a session [paper: the phase; ours:
/// its room and length]: every agent learns the link between its own pain
/// and its own expression before any task. Its length is every world's;
/// the room (`zone`, `dangers`) is the hazard room's, which rescue,
/// snowdrift and cleanup open with ([`crate::room`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SelfExperienceParams {
    /// Ticks of the phase [ours: 300]; 0 skips it (only for kinds that do
    /// not learn from it, or brains loaded from a checkpoint).
    pub steps: u32,
    /// The room [ours: 5×5].
    pub zone: Size,
    /// Danger cells in the room [ours: 10 of 25, so a random walk is hurt
    /// often and calm often].
    pub dangers: u32,
}

impl Default for SelfExperienceParams {
    fn default() -> Self {
        Self { steps: 300, zone: Size::new(5, 5), dangers: 10 }
    }
}

/// One slot of the world.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotSpec {
    pub name: SlotName,
    /// One of its world's roles.
    pub role: Role,
    /// The kind the launcher starts here, and the kind an agent joining
    /// without naming one becomes.
    pub agent: AgentSpec,
    /// The launcher starts this slot's agent from a trained brain
    /// (`--load-brain`; a path relative to where the launcher runs) ...
    pub load_brain: Option<PathBuf>,
    /// ... and has it save its brain here at the end (`--save-brain`).
    pub save_brain: Option<PathBuf>,
    /// How long the world waits for this slot's action each tick
    /// (`None`: `timing.action_deadline_ms`): a person needs about a
    /// second. A tick waits for its slowest slot's deadline.
    pub deadline_ms: Option<u64>,
}

impl SlotSpec {
    /// How long the world waits for this slot's action, `timing` giving
    /// the default.
    pub fn deadline_ms(&self, timing: &TimingSection) -> u64 {
        self.deadline_ms.unwrap_or(timing.action_deadline_ms)
    }
}

/// What a human player's answer needs beyond its thinking time to reach
/// the world before the slot's deadline [ours: 250 ms, loopback to a
/// router and back with room to spare].
pub const HUMAN_MARGIN_MS: u64 = 250;

/// Why a `human` with `spec`'s thinking time cannot play a slot whose
/// deadline is `deadline_ms` (`None`: it can, or it is not a human).
pub fn human_deadline_problem(spec: &AgentSpec, deadline_ms: u64) -> Option<String> {
    let AgentSpec::Human { think } = spec else { return None };
    let needs = (f64::from(*think) * 1000.0).ceil() as u64 + HUMAN_MARGIN_MS;
    (needs > deadline_ms).then(|| {
        format!(
            "a human thinking {think} s needs a deadline of at least {needs} ms ({HUMAN_MARGIN_MS} ms for the \
             answer to arrive); this slot's is {deadline_ms} ms: set its `deadline_ms` or a shorter `think`"
        )
    })
}

/// A manifest refused: which file, which field, why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ManifestError {
    pub file: String,
    pub field: String,
    pub reason: String,
    /// Where in the file, for a TOML error (1-based).
    pub line: Option<usize>,
    pub column: Option<usize>,
}

impl fmt::Display for ManifestError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}: {}", self.file, self.reason)
        } else {
            write!(f, "{}: `{}`: {}", self.file, self.field, self.reason)
        }
    }
}

/// One field of a parsed manifest that does not hold: which, and why (the
/// file is added where the manifest is read).
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub field: String,
    pub reason: String,
}

impl Invalid {
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { field: field.into(), reason: reason.into() }
    }

    /// As the error of `file`.
    pub fn in_file(self, file: &str) -> ManifestError {
        ManifestError { file: file.to_string(), field: self.field, reason: self.reason, line: None, column: None }
    }
}

// ---- the raw TOML shape ----------------------------------------------------

/// The shared sections; a world's own are read by its module, and any
/// other top-level key is refused before this is read.
#[derive(Deserialize)]
pub(crate) struct RawManifest {
    pub(crate) world: WorldSection,
    #[serde(default)]
    pub(crate) network: NetworkSection,
    #[serde(default)]
    pub(crate) timing: TimingSection,
    #[serde(default)]
    pub(crate) recorder: RecorderSection,
    #[serde(default)]
    pub(crate) self_experience: SelfExperienceParams,
    #[serde(default)]
    pub(crate) slots: Vec<RawSlot>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSlot {
    pub(crate) name: SlotName,
    pub(crate) role: Role,
    pub(crate) agent: AgentSpec,
    #[serde(default)]
    pub(crate) load_brain: Option<PathBuf>,
    #[serde(default)]
    pub(crate) save_brain: Option<PathBuf>,
    #[serde(default)]
    pub(crate) deadline_ms: Option<u64>,
}

impl ManifestCore {
    /// The slot called `name`, with its index.
    pub fn slot(&self, name: &SlotName) -> Option<(usize, &SlotSpec)> {
        self.slots.iter().enumerate().find(|(_, s)| &s.name == name)
    }

    /// The index of the first slot playing `role`, if one does.
    pub fn slot_of(&self, role: &str) -> Option<usize> {
        self.slots.iter().position(|s| s.role == role)
    }

    /// The shared sections' checks; the world's module checks its own and
    /// the slots ([`crate::def::check_slots`]).
    pub(crate) fn validate(&self) -> Result<(), Invalid> {
        let err = |field: &str, reason: String| Err(Invalid::new(field, reason));
        if self.world.episodes == 0 || self.world.episodes > 10_000_000 {
            return err("world.episodes", format!("{} is out of range 1..=10000000", self.world.episodes));
        }
        if let Err(reason) = protocol::endpoint::validate(&self.network.endpoint) {
            return err("network.endpoint", reason.to_string());
        }
        let t = &self.timing;
        if t.action_deadline_ms == 0 || t.action_deadline_ms > 3_600_000 {
            return err("timing.action_deadline_ms", format!("{} is out of range 1..=3600000", t.action_deadline_ms));
        }
        if t.pace_ms > 60_000 {
            return err("timing.pace_ms", format!("{} is out of range 0..=60000", t.pace_ms));
        }
        if t.missed_limit == 0 {
            return err("timing.missed_limit", "must be at least 1".to_string());
        }
        if self.recorder.dir.trim().is_empty() {
            return err("recorder.dir", "must not be empty".to_string());
        }
        self.validate_self_experience()?;
        for (i, s) in self.slots.iter().enumerate() {
            if (s.save_brain.is_some() || s.load_brain.is_some()) && !s.agent.saves_brain() {
                let field = if s.save_brain.is_some() { "save_brain" } else { "load_brain" };
                let can: Vec<String> =
                    protocol::KINDS.iter().filter(|k| k.saves_brain).map(|k| format!("`{}`", k.name)).collect();
                return err(
                    &format!("slots[{i}].{field}"),
                    format!("kind `{}` cannot save or load a brain (only {} can)", s.agent.kind(), can.join(", ")),
                );
            }
            if let Some(d) = s.deadline_ms {
                if d == 0 || d > 3_600_000 {
                    return err(&format!("slots[{i}].deadline_ms"), format!("{d} is out of range 1..=3600000"));
                }
            }
            if let Some(problem) = human_deadline_problem(&s.agent, s.deadline_ms(t)) {
                return err(&format!("slots[{i}].deadline_ms"), problem);
            }
        }
        Ok(())
    }

    fn validate_self_experience(&self) -> Result<(), Invalid> {
        let err = |field: &str, reason: String| Err(Invalid::new(field, reason));
        let se = &self.self_experience;
        if se.steps > 1_000_000 {
            return err("self_experience.steps", format!("{} is out of range 0..=1000000", se.steps));
        }
        let z = se.zone;
        if !(2..=32).contains(&z.w) || !(2..=32).contains(&z.h) {
            return err("self_experience.zone", format!("{z} is out of range: width and height must be 2..=32"));
        }
        let cells = z.cells() as u32;
        if se.dangers == 0 || se.dangers >= cells {
            return err(
                "self_experience.dangers",
                format!("{} danger cells do not fit a {z} room: need 1..={}", se.dangers, cells - 1),
            );
        }
        if se.steps == 0 {
            // A trained brain loaded from a checkpoint learned from one already.
            if let Some(i) = self.slots.iter().position(|s| s.agent.needs_self_experience() && s.load_brain.is_none()) {
                return err(
                    "self_experience.steps",
                    format!("is 0, but slots[{i}] ({}) learns its empathy from self-experience", self.slots[i].agent),
                );
            }
        }
        Ok(())
    }
}

/// A world's own section of a manifest, read from the whole text so that
/// an error in it names its field, line and column: `T` is a struct of the
/// world's sections (`#[serde(default)] rescue: RescueParams`), which
/// ignores every other key (the shared ones were read already, and unknown
/// ones refused).
pub fn read_sections<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T, ManifestError> {
    toml::from_str(text).map_err(|e| toml_error(file, text, &e))
}

pub(crate) fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> ManifestError {
    let (field, at, line, column) = match e.span() {
        Some(span) => {
            let start = span.start.min(text.len());
            let before = &text[..start];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (field_at(text, span), format!(" (line {line}, column {col})"), Some(line), Some(col))
        }
        None => (String::new(), String::new(), None, None),
    };
    ManifestError { file: file.to_string(), field, reason: format!("{}{at}", e.message().trim_end()), line, column }
}

/// The dotted path of the key an error span points at, e.g.
/// `slots[1].agent.kind`, read off the text around it: the table header
/// above (with its index for `[[array]]` tables) and the keys on the line
/// before the span. Good for the flat manifests we write; empty when unsure.
fn field_at(text: &str, span: std::ops::Range<usize>) -> String {
    let start = span.start.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let mut path: Vec<String> = Vec::new();
    // The table the line belongs to.
    let mut header: Option<(String, bool)> = None;
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for l in text[..line_start].lines() {
        let t = l.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            *counts.entry(name.clone()).or_default() += 1;
            header = Some((name, true));
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            header = Some((name.trim().to_string(), false));
        }
    }
    let line = &text[line_start..];
    let line = line.split('\n').next().unwrap_or("");
    let on_header = line.trim_start().starts_with('[');
    if let Some((name, array)) = header.filter(|_| !on_header) {
        if array {
            let i = counts.get(&name).copied().unwrap_or(1).saturating_sub(1);
            path.push(format!("{name}[{i}]"));
        } else {
            path.push(name);
        }
    }
    // Keys written before the span on its line: `agent = { kind = ` gives
    // agent.kind. When the span is itself a key (unknown field), add it.
    let prefix = &text[line_start..start];
    for part in prefix.split('=').take_while(|_| true) {
        let key = part.rsplit(['{', ',', ' ']).find(|s| !s.trim().is_empty()).unwrap_or("").trim();
        if !key.is_empty()
            && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            && prefix.contains(&format!("{key} ="))
        {
            path.push(key.to_string());
        }
    }
    let spanned = text.get(span.clone()).unwrap_or("").trim();
    let rest = &text[span.end.min(text.len())..];
    if !spanned.is_empty()
        && spanned.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && rest.trim_start().starts_with('=')
    {
        path.push(spanned.to_string());
    }
    path.join(".")
}
