//! Bad input up front: a bad manifest or flag is refused before anything
//! starts, naming the file, the field and the reason; every binary's
//! `--help` explains every flag.

use integration_tests::*;
use protocol::exit::Code;
use std::time::Duration;

const T: Duration = Duration::from_secs(20);

/// The demo manifest with one replacement.
fn broken(s: &Scratch, name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(repo().join("scenarios/rescue-demo.toml")).expect("demo");
    assert!(text.contains(from), "the demo manifest has no {from:?}");
    let path = s.path(&format!("{name}.toml"));
    std::fs::write(&path, text.replacen(from, to, 1)).expect("write");
    path.to_str().unwrap_or_default().to_string()
}

#[test]
fn bad_manifests_are_refused_naming_file_field_and_reason() {
    let s = Scratch::new("bad-manifest");
    let port = free_port();
    let cases = [
        (
            "unknown-kind",
            "kind = \"scripted-helper\"",
            "kind = \"telepath\"",
            "slots[0].agent.kind",
            "unknown variant `telepath`",
        ),
        (
            "wrong-role",
            "kind = \"scripted-helper\"",
            "kind = \"wanderer\"",
            "slots[0].agent.kind",
            "cannot play role `helper`",
        ),
        (
            "no-wanderer",
            "role = \"wanderer\"\nagent = { kind = \"wanderer\" }",
            "role = \"helper\"\nagent = { kind = \"greedy\" }",
            "slots",
            "exactly one slot with role `helper`",
        ),
        ("too-many-dangers", "dangers = 4", "dangers = 40", "rescue.dangers", "do not fit a 5x5 zone"),
        ("zero-episodes", "episodes = 20", "episodes = 0", "world.episodes", "out of range"),
        (
            "tiny-zone",
            "helper_zone = { w = 7, h = 7 }",
            "helper_zone = { w = 1, h = 7 }",
            "rescue.helper_zone",
            "out of range",
        ),
        ("typo", "step_limit = 50", "step_limt = 50", "rescue.step_limt", "unknown field"),
        ("bad-endpoint", "tcp/127.0.0.1:7460", "udp/127.0.0.1:7460", "network.endpoint", "not a TCP endpoint"),
    ];
    for (name, from, to, field, _why) in cases {
        let path = broken(&s, name, from, to);
        for cmd in ["check", "serve", "launch"] {
            let (status, _, err) = run(&s, &format!("{name}-{cmd}"), "env-server", &[cmd, &path], T);
            assert_eq!(code(status), Some(Code::Usage), "{name} {cmd}: {err}");
            let refusal = event(&err, "usage").expect("a usage event");
            assert_eq!(refusal.field("file").as_deref(), Some(path.as_str()), "{name} {cmd}: {err}");
            let named = refusal.field("field").unwrap_or_default();
            assert!(named == field || named.ends_with(&format!(".{field}")), "{name} {cmd}: names {field}: {err}");
        }
    }
    // Unreachable endpoints: an address not on this machine, a port in use.
    let held = std::net::TcpListener::bind(("127.0.0.1", port)).expect("bind");
    for (name, ep) in [("foreign", "tcp/192.0.2.1:7460".to_string()), ("in-use", format!("tcp/127.0.0.1:{port}"))] {
        let path = broken(&s, name, "tcp/127.0.0.1:7460", &ep);
        for cmd in ["serve", "launch"] {
            let (status, _, err) = run(&s, &format!("{name}-{cmd}"), "env-server", &[cmd, &path], T);
            assert_eq!(code(status), Some(Code::Usage), "{name} {cmd}: {err}");
            let refusal = event(&err, "usage").and_then(|e| e.field("message")).unwrap_or_default();
            assert!(refusal.contains(&path) && refusal.contains("network.endpoint"), "{name} {cmd}:\n{err}");
        }
    }
    drop(held);
    assert!(!s.path("recordings").exists(), "a refused launch started nothing");
    let (status, _, err) = run(&s, "missing", "env-server", &["check", "/nonexistent/m.toml"], T);
    assert_eq!(code(status), Some(Code::Usage));
    assert_eq!(event(&err, "usage").and_then(|e| e.field("file")).as_deref(), Some("/nonexistent/m.toml"), "{err}");
}

#[test]
fn bad_flags_are_refused() {
    let s = Scratch::new("bad-flags");
    // (binary, flags, what the refusal must name: the flag or value at
    // fault; "" where clap refuses before our code runs)
    let cases: [(&str, &[&str], &str); 8] = [
        ("agent", &["--slot", "helper", "--connect", "tcp/no-such-host.invalid:7460"], "no-such-host.invalid"),
        ("agent", &["--slot", "helper", "--connect", "tcp/127.0.0.1"], "--connect tcp/127.0.0.1"),
        ("agent", &["--slot", "helper", "--wait", "0"], "--wait 0"),
        ("agent", &["--slot", "he/lper"], ""),
        ("agent", &[], "--slot"),
        ("agent", &["--slot", "helper", "telepath"], ""),
        ("recorder", &["record", "--connect", "udp/127.0.0.1:1"], "udp/127.0.0.1:1"),
        ("env-server", &["serve", "scenarios/rescue-demo.toml", "--start-timeout=-3"], "--start-timeout"),
    ];
    for (binary, args, needle) in cases {
        let mut full: Vec<String> = args.iter().map(|a| a.to_string()).collect();
        if binary == "env-server" {
            full[1] = repo().join(&full[1]).display().to_string();
        }
        let refs: Vec<&str> = full.iter().map(String::as_str).collect();
        let (status, _, err) = run(&s, binary, binary, &refs, T);
        assert_eq!(code(status), Some(Code::Usage), "{binary} {args:?}: {err}");
        if !needle.is_empty() {
            let refusal = event(&err, "usage").and_then(|e| e.field("message")).unwrap_or_default();
            assert!(refusal.contains(needle), "{binary} {args:?}: the refusal names {needle:?}:\n{err}");
        }
    }
}

/// Every option in a `--help` text has words after it (clap prints the
/// description on the same line or, for long ones, on the next).
fn assert_every_flag_explained(what: &str, help: &str) {
    let lines: Vec<&str> = help.lines().collect();
    let mut flags = 0;
    for (i, line) in lines.iter().enumerate() {
        let t = line.trim_start();
        if !(t.starts_with("--") || (t.starts_with('-') && t.chars().nth(1).is_some_and(|c| c.is_ascii_alphabetic()))) {
            continue;
        }
        flags += 1;
        let spec_end = t.find("  ").unwrap_or(t.len());
        let same_line = t[spec_end..].trim();
        let next = lines.get(i + 1).map_or("", |l| l.trim());
        let next_is_text = !next.is_empty() && !next.starts_with('-');
        assert!(!same_line.is_empty() || next_is_text, "{what}: {t:?} has no description\n{help}");
    }
    assert!(flags > 0, "{what}: no options found in\n{help}");
}

#[test]
fn every_help_explains_every_flag() {
    let s = Scratch::new("help");
    let cmds: [(&str, &[&str]); 9] = [
        ("env-server", &[]),
        ("env-server", &["serve"]),
        ("env-server", &["launch"]),
        ("env-server", &["check"]),
        ("env-server", &["bench"]),
        ("agent", &[]),
        ("recorder", &["record"]),
        ("recorder", &["summary"]),
        ("recorder", &["dump"]),
    ];
    for (binary, sub) in cmds {
        let mut args: Vec<&str> = sub.to_vec();
        args.push("--help");
        let (status, out, err) = run(&s, binary, binary, &args, T);
        assert!(status.success(), "{binary} {sub:?} --help: {err}");
        assert_every_flag_explained(&format!("{binary} {sub:?}"), &out);
    }
    // The shared connection flags are everywhere.
    for (binary, sub) in [("agent", None), ("recorder", Some("record")), ("env-server", Some("serve"))] {
        let args: Vec<&str> = sub.into_iter().chain(["--help"]).collect();
        let (_, out, _) = run(&s, binary, binary, &args, T);
        for flag in ["--mode", "--connect", "--listen", "--zenoh-config"] {
            assert!(out.contains(flag), "{binary} lacks {flag}");
        }
    }
}

#[test]
fn oversized_manifests_are_refused_up_front() {
    let s = Scratch::new("big-manifest");
    let demo = std::fs::read_to_string(repo().join("scenarios/rescue-demo.toml")).expect("demo");
    // Over the size a session start can carry (a padded comment), and more
    // slots than a slot index can name: both refused before anything runs,
    // naming the limit.
    let padded = s.path("padded.toml");
    std::fs::write(&padded, format!("{demo}\n# {}\n", "x".repeat(protocol::limits::MAX_MANIFEST_BYTES)))
        .expect("write");
    let many = s.path("many.toml");
    let extra: String = (0..protocol::limits::MAX_SLOTS + 1)
        .map(|i| format!("\n[[slots]]\nname = \"w{i}\"\nrole = \"wanderer\"\nagent = {{ kind = \"wanderer\" }}\n"))
        .collect();
    std::fs::write(&many, format!("{demo}{extra}")).expect("write");
    for (path, field, why) in [(&padded, "", "MAX_MANIFEST_BYTES"), (&many, "slots", "at most 256")] {
        let p = path.to_str().unwrap_or_default();
        for cmd in ["check", "serve"] {
            let (status, _, err) = run(&s, cmd, "env-server", &[cmd, p], T);
            assert_eq!(code(status), Some(Code::Usage), "{p} {cmd}: {err}");
            let refusal = event(&err, "usage").expect("a usage event");
            assert_eq!(refusal.field("field").unwrap_or_default(), field, "{err}");
            assert!(refusal.field("message").unwrap_or_default().contains(why), "{err}");
        }
    }
}

#[test]
fn brain_files_that_cannot_work_are_refused_before_any_session() {
    let s = Scratch::new("brain-files");
    // A save path on a file system nobody can write (procfs), and a damaged
    // checkpoint to load: both refused at once, before a join.
    let damaged = s.path("damaged.brain");
    std::fs::write(&damaged, b"EMPBRAIN\x02\x00not a brain at all, and too short for its checksum").expect("write");
    let d = damaged.to_str().unwrap_or_default();
    let cases: [(&[&str], &str); 2] = [
        (
            &["--slot", "helper", "--save-brain", "/proc/empathy/helper.brain", "empathic", "--empathy", "0.9"],
            "--save-brain",
        ),
        (&["--slot", "helper", "--load-brain", d, "empathic", "--empathy", "0.9"], "--load-brain"),
    ];
    for (args, needle) in cases {
        let (status, _, err) = run(&s, "agent", "agent", args, T);
        assert_eq!(code(status), Some(Code::Usage), "{args:?}: {err}");
        let refusal = event(&err, "usage").and_then(|e| e.field("message")).unwrap_or_default();
        assert!(refusal.contains(needle), "{args:?}: {err}");
    }
    // The same in a manifest, for check and simulate.
    let train = std::fs::read_to_string(repo().join("scenarios/deception-train.toml")).expect("manifest");
    let m = s.path("save.toml");
    let text = train.replacen("save_brain = \"helper.brain\"", "save_brain = \"/proc/empathy/helper.brain\"", 1);
    assert_ne!(text, train, "the training manifest saves the helper's brain");
    std::fs::write(&m, text).expect("write");
    for cmd in ["check", "simulate"] {
        let (status, _, err) = run(&s, cmd, "env-server", &[cmd, m.to_str().unwrap_or_default()], T);
        assert_eq!(code(status), Some(Code::Usage), "{cmd}: {err}");
        assert!(
            event(&err, "usage").and_then(|e| e.field("field")).is_some_and(|f| f.ends_with("save_brain")),
            "{err}"
        );
    }
}

/// `check` states the size a recording will have, and warns when it is
/// large: the demo's world is small; ten million of its episodes are not.
#[test]
fn check_states_the_recordings_size_and_warns_past_a_gigabyte() {
    let s = Scratch::new("recording-size");
    let demo = broken(&s, "demo", "episodes = 20", "episodes = 20");
    let (status, out, err) = run(&s, "check-demo", "env-server", &["check", &demo], T);
    assert!(status.success(), "{err}");
    let line = out.lines().find(|l| l.starts_with("# recording: about ")).unwrap_or_else(|| panic!("no size in {out}"));
    assert!(line.contains(" kB "), "the demo records kilobytes: {line}");
    assert!(!err.contains("large_recording") && !err.contains("may take"), "{err}");
    let huge = broken(&s, "huge", "episodes = 20", "episodes = 10000000");
    let (status, out, err) = run(&s, "check-huge", "env-server", &["check", &huge], T);
    assert!(status.success(), "a large recording is a warning, not a refusal: {err}");
    assert!(out.contains("# recording: about "), "{out}");
    assert!(err.contains("the recording may take") && err.contains(" GB"), "{err}");
}
