//! The same manifest and seeds give identical recorded episodes, over zenoh,
//! across two runs — every message byte for byte, wall-clock fields aside.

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
            _ => m.data.clone(),
        };
        out.entry(m.topic.clone()).or_default().push(data);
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

/// The same session driven in one process (the engine and the brains, no
/// transport) and over zenoh (every agent its own process): the same
/// episodes, message for message — including the spiking brain's
/// self-experience, learning and telemetry.
#[test]
fn in_process_and_over_zenoh_give_the_same_episodes() {
    let s = Scratch::new("equivalence");
    let world = world("equiv");
    let text = std::fs::read_to_string(repo().join("scenarios/rescue-empathic.toml"))
        .expect("manifest")
        .replace("id = \"empathic\"", &format!("id = \"{world}\""))
        .replace("tcp/127.0.0.1:7461", &format!("tcp/127.0.0.1:{}", free_port()))
        .replace("episodes = 2000", "episodes = 25")
        .replace("[self_experience]\nsteps = 300", "[self_experience]\nsteps = 40");
    let path = s.path("m.toml");
    std::fs::write(&path, &text).expect("write");
    let manifest = protocol::manifest::Manifest::load(&path).expect("valid");
    let mut local: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    let w = WorldId::new(world.clone()).expect("id");
    local_engine::simulate(&manifest, |o| {
        local.entry(o.stream.key(&w)).or_default().push(o.bytes.clone());
    })
    .expect("in-process run");

    let rec = s.path("r.mcap");
    let (status, _, err) = run(
        &s,
        "launch",
        "env-server",
        &["launch", path.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
        Duration::from_secs(120),
    );
    assert!(status.success(), "{err}");
    let remote = normalised(&rec, &w);
    let session = keys::session(&w);
    let compared: Vec<&String> = local.keys().filter(|k| **k != session && !k.contains("/roster")).collect();
    assert!(compared.iter().any(|k| k.contains("/brain/")), "the brain's telemetry is compared too");
    for key in compared {
        assert_eq!(Some(&local[key]), remote.get(key), "{key} differs between in-process and zenoh");
    }
}
