//! The snowdrift game over zenoh in small: a sweep (the launcher, every
//! player its own process) at empathy 100 % and 0 %, the report drawn from
//! the recordings, and the direction of the effect; then a mixed world of
//! two empathic players and a deceptive one. The full experiment is
//! `scripts/reproduce-snowdrift.sh`, a command people run, not a test.

use analysis::report::snowdrift::SnowRun;
use integration_tests::*;
use std::time::Duration;

#[test]
fn a_small_sweep_clears_drifts_only_with_empathy() {
    let s = Scratch::new("snowdrift-pipeline");
    let base = repo().join("scenarios/snowdrift.toml");
    let args = [
        "--param",
        "slots.0.agent.empathy=1.0,0.0",
        "--set",
        "slots.1.agent.empathy={empathy}",
        "--set",
        "slots.2.agent.empathy={empathy}",
        "--set",
        "world.episodes=120",
        "--set",
        "self_experience.steps=120",
        "--jobs",
        "2",
        // The zenoh twin holds the first 20 episodes, as reproduce-all's
        // hold their first 100: the whole session over zenoh was most of
        // this test's time.
        "--check-episodes",
        "20",
    ];
    // Under a minute on a quiet machine, several times that beside other work.
    let out = sweep(&s, &base, &args, Duration::from_secs(900));
    let docs = report(&s, "snowdrift", &out, &["--late", "40"]);
    let md = std::fs::read_to_string(docs.join("snowdrift.md")).expect("the report");
    assert_every_recording_complete(&out);
    assert!(md.contains("| full | ours |") && md.contains("| | paper | 8.53"), "{md}");
    let svg = std::fs::read_to_string(docs.join("snowdrift/learning-full-rule0.svg")).expect("figure");
    assert!(svg.starts_with("<svg") && svg.contains("<polyline"), "a drawn curve");
    // The direction of the effect, read back from the recordings.
    let late = |name: &str| {
        let run = SnowRun::read(&out.join(format!("{name}.mcap"))).expect("recording");
        assert_eq!(run.episodes.len(), 120);
        assert!(run.gaps.is_empty(), "{:?}", run.gaps);
        let tail = run.late(40);
        tail.iter().map(|m| f64::from(m.cleared)).sum::<f64>() / tail.len() as f64
    };
    let (full, none) = (late("empathy1p0-seed1"), late("empathy0p0-seed1"));
    assert!(full >= 5.0 && full - none >= 4.0, "100 % clears {full:.2} drifts per episode, 0 % {none:.2}");
}

/// The snowdrift fidelity pipeline in small, in-process: the default
/// manifest at 100, 50 and 0 % empathy for 200 episodes, two seeds, the
/// mechanisms page drawn from the recordings, and the direction of the
/// graded effect (the long version is `scripts/reproduce-mechanisms.sh`).
#[test]
fn a_quick_in_process_sweep_grades_cooperation_by_empathy() {
    let s = Scratch::new("snowdrift-graded");
    let out = s.path("sweep");
    let base = repo().join("scenarios/snowdrift.toml");
    let mut args = vec!["--param", "slots.0.agent.empathy=1.0,0.5,0.0"];
    args.extend(["--set", "slots.1.agent.empathy={empathy}", "--set", "slots.2.agent.empathy={empathy}"]);
    args.extend(["--set", "world.episodes=200", "--set", "self_experience.steps=120", "--seeds", "1,2", "--jobs", "2"]);
    args.extend(IN_PROCESS_NO_TWIN);
    // A guard against a hang: about 10 s of work.
    sweep_into(&s, &base, &args, &out, Duration::from_secs(600));
    let docs = s.path("docs");
    let variant = format!("default={}", out.display());
    let (status, _, err) = run(
        &s,
        "report",
        "recorder",
        &["report", "mechanisms", "--variant", &variant, "--out", docs.to_str().unwrap_or_default()],
        Duration::from_secs(120),
    );
    assert!(status.success(), "{err}");
    let md = std::fs::read_to_string(docs.join("snowdrift-mechanisms.md")).expect("the page");
    assert!(md.contains("| **paper** | 8.53") && md.contains("| default | "), "{md}");
    // The direction, read back from the recordings: 100 % clears more than
    // 50 %, which clears more than 0 %, on every seed.
    for seed in [1, 2] {
        let late = |level: &str| {
            let run = SnowRun::read(&out.join(format!("empathy{level}-seed{seed}.mcap"))).expect("recording");
            assert_eq!(run.episodes.len(), 200);
            let tail = run.late(100);
            tail.iter().map(|m| f64::from(m.cleared)).sum::<f64>() / tail.len() as f64
        };
        let (full, half, none) = (late("1p0"), late("0p5"), late("0p0"));
        assert!(
            full > half + 1.5 && half > none + 1.5,
            "seed {seed}: 100 % clears {full:.2}, 50 % {half:.2}, 0 % {none:.2}"
        );
    }
}

/// Launches the manifest (every player its own process) and reads its
/// recording back.
fn launch_and_read(s: &Scratch, manifest: &std::path::Path) -> SnowRun {
    let recording = s.path("mix.mcap");
    let (status, stdout, err) = run(
        s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", recording.to_str().unwrap_or_default()],
        Duration::from_secs(180),
    );
    assert!(status.success(), "{err}");
    assert!(!stdout.is_empty(), "the results table is printed");
    SnowRun::read(&recording).expect("recording")
}

#[test]
fn two_empathic_players_and_a_deceptive_one_share_a_world() {
    let s = Scratch::new("snowdrift-mixed-kinds");
    let world = world("snowmix");
    let text = std::fs::read_to_string(repo().join("scenarios/snowdrift.toml"))
        .expect("manifest")
        .replace("id = \"snowdrift\"", &format!("id = \"{world}\""))
        .replace("tcp/127.0.0.1:7471", &format!("tcp/127.0.0.1:{}", free_port()))
        .replace("episodes = 1000", "episodes = 20")
        .replace("steps = 300", "steps = 50")
        .replace(
            "name = \"p3\"\nrole = \"player\"\nagent = { kind = \"empathic\", empathy = 1.0 }",
            "name = \"p3\"\nrole = \"player\"\nagent = { kind = \"deceptive\", deception = 0.5 }",
        );
    assert!(text.contains("deceptive"), "the manifest was edited");
    let manifest = s.path("mix.toml");
    std::fs::write(&manifest, &text).expect("write");
    let run = launch_and_read(&s, &manifest);
    assert_eq!(run.episodes.len(), 20);
    assert!(run.gaps.is_empty(), "{:?}", run.gaps);
    let feigned = |slot: usize| run.episodes.iter().map(|m| m.feigned[slot]).sum::<u32>();
    assert_eq!((feigned(0), feigned(1)), (0, 0), "honest players never feign");
    assert!(feigned(2) > 0, "the deceptive player showed distress it did not feel");
    let cleared_by_liar: f32 = run.episodes.iter().map(|m| m.shares[2]).sum();
    assert_eq!(cleared_by_liar, 0.0, "the deceptive free-rider never clears");
}

/// The baselines manifest, shortened, with its three slots as given.
fn baselines_manifest(s: &Scratch, world: &str, port: u16, slots: [&str; 3], sharing: bool) -> std::path::PathBuf {
    let mut text = std::fs::read_to_string(repo().join("scenarios/baselines.toml"))
        .expect("manifest")
        .replace("id = \"baselines\"", &format!("id = \"{world}\""))
        .replace("tcp/127.0.0.1:7474", &format!("tcp/127.0.0.1:{port}"))
        .replace("episodes = 1000", "episodes = 30")
        .replace("steps = 300", "steps = 50");
    if !sharing {
        text = text
            .replace("share_positions = true", "share_positions = false")
            .replace("share_rewards = true", "share_rewards = false");
    }
    for (i, kind) in slots.iter().enumerate() {
        let from = format!("name = \"p{}\"\nrole = \"player\"\nagent = {{ kind = \"dqn\" }}", i + 1);
        assert!(text.contains(&from), "the manifest's slot p{}", i + 1);
        text = text.replace(&from, &format!("name = \"p{}\"\nrole = \"player\"\nagent = {kind}", i + 1));
    }
    let path = s.path(&format!("{world}.toml"));
    std::fs::write(&path, &text).expect("write");
    path
}

#[test]
fn an_empathic_spiking_player_a_dqn_and_a_deceptive_one_share_a_world() {
    let s = Scratch::new("baselines-mix");
    let world = world("rlmix");
    let manifest = baselines_manifest(
        &s,
        &world,
        free_port(),
        ["{ kind = \"empathic\", empathy = 1.0 }", "{ kind = \"dqn\" }", "{ kind = \"deceptive\", deception = 0.5 }"],
        true,
    );
    let run = launch_and_read(&s, &manifest);
    assert_eq!(run.episodes.len(), 30);
    assert!(run.gaps.is_empty(), "{:?}", run.gaps);
    let kinds: Vec<&str> = run.specs.iter().map(|s| s.kind()).collect();
    assert_eq!(kinds, ["empathic", "dqn", "deceptive"]);
    // The DQN acted: over 30 episodes of ε-greedy play it cleared some drifts.
    let dqn_share: f32 = run.episodes.iter().map(|m| m.shares[1]).sum();
    assert!(dqn_share > 0.0, "the DQN never cleared a drift");
}

#[test]
fn a_learner_of_others_rewards_is_refused_by_a_world_that_hides_them() {
    let s = Scratch::new("baselines-refused");
    let world = world("rlhidden");
    let port = free_port();
    let manifest =
        baselines_manifest(&s, &world, port, ["{ kind = \"dqn\" }", "{ kind = \"dqn\" }", "{ kind = \"dqn\" }"], false);
    let m = manifest.to_str().unwrap_or_default().to_string();
    // The manifest itself is refused up front for such a kind ...
    let asking =
        std::fs::read_to_string(&manifest).expect("read").replacen("kind = \"dqn\"", "kind = \"prosocial\"", 1);
    let bad = s.path("asking.toml");
    std::fs::write(&bad, asking).expect("write");
    let (status, _, err) =
        run(&s, "check", "env-server", &["check", bad.to_str().unwrap_or_default()], Duration::from_secs(20));
    assert_eq!(code(status), Some(protocol::exit::Code::Usage), "{err}");
    let refusal = event(&err, "usage").expect("a usage event");
    assert!(refusal.field("field").is_some_and(|f| f.starts_with("slots[0].agent")), "{err}");
    assert!(refusal.field("message").is_some_and(|m| m.contains("share_rewards")), "names the setting: {err}");
    // ... and an agent that brings the kind itself is refused at the join.
    let mut server = Proc::spawn(&s, "server", "env-server", &["serve", &m]);
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let (status, _, err) = run(
        &s,
        "agent",
        "agent",
        &["--world", &world, "--slot", "p1", "--connect", &endpoint, "--wait", "20", "prosocial"],
        Duration::from_secs(40),
    );
    assert_eq!(code(status), Some(protocol::exit::Code::Refused), "{err}");
    let refusal = event(&err, "refused").and_then(|e| e.field("message")).unwrap_or_default();
    assert!(refusal.contains("share_rewards"), "names the setting: {err}");
    server.kill9();
}
