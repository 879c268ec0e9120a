//! Fidelity round three in small: the rescue helper at F_e 25 % with the
//! hard felt threshold and with a soft one, in-process for a few episodes;
//! the mechanisms page's rescue rows drawn from both sweeps; and the
//! direction of the mechanism, read back from the recordings: a quarter of
//! empathy leaves D at rest under the hard threshold (no dopamine at
//! relief), and lowers it a little under the soft one. The long version is
//! `scripts/reproduce-fidelity.sh`.

use analysis::report::rescue::read_levels;
use integration_tests::*;
use std::time::Duration;

#[test]
fn a_soft_threshold_gives_a_quarter_of_empathy_a_relief_the_hard_one_does_not() {
    let s = Scratch::new("fidelity-quick");
    let base = repo().join("scenarios/rescue-empathic.toml");
    let mut dirs = Vec::new();
    for (name, snn) in [
        ("hard", "{ vta = { felt_threshold = 0.25 } }"),
        ("soft", "{ vta = { felt_threshold = 0.25, felt_softness = 0.12 } }"),
    ] {
        let out = s.path(name);
        let snn = format!("slots.0.agent.snn={snn}");
        let mut args = vec!["--param", "slots.0.agent.empathy=0.25", "--set", &snn, "--set", "world.episodes=60"];
        args.extend(["--seeds", "1,2", "--jobs", "2"]);
        args.extend(IN_PROCESS_NO_TWIN);
        sweep_into(&s, &base, &args, &out, Duration::from_secs(300));
        assert_every_recording_complete(&out);
        dirs.push(out);
    }
    // The direction: DA at the first calm tick after a felt distress.
    let relief = |dir: &std::path::Path| -> Vec<f64> {
        let recordings = recording::sweep_dir::recordings(dir).expect("the sweep's recordings");
        let levels = read_levels(&recordings, 30).expect("rescue runs");
        assert_eq!(levels.len(), 2);
        assert!(levels.iter().all(|l| l.relief_n > 0), "every run felt a distress and its relief");
        levels.iter().map(|l| l.da_relief).collect()
    };
    let (hard, soft) = (relief(&dirs[0]), relief(&dirs[1]));
    assert!(hard.iter().all(|d| *d == 0.0), "the hard threshold leaves D at rest at 25 %: {hard:?}");
    assert!(soft.iter().all(|d| *d > 0.5), "the soft one lowers it, and relief gives DA: {soft:?}");
    // The mechanisms page: a snowdrift variant (a small sweep of three
    // 25 % players) and both rescue sweeps as rescue rows.
    let snow = s.path("snowdrift");
    let snow_base = repo().join("scenarios/snowdrift.toml");
    let mut args = vec!["--param", "slots.0.agent.empathy=0.25"];
    args.extend(["--set", "slots.1.agent.empathy={empathy}", "--set", "slots.2.agent.empathy={empathy}"]);
    args.extend(["--set", "world.episodes=20", "--set", "self_experience.steps=60", "--seeds", "1"]);
    args.extend(IN_PROCESS_NO_TWIN);
    sweep_into(&s, &snow_base, &args, &snow, Duration::from_secs(300));
    let docs = s.path("docs");
    let snow_arg = format!("hard threshold={}", snow.to_string_lossy());
    let (hard_dir, soft_dir) = (dirs[0].to_string_lossy(), dirs[1].to_string_lossy());
    let (hard_arg, soft_arg) = (format!("hard threshold={hard_dir}"), format!("soft, k = 0.12={soft_dir}"));
    let args = [
        "report",
        "mechanisms",
        "--variant",
        &snow_arg,
        "--rescue",
        &hard_arg,
        "--rescue",
        &soft_arg,
        "--out",
        docs.to_str().unwrap_or_default(),
        "--command",
        "bash scripts/reproduce-fidelity.sh",
    ];
    let (status, _, err) = run(&s, "report", "recorder", &args, Duration::from_secs(120));
    assert!(status.success(), "{err}");
    let md = std::fs::read_to_string(docs.join("snowdrift-mechanisms.md")).expect("the page");
    assert!(md.contains("## Rescue, the same mechanisms") && md.contains("| **paper** | 8.53"), "{md}");
    assert!(
        md.contains("| hard threshold | ") && md.contains("| soft, k = 0.12 | "),
        "a row per rescue variant (the label keeps its `=`):\n{md}"
    );
}
