//! Each process runs zenoh's threads as its role says
//! (`protocol::zenoh_threads`), read from the threads' names in /proc
//! while a demo world plays: zenoh names a pool's threads `rx-0`, `acc-0`…

use integration_tests::*;
use std::collections::BTreeSet;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(60);

/// The zenoh pools a process has threads of (`rx`, `tx`, `acc`, `app`,
/// `net`), from the names of its threads.
fn pools(pid: u32) -> BTreeSet<String> {
    let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).expect("the process's threads");
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
        .filter_map(|name| {
            let (pool, n) = name.trim().split_once('-')?;
            let zenoh = ["rx", "tx", "acc", "app", "net"].contains(&pool) && n.parse::<u32>().is_ok();
            zenoh.then(|| pool.to_string())
        })
        .collect()
}

#[test]
fn the_world_reads_and_accepts_on_one_pool_and_the_agent_runs_zenoh_on_one() {
    let s = Scratch::new("zenoh-threads");
    let world = world("threads");
    let port = free_port();
    // Long enough to be read mid-session; the processes are killed after.
    let manifest = demo_manifest(&s, &world, port, 100_000, "");
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let w = Demo::start(&s, &manifest, &world, &s.path("rec.mcap"), straight_to(&endpoint));
    w.server.wait_for_event("started", LONG);
    let set = |v: &[&str]| v.iter().map(|p| p.to_string()).collect::<BTreeSet<_>>();
    // The world's process: `acc`, `app` and `net` handed over to `rx`,
    // `tx` apart, our own runtime beside them.
    assert_eq!(pools(w.server.pid()), set(&["rx", "tx"]), "the env-server's zenoh pools");
    // The agent: every pool on `tx`.
    assert_eq!(pools(w.helper.pid()), set(&["tx"]), "an agent's zenoh pools");
    // The recorder keeps zenoh's own (it listens on nothing, so no `acc`).
    assert_eq!(pools(w.recorder.pid()), set(&["rx", "tx", "app", "net"]), "the recorder's zenoh pools");
}

/// A layout the user chose is theirs: `ZENOH_RUNTIME='()'` gives the
/// env-server zenoh's own pools back, the acceptor's among them.
#[test]
fn a_zenoh_runtime_the_user_set_is_left_alone() {
    let s = Scratch::new("zenoh-threads-user");
    let world = world("threadsuser");
    let manifest = demo_manifest(&s, &world, free_port(), 10, "");
    let m = manifest.to_str().expect("a UTF-8 path");
    let server = Proc::spawn_with_env(&s, "server", "env-server", &["serve", m], &[("ZENOH_RUNTIME", "()")]);
    // It listens at once and waits for its agents; the acceptor starts
    // with the listener.
    let until = std::time::Instant::now() + LONG;
    let mut seen = pools(server.pid());
    while !seen.contains("acc") && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(50));
        seen = pools(server.pid());
    }
    drop(server);
    assert!(seen.contains("acc") && seen.contains("app"), "zenoh's own pools: {seen:?}");
}
