//! Protocol 6 → 7, frozen: the one layout of a recording protocol 7
//! changed (commits 3381c3d and before, back to 9e1952d), and what it
//! becomes in protocol 7's bytes, for [`super::v7`] to take on from there.
//!
//! Protocol 7 (joins) added the signed notices, a stream protocol 6 never
//! wrote, and counted refused joins in the session end's statistics; the
//! counters a protocol-6 server did not keep read as zero. Every other
//! message keeps its bytes.

use super::{v7, v8};
use protocol::keys::Stream;
use serde::{Deserialize, Serialize};

/// The protocol version this module reads.
pub const VERSION: u8 = 6;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SessionEvent {
    Start(v8::SessionStart),
    End(SessionEnd),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionEnd {
    pub session: u64,
    pub reason: v8::EndReason,
    pub ticks: u64,
    pub episodes: u32,
    pub stats: Stats,
    pub published: Vec<(String, u64)>,
}

#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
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
}

/// `bytes` (protocol 6) as protocol 7 writes them (its last layout, with
/// `oversized`); `None`: not a message protocol 6 could have written.
pub fn upgrade(stream: Option<&Stream>, bytes: &[u8]) -> Option<Vec<u8>> {
    match stream? {
        Stream::Session => {
            let e = match super::decode::<SessionEvent>(VERSION, bytes)? {
                SessionEvent::Start(s) => v8::SessionEvent::Start(s),
                SessionEvent::End(e) => v8::SessionEvent::End(v8::SessionEnd {
                    session: e.session,
                    reason: e.reason,
                    ticks: e.ticks,
                    episodes: e.episodes,
                    stats: v8::Stats {
                        accepted: e.stats.accepted,
                        malformed: e.stats.malformed,
                        unauthorized: e.stats.unauthorized,
                        unknown_agent: e.stats.unknown_agent,
                        stale: e.stats.stale,
                        duplicate: e.stats.duplicate,
                        invalid_act: e.stats.invalid_act,
                        missed: e.stats.missed,
                        vacant: e.stats.vacant,
                        overflow: e.stats.overflow,
                        refused_joins: 0,
                        oversized: 0,
                    },
                    published: e.published,
                }),
            };
            Some(super::encode(v7::VERSION, &e))
        }
        Stream::Notice(_) => None,
        _ => super::same_bytes(VERSION, v7::VERSION, bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_session_end_gains_zero_refused_joins_and_the_rest_keeps_its_bytes() {
        let end = SessionEvent::End(SessionEnd {
            session: 2,
            reason: v8::EndReason::Interrupted,
            ticks: 11,
            episodes: 1,
            stats: Stats { accepted: 5, missed: 2, ..Default::default() },
            published: vec![],
        });
        let new = upgrade(Some(&Stream::Session), &super::super::encode(VERSION, &end)).expect("upgraded");
        match super::super::decode(v7::VERSION, &new) {
            Some(v8::SessionEvent::End(e)) => {
                assert_eq!((e.stats.accepted, e.stats.missed, e.stats.refused_joins, e.stats.oversized), (5, 2, 0, 0));
                assert_eq!(e.reason, v8::EndReason::Interrupted);
            }
            other => panic!("a session end: {other:?}"),
        }
        assert_eq!(upgrade(Some(&Stream::Episode), &[VERSION, 4]), Some(vec![v7::VERSION, 4]));
        assert_eq!(upgrade(Some(&Stream::Session), &[VERSION, 0xff]), None, "garbage: left alone");
    }
}
