//! The same manifest and seeds give identical recorded episodes, over zenoh,
//! across two runs — every message byte for byte, apart from what names the
//! run (`recording::diff`).
//! (In-process against zenoh is `local_engine.rs`.)

use integration_tests::*;
use protocol::keys;
use protocol::WorldId;
use recording::reader::Recording;
use std::time::Duration;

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
    let (a, b) = (Recording::read(&recordings[0]).expect("read"), Recording::read(&recordings[1]).expect("read"));
    assert!(a.truncated.is_none() && b.truncated.is_none());
    // Every channel, message for message, apart from what names the run
    // (session ids, wall-clock times, the per-join secrets' signatures):
    // the one comparison `recorder diff` makes.
    let d = recording::diff::diff(&a, &b);
    assert!(d.is_same(), "{}", d.render("run-0", "run-1"));
    // The streams a result depends on are all there.
    for needed in [keys::truth(&w), keys::episode(&w), keys::session(&w)] {
        assert!(a.topic(&needed).next().is_some(), "{needed} missing");
    }
}
