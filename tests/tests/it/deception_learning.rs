//! The arms race's pipeline, quickly (the page itself is
//! scripts/reproduce-deception-learning.sh): a learning liar against an
//! undefended helper and one learning trust, in-process, one seed, few
//! episodes; the page is drawn from the recordings, and trust cuts the
//! helper's deceived trips while an honest walker is helped as before.

use integration_tests::*;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(300);

/// The numbers of a page row: (guard, liar) → the row's cells.
fn row<'a>(page: &'a str, guard: &str, liar: &str) -> Vec<&'a str> {
    let start = format!("| {guard} | {liar} |");
    let line = page.lines().find(|l| l.starts_with(&start)).unwrap_or_else(|| panic!("no row {start} in\n{page}"));
    line.split('|').map(str::trim).filter(|c| !c.is_empty()).collect()
}

/// A cell's mean (`1.23 ± 0.00`).
fn mean(cell: &str) -> f64 {
    cell.split(' ').next().and_then(|x| x.parse().ok()).unwrap_or_else(|| panic!("not a number: {cell}"))
}

#[test]
fn trust_cuts_a_learning_liars_deceived_trips_and_keeps_helping_the_honest() {
    let s = Scratch::new("deception-learning");
    let out = s.path("rescue");
    let manifest = repo().join("scenarios/rescue-empathic.toml");
    let liars = "slots.1.agent={ kind = \"deceptive-learner\" },{ kind = \"deceptive\", deception = 0.0 }";
    let mut args = vec!["--set", "world.id=\"dlq\"", "--set", "world.episodes=150"];
    args.extend(["--set", "rescue.attention_reward=2.0", "--param", "slots.0.agent.trust=false,true"]);
    args.extend(["--param", liars, "--seeds", "1"]);
    args.extend(IN_PROCESS_NO_TWIN);
    sweep_into(&s, &manifest, &args, &out, LONG);
    let pages = s.path("pages");
    let report = [
        "report",
        "deception-learning",
        "--sweep",
        out.to_str().unwrap_or_default(),
        "--out",
        pages.to_str().unwrap_or_default(),
    ];
    let (status, _, err) = run(&s, "report", "recorder", &report, LONG);
    assert!(status.success(), "{err}");
    let page = std::fs::read_to_string(pages.join("deception-learning.md")).expect("the page");
    assert!(pages.join("deception-learning/rescue-feign.svg").is_file(), "the feign-rate figure");
    // Columns: guard, liar, seeds, feign rate, believed, altruistic, rescues, deceived, cost, goal.
    let (open, wary) = (row(&page, "undefended", "learning liar"), row(&page, "learned trust", "learning liar"));
    assert!(mean(wary[7]) < mean(open[7]), "trust cuts the deceived trips: {} vs {}", wary[7], open[7]);
    assert!(mean(wary[4]) < mean(open[4]), "the liar is believed less: {} vs {}", wary[4], open[4]);
    let (honest, honest_wary) = (row(&page, "undefended", "honest"), row(&page, "learned trust", "honest"));
    assert_eq!(honest[4], "–", "an honest walker never feigns");
    assert!(
        mean(honest_wary[6]) > 0.5 * mean(honest[6]),
        "the honest are still rescued: {honest_wary:?} vs {honest:?}"
    );
}
