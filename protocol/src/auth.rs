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
#[derive(Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Secret(pub [u8; 32]);

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Secret(..)")
    }
}

type HmacSha3 = Hmac<Sha3_256>;

fn tag(secret: &Secret, world: &WorldId, agent: &AgentId, body: &AgentBody, buf: &mut Vec<u8>) -> HmacSha3 {
    encode_into(body, buf);
    // A 32-byte key is always a valid HMAC key.
    let mut mac = match HmacSha3::new_from_slice(&secret.0) {
        Ok(m) => m,
        Err(_) => unreachable!("hmac accepts keys of any length"),
    };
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
    let full = tag(secret, world, agent, &body, buf).finalize().into_bytes();
    let mut mac = [0u8; 16];
    mac.copy_from_slice(&full[..16]);
    AgentMsg { body, mac }
}

/// Whether `msg` was signed with `secret` for `agent` in `world`
/// (constant-time comparison).
pub fn verify(secret: &Secret, world: &WorldId, agent: &AgentId, msg: &AgentMsg, buf: &mut Vec<u8>) -> bool {
    tag(secret, world, agent, &msg.body, buf).verify_truncated_left(&msg.mac).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Act, ActionBody, Emotion};

    fn ids() -> (WorldId, AgentId, AgentId) {
        (WorldId::new("w").expect("id"), AgentId::new("alice").expect("id"), AgentId::new("bob").expect("id"))
    }

    fn body(tick: u64) -> AgentBody {
        AgentBody::Action(ActionBody { tick, act: Act::Up, shown: Emotion::Neutral, telemetry: vec![] })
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
    fn debug_hides_the_secret() {
        assert_eq!(format!("{:?}", Secret([1; 32])), "Secret(..)");
    }
}
