//! Asking to join a world: the request, reading every answer, and which
//! answers are believed.
//!
//! Anyone on the network can declare a queryable on a world's join key and
//! answer, so an answer counts only as far as it is proven: with the world
//! key (the file the env-server writes, read again at every attempt), a
//! Welcome must carry the env-server's proof for this very join and a
//! refusal the reply's tag (`auth::reply_tag`); anything else is dropped
//! and counted. With no key to check, the first Welcome is taken and a
//! refusal ends the run only once it has been repeated for
//! [`UNPROVEN_REFUSAL_PATIENCE`] with no Welcome in between, so a peer that
//! refuses every join before the env-server is up does not end an agent
//! started first.

use crate::{AgentConfig, AgentError, Exit, Result};
use protocol::join_chain::JoinChain;
use protocol::keys;
use protocol::{decode, encode, JoinReply, Refusal, RefusalReason, Welcome, SOFTWARE_VERSION};
use std::time::{Duration, Instant};

/// How long a join waits for every answer to arrive.
const JOIN_ANSWER_WAIT: Duration = Duration::from_secs(3);

/// How long a join refused because a live process holds this id's slot
/// asks again: the old process's token is gone within a second of its end.
const HOLDER_ALIVE_PATIENCE: Duration = Duration::from_secs(5);

/// How long refusals nobody proved are asked past, with no world key to
/// check them (a remote agent without the key file): a real env-server
/// says the same again, and the run ends; a false queryable answering
/// before the env-server is up is outlasted.
const UNPROVEN_REFUSAL_PATIENCE: Duration = Duration::from_secs(10);

/// A join request of this agent, its nonce the next link of the process's
/// chain (so the env-server knows a rejoin of the slot it holds), with the
/// operator's authority when it replaces.
fn join_request(cfg: &AgentConfig, key: Option<&protocol::auth::WorldKey>, nonce: [u8; 16]) -> protocol::Join {
    // A fresh authority for every attempt: each is good for one join.
    let authority = key.filter(|_| cfg.replace).map(|k| {
        let slot = cfg.slot.as_ref().map_or("", |s| s.as_str());
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis());
        protocol::auth::authorize(k, &cfg.world, &cfg.agent, slot, now as u64)
    });
    protocol::Join {
        agent: cfg.agent.clone(),
        slot: cfg.slot.clone(),
        spec: cfg.spec.clone(),
        replace: cfg.replace,
        authority,
        software: SOFTWARE_VERSION.to_string(),
        nonce,
    }
}

/// The world key as it is now: read again at every attempt from its file
/// (the one given, else this user's default for the world), so the fresh
/// key of a restarted env-server is the one its Welcome is checked
/// against and its authority made with; the key read at the start if the
/// file is gone.
fn current_key(cfg: &AgentConfig) -> Option<protocol::auth::WorldKey> {
    let path = cfg.world_key_file.clone().unwrap_or_else(|| protocol::world_key::default_path(&cfg.world));
    protocol::world_key::read(&path).ok().or_else(|| cfg.world_key.clone())
}

/// What stops the asking: a refusal, or a reply this agent cannot read
/// (another protocol version).
#[derive(Debug, Clone)]
enum Answer {
    Refused(Refusal),
    Unreadable(String),
}

impl Answer {
    fn describe(&self) -> String {
        match self {
            Answer::Refused(r) => format!("{:?}: {}", r.reason, r.detail),
            Answer::Unreadable(why) => why.clone(),
        }
    }
}

/// Every answer one join request got: a believed Welcome ends the reading;
/// otherwise the first proven answer and the first unproven one are kept.
#[derive(Default)]
struct Answers {
    welcome: Option<Welcome>,
    /// Proven with the world key.
    proven: Option<Answer>,
    /// With no key to check it.
    unchecked: Option<Answer>,
    /// Failed the world key's check: somebody else's answer, dropped.
    forged: Option<Answer>,
}

/// Reads the answers to one join.
async fn read_answers(
    replies: &zenoh::handlers::FifoChannelHandler<zenoh::query::Reply>,
    key: Option<&protocol::auth::WorldKey>,
    nonce: &[u8; 16],
) -> Answers {
    // Every answer is read before a refusal is acted on: another queryable
    // may refuse (or welcome) falsely first.
    let mut answers = Answers::default();
    while let Ok(reply) = replies.recv_async().await {
        let Ok(sample) = reply.result() else { continue };
        let bytes = sample.payload().to_bytes();
        let tag = sample.attachment().map(|a| a.to_bytes().to_vec()).unwrap_or_default();
        let answer = match decode::<JoinReply>(&bytes) {
            Ok(JoinReply::Welcome(w)) => {
                if key.is_none_or(|k| protocol::auth::verify_welcome(k, nonce, &w)) {
                    answers.welcome = Some(*w);
                    return answers;
                }
                tracing::warn!(event = "forged_welcome", "dropped a Welcome without the env-server's proof");
                continue;
            }
            Ok(JoinReply::Refused(r)) => Answer::Refused(r),
            Err(e) => Answer::Unreadable(match protocol::codec::peek_version(&bytes) {
                Some(v) if v != protocol::PROTOCOL_VERSION => {
                    format!("the env-server speaks protocol v{v}, this agent v{}", protocol::PROTOCOL_VERSION)
                }
                _ => format!("unreadable reply to the join: {e}"),
            }),
        };
        let slot = match key {
            None => &mut answers.unchecked,
            Some(k) if protocol::auth::verify_reply(k, nonce, &bytes, &tag) => &mut answers.proven,
            Some(_) => {
                tracing::warn!(
                    event = "forged_refusal",
                    "dropped an answer to the join without the env-server's proof: {}",
                    answer.describe()
                );
                &mut answers.forged
            }
        };
        slot.get_or_insert(answer);
    }
    answers
}

/// Asks to join until a server answers. `Ok(Err(exit))` ends the run.
pub(crate) async fn join(
    session: &zenoh::Session,
    cfg: &AgentConfig,
    chain: &mut JoinChain,
) -> Result<std::result::Result<Welcome, Exit>> {
    let give_up = Instant::now() + cfg.wait;
    let mut next_note = Instant::now() + Duration::from_secs(2);
    // A restart may ask before the server has seen the old process go:
    // it is refused as `HolderAlive` until then, so it asks again a while.
    let mut holder_alive_until: Option<Instant> = None;
    let mut unchecked_until: Option<Instant> = None;
    // The last answer not believed, named if the wait runs out.
    let mut disbelieved: Option<Answer> = None;
    loop {
        let key = current_key(cfg);
        let nonce = chain.next_nonce();
        let request = join_request(cfg, key.as_ref(), nonce);
        let replies = protocol::net::ask_all(session, keys::join(&cfg.world))
            .payload(encode(&request))
            // Long enough for a busy env-server's answer to come after
            // another queryable's. A Welcome lost to the timeout leaves the
            // slot held by this very process; its next join (the next link
            // of its chain) takes it back.
            .timeout(JOIN_ANSWER_WAIT)
            .await
            .map_err(|source| AgentError::Zenoh { what: "send the join request", source })?;
        let asked = Instant::now();
        let answers = read_answers(&replies, key.as_ref(), &nonce).await;
        if let Some(w) = answers.welcome {
            return Ok(Ok(w));
        }
        let (answer, proven) = match (answers.proven, answers.unchecked) {
            (Some(a), _) => (Some(a), true),
            (None, Some(a)) => (Some(a), false),
            (None, None) => (None, false),
        };
        if answer.is_none() {
            disbelieved = answers.forged.or(disbelieved);
        }
        let holder_alive = matches!(&answer, Some(Answer::Refused(r)) if r.reason == RefusalReason::HolderAlive);
        match answer {
            Some(a) if holder_alive && holder_alive_until.is_none_or(|t| Instant::now() < t) => {
                let until = *holder_alive_until.get_or_insert(Instant::now() + HOLDER_ALIVE_PATIENCE);
                tracing::info!(
                    event = "holder_alive",
                    "{}; asking again until {:?} from now",
                    a.describe(),
                    until - Instant::now()
                );
            }
            Some(a) if !proven && unchecked_until.is_none_or(|t| Instant::now() < t) => {
                let until = *unchecked_until.get_or_insert(Instant::now() + UNPROVEN_REFUSAL_PATIENCE);
                tracing::info!(
                    event = "unproven_refusal",
                    "{} (no world key to prove it the env-server's; asking again until {:?} from now)",
                    a.describe(),
                    until - Instant::now()
                );
                disbelieved = Some(a);
            }
            Some(a) => {
                let why = a.describe();
                let reason = match &a {
                    Answer::Refused(r) => format!("{:?}", r.reason),
                    Answer::Unreadable(_) => "Unreadable".to_string(),
                };
                tracing::error!(event = "refused", world = %cfg.world, reason, "refused by world {}: {why}", cfg.world);
                return Ok(Err(Exit::Refused(why)));
            }
            None => {}
        }
        let now = Instant::now();
        if now >= give_up {
            let last = disbelieved.as_ref().map(|a| format!("; the last answer not believed: {}", a.describe()));
            tracing::error!(
                event = "no_server",
                world = %cfg.world,
                "no env-server of world {} answered within {:?} ({}){}",
                cfg.world,
                cfg.wait,
                cfg.net.describe(),
                last.unwrap_or_default()
            );
            return Ok(Err(Exit::ServerLost));
        }
        if now >= next_note {
            tracing::info!(
                event = "waiting_for_server",
                world = %cfg.world,
                "waiting for the env-server of world {} ({})",
                cfg.world,
                cfg.net.describe()
            );
            next_note = now + Duration::from_secs(5);
        }
        // The query's own timeout paces retries when nobody is there; when
        // the link is down the get returns at once, so pace it here too.
        let spent = asked.elapsed();
        if spent < Duration::from_millis(200) {
            tokio::time::sleep(Duration::from_millis(200) - spent).await;
        }
    }
}
