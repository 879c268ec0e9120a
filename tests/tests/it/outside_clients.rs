//! Outside clients: the reference MCAP reader (Python `mcap`) reads our
//! recordings, and the official Python zenoh client, misbehaving in a live
//! world, is counted and dropped without disturbing it.

use integration_tests::*;
use protocol::keys;
use protocol::{decode, EndReason, WorldId};
use recording::reader::Recording;
use std::collections::BTreeMap;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(60);

#[test]
fn the_python_mcap_reader_reads_a_recording() {
    let s = Scratch::new("py-read");
    let world = world("pyread");
    let manifest = demo_manifest(&s, &world, free_port(), 5, "");
    let rec = s.path("r.mcap");
    let (status, _, err) = run(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
        LONG,
    );
    assert!(status.success(), "{err}");
    let (status, out, err) = run_python("read_recording.py", &[rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "{err}");
    let py: serde_json::Value = serde_json::from_str(&out).expect("json");
    let ours = Recording::read(&rec).expect("recording");
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    for m in &ours.messages {
        *counts.entry(m.topic.to_string()).or_default() += 1;
    }
    let theirs: BTreeMap<String, u64> = serde_json::from_value(py["topics"].clone()).expect("topics");
    assert_eq!(theirs, counts);
    assert_eq!(py["truncated"], false);
    assert_eq!(py["version_bytes"], serde_json::json!([protocol::PROTOCOL_VERSION]));
    let w = WorldId::new(world).expect("id");
    assert_eq!(py["schemas"][keys::truth(&w)], "empathy.Truth");
    let meta: Vec<String> = serde_json::from_value(py["metadata"].clone()).expect("metadata");
    assert_eq!(meta, vec!["session".to_string(), "recording-end".to_string()]);
}

#[test]
fn a_misbehaving_python_zenoh_client_is_counted_and_dropped() {
    let s = Scratch::new("py-intruder");
    let world = world("intruder");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 150, "pace_ms = 5");
    let rec = s.path("r.mcap");
    let mut launch = Proc::spawn(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
    );
    launch.wait_for_event("recording", LONG);
    let version = protocol::PROTOCOL_VERSION.to_string();
    let (status, out, err) = run_python("intruder.py", &[&endpoint, &world, "helper", &version], LONG);
    assert!(status.success(), "{err}");
    let sent: serde_json::Value = serde_json::from_str(&out).expect("json");
    launch.succeed(LONG);

    // The bad join was refused with a reason: the version byte,
    // JoinReply::Refused (1), RefusalReason::BadRequest (5).
    let replies = sent["bad_join_replies"].as_array().cloned().unwrap_or_default();
    assert_eq!(replies.len(), 1, "{sent}");
    let refused = format!("{:02x}0105", protocol::PROTOCOL_VERSION);
    assert!(replies[0].as_str().unwrap_or_default().starts_with(&refused), "{sent}");

    let w = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let end = session_end(&r, &w);
    assert_eq!(end.reason, EndReason::Completed, "the world ran to its end");
    assert_eq!(end.episodes, 150);
    assert_eq!(end.stats.malformed, 5, "{:?}", end.stats);
    assert_eq!(end.stats.unauthorized, 3, "{:?}", end.stats);
    assert_eq!(end.stats.unknown_agent, 2, "{:?}", end.stats);
    assert!(
        launch.events().iter().any(|e| e.is("dropped") && e.field("kind").as_deref() == Some("unauthorized")),
        "logged:\n{}",
        launch.stderr()
    );
}

#[test]
fn a_python_client_cannot_take_a_live_agents_slot() {
    let s = Scratch::new("py-thief");
    let world = world("thief");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 150, "pace_ms = 5");
    let rec = s.path("r.mcap");
    let mut launch = Proc::spawn(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
    );
    launch.wait_for_event("recording", LONG);
    let version = protocol::PROTOCOL_VERSION.to_string();
    let (status, out, err) = run_python("slot_thief.py", &[&endpoint, &world, "wanderer", "wanderer", &version], LONG);
    assert!(status.success(), "{err}");
    launch.succeed(LONG);
    // Every attempt refused, each with its reason (RefusalReason's order:
    // HolderAlive = 7, NoAuthority = 8).
    let got: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(got["own_id"], serde_json::json!([7]), "{got}");
    assert_eq!(got["replace_without_authority"], serde_json::json!([8]), "{got}");
    assert_eq!(got["replace_with_forged_authority"], serde_json::json!([8]), "{got}");

    // The real wanderer kept its slot: it acted at every tick, nobody left,
    // and the session counted the three refusals.
    let w = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let slot = protocol::SlotName::new("wanderer").expect("id");
    let shown: Vec<protocol::Applied> =
        r.topic(&keys::shown(&w, &slot)).map(|m| decode(&m.data).expect("applied")).collect();
    assert!(!shown.is_empty());
    assert!(shown.iter().all(|a| a.source == protocol::ActSource::Agent), "the wanderer was never displaced");
    let roster: Vec<protocol::RosterEvent> =
        r.topic(&keys::roster(&w)).map(|m| decode(&m.data).expect("roster")).collect();
    assert!(roster.iter().all(|e| !matches!(e.change, protocol::RosterChange::Left(_))), "{roster:?}");
    let end = session_end(&r, &w);
    assert_eq!((end.reason, end.episodes, end.stats.refused_joins), (EndReason::Completed, 150, 3));
    assert!(
        launch.events().iter().any(|e| e.is("session_over") && e.process() == "agent wanderer"),
        "the wanderer saw its session through:\n{}",
        launch.stderr()
    );
}

/// The peak resident memory of process `pid` (`VmHWM`), in bytes.
fn peak_memory(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

#[test]
fn a_flood_from_a_python_client_drops_nothing_honest_and_holds_the_deadline() {
    let s = Scratch::new("py-flood");
    let world = world("flood");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    // A short deadline, so a tick held up by the flood would show as Missed.
    let manifest = demo_manifest(&s, &world, port, 250, "pace_ms = 5");
    let text = std::fs::read_to_string(&manifest).expect("manifest");
    std::fs::write(&manifest, text.replace("action_deadline_ms = 2000", "action_deadline_ms = 250")).expect("write");
    let m = manifest.to_str().unwrap_or_default();
    let rec = s.path("r.mcap");
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", m]);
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
    recorder.wait_for_event("recording", LONG);
    let version = protocol::PROTOCOL_VERSION.to_string();
    let (status, out, err) = run_python("flood.py", &[&endpoint, &world, "wanderer", &version, "4"], LONG);
    assert!(status.success(), "{err}");
    let peak = peak_memory(server.pid());
    server.succeed(LONG);
    helper.succeed(LONG);
    wanderer.succeed(LONG);
    recorder.succeed(LONG);
    let sent: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert!(sent["forged"].as_u64().unwrap_or(0) > 1000, "a real flood: {sent}");

    let w = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let end = session_end(&r, &w);
    assert_eq!((end.reason, end.episodes), (EndReason::Completed, 250));
    // Nothing honest was dropped or late: every tick had both agents'
    // actions, in time.
    assert_eq!((end.stats.missed, end.stats.vacant), (0, 0), "{:?}", end.stats);
    for slot in ["helper", "wanderer"] {
        let slot = protocol::SlotName::new(slot).expect("id");
        let shown: Vec<protocol::Applied> =
            r.topic(&keys::shown(&w, &slot)).map(|m| decode(&m.data).expect("applied")).collect();
        assert!(shown.iter().all(|a| a.source == protocol::ActSource::Agent), "{slot}: an action was lost");
    }
    // The flood was counted, each kind.
    assert!(end.stats.unauthorized > 1000, "{:?}", end.stats);
    assert!(end.stats.oversized > 0, "{:?}", end.stats);
    assert!(end.stats.refused_joins > 0, "{:?}", end.stats);
    // And it did not make the env-server grow without bound.
    assert!(peak > 0 && peak <= 256 << 20, "peak resident memory {} MiB", peak >> 20);
    eprintln!("env-server peak resident memory under the flood: {:.1} MiB", peak as f64 / (1 << 20) as f64);
}

#[test]
fn a_bare_recorder_token_does_not_start_a_world_that_requires_a_recorder() {
    let s = Scratch::new("py-fake-recorder");
    let world = world("fakerec");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 5, "");
    let m = manifest.to_str().unwrap_or_default();
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", m, "--start-timeout", "5"]);
    let _helper = Proc::spawn(&s, "helper", "agent", &["--world", &world, "--slot", "helper", "--connect", &endpoint]);
    let _wanderer =
        Proc::spawn(&s, "wanderer", "agent", &["--world", &world, "--slot", "wanderer", "--connect", &endpoint]);
    let (status, _, err) = run_python("fake_recorder.py", &[&endpoint, &world, "7"], LONG);
    assert!(status.success(), "{err}");
    // The agents were there, the token was there: the world still waited
    // for a recorder that proves itself, and gave up.
    assert_eq!(code(server.wait(LONG)), Some(protocol::exit::Code::Failure), "{}", server.stderr());
    let waiting: Vec<Event> = server.events().into_iter().filter(|e| e.is("waiting")).collect();
    assert!(
        waiting.iter().any(|e| e.field("missing").is_some_and(|m| m == "a recorder")),
        "it waited for a recorder only: {}",
        server.stderr()
    );
    assert!(server.events().iter().all(|e| !e.is("session_end")), "no session ran");
}

#[test]
fn forgeries_through_a_hostile_router_move_no_agent_and_stay_out_of_the_recording() {
    let s = Scratch::new("py-router");
    let world = world("router");
    let (router_port, port) = (free_port(), free_port());
    let router = format!("tcp/127.0.0.1:{router_port}");
    let manifest = demo_manifest(&s, &world, port, 120, "pace_ms = 10");
    let m = manifest.to_str().unwrap_or_default();
    let w = WorldId::new(world.clone()).expect("id");
    let wanderer_id = protocol::AgentId::new("wanderer").expect("id");
    let slot = protocol::SlotName::new("wanderer").expect("id");
    // What a hostile peer would send, if it could: an observation, a notice
    // and a roster event telling the wanderer it lost its slot, and a
    // session end, all in the right shape, none from the env-server.
    let forged_obs = protocol::Observation {
        tick: 1,
        episode: 0,
        step: 0,
        phase: protocol::Phase::Task,
        reward: 100.0,
        done: false,
        view: worlds::part::encode(
            worlds::rescue::VERSION,
            &worlds::rescue::parts::View::Task(worlds::rescue::parts::RescueView {
                role: worlds::rescue::parts::RescueRole::Wanderer,
                zone: protocol::Size::new(5, 5),
                pos: protocol::Cell::new(0, 0),
                goal: None,
                help: None,
                hurt: false,
                situation: worlds::perceived::Situation::default(),
                reflection: protocol::Emotion::Neutral,
                others: vec![],
            }),
        ),
    };
    let forged_notice = protocol::Notice {
        session: 0,
        body: protocol::NoticeBody::SlotLost { slot: slot.clone(), reason: protocol::LeaveReason::Replaced },
        mac: [0; 16],
    };
    let forged_roster = protocol::RosterEvent {
        tick: 1,
        slot: 1,
        slot_name: slot.clone(),
        agent: wanderer_id.clone(),
        spec: protocol::AgentSpec::Wanderer {},
        change: protocol::RosterChange::Left(protocol::LeaveReason::Replaced),
    };
    // And a Welcome of its own for every join, with a secret it knows.
    let forged_welcome = protocol::JoinReply::Welcome(Box::new(protocol::Welcome {
        session: 1,
        world: w.clone(),
        scenario: protocol::Scenario::new("rescue").expect("a name"),
        slot: slot.clone(),
        slot_index: 1,
        role: protocol::Role::new("wanderer").expect("a name"),
        spec: protocol::AgentSpec::Wanderer {},
        seed: 1,
        secret: protocol::auth::Secret([9; 32]),
        proof: [0; 16],
    }));
    let hex = |b: Vec<u8>| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
    let args: Vec<String> = vec![
        router.clone(),
        world.clone(),
        "6".to_string(),
        format!("obs/wanderer={}", hex(protocol::encode(&forged_obs))),
        format!("notice/wanderer={}", hex(protocol::encode(&forged_notice))),
        format!("roster={}", hex(protocol::encode(&forged_roster))),
        format!("join={}", hex(protocol::encode(&forged_welcome))),
        format!("answered={}", s.path("answered").display()),
        format!("ready={}", s.path("ready").display()),
    ];
    let mut attacker = std::process::Command::new(python())
        .arg(repo().join("tests/py/hostile_router.py"))
        .args(&args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("python");
    integration_tests::wait_until("the hostile router to listen", LONG, || s.path("ready").exists());
    // Every process in client mode, through the router.
    let client = ["--mode", "client", "--connect", &router];
    let mut server = Proc::spawn(&s, "server", "env-server", &[&["serve", m][..], &client[..]].concat());
    // The agents start once the env-server has written its world key: an
    // agent that can read it takes only a Welcome with its proof (one that
    // starts earlier, or has no key, takes the first Welcome it gets).
    server.wait_for_event("serving", LONG);
    let mut helper =
        Proc::spawn(&s, "helper", "agent", &[&["--world", &world, "--slot", "helper"][..], &client[..]].concat());
    let mut wanderer =
        Proc::spawn(&s, "wanderer", "agent", &[&["--world", &world, "--slot", "wanderer"][..], &client[..]].concat());
    let rec = s.path("r.mcap");
    let rec_s = rec.to_str().unwrap_or_default().to_string();
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &[&["record", "--world", &world, "--file", &rec_s][..], &client[..]].concat(),
    );
    server.succeed(LONG);
    helper.succeed(LONG);
    // The wanderer saw the session through: no forgery made it leave.
    assert_eq!(code(wanderer.wait(LONG)), Some(protocol::exit::Code::Done), "{}", wanderer.stderr());
    recorder.succeed(LONG);
    let _ = attacker.kill();
    let _ = attacker.wait();
    assert!(wanderer.events().iter().any(|e| e.is("forged_observation")), "{}", wanderer.stderr());
    assert!(wanderer.events().iter().any(|e| e.is("forged_notice")), "{}", wanderer.stderr());
    // Both agents were offered the router's Welcome too, and took the
    // env-server's (with its proof): had either taken the forged one, it
    // would have acted with a secret the env-server does not know, and the
    // session above would not have completed.
    let answered: u64 =
        std::fs::read_to_string(s.path("answered")).ok().and_then(|t| t.trim().parse().ok()).unwrap_or(0);
    assert!(answered >= 2, "the router answered the joins: {answered}");
    // The recorder refused the forgeries: none is in the file, and the
    // file's end record counts them.
    let r = Recording::read(&rec).expect("recording");
    let roster: Vec<protocol::RosterEvent> =
        r.topic(&keys::roster(&w)).map(|m| decode(&m.data).expect("roster")).collect();
    assert!(roster.iter().all(|e| !matches!(e.change, protocol::RosterChange::Left(_))), "{roster:?}");
    assert_eq!(r.topic(&keys::notice(&w, &wanderer_id)).count(), 1, "only the real session-over notice");
    let forged: u64 = r.meta("recording-end").and_then(|m| m.get("forged")).and_then(|v| v.parse().ok()).unwrap_or(0);
    assert!(forged > 10, "the recorder counted the forgeries: {forged}");
}
