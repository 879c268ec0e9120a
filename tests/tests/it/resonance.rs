//! The resonance world over zenoh in small: a sweep with every session
//! launched as processes (observer, patient, bender, recorder and
//! env-server), empathy 100 % and 0 %, the report drawn from the
//! recordings (with the raster from a saved brain), and the direction of
//! the effect; then the same world started one process per terminal, each
//! agent with its kind on its own command line. The full experiment is part
//! of `scripts/reproduce-all.sh`, a command people run, not a test.

use analysis::report::resonance::Session;
use integration_tests::*;
use std::time::Duration;

const EPISODES: &str = "world.episodes=40";

#[test]
fn a_small_sweep_over_zenoh_answers_bends_only_with_empathy() {
    let s = Scratch::new("resonance-pipeline");
    let base = repo().join("scenarios/resonance.toml");
    let (endpoint, id) =
        (format!("network.endpoint=\"tcp/127.0.0.1:{}\"", free_port()), format!("world.id=\"{}\"", world("res")));
    let args = [
        "--engine",
        "zenoh",
        "--param",
        "slots.0.agent.empathy=1.0,0.0",
        "--set",
        EPISODES,
        "--set",
        &endpoint,
        "--set",
        &id,
        "--set",
        "slots.0.save_brain=\"{out}/{run}.brain\"",
        "--jobs",
        "1",
    ];
    // A few seconds a session.
    let out = sweep(&s, &base, &args, Duration::from_secs(300));
    assert_every_recording_complete(&out);
    let docs = report(&s, "resonance", &out, &["--late", "40"]);
    let md = std::fs::read_to_string(docs.join("resonance.md")).expect("the report");
    assert!(md.contains("| empathic 100 % | 0.5 | 1 | wanderer | 1 |"), "{md}");
    assert!(md.contains("equal the recorded telemetry"), "the raster's replay agrees with the recording: {md}");
    let raster = std::fs::read_to_string(docs.join("resonance/raster.svg")).expect("the raster");
    assert!(raster.matches("<circle").count() > 500, "a raster of spikes");
    // The direction of the effect, read back from the recordings.
    let hit_rate = |name: &str| {
        let run = Session::read(&out.join(format!("{name}.mcap"))).expect("recording").expect("a resonance session");
        assert_eq!(run.episodes.len(), 40);
        assert!(run.gaps.is_empty(), "{:?}", run.gaps);
        let t = run.late(40);
        assert!(t.bends >= 30, "bends happen: {}", t.bends);
        t.hit_rate().expect("bends")
    };
    let (full, none) = (hit_rate("empathy1p0-seed1"), hit_rate("empathy0p0-seed1"));
    assert!(full >= 0.8 && full - none >= 0.5, "100 % answers {full:.2} of bends, 0 % {none:.2}");
}

#[test]
fn one_process_per_terminal_runs_the_same_world_as_the_launcher() {
    let s = Scratch::new("resonance-by-hand");
    let world = world("resh");
    let port = free_port();
    let text = std::fs::read_to_string(repo().join("scenarios/resonance.toml"))
        .expect("the scenario")
        .replace("id = \"res\"", &format!("id = \"{world}\""))
        .replace("episodes = 300", "episodes = 10")
        .replace("tcp/127.0.0.1:7462", &format!("tcp/127.0.0.1:{port}"));
    let manifest = s.path("resonance.toml");
    std::fs::write(&manifest, text).expect("manifest");
    let m = manifest.to_str().unwrap_or_default().to_string();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let summary = |rec: &std::path::Path| {
        let (status, out, err) = run(
            &s,
            "summary",
            "recorder",
            &["summary", rec.to_str().unwrap_or_default(), "--json"],
            Duration::from_secs(20),
        );
        assert!(status.success(), "incomplete recording {}: {err}", rec.display());
        serde_json::from_str::<serde_json::Value>(&out).expect("summary json")
    };
    let reference = s.path("launch.mcap");
    let (status, _, err) = run(
        &s,
        "launch",
        "env-server",
        &["launch", &m, "--out", reference.to_str().unwrap_or_default()],
        Duration::from_secs(60),
    );
    assert!(status.success(), "{err}");

    let rec = s.path("hand.mcap");
    let common = ["--world", world.as_str(), "--connect", endpoint.as_str()];
    let agent = |slot: &str, kind: &[&str]| {
        let mut args: Vec<&str> = common.to_vec();
        args.extend(["--slot", slot]);
        args.extend(kind);
        Proc::spawn(&s, slot, "agent", &args)
    };
    let mut procs = vec![
        agent("bender", &["bender"]),
        agent("observer", &["empathic", "--empathy", "0.95", "--set", "decision.step_decay=0.5"]),
        Proc::spawn(
            &s,
            "recorder",
            "recorder",
            &["record", "--world", &world, "--connect", &endpoint, "--file", rec.to_str().unwrap_or_default()],
        ),
        agent("patient", &["wanderer"]),
        Proc::spawn(&s, "server", "env-server", &["serve", &m]),
    ];
    for p in &mut procs {
        p.succeed(Duration::from_secs(60));
    }
    let (hand, launched) = (summary(&rec), summary(&reference));
    assert_eq!(hand, launched, "the hand-started world differs from the launched one");
    let episodes = hand.as_array().map_or(0, Vec::len);
    assert_eq!(episodes, 10, "{hand}");
}
