//! What the zenoh callbacks let into the env-server's loop. An action is
//! admitted only if it is small enough, decodes, is for an agent holding a
//! slot, carries that agent's signature, and its sender has room in its own
//! queue. Everything else is counted and dropped on zenoh's thread, before
//! it takes memory or a place in line: a flood from one sender (forged,
//! oversized, or its own surplus) cannot push out another agent's actions.
//! The engine still decides everything (it checks signatures again, ticks,
//! duplicates); this only keeps what cannot be genuine out of the queue.

use protocol::auth::{verify, Secret};
use protocol::limits::{ACTIONS_PER_AGENT, MAX_ACTION_BYTES};
use protocol::{decode, AgentId, AgentMsg, Stats, WorldId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, RwLock};

/// One holder as the callbacks see it.
#[derive(Debug)]
struct Holder {
    secret: Secret,
    queued: Arc<AtomicUsize>,
}

/// An admitted action; drop it (or call [`Admitted::done`]) once handled,
/// which frees its place in its sender's queue.
#[derive(Debug)]
pub struct Admitted {
    pub agent: AgentId,
    pub bytes: Vec<u8>,
    /// The engine's `holders_version` the signature was checked against.
    pub holders_version: u64,
    queued: Arc<AtomicUsize>,
}

impl Drop for Admitted {
    fn drop(&mut self) {
        self.queued.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The admission check, shared by the callbacks and the loop.
#[derive(Debug)]
pub struct Admission {
    world: WorldId,
    holders: RwLock<(u64, HashMap<AgentId, Holder>)>,
    oversized: AtomicU64,
    malformed: AtomicU64,
    unknown_agent: AtomicU64,
    unauthorized: AtomicU64,
    overflow: AtomicU64,
    /// Joins, queries and liveliness changes dropped: the control queue was
    /// full (a join flood). Not actions, so not in the stats' `overflow`.
    control_overflow: AtomicU64,
}

impl Admission {
    pub fn new(world: WorldId) -> Arc<Admission> {
        Arc::new(Admission {
            world,
            holders: RwLock::new((u64::MAX, HashMap::new())),
            oversized: AtomicU64::new(0),
            malformed: AtomicU64::new(0),
            unknown_agent: AtomicU64::new(0),
            unauthorized: AtomicU64::new(0),
            overflow: AtomicU64::new(0),
            control_overflow: AtomicU64::new(0),
        })
    }

    /// Takes the engine's holders when they changed (`version`).
    pub fn update(&self, version: u64, holders: impl FnOnce() -> Vec<(AgentId, Secret)>) {
        let Ok(mut h) = self.holders.write() else { return };
        if h.0 == version {
            return;
        }
        let old = std::mem::take(&mut h.1);
        h.1 = holders()
            .into_iter()
            .map(|(a, secret)| {
                // A holder that stays keeps its queue count.
                let queued = old
                    .get(&a)
                    .filter(|o| o.secret == secret)
                    .map_or_else(|| Arc::new(AtomicUsize::new(0)), |o| o.queued.clone());
                (a, Holder { secret, queued })
            })
            .collect();
        h.0 = version;
    }

    /// Whether the payload on `agent`'s act key goes in.
    pub fn action(&self, agent: AgentId, payload: &[u8]) -> Option<Admitted> {
        if payload.len() > MAX_ACTION_BYTES {
            self.oversized.fetch_add(1, Ordering::Relaxed);
            return None;
        }
        let Ok(h) = self.holders.read() else { return None };
        let Some(holder) = h.1.get(&agent) else {
            self.unknown_agent.fetch_add(1, Ordering::Relaxed);
            return None;
        };
        let Ok(msg) = decode::<AgentMsg>(payload) else {
            self.malformed.fetch_add(1, Ordering::Relaxed);
            return None;
        };
        let mut buf = Vec::with_capacity(payload.len());
        if !verify(&holder.secret, &self.world, &agent, &msg, &mut buf) {
            self.unauthorized.fetch_add(1, Ordering::Relaxed);
            return None;
        }
        if holder.queued.fetch_add(1, Ordering::Relaxed) >= ACTIONS_PER_AGENT {
            holder.queued.fetch_sub(1, Ordering::Relaxed);
            self.overflow.fetch_add(1, Ordering::Relaxed);
            return None;
        }
        Some(Admitted { agent, bytes: payload.to_vec(), holders_version: h.0, queued: holder.queued.clone() })
    }

    /// A payload past its key's limit (a join, checked by the loop).
    pub fn note_oversized(&self) {
        self.oversized.fetch_add(1, Ordering::Relaxed);
    }

    /// A full queue of actions dropped one.
    pub fn note_overflow(&self) {
        self.overflow.fetch_add(1, Ordering::Relaxed);
    }

    /// The full control queue dropped a join, a query or a liveliness change.
    pub fn note_control_overflow(&self) {
        self.control_overflow.fetch_add(1, Ordering::Relaxed);
    }

    /// The control queue's drops so far (a running total).
    pub fn control_overflow(&self) -> u64 {
        self.control_overflow.load(Ordering::Relaxed)
    }

    /// What was refused since the last call, for the engine's stats.
    pub fn take_rejects(&self) -> Stats {
        Stats {
            oversized: self.oversized.swap(0, Ordering::Relaxed),
            malformed: self.malformed.swap(0, Ordering::Relaxed),
            unknown_agent: self.unknown_agent.swap(0, Ordering::Relaxed),
            unauthorized: self.unauthorized.swap(0, Ordering::Relaxed),
            overflow: self.overflow.swap(0, Ordering::Relaxed),
            ..Stats::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::auth::sign;
    use protocol::{encode, Act, ActionBody, AgentBody, Emotion};

    fn setup() -> (Arc<Admission>, AgentId, Secret) {
        let a = Admission::new(WorldId::new("w").expect("id"));
        let (agent, secret) = (AgentId::new("wanderer").expect("id"), Secret([5; 32]));
        let (ag, se) = (agent.clone(), secret.clone());
        a.update(1, move || vec![(ag, se)]);
        (a, agent, secret)
    }

    fn action(secret: &Secret, agent: &AgentId, tick: u64) -> Vec<u8> {
        let body = AgentBody::Action(ActionBody { tick, act: Act::UP, shown: Emotion::Neutral, telemetry: vec![] });
        encode(&sign(secret, &WorldId::new("w").expect("id"), agent, body, &mut Vec::new()))
    }

    #[test]
    fn only_small_decodable_signed_actions_of_holders_go_in() {
        let (a, agent, secret) = setup();
        assert!(a.action(agent.clone(), &action(&secret, &agent, 0)).is_some());
        assert!(a.action(agent.clone(), &vec![protocol::PROTOCOL_VERSION; MAX_ACTION_BYTES + 1]).is_none());
        assert!(a.action(agent.clone(), b"\x07garbage").is_none());
        assert!(a.action(agent.clone(), &action(&Secret([6; 32]), &agent, 0)).is_none(), "forged");
        let stranger = AgentId::new("stranger").expect("id");
        assert!(a.action(stranger.clone(), &action(&secret, &stranger, 0)).is_none());
        let r = a.take_rejects();
        assert_eq!((r.oversized, r.malformed, r.unauthorized, r.unknown_agent), (1, 1, 1, 1));
        assert_eq!(a.take_rejects(), Stats::default(), "taken");
    }

    #[test]
    fn a_sender_past_its_queue_loses_only_its_own_surplus() {
        let (a, agent, secret) = setup();
        let other = AgentId::new("helper").expect("id");
        let other_secret = Secret([7; 32]);
        let (ag, se, ot, os) = (agent.clone(), secret.clone(), other.clone(), other_secret.clone());
        a.update(2, move || vec![(ag, se), (ot, os)]);
        let held: Vec<Admitted> = (0..ACTIONS_PER_AGENT as u64 + 10)
            .filter_map(|t| a.action(agent.clone(), &action(&secret, &agent, t)))
            .collect();
        assert_eq!(held.len(), ACTIONS_PER_AGENT);
        assert_eq!(a.take_rejects().overflow, 10);
        // The other agent still gets in.
        assert!(a.action(other.clone(), &action(&other_secret, &other, 0)).is_some());
        // Handling frees places.
        drop(held);
        assert!(a.action(agent.clone(), &action(&secret, &agent, 99)).is_some());
    }
}
