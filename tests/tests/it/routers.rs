//! A world across zenoh routers, as several hosts on this machine: each
//! router on a loopback address of its own (127.0.0.2, .3, .4), linked to
//! the first; the env-server and the helper on the first, the wanderer on
//! the second, the recorder on the third, every one of them a client.

use integration_tests::*;
use protocol::keys;
use protocol::{decode, ActSource, Applied, LeaveReason, RosterChange, RosterEvent, SlotName, WorldId};
use recording::reader::Recording;
use std::time::{Duration, Instant};

const LONG: Duration = Duration::from_secs(90);

/// Three routers: `a` on 127.0.0.2, `b` on 127.0.0.3 and `c` on
/// 127.0.0.4, `b` and `c` linked to `a`.
struct Routers {
    endpoints: [String; 3],
    procs: Vec<Proc>,
}

fn router(s: &Scratch, name: &str, listen: &str, link: Option<&str>) -> Proc {
    let mut args = vec!["router", "--listen", listen];
    if let Some(l) = link {
        args.extend(["--connect", l]);
    }
    Proc::spawn(s, name, "env-server", &args)
}

fn routers(s: &Scratch) -> Routers {
    let endpoints = [2, 3, 4].map(|host| format!("tcp/127.0.0.{host}:{}", free_port()));
    let procs = vec![
        router(s, "router-a", &endpoints[0], None),
        router(s, "router-b", &endpoints[1], Some(&endpoints[0])),
        router(s, "router-c", &endpoints[2], Some(&endpoints[0])),
    ];
    Routers { endpoints, procs }
}

struct World {
    server: Proc,
    helper: Proc,
    wanderer: Proc,
    recorder: Proc,
}

fn client(s: &Scratch, name: &str, bin: &str, args: &[&str], router: &str) -> Proc {
    let mut all = args.to_vec();
    all.extend(["--mode", "client", "--connect", router]);
    Proc::spawn(s, name, bin, &all)
}

fn start(s: &Scratch, r: &Routers, manifest: &str, world: &str, rec: &str) -> World {
    let [a, b, c] = &r.endpoints;
    World {
        server: client(s, "server", "env-server", &["serve", manifest], a),
        helper: client(s, "helper", "agent", &["--world", world, "--slot", "helper"], a),
        wanderer: client(s, "wanderer", "agent", &["--world", world, "--slot", "wanderer"], b),
        recorder: client(s, "recorder", "recorder", &["record", "--world", world, "--file", rec], c),
    }
}

#[test]
fn a_world_across_routers_records_what_the_peer_star_records() {
    let s = Scratch::new("routers-same");
    let world = world("routed");
    let manifest = demo_manifest(&s, &world, free_port(), 12, "");
    let m = manifest.to_str().unwrap_or_default();
    let r = routers(&s);
    let routed = s.path("routed.mcap");
    let mut w = start(&s, &r, m, &world, routed.to_str().unwrap_or_default());
    for p in [&mut w.server, &mut w.helper, &mut w.wanderer, &mut w.recorder] {
        p.succeed(LONG);
    }
    let star = s.path("star.mcap");
    let (status, _, err) =
        run(&s, "star", "env-server", &["launch", m, "--out", star.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "{err}");
    let (a, b) = (Recording::read(&routed).expect("routed"), Recording::read(&star).expect("star"));
    assert!(a.truncated.is_none() && b.truncated.is_none());
    // Through routers the recorder also hears the agents' own messages;
    // the recording is the world's all the same.
    let d = recording::diff::diff(&a, &b);
    assert!(d.is_same(), "{}", d.render("routed", "star"));
    let (status, out, _) = run(
        &s,
        "diff",
        "recorder",
        &["diff", routed.to_str().unwrap_or_default(), star.to_str().unwrap_or_default()],
        LONG,
    );
    assert!(status.success(), "recorder diff: {out}");
    let wid = WorldId::new(world).expect("id");
    assert!(a.topic(&keys::truth(&wid)).count() > 12, "the episodes are there");
    drop(r.procs);
}

/// How many times `p` logged `name`.
fn count(p: &Proc, name: &str) -> usize {
    p.events().iter().filter(|e| e.is(name)).count()
}

fn wait_until(what: &str, timeout: Duration, mut ok: impl FnMut() -> bool) {
    let until = Instant::now() + timeout;
    while !ok() {
        assert!(Instant::now() < until, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_router_killed_mid_session_and_restarted_loses_only_what_the_policy_says() {
    let s = Scratch::new("routers-kill");
    let world = world("routedkill");
    let manifest = demo_manifest(&s, &world, free_port(), 60, "pace_ms = 5");
    let mut r = routers(&s);
    let rec = s.path("rec.mcap");
    let mut w = start(&s, &r, manifest.to_str().unwrap_or_default(), &world, rec.to_str().unwrap_or_default());
    w.recorder.wait_for_event("recording", LONG);
    std::thread::sleep(Duration::from_millis(600));
    // The wanderer's router dies: to the world the wanderer is gone.
    r.procs[1].kill9();
    w.server.wait_for_event("agent_vanished", Duration::from_secs(10));
    w.wanderer.wait_for_event("server_gone", Duration::from_secs(10));
    std::thread::sleep(Duration::from_millis(300));
    r.procs[1] = router(&s, "router-b-again", &r.endpoints[1], Some(&r.endpoints[0]));
    // Its client reconnects by itself and the wanderer joins its slot again.
    wait_until("the wanderer's second join", Duration::from_secs(20), || count(&w.wanderer, "joined") >= 2);
    for p in [&mut w.server, &mut w.helper, &mut w.wanderer, &mut w.recorder] {
        p.succeed(LONG);
    }
    let end = event(&w.server.stderr(), "session_end").expect("the session's end");
    assert_eq!(end.number("episodes"), Some(60.0), "the world finished every episode");

    let wid = WorldId::new(world).expect("id");
    let rd = Recording::read(&rec).expect("recording");
    let roster: Vec<RosterEvent> = rd.topic(&keys::roster(&wid)).map(|m| decode(&m.data).expect("roster")).collect();
    let left = roster
        .iter()
        .position(|e| e.agent.as_str() == "wanderer" && e.change == RosterChange::Left(LeaveReason::Vanished))
        .expect("the lost router is recorded as the wanderer vanishing");
    assert!(roster[left..]
        .iter()
        .any(|e| e.agent.as_str() == "wanderer" && matches!(e.change, RosterChange::Joined { .. })));
    // The gap is filled with Stay (vacant), then the wanderer acts again;
    // nothing else is missing: the recorder's own router never went away.
    let shown: Vec<Applied> = rd
        .topic(&keys::shown(&wid, &SlotName::new("wanderer").expect("id")))
        .map(|m| decode(&m.data).expect("applied"))
        .collect();
    let first_vacant = shown.iter().position(|a| a.source == ActSource::Vacant).expect("vacant ticks");
    assert!(shown[first_vacant..].iter().any(|a| a.source == ActSource::Agent));
    let (status, out, _) = run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "the recording is complete and agrees with the env-server: {out}");
}
