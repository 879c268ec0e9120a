//! Per-episode measures computed from a recording alone, with two checks a
//! researcher can rely on: the recomputed measures agree with what the
//! env-server reported at each episode end, and the file holds every
//! message the env-server says it published.

/// A recording that is not one session of a world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotASession {
    #[error("the recording holds no messages and no session metadata")]
    Empty,
    #[error("topic {0} is not a world's key")]
    NoWorld(String),
    #[error("its world id: {0}")]
    BadWorld(#[from] protocol::IdError),
}

type Result<T, E = NotASession> = std::result::Result<T, E>;
use protocol::keys::{self, Stream};
use protocol::{
    decode, Applied, EpisodeEnd, EpisodeEndReason, EpisodeEvent, EpisodeSummary, Phase, SessionEnd, SessionEvent,
    Truth, WorldId, WorldPart,
};
use recording::reader::Recording;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use worlds::part::PartKind;
use worlds::WorldDef;

#[derive(Debug, Clone)]
pub struct Summary {
    pub world: WorldId,
    /// The module of the world it ran (`None`: none of this build's).
    pub def: Option<&'static dyn WorldDef>,
    pub session: Option<String>,
    pub scenario: Option<String>,
    pub seed: Option<String>,
    /// The task episodes' measures, recomputed from the recording, in the
    /// world's own types ([`Summary::measures`] reads them).
    pub episodes: Vec<WorldPart>,
    /// Episodes whose recomputed measures differ from the env-server's.
    pub mismatches: Vec<String>,
    /// Why the file is not a complete record of its session (empty: complete).
    pub gaps: Vec<String>,
    /// The session end was recorded (so `gaps` could be checked).
    pub ended: bool,
}

/// The world a recording belongs to: from its session metadata, else its
/// first topic.
fn world_of(rec: &Recording) -> Result<WorldId> {
    if let Some(w) = rec.meta("session").and_then(|m| m.get("world")) {
        return Ok(WorldId::new(w.clone())?);
    }
    let Some(first) = rec.messages.first() else {
        return Err(NotASession::Empty);
    };
    match first.topic.split('/').nth(1) {
        Some(w) => Ok(WorldId::new(w)?),
        None => Err(NotASession::NoWorld(first.topic.to_string())),
    }
}

/// What a summary reads of a recording: each task episode's layout and
/// end, every truth and applied act in order, the session's end, and how
/// many messages each topic holds.
struct Streams<'a> {
    layouts: BTreeMap<u32, WorldPart>,
    ends: BTreeMap<u32, EpisodeEnd>,
    truths: Vec<Truth>,
    applied: Vec<Applied>,
    session_end: Option<SessionEnd>,
    /// Messages per topic, and what the topic is (parsed once per topic,
    /// not once per message: a report reads hundreds of recordings).
    counts: HashMap<&'a str, (u64, Kind)>,
    undecodable: u64,
}

/// The streams a summary reads, of a topic's [`Stream`].
#[derive(Debug, Clone, Copy)]
enum Kind {
    Episode,
    Truth,
    Shown,
    Session,
    Other,
}

impl Kind {
    fn of(stream: Option<Stream>) -> Kind {
        match stream {
            Some(Stream::Episode) => Kind::Episode,
            Some(Stream::Truth) => Kind::Truth,
            Some(Stream::Shown(_)) => Kind::Shown,
            Some(Stream::Session) => Kind::Session,
            _ => Kind::Other,
        }
    }
}

impl<'a> Streams<'a> {
    fn read(rec: &'a Recording, world: &WorldId) -> Streams<'a> {
        let mut s = Streams {
            layouts: BTreeMap::new(),
            ends: BTreeMap::new(),
            truths: Vec::new(),
            applied: Vec::new(),
            session_end: None,
            counts: HashMap::new(),
            undecodable: 0,
        };
        for m in &rec.messages {
            let topic = s.counts.entry(&*m.topic).or_insert_with(|| (0, Kind::of(keys::parse(world, &m.topic))));
            topic.0 += 1;
            let read = match topic.1 {
                Kind::Episode => decode::<EpisodeEvent>(&m.data).map(|e| match e {
                    EpisodeEvent::Start(e) if e.phase == Phase::Task => {
                        s.layouts.insert(e.episode, e.layout);
                    }
                    EpisodeEvent::End(e) if e.phase == Phase::Task => {
                        s.ends.insert(e.episode, e);
                    }
                    _ => {}
                }),
                Kind::Truth => decode::<Truth>(&m.data).map(|t| s.truths.push(t)),
                Kind::Shown => decode::<Applied>(&m.data).map(|a| s.applied.push(a)),
                Kind::Session => decode::<SessionEvent>(&m.data).map(|e| {
                    if let SessionEvent::End(e) = e {
                        s.session_end = Some(e);
                    }
                }),
                Kind::Other => Ok(()),
            };
            if read.is_err() {
                s.undecodable += 1;
            }
        }
        s.truths.sort_by_key(|t| t.tick);
        s.applied.sort_by_key(|a| (a.tick, a.slot));
        s
    }

    /// Each task episode's measures recomputed from the truth and the
    /// applied acts, and where they disagree with the env-server's.
    fn recompute(&self, def: &dyn WorldDef, gaps: &mut Vec<String>) -> (Vec<WorldPart>, Vec<String>) {
        // Each task episode's truths, in tick order, grouped in one pass.
        let mut by_episode: HashMap<u32, Vec<&Truth>> = HashMap::new();
        for t in self.truths.iter().filter(|t| t.phase == Phase::Task) {
            by_episode.entry(t.episode).or_default().push(t);
        }
        let (mut episodes, mut mismatches) = (Vec::new(), Vec::new());
        for (ep, end) in &self.ends {
            if end.end == EpisodeEndReason::INTERRUPTED {
                continue;
            }
            let Some(layout) = self.layouts.get(ep) else {
                gaps.push(format!("episode {ep}: its start (layout) is missing"));
                continue;
            };
            let mut acc = match def.measure(*ep, layout) {
                Ok(acc) => acc,
                Err(e) => {
                    gaps.push(format!("episode {ep}: its layout does not read: {e}"));
                    continue;
                }
            };
            // Truth of tick t, then what was shown at t, then the truth of t + 1.
            let mine: &[&Truth] = by_episode.get(ep).map_or(&[], Vec::as_slice);
            let (first, last) = (mine.first().map_or(0, |t| t.tick), mine.last().map_or(0, |t| t.tick));
            let lo = self.applied.partition_point(|a| a.tick < first);
            let mut shown = self.applied[lo..].iter().take_while(|a| a.tick <= last).peekable();
            for &t in mine {
                while let Some(a) = shown.next_if(|a| a.tick < t.tick) {
                    acc.observe_applied(a);
                }
                acc.observe(t);
            }
            let mine = acc.finish();
            if EpisodeSummary::Task(mine.clone()) != end.summary {
                let reported = match &end.summary {
                    EpisodeSummary::Task(p) => def.json(PartKind::Measures, p),
                    other => serde_json::to_value(other).unwrap_or_default(),
                };
                mismatches.push(format!(
                    "episode {ep}: recomputed {}, the env-server reported {reported}",
                    def.json(PartKind::Measures, &mine)
                ));
            }
            episodes.push(mine);
        }
        (episodes, mismatches)
    }

    /// What is missing: undecodable messages, a cut, a late start, and any
    /// topic holding fewer messages than the env-server says it published.
    fn gaps(&self, rec: &Recording, world: &WorldId, gaps: &mut Vec<String>) {
        if self.undecodable > 0 {
            gaps.push(format!("{} messages could not be decoded", self.undecodable));
        }
        if let Some(reason) = &rec.truncated {
            gaps.push(format!("the file is cut short ({reason})"));
        }
        if rec.meta("session").and_then(|m| m.get("late_join")).is_some_and(|v| v == "true") {
            gaps.push("the recorder joined the session after it started".to_string());
        }
        let Some(end) = &self.session_end else {
            gaps.push("the session's end is not in the recording".to_string());
            return;
        };
        let session_key = keys::session(world);
        for (key, published) in &end.published {
            let mut got = self.counts.get(key.as_str()).map_or(0, |c| c.0);
            if *key == session_key {
                got = got.saturating_sub(1); // the end itself is not counted
            }
            if got != *published {
                gaps.push(format!("{key}: {got} of {published} messages"));
            }
        }
    }
}

/// Reads the recording at `path` and summarises it; a file that reads but
/// is no session of a world is refused, naming it.
pub fn read(path: &std::path::Path) -> crate::error::Result<(Recording, Summary)> {
    let rec = Recording::read(path)?;
    let summary = summarize(&rec)
        .map_err(|e| crate::error::Error::NotASession { path: path.to_path_buf(), reason: e.to_string() })?;
    Ok((rec, summary))
}

pub fn summarize(rec: &Recording) -> Result<Summary> {
    let world = world_of(rec)?;
    let def = rec.def();
    let streams = Streams::read(rec, &world);
    let mut gaps = Vec::new();
    let (episodes, mismatches) = match def {
        Some(def) => streams.recompute(def, &mut gaps),
        None => {
            gaps.push(format!(
                "its world `{}` is none of this build's ({}): its measures cannot be recomputed",
                rec.scenario().unwrap_or("?"),
                worlds::names().join(", ")
            ));
            (Vec::new(), Vec::new())
        }
    };
    streams.gaps(rec, &world, &mut gaps);
    let meta = rec.meta("session");
    let get = |k: &str| meta.and_then(|m| m.get(k)).cloned();
    Ok(Summary {
        world,
        def,
        session: get("session"),
        scenario: get("scenario"),
        seed: get("root_seed"),
        episodes,
        mismatches,
        gaps,
        ended: streams.session_end.is_some(),
    })
}

impl Summary {
    /// The task episodes' measures in the world's own type `T` (empty when
    /// the session is of another world).
    pub fn measures<T: serde::de::DeserializeOwned>(&self) -> Vec<T> {
        let Some(def) = self.def else { return Vec::new() };
        self.episodes.iter().filter_map(|p| worlds::part::decode(def.name(), def.version(), p).ok()).collect()
    }

    /// The task episodes' measures as JSON objects, one per episode.
    pub fn measures_json(&self) -> Vec<serde_json::Value> {
        let Some(def) = self.def else { return Vec::new() };
        self.episodes.iter().map(|p| def.json(PartKind::Measures, p)).collect()
    }

    pub fn is_complete(&self) -> bool {
        self.gaps.is_empty() && self.mismatches.is_empty()
    }

    /// The report `recorder summary` prints: a header, the same table the
    /// env-server prints, and any gap or mismatch.
    pub fn render(&self, rows: usize) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "world {} ({}), session {}, seed {}: {} episodes recorded",
            self.world,
            self.scenario.as_deref().unwrap_or("?"),
            self.session.as_deref().unwrap_or("?"),
            self.seed.as_deref().unwrap_or("?"),
            self.episodes.len()
        );
        if let Some(def) = self.def {
            out.push_str(&def.table(&self.episodes, rows));
        }
        if self.is_complete() {
            out.push_str("complete: every message the env-server published is in this file\n");
        }
        for g in &self.gaps {
            let _ = writeln!(out, "incomplete: {g}");
        }
        for m in &self.mismatches {
            let _ = writeln!(out, "mismatch: {m}");
        }
        out
    }
}
