//! The worked example of docs/analysis.md, as CI runs it: a small rescue
//! sweep (in-process), `recorder export` to Parquet, and the Python script
//! that redraws the paper's Fig. 5b from the tables with pandas and
//! matplotlib; the figure is written and altruism rises with F_e.

use integration_tests::*;
use std::time::Duration;

#[test]
fn the_worked_example_redraws_altruism_against_fe_from_the_export() {
    let s = Scratch::new("analysis");
    let base = repo().join("scenarios/rescue-empathic.toml");
    let args = ["--param", "slots.0.agent.empathy=0,0.5,0.95", "--set", "world.episodes=300", "--check", "0"];
    let sweep = sweep(&s, &base, &args, Duration::from_secs(120));
    let tables = s.path("tables");
    let (status, _, err) = run(
        &s,
        "export",
        "recorder",
        &["export", "--sweep", sweep.to_str().unwrap_or_default(), "--out", tables.to_str().unwrap_or_default()],
        Duration::from_secs(60),
    );
    assert!(status.success(), "{err}");
    let figure = s.path("fig5b.png");
    let (status, out, err) = run_python_file(
        &repo().join("docs/analysis/altruism_vs_fe.py"),
        &[tables.to_str().unwrap_or_default(), figure.to_str().unwrap_or_default(), "--late", "150", "--json"],
        Duration::from_secs(120),
    );
    assert!(status.success(), "{err}");
    let png = std::fs::read(&figure).expect("the figure");
    assert!(png.starts_with(b"\x89PNG"), "a PNG was drawn");
    let read: serde_json::Value = serde_json::from_str(out.trim()).expect("json");
    let levels: Vec<(f64, f64)> = read["levels"]
        .as_array()
        .expect("levels")
        .iter()
        .map(|l| (l[0].as_f64().unwrap_or(f64::NAN), l[1].as_f64().unwrap_or(f64::NAN)))
        .collect();
    assert_eq!(levels.len(), 3, "three levels: {out}");
    let (none, full) = (levels[0].1, levels[2].1);
    assert!(levels[0].0 < 0.01 && levels[2].0 > 0.9, "F_e as measured: {levels:?}");
    assert!(full - none >= 0.3, "altruism rises with F_e: {levels:?}");
}
