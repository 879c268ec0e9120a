//! Per-join secrets and the signatures that prove an agent acts only for
//! its own slot.
//!
//! The secret travels once, in the Welcome (a query reply, seen only by the
//! joining agent). Every [`AgentMsg`] then carries an HMAC-SHA3-256 tag,
//! truncated to 16 bytes, over the world, the agent id and the encoded body.
//! The secret itself is never published, so a process that taps the key
//! space (a recorder, a deceptive agent) cannot forge actions, and the tick
//! inside the body stops a replay in a later tick. `hmac` and `sha3` are
//! already in zenoh's dependency tree.

use crate::codec::encode_into;
use crate::{AgentBody, AgentId, AgentMsg, WorldId};
use hmac::{Hmac, Mac as _};
use serde::{Deserialize, Serialize};
use sha3::Sha3_256;

/// A message signature.
pub type Mac = [u8; 16];

/// A per-join secret. Its `Debug` never shows the bytes.
#[derive(Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Secret(pub [u8; 32]);

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Secret(..)")
    }
}

type HmacSha3 = Hmac<Sha3_256>;

/// An HMAC-SHA3-256 keyed with `key`.
///
/// Keying costs two of SHA-3's permutations (the inner and the outer
/// padded key), as much as hashing 272 bytes, and most of what is signed
/// here is shorter than that (an action, a `shown`); the env-server keys
/// its world key and each holder's secret thousands of times a second. So
/// each thread keeps the keyed states of the last few keys and clones
/// them: the tags are the same bits (a test checks), the permutations per
/// tag half for a short message. At most [`KEYED_CACHE`] keys per thread
/// (emptied when full), and only keys this process holds anyway.
fn keyed(key: &[u8; 32]) -> HmacSha3 {
    thread_local! {
        static STATES: std::cell::RefCell<std::collections::HashMap<[u8; 32], HmacSha3>> =
            std::cell::RefCell::new(std::collections::HashMap::new());
    }
    STATES.with(|states| {
        let mut states = states.borrow_mut();
        if let Some(m) = states.get(key) {
            return m.clone();
        }
        if states.len() >= KEYED_CACHE {
            states.clear();
        }
        let m = keyed_afresh(key);
        states.insert(*key, m.clone());
        m
    })
}

/// How many keys' states [`keyed`] keeps per thread: a world's holders
/// (up to 255 slots) and its world key.
const KEYED_CACHE: usize = 512;

fn keyed_afresh(key: &[u8]) -> HmacSha3 {
    match HmacSha3::new_from_slice(key) {
        Ok(m) => m,
        Err(_) => unreachable!("hmac accepts keys of any length"),
    }
}

/// The first 16 bytes of the tag: the length every signature here has.
fn truncated(mac: HmacSha3) -> Mac {
    let full = mac.finalize().into_bytes();
    let mut out = [0u8; 16];
    out.copy_from_slice(&full[..16]);
    out
}

fn tag(secret: &Secret, world: &WorldId, agent: &AgentId, body: &AgentBody, buf: &mut Vec<u8>) -> HmacSha3 {
    encode_into(body, buf);
    // A 32-byte key is always a valid HMAC key.
    let mut mac = keyed(&secret.0);
    mac.update(b"empathy-agent-msg\0");
    mac.update(world.as_str().as_bytes());
    mac.update(&[0]);
    mac.update(agent.as_str().as_bytes());
    mac.update(&[0]);
    mac.update(buf);
    mac
}

/// Signs `body` for `agent` in `world`. `buf` is scratch space reused
/// between calls so the hot path does not allocate.
pub fn sign(secret: &Secret, world: &WorldId, agent: &AgentId, body: AgentBody, buf: &mut Vec<u8>) -> AgentMsg {
    let mac = truncated(tag(secret, world, agent, &body, buf));
    AgentMsg { body, mac }
}

/// Whether `msg` was signed with `secret` for `agent` in `world`
/// (constant-time comparison).
pub fn verify(secret: &Secret, world: &WorldId, agent: &AgentId, msg: &AgentMsg, buf: &mut Vec<u8>) -> bool {
    tag(secret, world, agent, &msg.body, buf).verify_truncated_left(&msg.mac).is_ok()
}

fn notice_mac(secret: &Secret, world: &WorldId, agent: &AgentId, session: u64, body: &crate::NoticeBody) -> HmacSha3 {
    let mut mac = keyed(&secret.0);
    mac.update(b"empathy-notice\0");
    mac.update(world.as_str().as_bytes());
    mac.update(&[0]);
    mac.update(agent.as_str().as_bytes());
    mac.update(&[0]);
    mac.update(&session.to_le_bytes());
    mac.update(&crate::encode(body));
    mac
}

/// A notice to `agent` only it can verify (its per-join secret).
pub fn sign_notice(
    secret: &Secret,
    world: &WorldId,
    agent: &AgentId,
    session: u64,
    body: crate::NoticeBody,
) -> crate::Notice {
    let mac = truncated(notice_mac(secret, world, agent, session, &body));
    crate::Notice { session, body, mac }
}

/// Whether `n` was signed for `agent` with `secret`.
pub fn verify_notice(secret: &Secret, world: &WorldId, agent: &AgentId, n: &crate::Notice) -> bool {
    notice_mac(secret, world, agent, n.session, &n.body).verify_truncated_left(&n.mac).is_ok()
}

/// The tag the env-server puts on a publication (in its zenoh attachment,
/// see [`attachment`]): an HMAC with `key` over the key expression, the
/// publication's sequence number and the payload. With the world key on
/// everything it publishes, anyone holding the key (the recorder, the
/// operator's tools) can tell its messages from a forgery; with an agent's
/// secret on that agent's observations and notices, the agent can; with
/// the sequence number under both, a receiver that keeps the last number
/// per key refuses a replay.
pub fn publication_tag(key: &[u8; 32], key_expr: &str, seq: u64, payload: &[u8]) -> Mac {
    truncated(publication_mac(key, key_expr, seq, payload))
}

fn publication_mac(key: &[u8; 32], key_expr: &str, seq: u64, payload: &[u8]) -> HmacSha3 {
    let mut mac = keyed(key);
    mac.update(b"empathy-publication\0");
    mac.update(key_expr.as_bytes());
    mac.update(&[0]);
    mac.update(&seq.to_le_bytes());
    mac.update(payload);
    mac
}

/// Whether `tag` is [`publication_tag`] of this publication (constant time).
pub fn verify_publication(key: &[u8; 32], key_expr: &str, seq: u64, payload: &[u8], tag: &[u8]) -> bool {
    tag.len() == 16 && publication_mac(key, key_expr, seq, payload).verify_truncated_left(tag).is_ok()
}

/// What the env-server attaches to a publication: its sequence number (8
/// bytes, little endian; it grows with every publication of the process),
/// the world key's tag, and on an agent's own keys the tag of its secret.
pub fn attachment(world_key: &[u8; 32], agent: Option<&[u8; 32]>, key_expr: &str, seq: u64, payload: &[u8]) -> Vec<u8> {
    let mut att = Vec::with_capacity(40);
    att.extend_from_slice(&seq.to_le_bytes());
    att.extend_from_slice(&publication_tag(world_key, key_expr, seq, payload));
    if let Some(secret) = agent {
        att.extend_from_slice(&publication_tag(secret, key_expr, seq, payload));
    }
    att
}

/// An attachment read back: the sequence number, the world key's tag and
/// the agent's, if any. `None` when it has neither shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tags<'a> {
    pub seq: u64,
    pub world: &'a [u8],
    pub agent: Option<&'a [u8]>,
}

/// Reads an [`attachment`].
pub fn read_attachment(att: &[u8]) -> Option<Tags<'_>> {
    let seq = u64::from_le_bytes(att.get(..8)?.try_into().ok()?);
    match att.len() {
        24 => Some(Tags { seq, world: &att[8..24], agent: None }),
        40 => Some(Tags { seq, world: &att[8..24], agent: Some(&att[24..40]) }),
        _ => None,
    }
}

fn welcome_mac(key: &WorldKey, nonce: &[u8; 16], w: &crate::Welcome) -> HmacSha3 {
    let mut mac = keyed(&key.0);
    mac.update(b"empathy-welcome\0");
    mac.update(nonce);
    let unproven = crate::Welcome { proof: [0; 16], ..w.clone() };
    mac.update(&crate::encode(&unproven));
    mac
}

/// The proof of a Welcome answering the join with `nonce`.
pub fn welcome_proof(key: &WorldKey, nonce: &[u8; 16], w: &crate::Welcome) -> Mac {
    truncated(welcome_mac(key, nonce, w))
}

/// Whether `w` carries the world key's proof for the join with `nonce`.
pub fn verify_welcome(key: &WorldKey, nonce: &[u8; 16], w: &crate::Welcome) -> bool {
    welcome_mac(key, nonce, w).verify_truncated_left(&w.proof).is_ok()
}

/// The env-server's proof of its answer to a join, sent as the reply's
/// attachment: a tag with the world key over the join's nonce and the
/// reply's bytes. An agent holding the key believes a refusal (as a
/// Welcome) only with it, so a peer answering joins falsely cannot make it
/// quit, and a refusal captured from another join proves nothing.
pub fn reply_tag(key: &WorldKey, nonce: &[u8; 16], reply: &[u8]) -> Mac {
    truncated(reply_mac(key, nonce, reply))
}

fn reply_mac(key: &WorldKey, nonce: &[u8; 16], reply: &[u8]) -> HmacSha3 {
    let mut mac = keyed(&key.0);
    mac.update(b"empathy-join-reply\0");
    mac.update(nonce);
    mac.update(reply);
    mac
}

/// Whether `tag` is [`reply_tag`] of this reply to the join with `nonce`.
pub fn verify_reply(key: &WorldKey, nonce: &[u8; 16], reply: &[u8], tag: &[u8]) -> bool {
    tag.len() == 16 && reply_mac(key, nonce, reply).verify_truncated_left(tag).is_ok()
}

/// The world key: operator authority over one world (taking a live
/// agent's slot). The env-server makes one at start and writes it to a file
/// only its user can read (`crate::world_key`); whoever holds the file can
/// replace agents. Its `Debug` never shows the bytes.
#[derive(Clone, PartialEq, Eq)]
pub struct WorldKey(pub [u8; 32]);

impl std::fmt::Debug for WorldKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("WorldKey(..)")
    }
}

/// Proof of operator authority in a join: a tag with the world key over
/// the world, the agent, the slot and the time it was made, so it is good
/// for that one join only (the env-server refuses it when stale or seen
/// before).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Authority {
    pub unix_ms: u64,
    pub mac: Mac,
}

fn authority_mac(key: &WorldKey, world: &WorldId, agent: &AgentId, slot: &str, unix_ms: u64) -> HmacSha3 {
    let mut mac = keyed(&key.0);
    mac.update(b"empathy-replace\0");
    for part in [world.as_str(), agent.as_str(), slot] {
        mac.update(part.as_bytes());
        mac.update(&[0]);
    }
    mac.update(&unix_ms.to_le_bytes());
    mac
}

/// The authority to make `agent` take `slot` ("" for any) of `world` now.
pub fn authorize(key: &WorldKey, world: &WorldId, agent: &AgentId, slot: &str, unix_ms: u64) -> Authority {
    let mac = truncated(authority_mac(key, world, agent, slot, unix_ms));
    Authority { unix_ms, mac }
}

/// Whether `a` was made with `key` for exactly this join (the time is
/// checked by the caller, which has a clock).
pub fn verify_authority(key: &WorldKey, world: &WorldId, agent: &AgentId, slot: &str, a: &Authority) -> bool {
    authority_mac(key, world, agent, slot, a.unix_ms).verify_truncated_left(&a.mac).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Act, ActionBody, Emotion};

    #[test]
    fn a_kept_keyed_state_gives_the_tag_a_fresh_one_gives() {
        let fresh = |key: &[u8; 32], data: &[u8]| {
            let mut m = keyed_afresh(key);
            m.update(data);
            m.finalize().into_bytes()
        };
        let kept = |key: &[u8; 32], data: &[u8]| {
            let mut m = keyed(key);
            m.update(data);
            m.finalize().into_bytes()
        };
        // Past the cache's size, so it is emptied and filled again on the way.
        for round in 0..2 {
            for i in 0..(KEYED_CACHE as u32 + 40) {
                let mut key = [0u8; 32];
                key[..4].copy_from_slice(&i.to_le_bytes());
                let data = format!("message {i} of round {round}");
                assert_eq!(kept(&key, data.as_bytes()), fresh(&key, data.as_bytes()), "key {i}");
                // Twice: the second comes from the kept state.
                assert_eq!(kept(&key, b"again"), fresh(&key, b"again"), "key {i} again");
            }
        }
        // And the published tags are the ones a fresh key gives, bit for bit.
        let (k, p) = ([9u8; 32], vec![7u8; 1000]);
        let mut m = keyed_afresh(&k);
        m.update(b"empathy-publication\0");
        m.update(b"w/obs/a");
        m.update(&[0]);
        m.update(&5u64.to_le_bytes());
        m.update(&p);
        assert_eq!(publication_tag(&k, "w/obs/a", 5, &p), truncated(m));
    }

    #[test]
    fn authority_is_for_one_world_agent_slot_and_time() {
        let (world, alice, bob) = ids();
        let key = WorldKey([3; 32]);
        let a = authorize(&key, &world, &alice, "wanderer", 1000);
        assert!(verify_authority(&key, &world, &alice, "wanderer", &a));
        assert!(!verify_authority(&key, &world, &bob, "wanderer", &a));
        assert!(!verify_authority(&key, &world, &alice, "helper", &a));
        assert!(!verify_authority(&WorldKey([4; 32]), &world, &alice, "wanderer", &a));
        assert!(!verify_authority(&key, &world, &alice, "wanderer", &Authority { unix_ms: 1001, ..a.clone() }));
        assert_eq!(format!("{key:?}"), "WorldKey(..)");
    }

    fn ids() -> (WorldId, AgentId, AgentId) {
        (WorldId::new("w").expect("id"), AgentId::new("alice").expect("id"), AgentId::new("bob").expect("id"))
    }

    fn body(tick: u64) -> AgentBody {
        AgentBody::Action(ActionBody { tick, act: Act::UP, shown: Emotion::Neutral, telemetry: vec![] })
    }

    #[test]
    fn signature_checks_only_for_the_signer() {
        let (world, alice, bob) = ids();
        let mut buf = Vec::new();
        let secret = Secret([7; 32]);
        let msg = sign(&secret, &world, &alice, body(3), &mut buf);
        assert!(verify(&secret, &world, &alice, &msg, &mut buf));
        // Another agent's key, another secret, another world: all refused.
        assert!(!verify(&secret, &world, &bob, &msg, &mut buf));
        assert!(!verify(&Secret([8; 32]), &world, &alice, &msg, &mut buf));
        let other_world = WorldId::new("v").expect("id");
        assert!(!verify(&secret, &other_world, &alice, &msg, &mut buf));
    }

    #[test]
    fn tampering_with_the_body_breaks_the_signature() {
        let (world, alice, _) = ids();
        let mut buf = Vec::new();
        let secret = Secret([7; 32]);
        let mut msg = sign(&secret, &world, &alice, body(3), &mut buf);
        msg.body = body(4);
        assert!(!verify(&secret, &world, &alice, &msg, &mut buf));
    }

    #[test]
    fn a_join_reply_is_proven_for_its_join_and_key_only() {
        let key = WorldKey([3; 32]);
        let tag = reply_tag(&key, &[1; 16], b"refused");
        assert!(verify_reply(&key, &[1; 16], b"refused", &tag));
        assert!(!verify_reply(&key, &[2; 16], b"refused", &tag), "another join");
        assert!(!verify_reply(&key, &[1; 16], b"welcome", &tag), "another answer");
        assert!(!verify_reply(&WorldKey([4; 32]), &[1; 16], b"refused", &tag), "another key");
        assert!(!verify_reply(&key, &[1; 16], b"refused", &tag[..8]), "a short tag");
    }

    #[test]
    fn a_publication_tag_binds_its_key_number_and_payload() {
        let (w, a) = ([1; 32], [2; 32]);
        let att = attachment(&w, Some(&a), "k", 7, b"p");
        let t = read_attachment(&att).expect("its shape");
        assert_eq!(t.seq, 7);
        assert!(verify_publication(&w, "k", 7, b"p", t.world));
        assert!(verify_publication(&a, "k", 7, b"p", t.agent.expect("the agent's tag")));
        // The same bytes under another number (a replay renumbered), key or
        // payload do not check.
        assert!(!verify_publication(&w, "k", 8, b"p", t.world));
        assert!(!verify_publication(&w, "j", 7, b"p", t.world));
        assert!(!verify_publication(&w, "k", 7, b"q", t.world));
        assert!(!verify_publication(&a, "k", 7, b"p", t.world), "the world tag is not the agent's");
        assert_eq!(read_attachment(&attachment(&w, None, "k", 7, b"p")).and_then(|t| t.agent), None);
        assert_eq!(read_attachment(&att[..30]), None);
    }

    #[test]
    fn debug_hides_the_secret() {
        assert_eq!(format!("{:?}", Secret([1; 32])), "Secret(..)");
    }
}
