//! One recording as three tidy tables:
//!
//! - **steps**: one row per slot per tick — where it was and what it
//!   really felt (truth), what it perceived (its observation), what it did
//!   and showed and how the act was applied (own, missed, vacant, invalid),
//!   the reward its last act earned, and every brain telemetry value as a
//!   column of its own (`t_<name>`);
//! - **episodes**: the per-episode measures of the world, as `recorder
//!   summary` recomputes them from the truth (self-experience excluded);
//! - **sessions**: the session's manifest, seeds, versions and how
//!   complete the file is.
//!
//! A file cut short (a killed recorder) gives every row up to the cut.

use super::table::{Table, Value};
use protocol::keys::{self, Stream};
use protocol::{
    decode, AgentId, AgentSpec, Applied, BrainSample, Observation, RosterChange, RosterEvent, SessionEvent,
    SessionStart, Truth,
};
use recorder::summary::Summary;
use recording::reader::Recording;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use worlds::mind::Glance;
use worlds::WorldDef;

/// The three tables of one recording.
#[derive(Debug, Default)]
pub struct Tables {
    pub steps: Table,
    pub episodes: Table,
    pub sessions: Table,
}

/// What each agent of a recording is, and the names of its telemetry
/// values: from the session start and every later join.
#[derive(Debug, Default)]
pub struct Agents {
    pub kind: HashMap<AgentId, String>,
    pub telemetry: HashMap<AgentId, Vec<String>>,
}

impl Agents {
    fn learn(&mut self, agent: &AgentId, spec: &AgentSpec, telemetry: &[String]) {
        self.kind.insert(agent.clone(), spec.to_string());
        self.telemetry.insert(agent.clone(), telemetry.to_vec());
    }

    pub fn of(rec: &Recording, world: &protocol::WorldId) -> Agents {
        let mut agents = Agents::default();
        for m in &rec.messages {
            match keys::parse(world, &m.topic) {
                Some(Stream::Session) => {
                    if let Ok(SessionEvent::Start(s)) = decode::<SessionEvent>(&m.data) {
                        for h in s.slots.iter().filter_map(|slot| slot.holder.as_ref()) {
                            agents.learn(&h.agent, &h.spec, &h.telemetry);
                        }
                    }
                }
                Some(Stream::Roster) => {
                    if let Ok(RosterEvent { agent, spec, change: RosterChange::Joined { telemetry }, .. }) =
                        decode::<RosterEvent>(&m.data)
                    {
                        agents.learn(&agent, &spec, &telemetry);
                    }
                }
                _ => {}
            }
        }
        agents
    }
}

/// What an observation says the agent perceived of the others (as its
/// world reads the view): a compact `slot:expression` list (`!` after it:
/// the situation shown as hazardous) of those in view, and whether any of
/// them showed distress.
fn perceived(glance: &Glance) -> (String, bool) {
    let mut text = String::new();
    let mut distress = false;
    for o in &glance.others {
        let Some(e) = o.expression else { continue };
        if !text.is_empty() {
            text.push(' ');
        }
        text.push_str(&format!("{}:{e}{}", o.slot, if o.situation == Some(true) { "!" } else { "" }));
        distress |= e == protocol::Emotion::Negative;
    }
    (text, distress)
}

/// An act as its world names it (`act<N>` for one it does not name).
fn act_name(def: Option<&dyn WorldDef>, act: protocol::Act) -> String {
    def.and_then(|d| d.act_name(act)).map_or_else(|| format!("act{}", act.0), str::to_string)
}

/// Reads one recording into its tables; `file` names it in every row.
pub fn tables(path: &Path, file: &str) -> recorder::error::Result<Tables> {
    let (rec, summary) = recorder::summary::read(path)?;
    Ok(from_recording(&rec, &summary, file))
}

/// What the tables read of a recording, by tick.
#[derive(Default)]
struct Streams {
    start: Option<SessionStart>,
    truths: Vec<Truth>,
    applied: HashMap<(u64, u8), Applied>,
    observed: HashMap<(u64, AgentId), Observation>,
    telemetry: HashMap<(u64, AgentId), Vec<f32>>,
}

impl Streams {
    fn read(rec: &Recording, world: &protocol::WorldId) -> Streams {
        let mut s = Streams::default();
        for m in &rec.messages {
            match keys::parse(world, &m.topic) {
                Some(Stream::Session) => {
                    if let Ok(SessionEvent::Start(start)) = decode::<SessionEvent>(&m.data) {
                        s.start = Some(start);
                    }
                }
                Some(Stream::Truth) => {
                    if let Ok(t) = decode::<Truth>(&m.data) {
                        s.truths.push(t);
                    }
                }
                Some(Stream::Shown(_)) => {
                    if let Ok(a) = decode::<Applied>(&m.data) {
                        s.applied.insert((a.tick, a.slot), a);
                    }
                }
                Some(Stream::Obs(agent)) => {
                    if let Ok(o) = decode::<Observation>(&m.data) {
                        s.observed.insert((o.tick, agent), o);
                    }
                }
                Some(Stream::Brain(agent)) => {
                    if let Ok(b) = decode::<BrainSample>(&m.data) {
                        s.telemetry.insert((b.tick, agent), b.values);
                    }
                }
                _ => {}
            }
        }
        s.truths.sort_by_key(|t| t.tick);
        s
    }
}

/// The columns that name a row's session in every table.
struct Ids<'a> {
    session: String,
    file: &'a str,
    world: &'a str,
    scenario: String,
}

impl Ids<'_> {
    fn cells(&self) -> Vec<(&'static str, Value)> {
        vec![
            ("session", Value::from(self.session.as_str())),
            ("file", Value::from(self.file)),
            ("world", Value::from(self.world)),
            ("scenario", Value::from(self.scenario.as_str())),
        ]
    }
}

pub fn from_recording(rec: &Recording, summary: &Summary, file: &str) -> Tables {
    let world = &summary.world;
    let streams = Streams::read(rec, world);
    let ids = Ids {
        session: summary.session.clone().unwrap_or_default(),
        file,
        world: world.as_str(),
        scenario: summary.scenario.clone().unwrap_or_default(),
    };
    Tables {
        steps: steps(rec, summary, &streams, &ids),
        episodes: episodes(summary, &ids),
        sessions: sessions(rec, summary, streams.start.as_ref(), &ids),
    }
}

/// A row per slot per tick: truth, what it perceived, what it did and how
/// it was applied, the reward, every telemetry value as a column.
fn steps(rec: &Recording, summary: &Summary, s: &Streams, ids: &Ids) -> Table {
    let def: Option<&dyn WorldDef> = summary.def;
    let agents = Agents::of(rec, &summary.world);
    // Each agent's telemetry columns, named once.
    let columns: HashMap<&AgentId, Vec<String>> =
        agents.telemetry.iter().map(|(a, names)| (a, names.iter().map(|n| format!("t_{n}")).collect())).collect();
    let slot_names: BTreeMap<u8, String> = s
        .start
        .as_ref()
        .map(|s| s.slots.iter().map(|slot| (slot.index, slot.name.to_string())).collect())
        .unwrap_or_default();
    let mut steps = Table::new();
    let mut owned: Vec<(String, Value)> = Vec::new();
    for t in &s.truths {
        let world_columns = def.map(|d| d.truth_columns(t)).unwrap_or_default();
        for a in &t.agents {
            let act = s.applied.get(&(t.tick, a.slot));
            let agent = act.and_then(|x| x.agent.clone());
            let mut cells: Vec<(&str, Value)> = Vec::with_capacity(32);
            let mut fixed = ids.cells();
            fixed.extend([
                ("episode", Value::from(t.episode)),
                ("phase", Value::from(format!("{:?}", t.phase))),
                ("tick", Value::from(t.tick)),
                ("step", Value::from(t.step)),
                ("slot", Value::from(a.slot)),
                ("slot_name", Value::from(slot_names.get(&a.slot).cloned())),
                ("agent", Value::from(agent.as_ref().map(|x| x.to_string()))),
                ("kind", Value::from(agent.as_ref().and_then(|x| agents.kind.get(x).cloned()))),
            ]);
            // The world's own columns: a cell's x and y, an arm's angle, …
            if let Some(cols) = world_columns.get(usize::from(a.slot)) {
                fixed.extend(cols.iter().map(|(name, v)| (*name, Value::from_json(v))));
            }
            fixed.extend([
                ("felt", Value::from(a.felt.to_string())),
                ("hurt", Value::from(a.hurt)),
                ("reward", Value::from(a.reward)),
            ]);
            let obs = agent.as_ref().and_then(|x| s.observed.get(&(t.tick, x.clone())));
            let glance = obs.and_then(|o| def.and_then(|d| d.glance(o.phase, &o.view)));
            let (seen, distress) = match glance {
                Some(g) => {
                    let (s, d) = perceived(&g);
                    (Some(s), Some(d))
                }
                None => (None, None),
            };
            fixed.extend([
                ("perceived", Value::from(seen)),
                ("perceived_distress", Value::from(distress)),
                ("act", Value::from(act.map(|x| act_name(def, x.act)))),
                ("source", Value::from(act.map(|x| format!("{:?}", x.source)))),
                ("shown", Value::from(act.map(|x| x.shown.to_string()))),
            ]);
            cells.extend(fixed);
            owned.clear();
            if let Some(x) = agent.as_ref() {
                if let (Some(values), Some(names)) = (s.telemetry.get(&(t.tick, x.clone())), columns.get(x)) {
                    owned.extend(names.iter().cloned().zip(values.iter().map(|&v| Value::from(v))));
                }
            }
            cells.extend(owned.iter().map(|(n, v)| (n.as_str(), v.clone())));
            steps.push(cells);
        }
    }
    steps
}

/// Each world's per-episode measures, recomputed from the truth: the
/// episode number first, then the measures by name.
fn episodes(summary: &Summary, ids: &Ids) -> Table {
    let mut episodes = Table::new();
    for row in summary.measures_json() {
        let serde_json::Value::Object(fields) = row else { continue };
        let mut cells: Vec<(&str, Value)> = ids.cells();
        let mut owned: Vec<(String, Value)> = fields.iter().map(|(k, v)| (k.clone(), Value::from_json(v))).collect();
        owned.sort_by_key(|(k, _)| k != "episode");
        cells.extend(owned.iter().map(|(k, v)| (k.as_str(), v.clone())));
        episodes.push(cells);
    }
    episodes
}

/// The session's one row: manifest, seeds, versions, whether it is
/// complete.
fn sessions(rec: &Recording, summary: &Summary, s: Option<&SessionStart>, ids: &Ids) -> Table {
    let mut sessions = Table::new();
    let meta = rec.meta("session");
    let get = |k: &str| meta.and_then(|m| m.get(k)).cloned();
    let mut cells: Vec<(&str, Value)> = ids.cells();
    cells.extend([
        ("root_seed", Value::from(s.map(|s| s.root_seed))),
        ("protocol", Value::from(s.map(|s| u32::from(s.protocol)))),
        ("software", Value::from(s.map(|s| s.software.clone()))),
        ("engine", Value::from(get("engine"))),
        ("started_unix_ms", Value::from(s.map(|s| s.started_unix_ms))),
        ("manifest_path", Value::from(s.map(|s| s.manifest_path.clone()))),
        ("manifest", Value::from(s.map(|s| s.manifest.clone()))),
        ("slots", Value::from(get("slots"))),
        ("episodes", Value::from(summary.episodes.len() as u64)),
        ("ended", Value::from(summary.ended)),
        ("complete", Value::from(summary.is_complete())),
        ("gaps", Value::from(summary.gaps.iter().chain(&summary.mismatches).cloned().collect::<Vec<_>>().join("; "))),
    ]);
    sessions.push(cells);
    sessions
}

#[cfg(test)]
mod tests {
    use super::*;
    use worlds::mind::Other;

    #[test]
    fn what_an_agent_perceived_is_listed_compactly() {
        let g = Glance {
            others: vec![
                Other { slot: 1, expression: Some(protocol::Emotion::Negative), situation: Some(true), reward: None },
                Other { slot: 2, expression: None, situation: None, reward: Some(1.0) },
                Other { slot: 3, expression: Some(protocol::Emotion::Neutral), situation: None, reward: None },
            ],
            ..Glance::default()
        };
        assert_eq!(perceived(&g), ("1:negative! 3:neutral".to_string(), true), "those out of view are left out");
    }
}
