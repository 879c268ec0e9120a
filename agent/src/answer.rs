//! Answering an observation: checked as the env-server's for this join,
//! decided by the brain, signed. Synchronous and apart from the session
//! loop, so the same code runs in the loop or inside zenoh's own callback
//! (see `Link::play`: a brain that never blocks answers there, one thread
//! wake a tick fewer).

use brain::Brain;
use protocol::auth::{sign, Secret};
use protocol::{decode, encode, AgentBody, AgentId, Observation, WorldId};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

/// The brain, shared by the session loop and zenoh's callback (one of them
/// at a time holds it; across joins and for the final checkpoint it is the
/// same brain).
pub(crate) type SharedBrain = Arc<Mutex<Box<dyn Brain>>>;

/// Locks the brain. A panic inside it (poisoning the lock) has already
/// ended the run's thread; what is left of it is still the one to save.
pub(crate) fn lock(brain: &SharedBrain) -> MutexGuard<'_, Box<dyn Brain>> {
    brain.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A join's [`Answerer`] as zenoh's callback holds it: the callback answers
/// and publishes under its lock, so [`Turn::close`] (when the agent says
/// `Leave`) waits for an answer in progress, put included, and every later
/// observation goes unanswered. Without it an action could follow the
/// `Leave` onto the wire.
#[derive(Debug)]
pub(crate) struct Turn(Mutex<Option<Answerer>>);

impl Turn {
    pub(crate) fn new(answerer: Answerer) -> Turn {
        Turn(Mutex::new(Some(answerer)))
    }

    /// Runs `f` on the answerer, unless the turn is closed.
    pub(crate) fn with<R>(&self, f: impl FnOnce(&mut Answerer) -> R) -> Option<R> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).as_mut().map(f)
    }

    /// Ends the turn once an answer in progress is done.
    pub(crate) fn close(&self) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = None;
    }
}

/// One join's answering state: its secret, the last genuine observation's
/// number, what it dropped.
#[derive(Debug)]
pub(crate) struct Answerer {
    world: WorldId,
    agent: AgentId,
    secret: Secret,
    /// The sequence number of the last genuine observation of this join.
    last_seq: Option<u64>,
    forged: u64,
    replayed: u64,
    buf: Vec<u8>,
    telemetry: Vec<f32>,
}

impl Answerer {
    pub(crate) fn new(world: WorldId, agent: AgentId, secret: Secret) -> Answerer {
        Answerer {
            world,
            agent,
            secret,
            last_seq: None,
            forged: 0,
            replayed: 0,
            buf: Vec::with_capacity(256),
            telemetry: Vec::new(),
        }
    }

    /// The signed action to publish for sample `s`, if it is a genuine new
    /// observation that asks for one (an episode's end is told to the
    /// brain, and needs no answer).
    pub(crate) fn answer(&mut self, mind: &SharedBrain, s: &zenoh::sample::Sample) -> Option<Vec<u8>> {
        let payload = s.payload().to_bytes();
        let att = s.attachment().map(|a| a.to_bytes().into_owned()).unwrap_or_default();
        self.answer_bytes(lock(mind).as_mut(), s.key_expr().as_str(), &payload, &att)
    }

    fn answer_bytes(&mut self, mind: &mut dyn Brain, key: &str, payload: &[u8], att: &[u8]) -> Option<Vec<u8>> {
        // The env-server tags what it tells this agent with the agent's
        // secret (the attachment's last tag), over a sequence number that
        // only grows: anything else on this key is a forgery from another
        // peer, or a replay of what it said before.
        let seq = protocol::auth::read_attachment(att).and_then(|t| {
            let tag = t.agent?;
            protocol::auth::verify_publication(&self.secret.0, key, t.seq, payload, tag).then_some(t.seq)
        });
        let Some(seq) = seq else {
            self.forged += 1;
            let total = self.forged;
            if total <= 5 || total.is_multiple_of(100) {
                tracing::warn!(event = "forged_observation", total, "dropped an observation not tagged for this agent");
            }
            return None;
        };
        if self.last_seq.is_some_and(|last| seq <= last) {
            self.replayed += 1;
            let total = self.replayed;
            if total <= 5 || total.is_multiple_of(100) {
                tracing::warn!(event = "replayed_observation", total, "dropped a replayed observation");
            }
            return None;
        }
        self.last_seq = Some(seq);
        let obs: Observation = match decode(payload) {
            Ok(o) => o,
            Err(e) => {
                tracing::warn!(event = "malformed_observation", "dropped a malformed observation: {e}");
                return None;
            }
        };
        if obs.done {
            mind.end_episode(&obs);
            return None;
        }
        let d = mind.act(&obs);
        self.telemetry.clear();
        mind.telemetry(&mut self.telemetry);
        let body = AgentBody::Action(protocol::ActionBody {
            tick: obs.tick,
            act: d.act,
            shown: d.shown,
            telemetry: self.telemetry.clone(),
        });
        Some(encode(&sign(&self.secret, &self.world, &self.agent, body, &mut self.buf)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::Duration;

    fn answerer() -> Answerer {
        Answerer::new(WorldId::new("w").expect("an id"), AgentId::new("a").expect("an id"), Secret([7; 32]))
    }

    #[test]
    fn a_closed_turn_waits_for_the_answer_in_progress_then_answers_nothing() {
        let turn = Arc::new(Turn::new(answerer()));
        let (started_tx, started) = std::sync::mpsc::channel();
        let put = Arc::new(AtomicBool::new(false));
        let callback = {
            let (turn, put) = (turn.clone(), put.clone());
            std::thread::spawn(move || {
                turn.with(|_| {
                    started_tx.send(()).expect("the test waits");
                    // An answer being published while the agent says Leave.
                    std::thread::sleep(Duration::from_millis(200));
                    put.store(true, Ordering::SeqCst);
                })
            })
        };
        started.recv().expect("the answer started");
        turn.close();
        assert!(put.load(Ordering::SeqCst), "close returned before the answer in progress was put");
        assert!(callback.join().expect("no panic").is_some());
        assert!(turn.with(|_| ()).is_none(), "a closed turn still answered");
    }
}
