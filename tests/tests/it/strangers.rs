//! Outside clients that pass for an agent or a recorder without being one
//! (the official Python zenoh binding, on loopback), and the restarts that
//! must get every real process its place back.

use integration_tests::{code, demo_manifest, free_port, python, repo, run_python, wait_until, world, Proc, Scratch};
use protocol::exit::Code;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(60);

fn spawn_python(args: &[&str]) -> std::process::Child {
    std::process::Command::new(python())
        .arg(repo().join("tests/py/stranger.py"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("python")
}

#[test]
fn a_join_that_never_becomes_an_agent_loses_its_slot_to_the_honest_one() {
    let s = Scratch::new("stranger-join");
    let world = world("stranger");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 5, "");
    let m = manifest.to_str().unwrap_or_default();
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", m, "--start-timeout", "60"]);
    server.wait_for_event("serving", LONG);
    // One raw join for the wanderer's slot, under another id, with no token
    // and never a Ready; the stranger stays connected, doing nothing.
    let version = protocol::PROTOCOL_VERSION.to_string();
    let (status, out, err) =
        run_python("stranger.py", &["join", &endpoint, &world, "squatter", "wanderer", &version, "8"], LONG);
    assert!(status.success(), "{err}");
    assert!(out.contains("\"welcomed\": true"), "the stranger got a Welcome: {out}");
    // It loses the slot within the token grace, and the world is whole
    // again with the real processes.
    server.wait_for_event_where("holder_expired", |e| e.field("agent").as_deref() == Some("squatter"), LONG);
    let rec = s.path("r.mcap");
    let mut helper =
        Proc::spawn(&s, "helper", "agent", &["--world", &world, "--slot", "helper", "--connect", &endpoint]);
    let mut wanderer =
        Proc::spawn(&s, "wanderer", "agent", &["--world", &world, "--slot", "wanderer", "--connect", &endpoint]);
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &["record", "--world", &world, "--connect", &endpoint, "--file", rec.to_str().unwrap_or_default()],
    );
    server.succeed(LONG);
    helper.succeed(LONG);
    wanderer.succeed(LONG);
    recorder.succeed(LONG);
}

#[test]
fn a_killed_recorders_token_held_by_a_stranger_does_not_start_a_world() {
    let s = Scratch::new("stranger-recorder");
    let world = world("recsquat");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 5, "");
    let m = manifest.to_str().unwrap_or_default();
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", m, "--start-timeout", "20"]);
    server.wait_for_event("serving", LONG);
    // The stranger declares the recorder's token first (so no delete is
    // ever seen for that key), then the real recorder proves itself.
    let ready = s.path("token");
    let key = format!("empathy/{world}/alive/recorder/main");
    let mut stranger = spawn_python(&["token", &endpoint, &key, "30", ready.to_str().unwrap_or_default()]);
    wait_until("the stranger's token", LONG, || ready.exists());
    let rec = s.path("r.mcap");
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &["record", "--world", &world, "--connect", &endpoint, "--file", rec.to_str().unwrap_or_default()],
    );
    recorder.wait_for_event("counted", LONG);
    recorder.kill9();
    // Past the proof's freshness, the agents come: the token is still
    // there, the recorder is not, and the world must not start.
    std::thread::sleep(Duration::from_millis(protocol::limits::RECORDER_PROOF_FRESH_MS + 1000));
    let _helper = Proc::spawn(&s, "helper", "agent", &["--world", &world, "--slot", "helper", "--connect", &endpoint]);
    let _wanderer =
        Proc::spawn(&s, "wanderer", "agent", &["--world", &world, "--slot", "wanderer", "--connect", &endpoint]);
    assert_eq!(code(server.wait(LONG)), Some(Code::Failure), "{}", server.stderr());
    assert!(server.events().iter().all(|e| !e.is("started")), "no session ran: {}", server.stderr());
    let last_wait = server.events().into_iter().rfind(|e| e.is("waiting"));
    assert_eq!(last_wait.and_then(|e| e.field("missing")).as_deref(), Some("a recorder"), "{}", server.stderr());
    let _ = stranger.kill();
    let _ = stranger.wait();
}

#[test]
fn a_false_refusal_before_the_env_server_is_up_does_not_end_an_agent() {
    let s = Scratch::new("false-refusal");
    let world = world("falserefusal");
    let (router_port, port) = (free_port(), free_port());
    let router = format!("tcp/127.0.0.1:{router_port}");
    let manifest = demo_manifest(&s, &world, port, 5, "");
    let m = manifest.to_str().unwrap_or_default();
    let refusal = protocol::JoinReply::Refused(protocol::Refusal {
        reason: protocol::RefusalReason::SlotTaken,
        detail: "slot `wanderer` is held by agent mallory".to_string(),
    });
    let hex: String = protocol::encode(&refusal).iter().map(|b| format!("{b:02x}")).collect();
    let ready = s.path("ready");
    let mut router_proc = std::process::Command::new(python())
        .arg(repo().join("tests/py/hostile_router.py"))
        .args([router.as_str(), world.as_str(), "0", &format!("join={hex}"), &format!("ready={}", ready.display())])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("python");
    wait_until("the hostile router to listen", LONG, || ready.exists());
    let client = ["--mode", "client", "--connect", &router];
    // The agents first: only the false refusals answer them.
    let mut helper =
        Proc::spawn(&s, "helper", "agent", &[&["--world", &world, "--slot", "helper"][..], &client[..]].concat());
    let mut wanderer =
        Proc::spawn(&s, "wanderer", "agent", &[&["--world", &world, "--slot", "wanderer"][..], &client[..]].concat());
    wanderer.wait_for_event("unproven_refusal", LONG);
    std::thread::sleep(Duration::from_secs(2));
    let mut server = Proc::spawn(&s, "server", "env-server", &[&["serve", m][..], &client[..]].concat());
    let rec = s.path("r.mcap");
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &[&["record", "--world", &world, "--file", rec.to_str().unwrap_or_default()][..], &client[..]].concat(),
    );
    // With the env-server's key there, a false refusal is dropped and a
    // true one still ends an agent (one asking for the held helper slot
    // under another id gets both).
    server.wait_for_event("started", LONG);
    let mut intruder = Proc::spawn(
        &s,
        "intruder",
        "agent",
        &[&["--world", &world, "--slot", "helper", "--id", "intruder"][..], &client[..]].concat(),
    );
    assert_eq!(code(intruder.wait(LONG)), Some(Code::Refused), "{}", intruder.stderr());
    assert!(intruder.events().iter().any(|e| e.is("forged_refusal")), "{}", intruder.stderr());
    let refused = intruder.events().into_iter().find(|e| e.is("refused")).expect("refused");
    let why = refused.field("message").unwrap_or_default();
    assert!(why.contains("SlotTaken") && !why.contains("mallory"), "the env-server's refusal: {why}");
    server.succeed(LONG);
    helper.succeed(LONG);
    wanderer.succeed(LONG);
    recorder.succeed(LONG);
    let _ = router_proc.kill();
    let _ = router_proc.wait();
}

#[test]
fn a_token_squatted_on_a_killed_agents_id_does_not_lock_out_its_restart() {
    let s = Scratch::new("stranger-agent-token");
    let world = world("agentsquat");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 5, "");
    let m = manifest.to_str().unwrap_or_default();
    // No recorder yet: the world waits with both agents seated and ready.
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", m]);
    server.wait_for_event("serving", LONG);
    let agent =
        |name: &str| Proc::spawn(&s, name, "agent", &["--world", &world, "--slot", name, "--connect", &endpoint]);
    let mut helper = agent("helper");
    let mut wanderer = agent("wanderer");
    wanderer.wait_for_event("joined", LONG);
    // A stranger holds the wanderer's token too, then the wanderer dies:
    // its id stays "alive" for anyone who trusts tokens.
    let ready = s.path("token");
    let key = format!("empathy/{world}/alive/agent/wanderer");
    let mut stranger = spawn_python(&["token", &endpoint, &key, "60", ready.to_str().unwrap_or_default()]);
    wait_until("the stranger's token", LONG, || ready.exists());
    wanderer.kill9();
    // Its restart gets the slot back once the old process has been silent
    // (no signed message) for HOLDER_SILENT_MS.
    let mut restarted = agent("wanderer");
    restarted.wait_for_event("joined", LONG);
    let rec = s.path("r.mcap");
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &["record", "--world", &world, "--connect", &endpoint, "--file", rec.to_str().unwrap_or_default()],
    );
    server.succeed(LONG);
    helper.succeed(LONG);
    restarted.succeed(LONG);
    recorder.succeed(LONG);
    let _ = stranger.kill();
    let _ = stranger.wait();
}

#[test]
fn replayed_env_server_messages_are_refused_and_counted() {
    let s = Scratch::new("replay");
    let world = world("replay");
    let (router_port, port) = (free_port(), free_port());
    let router = format!("tcp/127.0.0.1:{router_port}");
    let manifest = demo_manifest(&s, &world, port, 60, "pace_ms = 10");
    let m = manifest.to_str().unwrap_or_default();
    // A router with no access control: anyone connected may publish.
    let mut router_proc = Proc::spawn(&s, "router", "env-server", &["router", "--listen", &router]);
    let client = ["--mode", "client", "--connect", &router];
    let rec = s.path("r.mcap");
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &[&["record", "--world", &world, "--file", rec.to_str().unwrap_or_default()][..], &client[..]].concat(),
    );
    let mut server = Proc::spawn(&s, "server", "env-server", &[&["serve", m][..], &client[..]].concat());
    let mut helper =
        Proc::spawn(&s, "helper", "agent", &[&["--world", &world, "--slot", "helper"][..], &client[..]].concat());
    let mut wanderer =
        Proc::spawn(&s, "wanderer", "agent", &[&["--world", &world, "--slot", "wanderer"][..], &client[..]].concat());
    server.wait_for_event("started", LONG);
    // Two seconds captured, then replayed over and over while the world runs.
    let (status, out, err) = run_python("replayer.py", &[&router, &world, "wanderer", "2", "6"], LONG);
    assert!(status.success(), "{err}");
    let got: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert!(got["captured"].as_u64().is_some_and(|n| n > 10), "{got}");
    server.succeed(LONG);
    helper.succeed(LONG);
    wanderer.succeed(LONG);
    recorder.succeed(LONG);
    // The wanderer did not act on a replayed observation, the recorder kept
    // none of them, counted them, and the file is complete.
    assert!(wanderer.events().iter().any(|e| e.is("replayed_observation")), "{}", wanderer.stderr());
    let r = recording::reader::Recording::read(&rec).expect("recording");
    let replayed: u64 =
        r.meta("recording-end").and_then(|m| m.get("replayed")).and_then(|v| v.parse().ok()).unwrap_or(0);
    assert!(replayed > 10, "the recorder counted the replays: {replayed}");
    let w = protocol::WorldId::new(world).expect("id");
    let end = integration_tests::session_end(&r, &w);
    assert_eq!(end.stats.stale, 0, "no action answered a replayed observation: {:?}", end.stats);
    let (status, out, _) =
        integration_tests::run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "{out}");
    router_proc.kill9();
}
