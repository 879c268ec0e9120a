//! Recordings written by an older protocol, upgraded as they are read: each
//! message is decoded with that protocol's frozen types and encoded as the
//! next protocol wrote it, one step at a time up to this build's, so every
//! `recorder` command reads an old file as it reads a new one. The file
//! itself is never rewritten; the recording says which version it was
//! upgraded from ([`Recording::upgraded_from`]).
//!
//! - [`v3`]: protocol 3 → 4 (the brain's empathic dopamine gained a gate,
//!   off);
//! - [`v4`]: protocol 4 → 5 (the VTA gained the felt threshold, 0 for the
//!   paper's D these brains ran);
//! - [`v5`]: protocol 5 → 6 (an agent's spec, a Rust enum, becomes the
//!   TOML text of its kind and parameters);
//! - [`v6`]: protocol 6 → 7 (the session end's refused joins);
//! - [`v7`]: protocol 7 → 8 (an agent's truth gained its arm);
//! - [`v8`]: protocol 8 → 9, the last before the table of worlds (commit
//!   68db229): its worlds' views, layouts, measures, truths and events were
//!   variants of shared enums; they become the worlds' own parts.
//!
//! Protocols 1 and 2 (the project's first day, before the snowdrift world's
//! layouts and the self-experience phase took their recorded form) are not
//! read. A file of theirs, or of a newer protocol than this build's, is
//! refused by name ([`Unreadable`]).
//!
//! `golden.txt` holds each protocol's golden messages as its last commit
//! pinned them; a test holds every step to turning one protocol's into the
//! next one's, byte for byte.
//!
//! A message an old build could not have written (it does not decode with
//! the old types) is left as it is, so today's reader reports it as
//! undecodable, as it would any damaged message.

pub mod v3;
pub mod v4;
pub mod v5;
pub mod v6;
pub mod v7;
pub mod v8;

use crate::recorded::Recording;
use bytes::Bytes;
use protocol::keys::{self, Stream};
use serde::Serialize;

/// The oldest protocol this build reads.
pub const OLDEST: u8 = v3::VERSION;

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
    // Each message's stream is worked out once, for every step.
    let streams: Vec<Option<Stream>> = rec.messages.iter().map(|m| keys::parse(&world, &m.topic)).collect();
    // One step per protocol, each from its frozen types to the next's bytes.
    for (version, step) in STEPS {
        if from <= version {
            each(rec, &streams, step);
        }
    }
    let cx = v8::Context::of(rec, &world);
    each(rec, &streams, |stream, data| v8::upgrade(&cx, stream, data));
    rec.upgraded_from = Some(from);
    Ok(())
}

/// One protocol's step: its message (and stream) to the next protocol's
/// bytes, `None` to leave it.
type Step = fn(Option<&Stream>, &[u8]) -> Option<Vec<u8>>;

/// The steps before protocol 8's, each with the protocol it reads, oldest
/// first.
const STEPS: [(u8, Step); 5] = [
    (v3::VERSION, v3::upgrade),
    (v4::VERSION, v4::upgrade),
    (v5::VERSION, v5::upgrade),
    (v6::VERSION, v6::upgrade),
    (v7::VERSION, v7::upgrade),
];

/// Replaces every message `upgrade` returns new bytes for (`streams`: each
/// message's stream, in order).
fn each(rec: &mut Recording, streams: &[Option<Stream>], upgrade: impl Fn(Option<&Stream>, &[u8]) -> Option<Vec<u8>>) {
    for (m, stream) in rec.messages.iter_mut().zip(streams) {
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
        let err = upgrade(&mut declaring("2", 2), None).expect_err("older");
        assert!(err.to_string().starts_with("written by protocol v2, older than any this build reads (v3 to"), "{err}");
        // The channels' word wins over the session's.
        assert!(upgrade(&mut declaring("2", 2), Some(newest)).is_ok());
        // An undeclared file whose first byte is damage is read as it is.
        let mut rec = declaring("x", 0xee);
        assert!(upgrade(&mut rec, None).is_ok());
        assert_eq!((rec.upgraded_from, &rec.messages[0].data[..]), (None, &[0xee, 1][..]));
    }

    /// The stream a golden message travels on.
    fn stream_of(name: &str) -> Stream {
        let agent = || protocol::AgentId::new("helper").expect("id");
        match name.split('_').next() {
            Some("session") => Stream::Session,
            Some("roster") => Stream::Roster,
            Some("episode") => Stream::Episode,
            Some("truth") => Stream::Truth,
            Some("observation") => Stream::Obs(agent()),
            Some("applied") => Stream::Shown(protocol::SlotName::new("helper").expect("slot")),
            Some("brain") => Stream::Brain(agent()),
            _ => unreachable!("a golden message of golden.txt: {name}"),
        }
    }

    fn hex(s: &str) -> Vec<u8> {
        (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).expect("hex")).collect()
    }

    #[test]
    fn every_step_turns_each_protocols_golden_bytes_into_the_next_ones() {
        let golden: Vec<(&str, &str, Vec<u8>)> = include_str!("golden.txt")
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (f[0], f[1], hex(f[2]))
            })
            .collect();
        let at = |v: &str, name: &str| golden.iter().find(|g| g.0 == v && g.1 == name).map(|g| g.2.clone());
        let steps: [(&str, &str, Step); 7] = [
            ("3", "4", v3::upgrade),
            ("4", "5-early", v4::upgrade),
            ("5-early", "6", v5::upgrade),
            ("5", "6", v5::upgrade),
            ("6", "7", v6::upgrade),
            ("7-early", "8", v7::upgrade),
            ("7", "8", v7::upgrade),
        ];
        let mut compared = 0;
        for (from, to, step) in steps {
            for (_, name, old) in golden.iter().filter(|g| g.0 == from && g.1 != "join_empathic") {
                let new = at(to, name).expect("the same message in the next protocol");
                let got = step(Some(&stream_of(name)), old).expect("upgraded");
                assert_eq!(got, new, "protocol {from} → {to}: {name}");
                compared += 1;
            }
        }
        assert_eq!(compared, 84, "every golden message of every step");

        // An empathic spec with every brain parameter, from each protocol
        // up to today's: the values each brain ran with, the parameters
        // added since at what that brain did without them.
        fn spec<S: serde::de::DeserializeOwned>(join: &[u8]) -> S {
            // A join: the agent's id, the slot asked for, `replace`, the spec, ...
            let (head, _rest): ((String, Option<String>, bool, S), _) =
                postcard::take_from_bytes(&join[1..]).expect("a join");
            head.3
        }
        let join = |v: &str| at(v, "join_empathic").expect("join_empathic");
        let up = |s: v5::AgentSpec| s.upgraded().expect("today's spec");
        let early = |s: v5::AgentSpec<v5::SnnConfig<v5::EarlyEmpathyConfig>>| {
            up(s.map(|snn| snn.map(v5::EmpathyConfig::from, |v| v)))
        };
        let from_4 = |s: v5::AgentSpec<v5::SnnConfig<v5::EarlyEmpathyConfig, v4::VtaConfig>>| {
            early(s.map(|snn| snn.map(|e| e, v5::VtaConfig::from)))
        };
        let from_3 = |s: v5::AgentSpec<v5::SnnConfig<v3::EmpathyConfig, v4::VtaConfig>>| {
            from_4(s.map(|snn| snn.map(v5::EarlyEmpathyConfig::from, |v| v)))
        };
        let today_6: protocol::AgentSpec = spec(&join("6"));
        let snn_of = |s: &protocol::AgentSpec| match s {
            protocol::AgentSpec::Empathic { empathy, defence, snn, .. } => (*empathy, *defence, snn.clone()),
            other => panic!("an empathic spec: {other:?}"),
        };
        let (e6, d6, snn6) = snn_of(&today_6);
        assert_eq!(snn_of(&up(spec(&join("5")))), (e6, d6, snn6.clone()), "protocol 5 reads as 6 wrote it");
        // Early protocol 5's defaults: no memory of a distress nor (a default
        // then) of the last drift seen.
        let mut no_memory = snn6.clone();
        no_memory.empathy.distress_memory_ticks = 0;
        no_memory.decision.memory_ticks = 0;
        assert_eq!(snn_of(&early(spec(&join("5-early")))), (e6, d6, no_memory.clone()), "early 5");
        // Protocol 4's: and no felt threshold.
        let mut four = no_memory;
        four.vta.felt_threshold = 0.0;
        assert_eq!(snn_of(&from_4(spec(&join("4")))), (e6, d6, four.clone()), "protocol 4");
        assert_eq!(snn_of(&from_3(spec(&join("3")))), (e6, d6, four), "protocol 3: the gate off, as 4's default");
    }

    /// This build's golden messages are the ones `golden.txt` holds for its
    /// protocol: new bytes under the same version would leave every
    /// recording of the old bytes unreadable (it happened in protocols 2, 5
    /// and 7), so they need a bump and a step here.
    #[test]
    fn todays_golden_bytes_are_the_ones_recorded_for_todays_protocol() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../protocol/src/messages/golden.txt");
        let today = std::fs::read_to_string(path).expect("protocol's golden messages");
        let version = protocol::PROTOCOL_VERSION.to_string();
        let kept: Vec<&str> = include_str!("golden.txt")
            .lines()
            .filter_map(|l| l.strip_prefix(&version).and_then(|l| l.strip_prefix(' ')))
            .collect();
        assert!(!kept.is_empty(), "golden.txt holds protocol {version}'s messages");
        let today: Vec<&str> = today.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(
            today, kept,
            "protocol/src/messages/golden.txt changed under protocol {version}: bump PROTOCOL_VERSION, add an upgrade \
             step from {version}, and add the new protocol's lines to recording/src/upgrade/golden.txt"
        );
    }

    #[test]
    fn an_old_file_takes_every_step_from_its_version() {
        let mut rec = declaring("6", 6);
        upgrade(&mut rec, Some(6)).expect("read");
        assert_eq!(rec.upgraded_from, Some(6));
        assert_eq!(&rec.messages[0].data[..], &[protocol::PROTOCOL_VERSION, 1][..], "6 → 7 → 8 → today");
    }
}
