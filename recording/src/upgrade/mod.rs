//! Recordings written by an older protocol, upgraded as they are read: each
//! message is decoded with that protocol's frozen types and encoded as this
//! build writes it, so every `recorder` command reads an old file as it
//! reads a new one. The file itself is never rewritten; the recording says
//! which version it was upgraded from ([`Recording::upgraded_from`]).
//!
//! - [`v8`]: protocol 8, the last before the table of worlds (commit
//!   68db229): its worlds' views, layouts, measures, truths and events were
//!   variants of shared enums; they become the worlds' own parts.
//!
//! A message an old build could not have written (it does not decode with
//! the old types) is left as it is, so today's reader reports it as
//! undecodable, as it would any damaged message.

pub mod v8;

use crate::recorded::Recording;
use bytes::Bytes;
use protocol::keys::{self, Stream};

/// Upgrades every message of `rec` written by an older protocol this build
/// can read.
pub fn upgrade(rec: &mut Recording) {
    let Some(version) = written_in(rec) else { return };
    if version == protocol::PROTOCOL_VERSION {
        return;
    }
    let Some(world) = rec.world() else { return };
    match version {
        8 => {
            let cx = v8::Context::of(rec, &world);
            each(rec, &world, |stream, data| v8::upgrade(&cx, stream, data));
        }
        _ => return,
    }
    rec.upgraded_from = Some(version);
}

/// Replaces every message `upgrade` returns new bytes for.
fn each(rec: &mut Recording, world: &protocol::WorldId, upgrade: impl Fn(Option<&Stream>, &[u8]) -> Option<Vec<u8>>) {
    for m in &mut rec.messages {
        let stream = keys::parse(world, &m.topic);
        if let Some(new) = upgrade(stream.as_ref(), &m.data) {
            m.data = Bytes::from(new);
        }
    }
}

/// The protocol version the recording's messages were written in: its
/// session metadata's, else the first message's version byte.
fn written_in(rec: &Recording) -> Option<u8> {
    if let Some(v) = rec.meta("session").and_then(|m| m.get("protocol")).and_then(|v| v.parse().ok()) {
        return Some(v);
    }
    rec.messages.first().and_then(|m| m.data.first().copied())
}
