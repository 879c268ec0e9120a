//! Faults: an agent killed mid-episode, the env-server killed, the recorder
//! killed. The documented policies (ARCHITECTURE.md, "Faults") are what
//! these tests check.

use integration_tests::*;
use protocol::exit::Code;
use protocol::keys;
use protocol::{decode, ActSource, LeaveReason, RosterChange, RosterEvent, SessionEvent, WorldId};
use recording::reader::Recording;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(60);

fn start(s: &Scratch, manifest: &str, world: &str, endpoint: &str, rec: &str) -> Demo {
    let pop = Demo::start(s, std::path::Path::new(manifest), world, std::path::Path::new(rec), straight_to(endpoint));
    pop.recorder.wait_for_event("recording", LONG);
    pop
}

#[test]
fn an_agent_killed_mid_episode_leaves_the_world_running_and_can_come_back() {
    let s = Scratch::new("kill-agent");
    let world = world("killagent");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 60, "pace_ms = 5");
    let m = manifest.to_str().unwrap_or_default();
    let rec = s.path("rec.mcap");
    let mut pop = start(&s, m, &world, &endpoint, rec.to_str().unwrap_or_default());
    wait_for_messages(&rec, 50, LONG);
    pop.wanderer.kill9();
    pop.server.wait_for_event("agent_vanished", Duration::from_secs(10));
    let mut back =
        Proc::spawn(&s, "wanderer-again", "agent", &["--world", &world, "--slot", "wanderer", "--connect", &endpoint]);
    back.wait_for_event_where("joined", |e| e.field("slot").as_deref() == Some("wanderer"), Duration::from_secs(20));
    pop.server.succeed(LONG);
    pop.helper.succeed(LONG);
    back.succeed(LONG);
    pop.recorder.succeed(LONG);
    let end = event(&pop.server.stderr(), "session_end").expect("the session's end");
    assert_eq!(end.number("episodes"), Some(60.0), "the world finished every episode");

    let w = WorldId::new(world.clone()).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let roster: Vec<RosterEvent> = r.topic(&keys::roster(&w)).map(|m| decode(&m.data).expect("roster")).collect();
    let left = roster
        .iter()
        .position(|e| e.agent.as_str() == "wanderer" && e.change == RosterChange::Left(LeaveReason::Vanished))
        .expect("the kill is recorded as the wanderer vanishing");
    assert!(
        roster[left..]
            .iter()
            .any(|e| e.agent.as_str() == "wanderer" && matches!(e.change, RosterChange::Joined { .. })),
        "the wanderer's return is recorded: {roster:?}"
    );
    let shown = shown(&r, &w, "wanderer");
    let first_vacant =
        shown.iter().position(|a| a.source == ActSource::Vacant).expect("the empty slot was filled with Stay");
    assert!(
        shown[first_vacant..].iter().any(|a| a.source == ActSource::Agent),
        "after coming back, the wanderer acts again"
    );
    assert!(shown.iter().filter(|a| a.source == ActSource::Vacant).all(|a| a.act == protocol::Act::STAY));
    let (status, out, _) = run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "{out}");
}

#[test]
fn a_killed_env_server_is_reported_and_agents_rejoin_its_successor() {
    let s = Scratch::new("kill-server");
    let world = world("killserver");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let long = demo_manifest(&s, &world, port, 100_000, "pace_ms = 5");
    let rec = s.path("first.mcap");
    let mut pop = start(&s, long.to_str().unwrap_or_default(), &world, &endpoint, rec.to_str().unwrap_or_default());
    wait_for_messages(&rec, 50, LONG);
    pop.server.kill9();

    // The recorder says so, closes its file, exits 3; the file is readable.
    let status = pop.recorder.wait(Duration::from_secs(20));
    assert_eq!(code(status), Some(Code::ServerLost), "{}", pop.recorder.stderr());
    assert!(event(&pop.recorder.stderr(), "server_gone").is_some(), "{}", pop.recorder.stderr());
    let r = Recording::read(&rec).expect("a readable recording");
    assert!(r.truncated.is_none(), "closed properly: {:?}", r.truncated);
    assert_eq!(r.metadata.last().and_then(|(_, m)| m.get("reason")).map(String::as_str), Some("server-lost"));
    let (status, out, err) =
        run(&s, "summary", "recorder", &["summary", "--json", rec.to_str().unwrap_or_default()], LONG);
    assert_eq!(code(status), Some(Code::Incomplete), "an incomplete session is reported as such: {out}");
    assert!(event(&err, "incomplete").is_some(), "{err}");

    // The agents say so and wait; a new env-server gets them back.
    pop.helper.wait_for_event("server_gone", Duration::from_secs(10));
    pop.wanderer.wait_for_event("server_gone", Duration::from_secs(10));
    let short = s.path("short.toml");
    std::fs::write(
        &short,
        std::fs::read_to_string(&long).expect("manifest").replace("episodes = 100000", "episodes = 5"),
    )
    .expect("write");
    let rec2 = s.path("second.mcap");
    let mut server = Proc::spawn(&s, "server2", "env-server", &["serve", short.to_str().unwrap_or_default()]);
    let mut recorder = Proc::spawn(
        &s,
        "recorder2",
        "recorder",
        &["record", "--world", &world, "--connect", &endpoint, "--file", rec2.to_str().unwrap_or_default()],
    );
    server.succeed(LONG);
    pop.helper.succeed(LONG);
    pop.wanderer.succeed(LONG);
    recorder.succeed(LONG);
    assert_eq!(event(&server.stderr(), "session_end").and_then(|e| e.number("episodes")), Some(5.0));
}

#[test]
fn an_agent_without_a_server_gives_up_after_its_wait() {
    let s = Scratch::new("no-server");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let (status, _, err) = run(
        &s,
        "agent",
        "agent",
        &["--slot", "helper", "--connect", &endpoint, "--wait", "1.5"],
        Duration::from_secs(20),
    );
    assert_eq!(code(status), Some(Code::ServerLost), "{err}");
    assert_eq!(event(&err, "no_server").and_then(|e| e.field("world")).as_deref(), Some("default"), "{err}");
}

#[test]
fn a_recording_cut_by_kill_9_is_readable_up_to_its_last_flush() {
    let s = Scratch::new("kill-recorder");
    let world = world("killrec");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 100_000, "pace_ms = 2");
    let rec = s.path("cut.mcap");
    let mut pop = start(&s, manifest.to_str().unwrap_or_default(), &world, &endpoint, rec.to_str().unwrap_or_default());
    // Killed once its flushes hold a few hundred messages (30 ticks or so).
    wait_for_messages(&rec, 300, LONG);
    pop.recorder.kill9();
    // The world goes on without its recorder; stop it by hand.
    let _ = std::process::Command::new("kill").args(["-TERM", &pop.server.pid().to_string()]).status();
    assert_eq!(code(pop.server.wait(LONG)), Some(Code::Interrupted));
    pop.helper.succeed(LONG);
    pop.wanderer.succeed(LONG);

    let r = Recording::read(&rec).expect("a cut recording still reads");
    assert!(r.truncated.is_some(), "no footer after kill -9");
    let w = WorldId::new(world.clone()).expect("id");
    let truths = r.topic(&keys::truth(&w)).count();
    assert!(truths > 20, "the flushed chunks hold the first ticks: {truths}");
    assert!(r.topic(&keys::session(&w)).any(|m| matches!(decode::<SessionEvent>(&m.data), Ok(SessionEvent::Start(_)))));
    let (status, out, err) =
        run(&s, "summary", "recorder", &["summary", "--json", rec.to_str().unwrap_or_default()], LONG);
    assert_eq!(code(status), Some(Code::Incomplete), "{out}");
    assert!(event(&err, "incomplete").is_some(), "{err}");
    let results: serde_json::Value = serde_json::from_str(&out).expect("json results");
    assert!(results.as_array().is_some_and(|a| !a.is_empty()), "the complete episodes are summarised: {out}");

    // The reference reader agrees on what is there.
    let (status, py, err) =
        run_python("read_recording.py", &[rec.to_str().unwrap_or_default(), "--allow-truncated"], LONG);
    assert!(status.success(), "{err}");
    let py: serde_json::Value = serde_json::from_str(&py).expect("json");
    assert_eq!(py["topics"][keys::truth(&w)].as_u64(), Some(truths as u64), "{py}");
}

#[test]
fn a_recorder_killed_by_kill_9_loses_at_most_its_last_second() {
    let s = Scratch::new("kill-recorder-ref");
    let world = world("killref");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 100_000, "pace_ms = 2");
    let (cut, whole) = (s.path("cut.mcap"), s.path("whole.mcap"));
    // A second recorder, the reference, records the same session whole.
    // The agents come only once both recorders are counted: the world
    // starts as soon as one recorder is, and a reference whose link came up
    // a moment after that would miss the session's start (it did, in about
    // a third of the runs).
    let connect = ["--connect", endpoint.as_str()];
    let spawn = |name: &str, bin: &str, args: &[&str]| {
        let mut all = args.to_vec();
        if bin != "env-server" {
            all.extend(connect);
        }
        Proc::spawn(&s, name, bin, &all)
    };
    let (m, c, w) =
        (manifest.to_str().unwrap_or_default(), cut.to_str().unwrap_or_default(), whole.to_str().unwrap_or_default());
    let server = spawn("server", "env-server", &["serve", m]);
    let recorder = spawn("recorder", "recorder", &["record", "--world", &world, "--file", c]);
    let mut reference =
        spawn("reference", "recorder", &["record", "--world", &world, "--id", "reference", "--file", w]);
    recorder.wait_for_event("counted", LONG);
    reference.wait_for_event("counted", LONG);
    let helper = spawn("helper", "agent", &["--world", &world, "--slot", "helper"]);
    let wanderer = spawn("wanderer", "agent", &["--world", &world, "--slot", "wanderer"]);
    let mut pop = Demo { server, helper, wanderer, recorder };
    pop.recorder.wait_for_event("recording", LONG);
    reference.wait_for_event("recording", LONG);
    wait_for_messages(&cut, 300, LONG);
    let killed_at =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
    pop.recorder.kill9();
    let _ = std::process::Command::new("kill").args(["-TERM", &pop.server.pid().to_string()]).status();
    assert_eq!(code(pop.server.wait(LONG)), Some(Code::Interrupted));
    reference.succeed(LONG);
    pop.helper.succeed(LONG);
    pop.wanderer.succeed(LONG);

    let (a, b) = (Recording::read(&cut).expect("the cut file reads"), Recording::read(&whole).expect("the reference"));
    assert!(a.truncated.is_some(), "no footer after kill -9");
    let topics: std::collections::BTreeSet<&str> = b.messages.iter().map(|m| &*m.topic).collect();
    // When the cut file began (its first message on any topic).
    let began = a.messages.iter().map(|m| m.log_time_ns).min().expect("the cut file holds messages");
    let mut lost = 0;
    for t in topics {
        let (ours, theirs): (Vec<_>, Vec<_>) = (a.topic(t).collect(), b.topic(t).collect());
        // The cut file may have joined a moment after the reference: align
        // on its first message, then it must be the reference's run of
        // messages from there, message for message. A topic it lacks
        // altogether owes everything the reference got on it after the cut
        // file began (0.2 s of margin): missing is lost, not "nothing".
        let from = match ours.first() {
            Some(first) => theirs
                .iter()
                .position(|m| m.data == first.data)
                .expect("the cut file's first message is in the reference"),
            None => theirs.iter().position(|m| m.log_time_ns > began + 200_000_000).unwrap_or(theirs.len()),
        };
        assert!(from + ours.len() <= theirs.len(), "{t}: more than the reference");
        for (x, y) in ours.iter().zip(&theirs[from..]) {
            assert_eq!(x.data, y.data, "{t}: the cut file differs from the reference");
        }
        // Everything the reference received more than a second before the
        // kill is in the cut file (0.2 s of margin for the two recorders'
        // receive times).
        let due = theirs[from..].iter().filter(|m| m.log_time_ns + 1_200_000_000 < killed_at).count();
        lost += due.saturating_sub(ours.len());
    }
    assert_eq!(lost, 0, "messages older than a second before the kill are missing from the cut file");
    assert!(a.messages.len() > 100, "the cut file holds the session up to its last flush: {}", a.messages.len());
}

/// A long demo world that does not wait for a recorder: its port, the
/// endpoint agents connect to, and its manifest.
fn world_without_recorder(s: &Scratch, world: &str) -> (u16, String, std::path::PathBuf) {
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(s, world, port, 100_000, "pace_ms = 2");
    let text = std::fs::read_to_string(&manifest).expect("manifest").replace("required = true", "required = false");
    std::fs::write(&manifest, text).expect("write");
    (port, endpoint, manifest)
}

/// The env-server and both agents, once the session has started.
fn started_world(s: &Scratch, world: &str, endpoint: &str, manifest: &std::path::Path) -> [Proc; 3] {
    let server = Proc::spawn(s, "server", "env-server", &["serve", manifest.to_str().unwrap_or_default()]);
    let helper = Proc::spawn(s, "helper", "agent", &["--world", world, "--slot", "helper", "--connect", endpoint]);
    let wanderer =
        Proc::spawn(s, "wanderer", "agent", &["--world", world, "--slot", "wanderer", "--connect", endpoint]);
    server.wait_for_event("started", LONG);
    helper.wait_for_event("joined", LONG);
    [server, helper, wanderer]
}

/// Waits for the recorder to join late, stops the world, and checks the
/// file: marked late, the rest of the session in it, nothing refused.
fn recorded_late(recorder: &mut Proc, [mut server, mut helper, mut wanderer]: [Proc; 3], rec: &std::path::Path) {
    recorder.wait_for_event("joined_late", LONG);
    wait_for_messages(rec, 20, LONG);
    let _ = std::process::Command::new("kill").args(["-TERM", &server.pid().to_string()]).status();
    assert_eq!(code(server.wait(LONG)), Some(Code::Interrupted));
    recorder.succeed(LONG);
    helper.succeed(LONG);
    wanderer.succeed(LONG);
    let r = Recording::read(rec).expect("the late recording");
    assert_eq!(r.meta("session").and_then(|m| m.get("late_join")).map(String::as_str), Some("true"));
    assert!(r.messages.len() > 10, "it recorded the rest of the session");
    assert!(r.meta("recording-end").is_some_and(|m| !m.contains_key("forged")), "nothing refused");
}

#[test]
fn a_recorder_started_mid_session_takes_the_env_servers_answer_and_records_the_rest() {
    let s = Scratch::new("late-recorder");
    let world = world("laterec");
    let (_, endpoint, manifest) = world_without_recorder(&s, &world);
    // The session has started before the recorder does.
    let players = started_world(&s, &world, &endpoint, &manifest);
    let rec = s.path("late.mcap");
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &["record", "--world", &world, "--connect", &endpoint, "--file", rec.to_str().unwrap_or_default()],
    );
    // It asks for the running session; the env-server's answer (with its
    // tag) opens the file, marked as joined late.
    recorded_late(&mut recorder, players, &rec);
}

#[test]
fn a_recorder_whose_link_comes_up_after_the_session_started_asks_then_and_records_the_rest() {
    let s = Scratch::new("late-link-recorder");
    let world = world("latelink");
    let (port, endpoint, manifest) = world_without_recorder(&s, &world);
    // The recorder starts first and dials a port where nothing listens
    // yet: no env-server appears to it, so it has no one to ask.
    let relay = free_port();
    let rec = s.path("late.mcap");
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &[
            "record",
            "--world",
            &world,
            "--connect",
            &format!("tcp/127.0.0.1:{relay}"),
            "--file",
            rec.to_str().unwrap_or_default(),
        ],
    );
    let players = started_world(&s, &world, &endpoint, &manifest);
    // Only now does its link come up (zenoh redials within half a
    // second): the session's start went by before it.
    let _link = integration_tests::proxy::Proxy::start(
        &format!("127.0.0.1:{relay}"),
        format!("127.0.0.1:{port}").parse().expect("addr"),
    );
    recorded_late(&mut recorder, players, &rec);
}

#[test]
fn in_the_peer_star_a_recorder_behind_a_dead_link_ends_server_lost_and_the_world_goes_on() {
    let s = Scratch::new("star-dead-recorder");
    let world = world("stardead");
    let port = free_port();
    let manifest = demo_manifest(&s, &world, port, 400, "");
    let server_ep = format!("127.0.0.1:{port}");
    // The recorder reaches the env-server through a proxy that is cut
    // mid-session; small buffers on the proxy (the throttle, set far above
    // any rate the world needs) make the stopped link fill soon.
    let link = integration_tests::proxy::Proxy::start("127.0.0.5:0", server_ep.parse().expect("addr"));
    link.throttle(1 << 30);
    let direct = format!("tcp/{server_ep}");
    let reach = |name: &str| match name {
        "env-server" => vec![],
        "recorder" => vec!["--connect".to_string(), link.endpoint()],
        _ => vec!["--connect".to_string(), direct.clone()],
    };
    let rec = s.path("rec.mcap");
    let mut w = Demo::start(&s, &manifest, &world, &rec, reach);
    w.recorder.wait_for_event("recording", LONG);
    wait_for_messages(&rec, 50, LONG);
    link.cut();
    for p in [&mut w.server, &mut w.helper, &mut w.wanderer] {
        p.succeed(LONG);
    }
    // A star peer keeps zenoh's default of 5 s before it closes a blocked
    // link (our routers use 1 s); with the demo's 2 s deadlines and 3
    // misses, no one loses a slot.
    let end = event(&w.server.stderr(), "session_end").expect("the session's end");
    assert_eq!(end.number("episodes"), Some(400.0), "the world finished every episode");
    for p in [&w.helper, &w.wanderer] {
        assert!(!p.events().iter().any(|e| e.is("slot_lost")), "{}", p.stderr());
    }
    // The recorder says what happened, by its exit code too, even though
    // its zenoh session cannot close cleanly over the dead link.
    let status = w.recorder.wait(LONG);
    assert_eq!(code(status), Some(Code::ServerLost), "{}", w.recorder.stderr());
    let r = Recording::read(&rec).expect("a readable recording");
    assert_eq!(r.metadata.last().and_then(|(_, m)| m.get("reason")).map(String::as_str), Some("server-lost"));
}
