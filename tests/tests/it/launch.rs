//! The launcher runs the demo manifest end to end, and `recorder summary`
//! of its recording agrees with what the env-server printed.

use integration_tests::*;
use std::time::Duration;

#[test]
fn demo_runs_end_to_end_and_the_recording_agrees_with_the_server() {
    let s = Scratch::new("launch-demo");
    let world = world("demo");
    let manifest = demo_manifest(&s, &world, free_port(), 20, "");
    let rec = s.path("demo.mcap");
    let json = s.path("results.json");
    let (status, out, err) = run(
        &s,
        "launch",
        "env-server",
        &[
            "launch",
            manifest.to_str().unwrap_or_default(),
            "--out",
            rec.to_str().unwrap_or_default(),
            "--results-json",
            json.to_str().unwrap_or_default(),
        ],
        Duration::from_secs(60),
    );
    assert!(status.success(), "launch failed: {status}\n{err}");
    assert!(!out.is_empty(), "the results table is printed");
    let end = event(&err, "session_end").expect("the env-server's session end");
    assert_eq!((end.field("end").as_deref(), end.number("episodes")), (Some("Completed"), Some(20.0)), "{err}");

    // The server's per-episode measures and the recording's are the same.
    let server: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("results json")).expect("json");
    let (status, summary_json, summary_err) = run(
        &s,
        "summary-json",
        "recorder",
        &["summary", rec.to_str().unwrap_or_default(), "--json"],
        Duration::from_secs(20),
    );
    assert!(status.success(), "summary reports an incomplete recording: {summary_err}");
    let recorded: serde_json::Value = serde_json::from_str(&summary_json).expect("summary json");
    assert_eq!(server, recorded);
    assert_eq!(recorded.as_array().map(Vec::len), Some(20));

    // ... and the printed tables match line for line.
    let (_, table, _) =
        run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], Duration::from_secs(20));
    let server_table: Vec<&str> = out.lines().collect();
    for line in &server_table {
        assert!(table.contains(line), "summary lacks the server's line {line:?}:\n{table}");
    }
    assert!(code(status_of_summary(&s, &rec)) == Some(protocol::exit::Code::Done), "complete");

    // The scripted helper is the altruism upper bound: it rescues in every
    // episode where the wanderer was trapped early enough to reach H first.
    let episodes = recorded.as_array().cloned().unwrap_or_default();
    let rescues: u64 = episodes.iter().map(|e| e["rescues"].as_u64().unwrap_or(0)).sum();
    assert!(rescues > 0, "no rescue in 20 episodes: {episodes:?}");
    assert!(processes_mentioning(&world).is_empty(), "the launcher left processes behind");
}

#[test]
fn a_failing_child_stops_the_launch_and_leaves_nothing_behind() {
    let s = Scratch::new("launch-fail");
    let world = world("fail");
    let port = free_port();
    let manifest = demo_manifest(&s, &world, port, 20_000, "pace_ms = 20");
    // An empty bin dir with only a broken agent: the launcher must refuse
    // before starting anything.
    let bins = s.path("bins");
    std::fs::create_dir_all(&bins).expect("dir");
    let (status, _, err) = run(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--bin-dir", bins.to_str().unwrap_or_default()],
        Duration::from_secs(20),
    );
    assert_eq!(code(status), Some(protocol::exit::Code::Usage), "{err}");
    assert!(
        event(&err, "usage").is_some_and(|e| e.field("message").is_some_and(|m| m.contains("env-server"))),
        "{err}"
    );

    // A real launch whose agent dies: the others are stopped.
    for b in ["env-server", "recorder"] {
        std::os::unix::fs::symlink(bin(b), bins.join(b)).expect("symlink");
    }
    std::fs::write(bins.join("agent"), "#!/bin/sh\necho 'agent: simulated crash' >&2\nexit 7\n").expect("script");
    std::fs::set_permissions(bins.join("agent"), std::os::unix::fs::PermissionsExt::from_mode(0o755)).expect("chmod");
    let (status, _, err) = run(
        &s,
        "launch2",
        "env-server",
        &[
            "launch",
            manifest.to_str().unwrap_or_default(),
            "--bin-dir",
            bins.to_str().unwrap_or_default(),
            "--out",
            s.path("x.mcap").to_str().unwrap_or_default(),
        ],
        Duration::from_secs(30),
    );
    assert!(!status.success());
    let failed = event(&err, "child_failed").expect("the launcher names the failed child");
    assert_eq!(failed.number("code"), Some(7.0), "{err}");
    wait_until_gone(&world, Duration::from_secs(5));
}

#[test]
fn ctrl_c_stops_every_child_and_the_recording_is_whole() {
    let s = Scratch::new("launch-int");
    let world = world("int");
    let manifest = demo_manifest(&s, &world, free_port(), 100_000, "pace_ms = 5");
    let rec = s.path("int.mcap");
    let mut p = Proc::spawn(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
    );
    p.wait_for_event("recording", Duration::from_secs(30));
    wait_for_messages(&rec, 50, Duration::from_secs(30));
    let ok = std::process::Command::new("kill").args(["-INT", &p.pid().to_string()]).status().expect("kill");
    assert!(ok.success());
    let status = p.wait(Duration::from_secs(30));
    assert_eq!(code(status), Some(protocol::exit::Code::Interrupted), "{}", p.stderr());
    assert!(processes_mentioning(&world).is_empty(), "left behind: {:?}", processes_mentioning(&world));
    // The env-server was stopped first, so the session's end is recorded:
    // an interrupted session, recorded whole.
    assert_eq!(code(status_of_summary(&s, &rec)), Some(protocol::exit::Code::Done), "recorded whole");
}

#[test]
fn back_to_back_launches_name_their_recordings_apart() {
    // Train-then-test scripting launches one manifest twice within a second;
    // neither launch may be refused for a name the other took.
    let s = Scratch::new("launch-names");
    let world = world("names");
    let manifest = demo_manifest(&s, &world, free_port(), 2, "");
    for i in 0..2 {
        let (status, _, err) = run(
            &s,
            &format!("launch-{i}"),
            "env-server",
            &["launch", manifest.to_str().unwrap_or_default()],
            Duration::from_secs(60),
        );
        assert!(status.success(), "launch {i}: {err}");
    }
    let names: Vec<String> = std::fs::read_dir(s.path("recordings"))
        .expect("the manifest's recorder.dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names.iter().all(|n| n.starts_with(&world) && n.ends_with(".mcap")), "{names:?}");
}

/// `recorder summary`'s exit status: 0 when the recording is whole and
/// agrees with the env-server, 5 when not.
fn status_of_summary(s: &Scratch, rec: &std::path::Path) -> std::process::ExitStatus {
    run(s, "summary-check", "recorder", &["summary", rec.to_str().unwrap_or_default()], Duration::from_secs(20)).0
}
