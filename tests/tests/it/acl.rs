//! zenoh's access control through a router, with the files `env-server acl`
//! writes for the manifest (for the demo, the shipped deploy/acl-router.json5
//! and acl-client.json5 with their placeholders filled; a unit test of
//! env-server's `acl` keeps them so): every client
//! authenticated by user name and password (zenoh's usrpwd), its user name
//! its identity. The router is on 127.0.0.2; the attackers are the official
//! Python client.

use integration_tests::*;
use protocol::{ActSource, EndReason, WorldId};
use recording::reader::Recording;
use std::path::{Path, PathBuf};
use std::time::Duration;

const LONG: Duration = Duration::from_secs(90);

struct Acl {
    scratch: PathBuf,
    endpoint: String,
    router: Proc,
}

/// A deploy/ template with its placeholders filled in, written to `out`.
fn config(template: &str, fill: &[(&str, &str)], out: &Path) -> PathBuf {
    let mut text = std::fs::read_to_string(repo().join("deploy").join(template)).expect("deploy template");
    for (from, to) in fill {
        text = text.replace(from, to);
    }
    std::fs::write(out, text).expect("write config");
    out.to_path_buf()
}

/// A router on 127.0.0.2 with the files `env-server acl` writes for the
/// manifest (router config, credentials, one client config per identity).
fn acl_router(s: &Scratch, manifest: &Path) -> Acl {
    let dir = s.path("acl");
    let (status, _, err) = run(
        s,
        "acl-files",
        "env-server",
        &["acl", manifest.to_str().unwrap_or_default(), "--out", dir.to_str().unwrap_or_default()],
        LONG,
    );
    assert!(status.success(), "{err}");
    let router_config = dir.join("router.json5");
    let endpoint = format!("tcp/127.0.0.2:{}", free_port());
    let router = Proc::spawn(
        s,
        "router",
        "env-server",
        &["router", "--zenoh-config", router_config.to_str().unwrap_or_default(), "--listen", &endpoint],
    );
    Acl { scratch: dir, endpoint, router }
}

/// The demo world, every process the client `name` of the router.
fn start(s: &Scratch, a: &Acl, manifest: &Path, world: &str, rec: &Path) -> Demo {
    let reach = |name: &str| {
        let config = a.scratch.join(format!("{name}.json5"));
        ["--mode", "client", "--connect", &a.endpoint, "--zenoh-config", config.to_str().unwrap_or_default()]
            .map(String::from)
            .to_vec()
    };
    Demo::start(s, manifest, world, rec, reach)
}

#[test]
fn a_world_through_the_access_controlled_router_records_what_the_star_records() {
    let s = Scratch::new("acl-world");
    let world = world("aclworld");
    let manifest = demo_manifest(&s, &world, free_port(), 12, "");
    let a = acl_router(&s, &manifest);
    let rec = s.path("acl.mcap");
    let mut w = start(&s, &a, &manifest, &world, &rec);
    w.succeed(LONG);
    let star = s.path("star.mcap");
    launch_star(&s, &manifest, &star);
    let (x, y) = (Recording::read(&rec).expect("acl"), Recording::read(&star).expect("star"));
    let d = recording::diff::diff(&x, &y);
    assert!(d.is_same(), "{}", d.render("acl", "star"));
    drop(a.router);
}

#[test]
fn the_acl_router_refuses_strangers_and_denies_what_a_client_may_not_do() {
    let s = Scratch::new("acl-attack");
    // The Python environment first (a fresh machine installs it now, which
    // takes longer than the world runs): the attack must come mid-session.
    python();
    let world = world("aclattack");
    // Long enough (about 25 s) for the attack and the refused logins to
    // happen mid-session (the control below fails otherwise).
    let manifest = demo_manifest(&s, &world, free_port(), 400, "pace_ms = 5");
    let a = acl_router(&s, &manifest);
    let rec = s.path("attack.mcap");
    let mut w = start(&s, &a, &manifest, &world, &rec);
    w.recorder.wait_for_event("recording", LONG);

    // A client with the wanderer's own credentials tries what only the
    // env-server or the helper may do.
    let version = protocol::PROTOCOL_VERSION.to_string();
    let own = a.scratch.join("wanderer.json5");
    let (status, out, err) = run_python(
        "acl_attacker.py",
        &[own.to_str().unwrap_or_default(), &a.endpoint, &world, "wanderer", "helper", &version],
        LONG,
    );
    assert!(status.success(), "{err}");
    let sent: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!((sent["own_garbage"].as_u64(), sent["victim_forged"].as_u64()), (Some(4), Some(3)), "{sent}");

    // A wrong password, an unknown user, no credentials: no session.
    let wrong = config("acl-client.json5", &[("NAME", "wanderer"), ("PASSWORD", "guessed")], &s.path("wrong.json5"));
    let unknown = config("acl-client.json5", &[("NAME", "mallory"), ("PASSWORD", "x")], &s.path("unknown.json5"));
    let bare = s.path("bare.json5");
    std::fs::write(&bare, r#"{ mode: "client", scouting: { multicast: { enabled: false } } }"#).expect("write");
    for (what, cfg) in [("a wrong password", &wrong), ("an unknown user", &unknown), ("no credentials", &bare)] {
        let (status, out, err) = run_python("auth_client.py", &[cfg.to_str().unwrap_or_default(), &a.endpoint], LONG);
        assert!(status.success(), "{err}");
        let got: serde_json::Value = serde_json::from_str(&out).expect("json");
        assert_eq!(got["opened"], false, "a client with {what} was let in: {got}");
    }

    w.succeed(LONG);

    let wid = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let end = session_end(&r, &wid);
    assert_eq!((end.reason, end.episodes), (EndReason::Completed, 400), "the world ran to its end");
    // Its own key: let through, and counted by the env-server (the control
    // that the attacker's messages reach the world when allowed).
    assert_eq!(end.stats.malformed, 4, "{:?}", end.stats);
    // The helper's key: denied by the router, so nothing to count.
    assert_eq!(end.stats.unauthorized, 0, "{:?}", end.stats);
    // The env-server's keys: denied, so the recorder refused nothing (the
    // end record names a count only when it is not zero).
    let end_record = r.metadata.iter().find(|(name, _)| name == "recording-end").map(|(_, m)| m);
    assert_eq!(end_record.and_then(|m| m.get("reason")).map(String::as_str), Some("session-ended"));
    assert_eq!(end_record.and_then(|m| m.get("forged")), None, "{:?}", r.metadata);
    // Its false server token and join queryable were denied too: nobody
    // saw the server leave, and the helper acted at every tick.
    for p in [&w.helper, &w.wanderer, &w.recorder] {
        assert!(!p.events().iter().any(|e| e.is("server_gone")), "{}", p.stderr());
    }
    let shown = shown(&r, &wid, "helper");
    assert!(!shown.is_empty() && shown.iter().all(|a| a.source == ActSource::Agent));
    drop(a.router);
}
