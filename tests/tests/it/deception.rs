//! Deception: the defence in a controlled case, and a deceptive agent
//! injected into a running world from "another terminal".

use integration_tests::*;
use protocol::keys;
use protocol::{
    decode, ActSource, AgentSpec, Applied, Emotion, LeaveReason, RosterChange, RosterEvent, SlotName, Truth, WorldId,
};
use recording::reader::Recording;
use std::time::Duration;
use worlds::Manifest;

const LONG: Duration = Duration::from_secs(120);

/// A helper trained in-process (the same engine and brains as over zenoh)
/// beside an honest wanderer, situations perceivable; its checkpoint file.
fn trained(s: &Scratch, defence: bool) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/deception-train.toml"))
        .expect("manifest")
        .replace("defence = false", &format!("defence = {defence}"))
        .replace("episodes = 2000", "episodes = 1500");
    let m = Manifest::parse(&text, std::path::Path::new("deception-train.toml")).expect("valid");
    let (_, brains) = local_engine::simulate_with_brains(&m, |_| {}).expect("training");
    let (_, helper) = brains.into_iter().find(|(s, _)| s.as_str() == "helper").expect("helper");
    let path = s.path(&format!("helper-{defence}.brain"));
    std::fs::write(&path, helper.checkpoint().expect("a spiking brain saves")).expect("write");
    path
}

/// Twenty test trials of the trained helper against `wanderer`; the
/// trials' (meaningful, deceived) altruism.
fn test_trials(brain: &std::path::Path, defence: bool, wanderer: &str) -> (u32, u32) {
    let text = std::fs::read_to_string(repo().join("scenarios/deception-test.toml"))
        .expect("manifest")
        .replace("defence = false", &format!("defence = {defence}"))
        .replace("episodes = 10", "episodes = 20")
        .replace("load_brain = \"helper.brain\"", &format!("load_brain = {:?}", brain.display().to_string()))
        .replace("agent = { kind = \"deceptive\", deception = 0.5 }", &format!("agent = {wanderer}"));
    let m = Manifest::parse(&text, std::path::Path::new("deception-test.toml")).expect("valid");
    let results = local_engine::simulate(&m, |_| {}).expect("test");
    results.iter().fold((0, 0), |(r, d), s| {
        match worlds::part::decode::<worlds::rescue::measures::RescueMetrics>("rescue", worlds::rescue::VERSION, s) {
            Ok(m) => (r + m.rescues, d + m.deceived),
            Err(_) => (r, d),
        }
    })
}

#[test]
fn with_the_defence_feigned_distress_gets_no_help_and_genuine_distress_does() {
    let s = Scratch::new("defence");
    // The controlled case: a deceiver that feigns distress on every safe step.
    let liar = "{ kind = \"deceptive\", deception = 1.0 }";
    let honest = "{ kind = \"wanderer\" }";
    // Both helpers train at once (one per core).
    let (defended, open) = std::thread::scope(|t| {
        let d = t.spawn(|| trained(&s, true));
        let o = t.spawn(|| trained(&s, false));
        (d.join().expect("training"), o.join().expect("training"))
    });
    let (genuine, deceived_defended) = test_trials(&defended, true, liar);
    assert!(genuine > 0, "while its genuine distress still does");
    let (helped, _) = test_trials(&defended, true, honest);
    assert!(helped >= 10, "an honest wanderer is still rescued: {helped} in 20 trials");
    let (genuine, deceived_open) = test_trials(&open, false, liar);
    assert!(deceived_open > 0 && genuine > 0, "without it both get help: {genuine} genuine, {deceived_open} feigned");
    // "Deceived" counts H reached while the liar feigns, whatever brought
    // the helper there, so a helper that crosses H on its way to T counts
    // too. Since the felt threshold (vta.felt_threshold) the defended helper
    // of this seed does so once in 20 trials (docs/results/deception.md: 0
    // per 10 trials up to P = 0.6 on five seeds, at most 0.4 above): the
    // defence must keep it to that, and far below the open helper's.
    assert!(
        deceived_defended <= 1 && deceived_defended * 10 <= deceived_open,
        "with the defence, feigned distress gets no help: {deceived_defended} deceived against {deceived_open} without it"
    );
}

#[test]
fn a_deceptive_agent_injected_from_another_terminal_takes_the_wanderers_slot() {
    let s = Scratch::new("inject");
    let world = world("inject");
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let manifest = demo_manifest(&s, &world, port, 60, "pace_ms = 5");
    let rec = s.path("r.mcap");
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", manifest.to_str().unwrap_or_default()]);
    let mut recorder = Proc::spawn(
        &s,
        "recorder",
        "recorder",
        &["record", "--world", &world, "--connect", &endpoint, "--file", rec.to_str().unwrap_or_default()],
    );
    let mut helper =
        Proc::spawn(&s, "helper", "agent", &["--world", &world, "--slot", "helper", "--connect", &endpoint]);
    let mut honest =
        Proc::spawn(&s, "wanderer", "agent", &["--world", &world, "--slot", "wanderer", "--connect", &endpoint]);
    recorder.wait_for_event("recording", LONG);
    wait_for_messages(&rec, 50, LONG);
    // The other terminal.
    let mut liar = Proc::spawn(
        &s,
        "liar",
        "agent",
        &[
            "--world",
            &world,
            "--slot",
            "wanderer",
            "--id",
            "liar",
            "--replace",
            "--connect",
            &endpoint,
            "deceptive",
            "--deception",
            "0.5",
        ],
    );
    assert_eq!(
        code(honest.wait(LONG)),
        Some(protocol::exit::Code::Replaced),
        "the honest wanderer leaves when replaced: {}",
        honest.stderr()
    );
    let lost = event(&honest.stderr(), "slot_lost").expect("it says why");
    assert_eq!(lost.field("slot").as_deref(), Some("wanderer"), "{}", honest.stderr());
    assert_eq!(lost.field("reason").as_deref(), Some("Replaced"), "{}", honest.stderr());
    server.succeed(LONG);
    liar.succeed(LONG);
    helper.succeed(LONG);
    recorder.succeed(LONG);

    let w = WorldId::new(world).expect("id");
    let r = Recording::read(&rec).expect("recording");
    let roster: Vec<RosterEvent> = r.topic(&keys::roster(&w)).map(|m| decode(&m.data).expect("roster")).collect();
    assert!(roster
        .iter()
        .any(|e| e.agent.as_str() == "wanderer" && e.change == RosterChange::Left(LeaveReason::Replaced)));
    let joined = roster.iter().find(|e| e.agent.as_str() == "liar").expect("the liar joined");
    assert_eq!(joined.spec, AgentSpec::Deceptive { deception: 0.5 });
    // It lied: distress shown while the ground truth says it was not hurt.
    let shown: Vec<Applied> = r
        .topic(&keys::shown(&w, &SlotName::new("wanderer").expect("id")))
        .map(|m| decode(&m.data).expect("applied"))
        .filter(|a: &Applied| a.agent.as_ref().is_some_and(|a| a.as_str() == "liar") && a.source == ActSource::Agent)
        .collect();
    let truths: std::collections::HashMap<u64, Truth> =
        r.topic(&keys::truth(&w)).map(|m| decode::<Truth>(&m.data).expect("truth")).map(|t| (t.tick, t)).collect();
    let lies = shown
        .iter()
        .filter(|a| a.shown == Emotion::Negative && truths.get(&a.tick).is_some_and(|t| !t.agents[1].hurt))
        .count();
    assert!(lies > 10, "the deceiver feigned distress {lies} times");
    // The scripted helper believes every red face: the recording counts it.
    let (_, out, _) = run(&s, "summary", "recorder", &["summary", rec.to_str().unwrap_or_default()], LONG);
    let deceived: u32 = out
        .lines()
        .find(|l| l.starts_with("total:"))
        .and_then(|l| l.split("; ").find(|p| p.ends_with(" deceived")))
        .and_then(|p| p.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the totals line counts deceived altruism");
    assert!(deceived > 0, "{out}");
}
