//! The in-process engine against the runtime: `env-server simulate` writes
//! the recording `recorder record` writes over zenoh (checked with
//! `recorder diff`, which must also see a difference where there is one),
//! carries brains from one session to the next, and a local sweep proves
//! itself by re-running a session over zenoh.

use integration_tests::*;
use recording::sweep_dir::Done;
use std::path::{Path, PathBuf};
use std::time::Duration;

const LONG: Duration = Duration::from_secs(300);

/// The empathic rescue manifest, short, in world `world` on a free port,
/// with root seed `seed`.
fn empathic_manifest(s: &Scratch, world: &str, seed: u64) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/rescue-empathic.toml"))
        .expect("manifest")
        .replace("id = \"empathic\"", &format!("id = \"{world}\""))
        .replace("seed = 1\n", &format!("seed = {seed}\n"))
        .replace("tcp/127.0.0.1:7461", &format!("tcp/127.0.0.1:{}", free_port()))
        .replace("episodes = 2000", "episodes = 25")
        .replace("[self_experience]\nsteps = 300", "[self_experience]\nsteps = 40");
    let path = s.path(&format!("{world}-seed{seed}.toml"));
    std::fs::write(&path, text).expect("write");
    path
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap_or_default()
}

#[test]
fn the_in_process_recording_is_the_one_the_recorder_writes_over_zenoh() {
    let sc = Scratch::new("local-vs-zenoh");
    let world = world("twin");
    let m = empathic_manifest(&sc, &world, 1);
    let (local, zenoh) = (sc.path("local.mcap"), sc.path("zenoh.mcap"));
    let (status, _, err) = run(&sc, "simulate", "env-server", &["simulate", s(&m), "--out", s(&local)], LONG);
    assert!(status.success(), "{err}");
    let (status, _, err) = run(&sc, "launch", "env-server", &["launch", s(&m), "--out", s(&zenoh)], LONG);
    assert!(status.success(), "{err}");

    let (status, out, err) = run(&sc, "diff", "recorder", &["diff", s(&local), s(&zenoh)], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Done), "the recordings differ:\n{out}{err}");
    // Every channel, the brains' telemetry and the session's start and end included.
    let rec = recording::reader::Recording::read(&local).expect("read");
    let topics: std::collections::BTreeSet<&str> = rec.messages.iter().map(|m| &*m.topic).collect();
    for needed in ["/truth", "/episode", "/session", "/brain/helper", "/obs/helper", "/shown/helper"] {
        assert!(topics.iter().any(|t| t.ends_with(needed)), "{needed} missing from {topics:?}");
    }
    assert_eq!(rec.meta("session").and_then(|m| m.get("engine")).map(String::as_str), Some("local"));
    // The recorder's own analyses read the in-process file unchanged.
    assert_eq!(summarised_episodes(&sc, &local), 25);
}

/// The learning liar and learned trust are as deterministic as the
/// brains: the in-process session and the one over zenoh record the same
/// bytes, their telemetry included, and the liar's learned brain is saved.
#[test]
fn a_learning_liar_records_the_same_in_process_and_over_zenoh() {
    let sc = Scratch::new("liar-twins");
    let world = world("liar");
    let m = empathic_manifest(&sc, &world, 2);
    let saved = sc.path("liar.brain");
    let text = std::fs::read_to_string(&m)
        .expect("manifest")
        .replace("start_beside_danger = true", "start_beside_danger = true\nattention_reward = 2.0")
        .replace("kind = \"empathic\", empathy = 0.95 }", "kind = \"empathic\", empathy = 0.95, trust = true }")
        .replace(
            "agent = { kind = \"wanderer\" }",
            &format!("agent = {{ kind = \"deceptive-learner\" }}\nsave_brain = {:?}", s(&saved)),
        );
    assert!(
        text.contains("deceptive-learner") && text.contains("attention_reward") && text.contains("trust"),
        "{text}"
    );
    std::fs::write(&m, text).expect("write");
    let (local, zenoh) = (sc.path("local.mcap"), sc.path("zenoh.mcap"));
    let (status, _, err) = run(&sc, "simulate", "env-server", &["simulate", s(&m), "--out", s(&local)], LONG);
    assert!(status.success(), "{err}");
    let in_process = std::fs::read(&saved).expect("the in-process session saved the liar");
    let _ = std::fs::remove_file(&saved);
    let (status, _, err) = run(&sc, "launch", "env-server", &["launch", s(&m), "--out", s(&zenoh)], LONG);
    assert!(status.success(), "{err}");
    let (status, out, err) = run(&sc, "diff", "recorder", &["diff", s(&local), s(&zenoh)], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Done), "the recordings differ:\n{out}{err}");
    assert_eq!(std::fs::read(&saved).expect("the agent process saved the liar"), in_process, "the saved brains differ");
    let rec = recording::reader::Recording::read(&local).expect("read");
    assert!(rec.messages.iter().any(|m| m.topic.ends_with("/brain/wanderer")), "the liar's telemetry is recorded");
    let start = rec
        .messages
        .iter()
        .find_map(|m| match protocol::decode::<protocol::SessionEvent>(&m.data) {
            Ok(protocol::SessionEvent::Start(s)) => Some(s),
            _ => None,
        })
        .expect("a session start");
    let helper = start.slots.iter().find_map(|x| x.holder.as_ref().filter(|h| h.agent.as_str() == "helper"));
    assert!(helper.is_some_and(|h| h.telemetry.iter().any(|n| n == "trust_level")), "the helper learned trust");
}

#[test]
fn recorder_diff_reports_where_two_sessions_part() {
    let sc = Scratch::new("diff-differs");
    let world = world("part");
    let (a, b) = (sc.path("a.mcap"), sc.path("b.mcap"));
    for (seed, out) in [(1, &a), (2, &b)] {
        let m = empathic_manifest(&sc, &world, seed);
        let (status, _, err) =
            run(&sc, &format!("sim{seed}"), "env-server", &["simulate", s(&m), "--out", s(out)], LONG);
        assert!(status.success(), "{err}");
    }
    let (status, out, _) = run(&sc, "diff", "recorder", &["diff", s(&a), s(&b)], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Different), "differing recordings exit 7:\n{out}");
    let read = |p: &std::path::Path| recording::reader::Recording::read(p).expect("read");
    let d = recording::diff::diff(&read(&a), &read(&b));
    assert!(d.differences.iter().any(|d| d.channel.ends_with("/truth")), "the truth channel differs: {d:?}");
    assert!(d.differences.iter().any(|d| d.channel == "metadata session"), "so does the seed: {d:?}");
    // A file against itself is the same.
    let (status, out, _) = run(&sc, "self", "recorder", &["diff", s(&a), s(&a)], LONG);
    assert!(status.success(), "{out}");
    // And a file that is not a recording is an error, not a difference.
    std::fs::write(sc.path("junk.mcap"), b"not mcap").expect("write");
    let (status, _, err) = run(&sc, "junk", "recorder", &["diff", s(&a), s(&sc.path("junk.mcap"))], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Failure), "{err}");
}

#[test]
fn simulate_carries_a_trained_brain_into_a_test_session() {
    // As a new user would: train with the shipped manifest's save_brain,
    // then run the test manifest that loads it, both in-process.
    let sc = Scratch::new("simulate-brains");
    let train = std::fs::read_to_string(repo().join("scenarios/deception-train.toml"))
        .expect("manifest")
        .replace("episodes = 2000", "episodes = 60")
        .replace("steps = 300", "steps = 60");
    std::fs::write(sc.path("train.toml"), train).expect("write");
    std::fs::copy(repo().join("scenarios/deception-test.toml"), sc.path("test.toml")).expect("copy");
    let (status, _, err) = run(&sc, "test-first", "env-server", &["simulate", "test.toml", "--no-record"], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Usage), "no brain yet: refused up front\n{err}");
    let refusal = event(&err, "usage").and_then(|e| e.field("message")).unwrap_or_default();
    assert!(refusal.contains("load_brain") && refusal.contains("helper.brain"), "names the field and file: {err}");
    let (status, _, err) = run(&sc, "train", "env-server", &["simulate", "train.toml", "--out", "train.mcap"], LONG);
    assert!(status.success(), "{err}");
    let brain = std::fs::read(sc.path("helper.brain")).expect("the brain was saved");
    assert!(brain.len() > 1000);
    let (status, _, err) = run(&sc, "test", "env-server", &["simulate", "test.toml", "--out", "test.mcap"], LONG);
    assert!(status.success(), "{err}");
    assert_eq!(event(&err, "session_end").and_then(|e| e.number("episodes")), Some(10.0), "{err}");
}

#[test]
fn a_local_sweep_checks_a_session_over_zenoh_brains_included() {
    let sc = Scratch::new("local-sweep");
    let out = sc.path("sweep");
    let base = repo().join("scenarios/deception-train.toml");
    let (status, _, err) = run(
        &sc,
        "sweep",
        "env-server",
        &[
            "sweep",
            s(&base),
            "--param",
            "slots.0.agent.defence=false,true",
            "--set",
            "world.episodes=80",
            "--set",
            "self_experience.steps=60",
            "--set",
            "slots.0.save_brain=\"{out}/{run}.brain\"",
            "--engine",
            "local",
            "--check",
            "1",
            "--out",
            s(&out),
        ],
        LONG,
    );
    assert!(status.success(), "{err}");
    let done = Done::read(&out).expect("sweep-done.json");
    assert_eq!(done.engine, recording::session_file::EngineKind::Local);
    assert_eq!(done.checked.len(), 1, "{done:?}");
    assert!(done.checked[0].matched, "{:?}", done.checked[0].differences);
    assert!(done.checked[0].twin.is_file());
    for run in ["defencefalse-seed1", "defencetrue-seed1"] {
        assert!(out.join(format!("{run}.mcap")).is_file(), "{run}");
        assert!(out.join(format!("{run}.brain")).is_file(), "{run}'s brain");
        assert!(out.join(format!("{run}.json")).is_file(), "{run}'s results");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".local") || n.ends_with(".zenoh"))
        .collect();
    assert!(leftovers.is_empty(), "the twin's brains were compared and removed: {leftovers:?}");
}

/// `--check-episodes`: the twin holds the session's first episodes only,
/// run again in-process and over zenoh, brains saved beside the twin and
/// not over the sweep's.
#[test]
fn a_twin_of_the_first_episodes_runs_them_in_both_engines() {
    let sc = Scratch::new("capped-twin");
    let out = sc.path("sweep");
    let base = repo().join("scenarios/deception-train.toml");
    let (status, _, err) = run(
        &sc,
        "sweep",
        "env-server",
        &[
            "sweep",
            s(&base),
            "--set",
            "world.episodes=40",
            "--set",
            "self_experience.steps=30",
            "--set",
            "slots.0.save_brain=\"{out}/{run}.brain\"",
            "--check-episodes",
            "6",
            "--out",
            s(&out),
        ],
        LONG,
    );
    assert!(status.success(), "{err}");
    let done = Done::read(&out).expect("sweep-done.json");
    let check = &done.checked[0];
    assert!(check.matched, "{:?}", check.differences);
    assert_eq!(check.episodes, Some(6));
    assert!(done.describe().contains("(their first 6 task episodes, in both engines)"), "{}", done.describe());
    let twins = out.join("twins");
    let capped = std::fs::read_to_string(twins.join("seed1.capped.toml")).expect("the capped manifest");
    assert!(capped.contains("episodes = 6"), "{capped}");
    for rec in [twins.join("seed1.local.mcap"), check.twin.clone()] {
        assert_eq!(summarised_episodes(&sc, &rec), 6, "{}", rec.display());
    }
    assert_eq!(summarised_episodes(&sc, &out.join("seed1.mcap")), 40, "the sweep's own session is whole");
    assert!(out.join("seed1.brain").is_file() && twins.join("seed1.slot0.brain").is_file());
    assert!(!twins.join("seed1.slot0.brain.zenoh").exists(), "the two engines saved the same brain");
}

#[test]
fn a_local_sweep_without_checks_says_so() {
    let sc = Scratch::new("check0");
    let base = repo().join("scenarios/rescue-demo.toml");
    let out = sc.path("o");
    let (status, _, err) = run(
        &sc,
        "sweep",
        "env-server",
        &["sweep", s(&base), "--param", "world.episodes=3", "--check", "0", "--out", s(&out)],
        LONG,
    );
    assert!(status.success(), "{err}");
    assert!(event(&err, "unchecked_sweep").is_some(), "it warns: {err}");
    let done = Done::read(&out).expect("sweep-done.json");
    assert!(done.checked.is_empty());
}

/// How many episodes `recorder summary --json` finds in a recording that it
/// judges complete.
fn summarised_episodes(sc: &Scratch, rec: &std::path::Path) -> usize {
    let (status, out, err) = run(sc, "summary", "recorder", &["summary", "--json", s(rec)], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Done), "{out}{err}");
    serde_json::from_str::<serde_json::Value>(&out).expect("json").as_array().map_or(0, Vec::len)
}
