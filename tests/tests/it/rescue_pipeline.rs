//! The rescue experiment's pipeline in small: a sweep over zenoh (the
//! launcher, real processes) at two empathy levels, the report drawn from
//! the recordings, and the direction of the effect. The full experiment is
//! `scripts/reproduce-rescue.sh`, a command people run, not a test.

use analysis::report::rescue::analyse;
use analysis::report::run::RunData;
use integration_tests::*;
use std::time::Duration;

#[test]
fn a_small_sweep_learns_altruism_only_with_empathy() {
    let s = Scratch::new("rescue-pipeline");
    let base = repo().join("scenarios/rescue-empathic.toml");
    let args = ["--param", "slots.0.agent.empathy=0,0.95", "--param", "world.episodes=300", "--jobs", "2"];
    let out = sweep(&s, &base, &args, Duration::from_secs(400));
    let docs = report(&s, "rescue", &out, &["--late", "150"]);
    let md = std::fs::read_to_string(docs.join("rescue.md")).expect("the report");
    assert!(!md.is_empty());
    assert_every_recording_complete(&out);
    for fig in ["fig5a-altruism-per-10-episodes.svg", "fig5b-altruism-vs-fe.svg", "fig11-distance.svg"] {
        let svg = std::fs::read_to_string(docs.join("rescue").join(fig)).expect(fig);
        assert!(svg.starts_with("<svg") && (svg.contains("<path") || svg.contains("<polyline")), "{fig}");
    }
    // The direction of the effect, read back from the recordings.
    let mut rates = Vec::new();
    for name in ["empathy0-episodes300-seed1", "empathy0p95-episodes300-seed1"] {
        let run = RunData::read(&out.join(format!("{name}.mcap"))).expect("recording");
        assert_eq!(run.episodes.len(), 300);
        let level = analyse(&run, 150);
        rates.push(level.late.per_opportunity().expect("opportunities"));
    }
    let (none, high) = (rates[0], rates[1]);
    assert!(high >= 0.5 && high - none >= 0.3, "F_e 95 % rescues in {high:.2} of opportunities, F_e 0 in {none:.2}");
}
