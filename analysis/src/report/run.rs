//! One recording, read into what the reports need.

use protocol::keys::{self, Stream};
use protocol::{decode, AgentSpec, BrainSample, EpisodeEvent, Phase, SessionEvent, SessionStart, WorldId};
use recorder::error::{Error, Result};
use recording::reader::Recording;
use std::path::{Path, PathBuf};
use worlds::rescue::measures::RescueMetrics;
use worlds::rescue::{HELPER, WANDERER};

/// One tick of one agent's brain telemetry.
#[derive(Debug, Clone)]
pub struct Sample {
    pub tick: u64,
    /// The task episode it belongs to (`None`: self-experience).
    pub episode: Option<u32>,
    pub values: Vec<f32>,
}

#[derive(Debug, Clone)]
pub struct RunData {
    pub path: PathBuf,
    pub world: WorldId,
    pub start: SessionStart,
    pub episodes: Vec<RescueMetrics>,
    /// Gaps the summary found (an incomplete recording is reported, not
    /// silently used).
    pub gaps: Vec<String>,
    /// The helper's kind and its telemetry.
    pub helper: Option<AgentSpec>,
    /// The wanderer's kind.
    pub wanderer: Option<AgentSpec>,
    pub names: Vec<String>,
    pub samples: Vec<Sample>,
}

impl RunData {
    pub fn read(path: &Path) -> Result<RunData> {
        let (rec, summary) = recorder::summary::read(path)?;
        let world = summary.world.clone();
        let start = session_start(&rec, &world, path)?;
        let helper_slot = start.slots.iter().find(|s| s.role == HELPER);
        let wanderer = start
            .slots
            .iter()
            .find(|s| s.role == WANDERER)
            .map(|s| s.holder.as_ref().map_or(s.spec.clone(), |h| h.spec.clone()));
        let holding = helper_slot.and_then(|s| s.holder.clone());
        let (helper, names, agent) = match holding {
            Some(h) => (Some(h.spec), h.telemetry, Some(h.agent)),
            None => (None, Vec::new(), None),
        };
        let samples = agent.map(|a| samples_of(&rec, &world, &a)).unwrap_or_default();
        Ok(RunData {
            path: path.to_path_buf(),
            world,
            start,
            episodes: summary.measures(),
            gaps: summary.gaps.into_iter().chain(summary.mismatches).collect(),
            helper,
            wanderer,
            names,
            samples,
        })
    }

    /// The helper's configured empathy level (`None`: not an empathic kind).
    pub fn level(&self) -> Option<f32> {
        match &self.helper {
            Some(AgentSpec::Empathic { empathy, .. }) => Some(*empathy),
            _ => None,
        }
    }

    /// The column of a telemetry value.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// The session start a recording holds (a session without one is not
/// read as one).
pub fn session_start(rec: &Recording, world: &WorldId, path: &Path) -> Result<SessionStart> {
    // A start this build cannot decode (a spec setting a parameter it does
    // not know, from a newer build) is named, not reported as missing.
    let mut undecoded = None;
    for m in rec.topic(&keys::session(world)) {
        match decode::<SessionEvent>(&m.data) {
            Ok(SessionEvent::Start(s)) => return Ok(s),
            Ok(_) => {}
            Err(e) => undecoded = Some(e),
        }
    }
    let reason = match undecoded {
        Some(e) => format!("its session start does not decode: {e}"),
        None => "no session start".to_string(),
    };
    Err(Error::NotASession { path: path.to_path_buf(), reason })
}

/// One agent's brain telemetry, in tick order, each sample placed in its
/// task episode.
pub fn samples_of(rec: &Recording, world: &WorldId, agent: &protocol::AgentId) -> Vec<Sample> {
    // Task episodes by first tick, to place each sample.
    let mut starts: Vec<(u64, u32)> = rec
        .topic(&keys::episode(world))
        .filter_map(|m| match decode::<EpisodeEvent>(&m.data) {
            Ok(EpisodeEvent::Start(s)) if s.phase == Phase::Task => Some((s.first_tick, s.episode)),
            _ => None,
        })
        .collect();
    starts.sort_unstable();
    let first_task = starts.first().map_or(u64::MAX, |s| s.0);
    let mut samples = Vec::new();
    let key = Stream::Brain(agent.clone()).key(world);
    for m in rec.topic(&key) {
        let Ok(s) = decode::<BrainSample>(&m.data) else { continue };
        let episode = if s.tick < first_task {
            None
        } else {
            let i = starts.partition_point(|(t, _)| *t <= s.tick);
            starts.get(i.wrapping_sub(1)).map(|(_, e)| *e)
        };
        samples.push(Sample { tick: s.tick, episode, values: s.values });
    }
    samples.sort_by_key(|s| s.tick);
    samples
}
