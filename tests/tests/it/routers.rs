//! A world across zenoh routers, as several hosts on this machine: each
//! router on a loopback address of its own (127.0.0.2, .3, .4), linked to
//! the first; the env-server and the helper on the first, the wanderer on
//! the second, the recorder on the third, every one of them a client.

use integration_tests::*;
use protocol::keys;
use protocol::{decode, ActSource, LeaveReason, RosterChange, RosterEvent, WorldId};
use recording::reader::Recording;
use std::time::Duration;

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

/// The demo world: the env-server and the helper on router `a`, the
/// wanderer on `b`, the recorder on `c`, all clients.
fn start(s: &Scratch, r: &Routers, manifest: &str, world: &str, rec: &str) -> Demo {
    let router_of = |name: &str| match name {
        "wanderer" => &r.endpoints[1],
        "recorder" => &r.endpoints[2],
        _ => &r.endpoints[0],
    };
    let reach = |name: &str| ["--mode", "client", "--connect", router_of(name)].map(String::from).to_vec();
    Demo::start(s, std::path::Path::new(manifest), world, std::path::Path::new(rec), reach)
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
    w.succeed(LONG);
    let star = s.path("star.mcap");
    launch_star(&s, &manifest, &star);
    let (a, b) = (Recording::read(&routed).expect("routed"), Recording::read(&star).expect("star"));
    assert!(a.truncated.is_none() && b.truncated.is_none());
    // Through routers the recorder also hears the agents' own messages;
    // the recording is the world's all the same.
    let d = recording::diff::diff(&a, &b);
    assert!(d.is_same(), "{}", d.render("routed", "star"));
    let (same, out) = recorder_diff(&s, &routed, &star);
    assert!(same, "recorder diff: {out}");
    let wid = WorldId::new(world).expect("id");
    assert!(a.topic(&keys::truth(&wid)).count() > 12, "the episodes are there");
    drop(r.procs);
}

/// How many times `p` logged `name`.
fn count(p: &Proc, name: &str) -> usize {
    p.events().iter().filter(|e| e.is(name)).count()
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
    wait_for_messages(&rec, 50, LONG);
    // The wanderer's router dies: to the world the wanderer is gone.
    r.procs[1].kill9();
    w.server.wait_for_event("agent_vanished", Duration::from_secs(10));
    w.wanderer.wait_for_event("server_gone", Duration::from_secs(10));
    r.procs[1] = router(&s, "router-b-again", &r.endpoints[1], Some(&r.endpoints[0]));
    // Its client reconnects by itself and the wanderer joins its slot again.
    wait_until("the wanderer's second join", Duration::from_secs(20), || count(&w.wanderer, "joined") >= 2);
    w.succeed(LONG);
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
    let shown = shown(&rd, &wid, "wanderer");
    let first_vacant = shown.iter().position(|a| a.source == ActSource::Vacant).expect("vacant ticks");
    assert!(shown[first_vacant..].iter().any(|a| a.source == ActSource::Agent));
    let (status, out, _) = run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "the recording is complete and agrees with the env-server: {out}");
}

/// Router `a` on 127.0.0.2 (the env-server, the helper), router `b` on
/// 127.0.0.3 (the wanderer) and router `c` on 127.0.0.4 (the recorder);
/// `b` and `c` linked to `a` through proxies on 127.0.0.5, which can cut
/// the link.
struct Linked {
    routers: Routers,
    to_b: integration_tests::proxy::Proxy,
    to_c: integration_tests::proxy::Proxy,
}

fn linked(s: &Scratch) -> Linked {
    linked_at(s, 0)
}

/// [`linked`], the link to `c` slowed to `c_rate` bytes/s (0: unslowed).
fn linked_at(s: &Scratch, c_rate: u64) -> Linked {
    let endpoints = [2, 3, 4].map(|host| format!("tcp/127.0.0.{host}:{}", free_port()));
    let a_addr = endpoints[0].trim_start_matches("tcp/").parse().expect("addr");
    let to_b = integration_tests::proxy::Proxy::start("127.0.0.5:0", a_addr);
    let to_c = integration_tests::proxy::Proxy::start("127.0.0.5:0", a_addr);
    to_c.throttle(c_rate);
    // Router a with a small, fixed send buffer (no kernel autotuning), so a
    // link that stops moving fills within a second or two, as a real
    // congested link would, instead of absorbing megabytes first; and with
    // the deploy/ configs' 1 s before a blocked link is closed.
    let a_config = s.path("router-a.json5");
    std::fs::write(
        &a_config,
        r#"{ mode: "router", scouting: { multicast: { enabled: false }, gossip: { enabled: false } },
             transport: { link: { tcp: { so_sndbuf: 32768 },
                                  tx: { queue: { congestion_control: { block: { wait_before_close: 1000000 } } } } } } }"#,
    )
    .expect("write");
    let a = Proc::spawn(
        s,
        "router-a",
        "env-server",
        &["router", "--zenoh-config", a_config.to_str().unwrap_or_default(), "--listen", &endpoints[0]],
    );
    let procs = vec![
        a,
        router(s, "router-b", &endpoints[1], Some(&to_b.endpoint())),
        router(s, "router-c", &endpoints[2], Some(&to_c.endpoint())),
    ];
    Linked { routers: Routers { endpoints, procs }, to_b, to_c }
}

#[test]
fn a_partition_between_routers_shorter_than_the_missed_limit_costs_only_missed_ticks() {
    let s = Scratch::new("routers-partition");
    let world = world("partition");
    // action_deadline_ms 2000 and missed_limit 3 (the demo's): a slot is
    // vacated after about 6 s without actions; the partition lasts 3 s.
    let manifest = demo_manifest(&s, &world, free_port(), 200, "pace_ms = 5");
    let l = linked(&s);
    let rec = s.path("rec.mcap");
    let mut w = start(&s, &l.routers, manifest.to_str().unwrap_or_default(), &world, rec.to_str().unwrap_or_default());
    w.recorder.wait_for_event("recording", LONG);
    wait_for_messages(&rec, 50, LONG);
    l.to_b.cut();
    // The partition itself: 3 s, under the 6 s after which a slot is vacated.
    std::thread::sleep(Duration::from_secs(3));
    l.to_b.heal();
    w.succeed(LONG);
    let wid = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let shown = shown(&r, &wid, "wanderer");
    let missed = shown.iter().filter(|a| a.source == ActSource::Missed).count();
    assert!((1..=2).contains(&missed), "the partition cost the wanderer 1-2 ticks at the deadline, not {missed}");
    assert!(!shown.iter().any(|a| a.source == ActSource::Vacant), "the wanderer kept its slot");
    assert!(shown.last().is_some_and(|a| a.source == ActSource::Agent), "and acts again after it");
    let roster: Vec<RosterEvent> = r.topic(&keys::roster(&wid)).map(|m| decode(&m.data).expect("roster")).collect();
    assert!(!roster.iter().any(|e| matches!(e.change, RosterChange::Left(_))), "{roster:?}");
    let (status, out, _) = run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "nothing else is missing: {out}");
}

/// The session's wall time and ticks/s, from the env-server's end event.
fn session_pace(server: &Proc) -> (f64, f64) {
    let end = event(&server.stderr(), "session_end").expect("the session's end");
    (end.number("secs").unwrap_or(f64::NAN), end.number("ticks_per_s").unwrap_or(f64::NAN))
}

#[test]
fn a_recorder_behind_a_dead_link_holds_the_world_up_for_seconds_not_for_ever() {
    let s = Scratch::new("routers-dead");
    let world = world("deadlink");
    let manifest = demo_manifest(&s, &world, free_port(), 150, "");
    let l = linked(&s);
    let rec = s.path("rec.mcap");
    let mut w = start(&s, &l.routers, manifest.to_str().unwrap_or_default(), &world, rec.to_str().unwrap_or_default());
    w.recorder.wait_for_event("recording", LONG);
    wait_for_messages(&rec, 50, LONG);
    // The recorder's link stops moving (and the kernel buffers fill).
    l.to_c.cut();
    for p in [&mut w.server, &mut w.helper, &mut w.wanderer] {
        p.succeed(LONG);
    }
    let end = event(&w.server.stderr(), "session_end").expect("the session's end");
    assert_eq!(end.number("episodes"), Some(150.0), "the world finished every episode");
    // The router closes a link that takes nothing for 1 s (our
    // wait_before_close; zenoh's default of 5 s vacated every slot here):
    // the world waits about that long and goes on, every agent keeping its
    // slot. The longest tick says so; the session's wall time does not (it
    // doubles on a loaded machine: 20 s here, 43 s on CI).
    let longest = end.number("max_tick_us").unwrap_or(f64::NAN) / 1e6;
    eprintln!("dead link: the longest tick took {longest} s");
    assert!(longest < 10.0, "held up for seconds, not for ever: the longest tick took {longest} s");
    for p in [&w.helper, &w.wanderer] {
        assert!(!p.events().iter().any(|e| e.is("slot_lost")), "{}", p.stderr());
    }
    // The recorder behind it is cut off, says so, and its file says so.
    let status = w.recorder.wait(LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::ServerLost), "{}", w.recorder.stderr());
    let r = Recording::read(&rec).expect("a readable recording");
    assert_eq!(r.metadata.last().and_then(|(_, m)| m.get("reason")).map(String::as_str), Some("server-lost"));
}

/// One demo world with the recorder's link to router `a` at `rate`
/// bytes/s (0: unslowed): its session's seconds and ticks/s, and the bytes
/// that crossed that link; every process succeeds and the recording is
/// complete (`recorder summary`) with no tick missed or vacated.
fn world_behind_a_link_at(rate: u64) -> (f64, f64, usize) {
    let s = Scratch::new("routers-slow");
    let world = world("slowlink");
    let manifest = demo_manifest(&s, &world, free_port(), 100, "");
    let l = linked_at(&s, rate);
    let rec = s.path("rec.mcap");
    let mut w = start(&s, &l.routers, manifest.to_str().unwrap_or_default(), &world, rec.to_str().unwrap_or_default());
    w.succeed(LONG);
    let (secs, ticks_per_s) = session_pace(&w.server);
    let (status, out, _) = run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "at {rate} B/s nothing is missing: {out}");
    let wid = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    for slot in ["helper", "wanderer"] {
        assert!(
            shown(&r, &wid, slot).iter().all(|a| a.source == ActSource::Agent),
            "at {rate} B/s {slot} acted at every tick"
        );
    }
    (secs, ticks_per_s, l.to_c.tapped().len())
}

#[test]
fn a_recorder_behind_a_slow_link_slows_the_world_to_its_pace_and_loses_nothing() {
    // The recorder's link at 40 KB/s, well below what the world sends it
    // at full speed (about 110 KB/s in a debug build here: 4.8-6.2 s for the
    // session's 595 KB unslowed), but above what zenoh's 1 s limit on a
    // blocked link allows (at 20 KB/s it closed the link as dead).
    const RATE: u64 = 40_000;
    // What the routers' and the kernel's buffers may still hold when the
    // session ends (measured at 50 KB/s: about 50 KB).
    const BUFFERED: usize = 150_000;
    let (secs, ticks_per_s, crossed) = world_behind_a_link_at(RATE);
    let paced = crossed.saturating_sub(BUFFERED) as f64 / RATE as f64;
    eprintln!(
        "slow link: {crossed} B at {RATE} B/s; session {secs} s, {ticks_per_s} ticks/s; paced bound {paced:.1} s"
    );
    assert!(
        crossed > 2 * BUFFERED && secs >= paced,
        "the world waited for the link: {crossed} B crossed it at {RATE} B/s, which takes {paced:.1} s beyond \
         the buffers; the session took {secs} s ({ticks_per_s} ticks/s)"
    );
}

#[test]
fn every_shipped_deploy_config_is_a_zenoh_config() {
    let s = Scratch::new("deploy-configs");
    let dir = repo().join("deploy");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).expect("deploy/") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("json5") {
            continue;
        }
        // Placeholders filled as an operator would.
        let text = std::fs::read_to_string(&path).expect("read");
        let dict = s.path("credentials.txt");
        std::fs::write(&dict, "helper:x\n").expect("write");
        let text = text
            .replace("DICTIONARY", dict.to_str().unwrap_or_default())
            .replace("ROUTER_A", "127.0.0.1")
            .replace("NAME", "helper")
            .replace("PASSWORD", "x");
        let filled = s.path(path.file_name().and_then(|n| n.to_str()).unwrap_or("c.json5"));
        std::fs::write(&filled, text).expect("write");
        let args = protocol::net::NetArgs { zenoh_config: Some(filled.clone()), ..Default::default() };
        let net = args.resolve(&[], &[]).expect("flags");
        net.zenoh_config().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        seen += 1;
    }
    assert!(seen >= 4, "the deploy configs: {seen}");
}
