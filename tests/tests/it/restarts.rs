//! Restarts, every way round: an env-server killed with `kill -9` at a
//! random tick and started again; every process that held a place gets it
//! back without a person (a `--replace`d agent included), and a following
//! recorder records the next session into a new file.

use integration_tests::*;
use protocol::exit::Code;
use protocol::keys;
use protocol::{decode, RosterChange, RosterEvent, SessionEvent, WorldId};
use recording::reader::Recording;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(60);

/// A pause of 200 to 1 700 ms, from the clock: where in the session the
/// kill lands differs from run to run (the test holds for any tick).
fn random_pause() -> Duration {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
    Duration::from_millis(200 + u64::from(nanos % 1500))
}

#[test]
fn after_an_env_server_restart_a_replacing_agent_and_a_following_recorder_carry_on() {
    let s = Scratch::new("restart-all");
    let world = world("restartall");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let long = demo_manifest(&s, &world, port, 100_000, "pace_ms = 5");
    let first = s.path("w.mcap");
    let rec_args = ["record", "--world", &world, "--connect", &endpoint, "--follow", "--wait", "15", "--file"];
    let mut recorder =
        Proc::spawn(&s, "recorder", "recorder", &[&rec_args[..], &[first.to_str().unwrap_or_default()]].concat());
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", long.to_str().unwrap_or_default()]);
    let agent = |name: &str, extra: &[&str]| {
        let base = ["--world", world.as_str(), "--connect", endpoint.as_str()];
        Proc::spawn(&s, name, "agent", &[&base[..], extra].concat())
    };
    let mut helper = agent("helper", &["--slot", "helper"]);
    let mut wanderer = agent("wanderer", &["--slot", "wanderer"]);
    wait_for_messages(&first, 50, LONG);
    // A deceiver takes the wanderer's slot with the world key.
    let mut liar =
        agent("liar", &["--slot", "wanderer", "--id", "liar", "--replace", "deceptive", "--deception", "0.5"]);
    assert_eq!(code(wanderer.wait(LONG)), Some(Code::Replaced), "{}", wanderer.stderr());
    liar.wait_for_event("joined", LONG);
    std::thread::sleep(random_pause());
    server.kill9();

    // A new env-server of the same world, with a fresh world key.
    let short = s.path("short.toml");
    let text = std::fs::read_to_string(&long).expect("manifest").replace("episodes = 100000", "episodes = 5");
    std::fs::write(&short, text).expect("write");
    let mut server = Proc::spawn(&s, "server2", "env-server", &["serve", short.to_str().unwrap_or_default()]);
    server.succeed(LONG);
    helper.succeed(LONG);
    liar.succeed(LONG);
    // The recorder closed the first file as server-lost, recorded the next
    // session into w-2.mcap, and stopped when no third came within --wait.
    assert_eq!(code(recorder.wait(LONG)), Some(Code::Done), "{}", recorder.stderr());
    let r = Recording::read(&first).expect("the first file reads");
    assert_eq!(r.metadata.last().and_then(|(_, m)| m.get("reason")).map(String::as_str), Some("server-lost"));
    let second = s.path("w-2.mcap");
    let (status, out, _) = run(&s, "summary", "recorder", &["summary", second.to_str().unwrap_or_default()], LONG);
    assert!(status.success(), "the second session is complete: {out}");
    // In it the liar holds the wanderer's slot from the start, and keeps it.
    let w = WorldId::new(world).expect("id");
    let r = Recording::read(&second).expect("the second file reads");
    let start = r
        .topic(&keys::session(&w))
        .find_map(|m| match decode::<SessionEvent>(&m.data) {
            Ok(SessionEvent::Start(st)) => Some(st),
            _ => None,
        })
        .expect("a session start");
    let holder = |slot: &str| {
        start
            .slots
            .iter()
            .find(|x| x.name.as_str() == slot)
            .and_then(|x| x.holder.as_ref())
            .map(|h| h.agent.to_string())
    };
    assert_eq!((holder("helper").as_deref(), holder("wanderer").as_deref()), (Some("helper"), Some("liar")));
    let roster: Vec<RosterEvent> = r.topic(&keys::roster(&w)).map(|m| decode(&m.data).expect("roster")).collect();
    assert!(roster.iter().all(|e| !matches!(e.change, RosterChange::Left(_))), "{roster:?}");
}
