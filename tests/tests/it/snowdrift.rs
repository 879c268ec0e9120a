//! The snowdrift game over zenoh in small: a sweep (the launcher, every
//! player its own process) at empathy 100 % and 0 %, the report drawn from
//! the recordings, and the direction of the effect; then a mixed world of
//! two empathic players and a deceptive one. The full experiment is
//! `scripts/reproduce-snowdrift.sh`, a command people run, not a test.

use integration_tests::*;
use recorder::report::snowdrift::SnowRun;
use std::time::Duration;

#[test]
fn a_small_sweep_clears_drifts_only_with_empathy() {
    let s = Scratch::new("snowdrift-pipeline");
    let out = s.path("sweep");
    let base = repo().join("scenarios/snowdrift.toml");
    let (status, _, err) = run(
        &s,
        "sweep",
        "env-server",
        &[
            "sweep",
            base.to_str().unwrap_or_default(),
            "--param",
            "slots.0.agent.empathy=1.0,0.0",
            "--set",
            "slots.1.agent.empathy={empathy}",
            "--set",
            "slots.2.agent.empathy={empathy}",
            // Negative while any drift remains: the mood rule under which
            // empathy has distress to relieve until the last drift.
            "--set",
            "snowdrift.crowded_above=0",
            "--set",
            "world.episodes=120",
            "--set",
            "self_experience.steps=120",
            "--jobs",
            "2",
            "--out",
            out.to_str().unwrap_or_default(),
        ],
        Duration::from_secs(400),
    );
    assert!(status.success(), "{err}");
    let docs = s.path("docs");
    let (status, _, err) = run(
        &s,
        "report",
        "recorder",
        &[
            "report",
            "snowdrift",
            "--sweep",
            out.to_str().unwrap_or_default(),
            "--out",
            docs.to_str().unwrap_or_default(),
            "--late",
            "40",
        ],
        Duration::from_secs(120),
    );
    assert!(status.success(), "{err}");
    let md = std::fs::read_to_string(docs.join("snowdrift.md")).expect("the report");
    assert!(md.contains("Every recording is complete"), "{md}");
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
    let recording = s.path("mix.mcap");
    let (status, stdout, err) = run(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", recording.to_str().unwrap_or_default()],
        Duration::from_secs(180),
    );
    assert!(status.success(), "{err}");
    assert!(stdout.contains("drifts cleared per episode"), "{stdout}");
    let run = SnowRun::read(&recording).expect("recording");
    assert_eq!(run.episodes.len(), 20);
    assert!(run.gaps.is_empty(), "{:?}", run.gaps);
    let feigned = |slot: usize| run.episodes.iter().map(|m| m.feigned[slot]).sum::<u32>();
    assert_eq!((feigned(0), feigned(1)), (0, 0), "honest players never feign");
    assert!(feigned(2) > 0, "the deceptive player showed distress it did not feel");
    let cleared_by_liar: f32 = run.episodes.iter().map(|m| m.shares[2]).sum();
    assert_eq!(cleared_by_liar, 0.0, "the deceptive free-rider never clears");
}
