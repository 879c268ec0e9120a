//! The same manifest and seeds give identical recorded episodes, over zenoh,
//! across two runs — every message byte for byte, wall-clock fields aside.
//! (In-process against zenoh is `local_engine.rs`.)

use integration_tests::*;
use protocol::keys::{self, Stream};
use protocol::{decode, SessionEvent, WorldId};
use recording::reader::Recording;
use std::collections::BTreeMap;
use std::time::Duration;

/// Per topic, the payloads in order; the session start and end lose their
/// random session id and wall-clock time.
fn normalised(path: &std::path::Path, world: &WorldId) -> BTreeMap<String, Vec<Vec<u8>>> {
    let rec = Recording::read(path).expect("recording");
    assert!(rec.truncated.is_none(), "{:?}", rec.truncated);
    let mut out: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for m in &rec.messages {
        let data = match keys::parse(world, &m.topic) {
            Some(Stream::Session) => match decode::<SessionEvent>(&m.data).expect("session event") {
                SessionEvent::Start(mut s) => {
                    s.session = 0;
                    s.started_unix_ms = 0;
                    protocol::encode(&SessionEvent::Start(s))
                }
                SessionEvent::End(mut e) => {
                    e.session = 0;
                    protocol::encode(&SessionEvent::End(e))
                }
            },
            _ => m.data.to_vec(),
        };
        out.entry(m.topic.to_string()).or_default().push(data);
    }
    out
}

#[test]
fn two_runs_record_identical_episodes() {
    let s = Scratch::new("determinism");
    let world = world("det");
    let manifest = demo_manifest(&s, &world, free_port(), 30, "");
    let mut recordings = Vec::new();
    for run_no in 0..2 {
        let rec = s.path(&format!("run-{run_no}.mcap"));
        let (status, _, err) = run(
            &s,
            &format!("launch-{run_no}"),
            "env-server",
            &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
            Duration::from_secs(60),
        );
        assert!(status.success(), "{err}");
        recordings.push(rec);
    }
    let w = WorldId::new(world).expect("world id");
    let a = normalised(&recordings[0], &w);
    let b = normalised(&recordings[1], &w);
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (topic, msgs) in &a {
        assert_eq!(msgs.len(), b[topic].len(), "{topic}: message counts differ");
        for (i, (x, y)) in msgs.iter().zip(&b[topic]).enumerate() {
            assert_eq!(x, y, "{topic}: message {i} differs");
        }
    }
    // The streams a result depends on are all there.
    for needed in [keys::truth(&w), keys::episode(&w), keys::session(&w)] {
        assert!(a.get(&needed).is_some_and(|v| !v.is_empty()), "{needed} missing");
    }
}
