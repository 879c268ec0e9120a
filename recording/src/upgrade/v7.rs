//! Protocol 7 → 8, frozen: the messages of protocol 7 (commits 8331bea to
//! 6a63da0) whose bytes protocol 8 changed, and what each becomes in
//! protocol 8's bytes, for [`super::v8`] to take on from there.
//!
//! Protocol 8 (resonance) appended variants to the shared enums, which
//! leaves every earlier variant's bytes as they were, and changed two
//! layouts a recording holds:
//! - every agent's truth gained its arm (`None` before resonance);
//! - nothing else: the session end's `oversized` count arrived inside
//!   protocol 7 (commit 66e71a6, eight minutes after the bump, without one
//!   of its own), so a protocol-7 session end is read with it, and without
//!   it (zero) when that is what the bytes hold.

use super::v8;
use protocol::keys::Stream;
use protocol::{Cell, Emotion};
use serde::{Deserialize, Serialize};

/// The protocol version this module reads.
pub const VERSION: u8 = 7;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    pub tick: u64,
    pub episode: u32,
    pub step: u32,
    pub phase: v8::Phase,
    pub agents: Vec<AgentTruth>,
    pub events: Vec<v8::WorldEvent>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentTruth {
    pub slot: u8,
    pub pos: Cell,
    pub felt: Emotion,
    pub hurt: bool,
    pub reward: f32,
}

/// A session event of protocol 7's first eight minutes (no `oversized`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum EarlySessionEvent {
    Start(v8::SessionStart),
    End(EarlySessionEnd),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EarlySessionEnd {
    pub session: u64,
    pub reason: v8::EndReason,
    pub ticks: u64,
    pub episodes: u32,
    pub stats: EarlyStats,
    pub published: Vec<(String, u64)>,
}

#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EarlyStats {
    pub accepted: u64,
    pub malformed: u64,
    pub unauthorized: u64,
    pub unknown_agent: u64,
    pub stale: u64,
    pub duplicate: u64,
    pub invalid_act: u64,
    pub missed: u64,
    pub vacant: u64,
    pub overflow: u64,
    pub refused_joins: u64,
}

impl From<EarlyStats> for v8::Stats {
    fn from(s: EarlyStats) -> Self {
        v8::Stats {
            accepted: s.accepted,
            malformed: s.malformed,
            unauthorized: s.unauthorized,
            unknown_agent: s.unknown_agent,
            stale: s.stale,
            duplicate: s.duplicate,
            invalid_act: s.invalid_act,
            missed: s.missed,
            vacant: s.vacant,
            overflow: s.overflow,
            refused_joins: s.refused_joins,
            oversized: 0,
        }
    }
}

/// `bytes` (protocol 7) as protocol 8 writes them; `None`: not a message
/// protocol 7 could have written.
pub fn upgrade(stream: Option<&Stream>, bytes: &[u8]) -> Option<Vec<u8>> {
    match stream? {
        Stream::Truth => {
            let t: Truth = super::decode(VERSION, bytes)?;
            Some(super::encode(
                v8::VERSION,
                &v8::Truth {
                    tick: t.tick,
                    episode: t.episode,
                    step: t.step,
                    phase: t.phase,
                    agents: t
                        .agents
                        .into_iter()
                        .map(|a| v8::AgentTruth {
                            slot: a.slot,
                            pos: a.pos,
                            felt: a.felt,
                            hurt: a.hurt,
                            reward: a.reward,
                            arm: None,
                        })
                        .collect(),
                    events: t.events,
                },
            ))
        }
        Stream::Session => {
            if let Some(e) = super::decode::<v8::SessionEvent>(VERSION, bytes) {
                return Some(super::encode(v8::VERSION, &e));
            }
            let e = match super::decode::<EarlySessionEvent>(VERSION, bytes)? {
                EarlySessionEvent::Start(s) => v8::SessionEvent::Start(s),
                EarlySessionEvent::End(e) => v8::SessionEvent::End(v8::SessionEnd {
                    session: e.session,
                    reason: e.reason,
                    ticks: e.ticks,
                    episodes: e.episodes,
                    stats: e.stats.into(),
                    published: e.published,
                }),
            };
            Some(super::encode(v8::VERSION, &e))
        }
        _ => super::same_bytes(VERSION, v8::VERSION, bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_truth_gains_no_arm_and_an_early_session_end_no_oversized_payloads() {
        let t = Truth {
            tick: 3,
            episode: 1,
            step: 2,
            phase: v8::Phase::Task,
            agents: vec![AgentTruth {
                slot: 0,
                pos: Cell::new(1, 2),
                felt: Emotion::Negative,
                hurt: true,
                reward: -1.0,
            }],
            events: vec![v8::WorldEvent::Trapped { slot: 0 }],
        };
        let new = upgrade(Some(&Stream::Truth), &super::super::encode(VERSION, &t)).expect("upgraded");
        let v8t: v8::Truth = super::super::decode(v8::VERSION, &new).expect("protocol 8");
        assert_eq!(v8t.agents[0].arm, None);
        assert_eq!((v8t.agents[0].pos, v8t.events.clone()), (Cell::new(1, 2), t.events));

        let early = EarlySessionEvent::End(EarlySessionEnd {
            session: 9,
            reason: v8::EndReason::Completed,
            ticks: 40,
            episodes: 2,
            stats: EarlyStats { accepted: 7, refused_joins: 1, ..Default::default() },
            published: vec![("k".into(), 3)],
        });
        let new = upgrade(Some(&Stream::Session), &super::super::encode(VERSION, &early)).expect("upgraded");
        match super::super::decode(v8::VERSION, &new) {
            Some(v8::SessionEvent::End(e)) => {
                assert_eq!((e.stats.accepted, e.stats.refused_joins, e.stats.oversized), (7, 1, 0));
                assert_eq!(e.published, vec![("k".to_string(), 3)]);
            }
            other => panic!("a session end: {other:?}"),
        }
        assert_eq!(upgrade(Some(&Stream::Roster), &[VERSION, 1, 2]), Some(vec![v8::VERSION, 1, 2]));
        assert_eq!(upgrade(Some(&Stream::Truth), &[VERSION, 0xff]), None, "garbage: left alone");
        assert_eq!(upgrade(Some(&Stream::Roster), &[6, 1]), None, "not protocol 7: left alone");
    }
}
