//! A sweep beyond one machine: the plan written without running it, its
//! shards run as separate processes in a shuffled order (one killed
//! mid-run and run again), merged, and equal run by run to the same plan
//! run as one shard (`recorder diff` on every pair).

use integration_tests::*;
use recording::sweep_dir::Done;
use std::path::Path;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(300);

fn s(p: &Path) -> &str {
    p.to_str().unwrap_or_default()
}

/// Plans a 6-run rescue sweep (3 empathy levels × 2 seeds) into `out`.
fn plan(sc: &Scratch, out: &Path) -> Vec<String> {
    let base = repo().join("scenarios/rescue-empathic.toml");
    let (status, stdout, err) = run(
        sc,
        &format!("plan-{}", out.file_name().and_then(|n| n.to_str()).unwrap_or("x")),
        "env-server",
        &[
            "sweep",
            s(&base),
            "--param",
            "slots.0.agent.empathy=0.5,0.75,0.95",
            "--set",
            "world.episodes=60",
            "--set",
            "self_experience.steps=40",
            "--seeds",
            "1,2",
            "--out",
            s(out),
            "--plan-only",
        ],
        LONG,
    );
    assert!(status.success(), "{err}");
    assert!(
        !out.join("sweep-done.json").exists()
            && std::fs::read_dir(out)
                .expect("dir")
                .flatten()
                .all(|e| { e.path().extension().is_none_or(|x| x != "mcap") }),
        "a plan runs nothing"
    );
    stdout.lines().map(|l| l.split('\t').nth(1).expect("a run's name").to_string()).collect()
}

fn shard(sc: &Scratch, dir: &Path, k: usize, n: usize, check: usize) -> Proc {
    let name = format!("shard-{k}-of-{n}-{}", dir.file_name().and_then(|n| n.to_str()).unwrap_or("x"));
    Proc::spawn(
        sc,
        &name,
        "env-server",
        &["sweep-shard", s(dir), "--shard", &format!("{k}/{n}"), "--jobs", "1", "--check", &check.to_string()],
    )
}

#[test]
fn shards_run_apart_in_any_order_resume_and_merge_into_the_one_machine_sweep() {
    let sc = Scratch::new("shards");
    let sharded = sc.path("sharded");
    let names = plan(&sc, &sharded);
    assert_eq!(names.len(), 6, "{names:?}");

    // Merging before anything ran names what is missing.
    let (status, _, err) = run(&sc, "merge-early", "env-server", &["sweep-merge", s(&sharded)], LONG);
    assert!(!status.success() && err.contains("6 of 6 runs are not complete"), "{err}");

    // First the plan run whole, as one shard (the one-machine sweep of it;
    // in the same directory, so the recordings name the same manifests),
    // its recordings set aside and its other outputs cleared.
    let whole = sc.path("whole");
    shard(&sc, &sharded, 1, 1, 0).succeed(LONG);
    std::fs::create_dir_all(&whole).expect("dir");
    for name in &names {
        let from = sharded.join(format!("{name}.mcap"));
        std::fs::rename(&from, whole.join(format!("{name}.mcap"))).expect("set aside");
        std::fs::remove_file(sharded.join(format!("{name}.json"))).expect("results");
    }
    std::fs::remove_dir_all(sharded.join("logs")).expect("logs");
    std::fs::remove_dir_all(sharded.join("shards")).expect("accounts");

    // Shard 2 of 3 is killed once its first run has begun, and run again.
    let mut cut = shard(&sc, &sharded, 2, 3, 0);
    let first = sharded.join(format!("{}.mcap", names[1]));
    let t = std::time::Instant::now();
    while !first.exists() && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    cut.kill9();
    for (k, check) in [(3, 1), (2, 0), (1, 1)] {
        let mut p = shard(&sc, &sharded, k, 3, check);
        p.succeed(LONG);
        if k == 2 {
            let planned = p.wait_for_event("shard_planned", Duration::from_secs(1));
            assert!(planned.number("runs").is_some_and(|n| n >= 1.0), "the cut run is redone: {planned:?}");
        }
    }
    // A shard whose runs are all complete does nothing more.
    let mut again = shard(&sc, &sharded, 1, 3, 0);
    again.succeed(LONG);
    let planned = again.wait_for_event("shard_planned", Duration::from_secs(1));
    assert_eq!(planned.number("runs"), Some(0.0), "{planned:?}");

    let (status, out, err) = run(&sc, "merge", "env-server", &["sweep-merge", s(&sharded)], LONG);
    assert!(status.success(), "{err}\n{out}");
    let done = Done::read(&sharded).expect("sweep-done.json");
    assert_eq!((done.runs, done.failed.len()), (6, 0), "{done:?}");
    assert_eq!(done.checked.len(), 2, "shards 1 and 3 each checked one of theirs: {done:?}");
    assert!(done.checked.iter().all(|c| c.matched), "{done:?}");
    assert_every_recording_complete(&sharded);

    for name in &names {
        let (a, b) = (sharded.join(format!("{name}.mcap")), whole.join(format!("{name}.mcap")));
        let (same, text) = recorder_diff(&sc, &a, &b);
        assert!(same, "{name}: {text}");
    }
    // Every results page reads the merged directory as a one-machine sweep's.
    assert_eq!(recording::sweep_dir::recordings(&sharded).expect("the plan").len(), 6);
}

/// The loopback ports of every run's manifest in `dir` (picked when the
/// plan was written).
fn planned_ports(dir: &Path) -> Vec<u16> {
    let mut ports = Vec::new();
    for e in std::fs::read_dir(dir.join("manifests")).expect("manifests").flatten() {
        let m = worlds::Manifest::load(&e.path()).expect("a planned manifest");
        ports.push(protocol::endpoint::TcpEndpoint::parse(&m.network.endpoint).expect("a TCP endpoint").port);
    }
    ports
}

#[test]
fn a_shard_on_a_host_where_the_plans_ports_are_taken_checks_on_ports_of_its_own() {
    let sc = Scratch::new("shard-ports");
    let capped = sc.path("capped");
    let whole = sc.path("whole");
    plan(&sc, &capped);
    plan(&sc, &whole);
    // Another process on the shard's host holds every port the plans name.
    let held: Vec<std::net::TcpListener> = [&capped, &whole]
        .iter()
        .flat_map(|d| planned_ports(d))
        .map(|p| std::net::TcpListener::bind(("127.0.0.1", p)).expect("hold a planned port"))
        .collect();
    assert_eq!(held.len(), 12);

    let shard = |dir: &Path, extra: &[&str]| {
        let mut args = vec!["sweep-shard", s(dir), "--shard", "1/1", "--jobs", "1", "--check", "1"];
        args.extend_from_slice(extra);
        let name = format!("shard-{}", dir.file_name().and_then(|n| n.to_str()).unwrap_or("x"));
        run(&sc, &name, "env-server", &args, LONG)
    };
    // A capped twin's manifest takes a port free here when it starts.
    let (status, _, err) = shard(&capped, &["--check-episodes", "5"]);
    assert!(status.success(), "{err}");
    let (status, out, err) = run(&sc, "merge", "env-server", &["sweep-merge", s(&capped)], LONG);
    assert!(status.success(), "{err}\n{out}");
    let done = Done::read(&capped).expect("sweep-done.json");
    assert_eq!((done.checked.len(), done.failed.len()), (1, 0), "{done:?}");
    assert!(done.checked.iter().all(|c| c.matched), "{done:?}");

    // A whole-session twin must record the plan's port: it says so.
    let (status, _, err) = shard(&whole, &[]);
    assert!(!status.success(), "a twin on a taken port cannot run");
    assert!(err.contains("is not free on this host") && err.contains("--check-episodes"), "{err}");
    drop(held);
}
