//! The cleanup world in small: an in-process sweep of players at empathy
//! 100 % and 0 %, the measures page drawn from the
//! recordings, and the direction of the effect; then a mixed world (an
//! empathic player, a scripted cleaner, a deceptive free-rider) started one
//! process per terminal over zenoh, which records what the launcher and the
//! in-process engine record, byte for byte. The full experiment is
//! `scripts/reproduce-cleanup.sh`, a command people run, not a test.

use integration_tests::*;
use std::path::Path;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(120);

/// Each task episode's collective return in a recording, from its summary.
fn collective(path: &Path) -> Vec<f64> {
    let rec = recording::reader::Recording::read(path).expect("recording");
    let summary = recorder::summary::summarize(&rec).expect("summary");
    let def = summary.def.expect("a world of this build");
    let i = def.headlines().iter().position(|(n, _)| *n == "collective").expect("a collective return");
    summary.episodes.iter().map(|p| def.headline(p).expect("measures")[i]).collect()
}

#[test]
fn a_small_sweep_and_its_page_show_empathy_raising_the_collective_return() {
    let s = Scratch::new("cleanup-pipeline");
    let base = repo().join("scenarios/cleanup.toml");
    let (endpoint, id) =
        (format!("network.endpoint=\"tcp/127.0.0.1:{}\"", free_port()), format!("world.id=\"{}\"", world("cleanup")));
    let args = [
        "--param",
        "slots.0.agent.empathy=1.0,0.0",
        "--set",
        "slots.1.agent.empathy={empathy}",
        "--set",
        "slots.2.agent.empathy={empathy}",
        "--set",
        "world.episodes=100",
        "--set",
        &endpoint,
        "--set",
        &id,
        // The zenoh twin of an in-process session is the second test's
        // (a debug build runs this world over zenoh at about 100 ticks a
        // second, so a twin here would cost two minutes).
        "--check",
        "0",
        "--seeds",
        "1,2",
        "--jobs",
        "2",
    ];
    // Seconds in-process.
    let out = sweep(&s, &base, &args, Duration::from_secs(300));
    assert_every_recording_complete(&out);
    let done = recording::sweep_dir::Done::read(&out).expect("sweep-done.json");
    assert!(done.ok() && done.failed.is_empty(), "{}", done.describe());
    let docs = report(&s, "measures", &out, &["--name", "cleanup", "--late", "50"]);
    let md = std::fs::read_to_string(docs.join("cleanup.md")).expect("the page");
    assert!(md.contains("| collective |") && md.contains("| 1, 2 |"), "{md}");
    let svg = std::fs::read_to_string(docs.join("cleanup/sweep-collective.svg")).expect("a figure");
    assert!(svg.starts_with("<svg"), "a drawn figure");
    // The direction of the effect over the last 50 episodes, seed by seed.
    let late = |name: &str| {
        let c = collective(&out.join(format!("{name}.mcap")));
        assert_eq!(c.len(), 100);
        c[50..].iter().sum::<f64>() / 50.0
    };
    for seed in [1, 2] {
        let full = late(&format!("empathy1p0-seed{seed}"));
        let none = late(&format!("empathy0p0-seed{seed}"));
        assert!(full > none + 1.0, "seed {seed}: the collective return at empathy 100 % {full:.2}, at 0 % {none:.2}");
    }
}

#[test]
fn a_mixed_world_one_process_per_terminal_records_what_the_launcher_and_the_engine_record() {
    let s = Scratch::new("cleanup-by-hand");
    let world = world("cleanh");
    let port = free_port();
    let text = std::fs::read_to_string(repo().join("scenarios/cleanup.toml"))
        .expect("the scenario")
        .replace("id = \"cleanup\"", &format!("id = \"{world}\""))
        .replace("episodes = 1000", "episodes = 10")
        .replace("steps = 300", "steps = 40")
        .replace("tcp/127.0.0.1:7478", &format!("tcp/127.0.0.1:{port}"))
        .replace(
            "name = \"p2\"\nrole = \"player\"\nagent = { kind = \"empathic\", empathy = 1.0 }",
            "name = \"p2\"\nrole = \"player\"\nagent = { kind = \"cleaner\", share = 0.2 }",
        )
        .replace(
            "name = \"p3\"\nrole = \"player\"\nagent = { kind = \"empathic\", empathy = 1.0 }",
            "name = \"p3\"\nrole = \"player\"\nagent = { kind = \"deceptive\", deception = 0.5 }",
        );
    assert!(text.contains("cleaner") && text.contains("deceptive"), "the mix is in the manifest");
    let manifest = s.path("cleanup.toml");
    std::fs::write(&manifest, text).expect("manifest");
    let m = manifest.to_str().unwrap_or_default().to_string();
    let endpoint = format!("tcp/127.0.0.1:{port}");

    let launched = s.path("launch.mcap");
    let (status, _, err) =
        run(&s, "launch", "env-server", &["launch", &m, "--out", launched.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "{err}");

    let hand = s.path("hand.mcap");
    let common = ["--world", world.as_str(), "--connect", endpoint.as_str()];
    let agent = |slot: &str, kind: &[&str]| {
        let mut args: Vec<&str> = common.to_vec();
        args.extend(["--slot", slot]);
        args.extend(kind);
        Proc::spawn(&s, slot, "agent", &args)
    };
    let mut procs = vec![
        agent("p3", &["deceptive", "--deception", "0.5"]),
        Proc::spawn(
            &s,
            "recorder",
            "recorder",
            &["record", "--world", &world, "--connect", &endpoint, "--file", hand.to_str().unwrap_or_default()],
        ),
        agent("p1", &["empathic", "--empathy", "1.0"]),
        Proc::spawn(&s, "server", "env-server", &["serve", &m]),
        agent("p2", &["cleaner", "--share", "0.2"]),
    ];
    for p in &mut procs {
        p.succeed(LONG);
    }
    let simulated = s.path("simulate.mcap");
    let (status, _, err) =
        run(&s, "simulate", "env-server", &["simulate", &m, "--out", simulated.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "{err}");
    for (a, b) in [(&hand, &launched), (&hand, &simulated)] {
        let (same, out) = recorder_diff(&s, a, b);
        assert!(same, "{} and {} differ: {out}", a.display(), b.display());
    }
    let (status, out, err) = run(&s, "summary", "recorder", &["summary", hand.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "the recording is complete: {err}");
    assert!(out.contains("collective return"), "{out}");
    assert_eq!(collective(&hand).len(), 10);
}
