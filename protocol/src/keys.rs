//! Every key expression of the runtime, in one place.
//!
//! A world `W` owns the key space `empathy/W/**`:
//!
//! | key                         | from → to            | payload |
//! |-----------------------------|----------------------|---------|
//! | `empathy/W/join`            | agent → server query | [`Join`](crate::Join) → [`JoinReply`](crate::JoinReply) |
//! | `empathy/W/act/<agent>`     | agent → server       | [`AgentMsg`](crate::AgentMsg) |
//! | `empathy/W/obs/<agent>`     | server → agent       | [`Observation`](crate::Observation) |
//! | `empathy/W/notice/<agent>`  | server → agent       | [`Notice`](crate::Notice), signed with the agent's secret |
//! | `empathy/W/session`         | server → all (+query)| [`SessionEvent`](crate::SessionEvent) |
//! | `empathy/W/recorder`        | recorder → server query | [`RecorderHello`](crate::RecorderHello) → [`RecorderWelcome`](crate::RecorderWelcome) |
//! | `empathy/W/roster`          | server → all         | [`RosterEvent`](crate::RosterEvent) |
//! | `empathy/W/episode`         | server → all         | [`EpisodeEvent`](crate::EpisodeEvent) |
//! | `empathy/W/truth`           | server → all         | [`Truth`](crate::Truth) |
//! | `empathy/W/shown/<slot>`    | server → all         | [`Applied`](crate::Applied) |
//! | `empathy/W/brain/<agent>`   | server → all         | [`BrainSample`](crate::BrainSample) |
//!
//! Live viewers' feed, outside the world's space so that no recorder (which
//! takes `empathy/W/**`) receives it: `empathy-view/W`, server → viewers,
//! [`ViewBatch`](crate::ViewBatch) — the messages of [`watched`]'s streams,
//! batched at most ten times a second (see `messages::view`).
//!
//! Liveliness tokens (a separate zenoh key space, seen only by liveliness
//! subscribers): `empathy/W/alive/server`, `empathy/W/alive/agent/<agent>`,
//! `empathy/W/alive/recorder/<id>`.
//!
//! Everything a recording needs is published by the env-server: in peer mode
//! peers do not forward for each other, so the recorder hears only the
//! process it is connected to (see ARCHITECTURE.md).

use crate::{AgentId, SlotName, WorldId};

/// The first segment of every key.
pub const ROOT: &str = "empathy";

/// `empathy/W/**`: everything of one world (what a recorder subscribes to).
pub fn world_space(w: &WorldId) -> String {
    format!("{ROOT}/{w}/**")
}

pub fn join(w: &WorldId) -> String {
    format!("{ROOT}/{w}/join")
}

pub fn act(w: &WorldId, agent: &AgentId) -> String {
    format!("{ROOT}/{w}/act/{agent}")
}

/// `empathy/W/act/*`: what the env-server subscribes to.
pub fn act_all(w: &WorldId) -> String {
    format!("{ROOT}/{w}/act/*")
}

pub fn obs(w: &WorldId, agent: &AgentId) -> String {
    format!("{ROOT}/{w}/obs/{agent}")
}

/// A recorder proves it is one (the world key) so that it counts as the
/// recorder a world may require.
pub fn recorder_hello(w: &WorldId) -> String {
    format!("{ROOT}/{w}/recorder")
}

pub fn notice(w: &WorldId, agent: &AgentId) -> String {
    format!("{ROOT}/{w}/notice/{agent}")
}

pub fn session(w: &WorldId) -> String {
    format!("{ROOT}/{w}/session")
}

pub fn roster(w: &WorldId) -> String {
    format!("{ROOT}/{w}/roster")
}

pub fn episode(w: &WorldId) -> String {
    format!("{ROOT}/{w}/episode")
}

pub fn truth(w: &WorldId) -> String {
    format!("{ROOT}/{w}/truth")
}

pub fn shown(w: &WorldId, slot: &SlotName) -> String {
    format!("{ROOT}/{w}/shown/{slot}")
}

pub fn brain(w: &WorldId, agent: &AgentId) -> String {
    format!("{ROOT}/{w}/brain/{agent}")
}

/// `empathy/W/shown/*`: every slot's applied actions.
pub fn shown_all(w: &WorldId) -> String {
    format!("{ROOT}/{w}/shown/*")
}

/// `empathy/W/brain/*`: every agent's telemetry.
pub fn brain_all(w: &WorldId) -> String {
    format!("{ROOT}/{w}/brain/*")
}

/// `empathy-view/W`: the batched feed of [`watched`]'s streams for live
/// viewers.
pub fn view(w: &WorldId) -> String {
    format!("{ROOT}-view/{w}")
}

/// The streams a live view (`recorder watch`) shows, and nothing more: not
/// the observations, which are most of a world's traffic (one per agent
/// per tick). The env-server batches these onto [`view`].
pub fn watched(s: &Stream) -> bool {
    matches!(
        s,
        Stream::Session | Stream::Roster | Stream::Episode | Stream::Truth | Stream::Shown(_) | Stream::Brain(_)
    )
}

pub fn alive_server(w: &WorldId) -> String {
    format!("{ROOT}/{w}/alive/server")
}

pub fn alive_agent(w: &WorldId, agent: &AgentId) -> String {
    format!("{ROOT}/{w}/alive/agent/{agent}")
}

pub fn alive_agents(w: &WorldId) -> String {
    format!("{ROOT}/{w}/alive/agent/*")
}

pub fn alive_recorder(w: &WorldId, id: &str) -> String {
    format!("{ROOT}/{w}/alive/recorder/{id}")
}

pub fn alive_recorders(w: &WorldId) -> String {
    format!("{ROOT}/{w}/alive/recorder/*")
}

/// A key of a world's space, classified.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Stream {
    Join,
    Act(AgentId),
    Obs(AgentId),
    Notice(AgentId),
    Session,
    Roster,
    Episode,
    Truth,
    Shown(SlotName),
    Brain(AgentId),
}

impl Stream {
    /// The key of this stream in world `w`.
    pub fn key(&self, w: &WorldId) -> String {
        match self {
            Stream::Join => join(w),
            Stream::Act(a) => act(w, a),
            Stream::Obs(a) => obs(w, a),
            Stream::Notice(a) => notice(w, a),
            Stream::Session => session(w),
            Stream::Roster => roster(w),
            Stream::Episode => episode(w),
            Stream::Truth => truth(w),
            Stream::Shown(s) => shown(w, s),
            Stream::Brain(a) => brain(w, a),
        }
    }

    /// The name of the message type on this stream, for recordings.
    pub fn message_type(&self) -> &'static str {
        match self {
            Stream::Join => "Join",
            Stream::Act(_) => "AgentMsg",
            Stream::Obs(_) => "Observation",
            Stream::Notice(_) => "Notice",
            Stream::Session => "SessionEvent",
            Stream::Roster => "RosterEvent",
            Stream::Episode => "EpisodeEvent",
            Stream::Truth => "Truth",
            Stream::Shown(_) => "Applied",
            Stream::Brain(_) => "BrainSample",
        }
    }
}

/// Classifies `key` as a stream of world `w`, or `None` when it is not one
/// of this world's keys.
pub fn parse(w: &WorldId, key: &str) -> Option<Stream> {
    let rest = key.strip_prefix(ROOT)?.strip_prefix('/')?;
    let rest = rest.strip_prefix(w.as_str())?.strip_prefix('/')?;
    let mut parts = rest.split('/');
    let first = parts.next()?;
    let second = parts.next();
    if parts.next().is_some() {
        return None;
    }
    Some(match (first, second) {
        ("join", None) => Stream::Join,
        ("session", None) => Stream::Session,
        ("roster", None) => Stream::Roster,
        ("episode", None) => Stream::Episode,
        ("truth", None) => Stream::Truth,
        ("act", Some(a)) => Stream::Act(AgentId::new(a).ok()?),
        ("obs", Some(a)) => Stream::Obs(AgentId::new(a).ok()?),
        ("notice", Some(a)) => Stream::Notice(AgentId::new(a).ok()?),
        ("shown", Some(s)) => Stream::Shown(SlotName::new(s).ok()?),
        ("brain", Some(a)) => Stream::Brain(AgentId::new(a).ok()?),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_streams() -> Vec<Stream> {
        let a = AgentId::new("a1").expect("id");
        let s = SlotName::new("helper").expect("id");
        vec![
            Stream::Join,
            Stream::Act(a.clone()),
            Stream::Obs(a.clone()),
            Stream::Notice(a.clone()),
            Stream::Session,
            Stream::Roster,
            Stream::Episode,
            Stream::Truth,
            Stream::Shown(s),
            Stream::Brain(a),
        ]
    }

    #[test]
    fn every_stream_round_trips_through_its_key() {
        let w = WorldId::new("demo").expect("id");
        for s in all_streams() {
            assert_eq!(parse(&w, &s.key(&w)), Some(s.clone()), "{s:?}");
        }
    }

    #[test]
    fn planes_never_overlap() {
        // Each key belongs to exactly one stream, and streams of different
        // kinds never share a key (the second segment tells them apart).
        let w = WorldId::new("demo").expect("id");
        let keys: Vec<String> = all_streams().iter().map(|s| s.key(&w)).collect();
        let mut unique = keys.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), keys.len());
        let second: Vec<&str> = keys.iter().map(|k| k.split('/').nth(2).unwrap_or("")).collect();
        let mut kinds = second.clone();
        kinds.sort();
        kinds.dedup();
        assert_eq!(kinds.len(), second.len());
        // Liveliness tokens live under `alive`, which no data stream uses.
        assert!(!second.contains(&"alive"));
        assert!(parse(&w, &alive_server(&w)).is_none());
    }

    #[test]
    fn foreign_keys_are_not_parsed() {
        let w = WorldId::new("demo").expect("id");
        let other = WorldId::new("demo2").expect("id");
        assert_eq!(parse(&w, &truth(&other)), None);
        assert_eq!(parse(&w, "empathy/demo/obs/a/b"), None);
        assert_eq!(parse(&w, "empathy/demo/obs/*"), None);
        assert_eq!(parse(&w, "other/demo/truth"), None);
        assert_eq!(parse(&w, "empathy/demo/nope"), None);
    }

    #[test]
    fn wildcards_cover_their_streams() {
        let w = WorldId::new("demo").expect("id");
        let a = AgentId::new("a1").expect("id");
        assert_eq!(act_all(&w).trim_end_matches('*'), act(&w, &a).trim_end_matches("a1"));
        assert_eq!(alive_agents(&w).trim_end_matches('*'), alive_agent(&w, &a).trim_end_matches("a1"));
        assert!(truth(&w).starts_with(world_space(&w).trim_end_matches("**")));
        // Recorders take the world's space; the viewers' feed is outside it.
        assert!(!view(&w).starts_with(world_space(&w).trim_end_matches("**")));
        assert!(parse(&w, &view(&w)).is_none());
    }
}
