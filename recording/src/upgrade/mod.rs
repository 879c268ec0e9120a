//! Recordings written by an older protocol, upgraded as they are read: each
//! message is decoded with that protocol's frozen types and encoded as the
//! next protocol wrote it, one step at a time up to this build's, so every
//! `recorder` command reads an old file as it reads a new one. The file
//! itself is never rewritten; the recording says which version it was
//! upgraded from ([`Recording::upgraded_from`]).
//!
//! - [`v6`]: protocol 6 → 7 (the session end's refused joins);
//! - [`v7`]: protocol 7 → 8 (an agent's truth gained its arm);
//! - [`v8`]: protocol 8 → 9, the last before the table of worlds (commit
//!   68db229): its worlds' views, layouts, measures, truths and events were
//!   variants of shared enums; they become the worlds' own parts.
//!
//! Protocols 1 to 5 are not read: their agent specs were a Rust enum, not
//! the TOML text every later one carries, and no archive of them is known
//! beyond this project's first four days. A file of theirs, or of a newer
//! protocol than this build's, is refused by name ([`Unreadable`]).
//!
//! A message an old build could not have written (it does not decode with
//! the old types) is left as it is, so today's reader reports it as
//! undecodable, as it would any damaged message.

pub mod v6;
pub mod v7;
pub mod v8;

use crate::recorded::Recording;
use bytes::Bytes;
use protocol::keys::{self, Stream};
use serde::Serialize;

/// The oldest protocol this build reads.
pub const OLDEST: u8 = v6::VERSION;

/// A recording written by a protocol this build does not read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Unreadable {
    #[error("written by protocol v{found}, this build reads up to v{newest}: read it with a newer build")]
    Newer { found: u8, newest: u8 },
    #[error("written by protocol v{found}, older than any this build reads (v{oldest} to v{newest})")]
    Older { found: u8, oldest: u8, newest: u8 },
}

/// Upgrades every message of `rec` written by an older protocol this build
/// can read; refuses a file its writer declared (in its channels' or its
/// session's metadata) as written by a protocol this build cannot read. A
/// version only guessed from a message's first byte refuses nothing: that
/// byte may be damage.
pub fn upgrade(rec: &mut Recording, channels_say: Option<u8>) -> Result<(), Unreadable> {
    let newest = protocol::PROTOCOL_VERSION;
    let declared = channels_say.or_else(|| session_says(rec));
    match declared {
        Some(found) if found > newest => return Err(Unreadable::Newer { found, newest }),
        Some(found) if found < OLDEST => return Err(Unreadable::Older { found, oldest: OLDEST, newest }),
        _ => {}
    }
    let Some(from) = declared.or_else(|| first_byte(rec)) else { return Ok(()) };
    if from >= newest || from < OLDEST {
        return Ok(());
    }
    let Some(world) = rec.world() else { return Ok(()) };
    // One step per protocol, each from its frozen types to the next's bytes.
    if from <= v6::VERSION {
        each(rec, &world, v6::upgrade);
    }
    if from <= v7::VERSION {
        each(rec, &world, v7::upgrade);
    }
    let cx = v8::Context::of(rec, &world);
    each(rec, &world, |stream, data| v8::upgrade(&cx, stream, data));
    rec.upgraded_from = Some(from);
    Ok(())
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

/// The protocol its session metadata says the session ran.
fn session_says(rec: &Recording) -> Option<u8> {
    rec.meta("session").and_then(|m| m.get("protocol")).and_then(|v| v.parse().ok())
}

/// The first message's version byte.
fn first_byte(rec: &Recording) -> Option<u8> {
    rec.messages.first().and_then(|m| m.data.first().copied())
}

/// One message of protocol `version`: its version byte, then postcard, all
/// of it.
pub fn decode<T: serde::de::DeserializeOwned>(version: u8, bytes: &[u8]) -> Option<T> {
    let (&v, body) = bytes.split_first()?;
    if v != version {
        return None;
    }
    let (value, rest) = postcard::take_from_bytes(body).ok()?;
    rest.is_empty().then_some(value)
}

/// `value` as protocol `version` framed it.
pub fn encode<T: Serialize>(version: u8, value: &T) -> Vec<u8> {
    let out = vec![version];
    match postcard::to_extend(value, out) {
        Ok(v) => v,
        // Encoding into a Vec fails only for types postcard cannot write
        // (maps of unknown length), which none of these frozen types is.
        Err(e) => unreachable!("a frozen message encodes: {e}"),
    }
}

/// A message whose layout a step did not change: its body under the next
/// version's byte (`None`: not of version `from`).
pub fn same_bytes(from: u8, to: u8, bytes: &[u8]) -> Option<Vec<u8>> {
    let (&v, body) = bytes.split_first()?;
    (v == from).then(|| [&[to][..], body].concat())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recorded::RecordedMessage;

    fn declaring(protocol: &str, first: u8) -> Recording {
        let meta = [("protocol".to_string(), protocol.to_string()), ("world".to_string(), "w".to_string())];
        Recording {
            messages: vec![RecordedMessage {
                topic: "empathy/w/roster".into(),
                log_time_ns: 0,
                data: Bytes::from(vec![first, 1]),
            }],
            metadata: vec![("session".to_string(), meta.into_iter().collect())],
            ..Default::default()
        }
    }

    #[test]
    fn a_declared_version_outside_what_this_build_reads_is_refused_by_number() {
        let newest = protocol::PROTOCOL_VERSION;
        let err = upgrade(&mut declaring(&(newest + 1).to_string(), newest + 1), None).expect_err("newer");
        assert_eq!(err, Unreadable::Newer { found: newest + 1, newest });
        assert_eq!(
            err.to_string(),
            format!(
                "written by protocol v{}, this build reads up to v{newest}: read it with a newer build",
                newest + 1
            )
        );
        let err = upgrade(&mut declaring("5", 5), None).expect_err("older");
        assert!(err.to_string().starts_with("written by protocol v5, older than any this build reads (v6 to"), "{err}");
        // The channels' word wins over the session's.
        assert!(upgrade(&mut declaring("5", 5), Some(newest)).is_ok());
        // An undeclared file whose first byte is damage is read as it is.
        let mut rec = declaring("x", 0xee);
        assert!(upgrade(&mut rec, None).is_ok());
        assert_eq!((rec.upgraded_from, &rec.messages[0].data[..]), (None, &[0xee, 1][..]));
    }

    #[test]
    fn an_old_file_takes_every_step_from_its_version() {
        let mut rec = declaring("6", 6);
        upgrade(&mut rec, Some(6)).expect("read");
        assert_eq!(rec.upgraded_from, Some(6));
        assert_eq!(&rec.messages[0].data[..], &[protocol::PROTOCOL_VERSION, 1][..], "6 → 7 → 8 → today");
    }
}
