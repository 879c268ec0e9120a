//! The RL baselines against the empathic spiking brain in the snowdrift
//! game (model-spec §5.3, paper Fig. 12b): drifts cleared per episode by
//! groups of one method each (mean ± sd over the last `late` episodes,
//! pooled over seeds), beside the paper's numbers, and the learning curves
//! of every method in one figure. Any run that mixes kinds gets a row of
//! its own.

use super::plot::{lines, Series};
use super::snowdrift::{cleared, curve, pm, preamble, read_runs, view_name, SnowRun, SnowdriftConfig};
use crate::error::{Error, Result};
use protocol::AgentSpec;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The paper's Fig. 12b: (method, drifts cleared, sd).
pub const PAPER: [(&str, f64, Option<f64>); 5] = [
    ("dqn", 4.28, None),
    ("empathic-dqn", 4.59, None),
    ("inequity-aversion", 6.2, None),
    ("prosocial", 6.71, None),
    ("proposed", 8.5, Some(1.3964)),
];

/// A run's method: every slot of one kind (the empathic spiking brain is
/// "proposed", labelled with its mood rule: it is the only kind that reads
/// moods, so the rule changes nothing for the others), else `None`.
fn method(r: &SnowRun) -> Option<String> {
    let first = r.specs.first()?;
    if !r.specs.iter().all(|s| s == first) {
        return None;
    }
    Some(match first {
        AgentSpec::Empathic { empathy, .. } => {
            format!("proposed ({:.0} %, mood rule {})", empathy * 100.0, r.crowded_above)
        }
        other => other.to_string(),
    })
}

fn paper_of(method: &str) -> Option<(f64, Option<f64>)> {
    // Every variant of a method sits beside the paper's one number for it.
    let key = PAPER.iter().map(|(m, _, _)| *m).find(|m| method.starts_with(m)).unwrap_or(method);
    let key = if method.starts_with("proposed") { "proposed" } else { key };
    PAPER.iter().find(|(m, _, _)| *m == key).map(|(_, v, sd)| (*v, *sd))
}

pub fn report(recordings: &[PathBuf], cfg: &SnowdriftConfig) -> Result<PathBuf> {
    let runs = read_runs(recordings)?;
    let late = cfg.late;
    // (view, remover paid, method) → runs
    let mut groups: BTreeMap<(u8, bool, String), Vec<&SnowRun>> = BTreeMap::new();
    let mut mixes: Vec<&SnowRun> = Vec::new();
    for r in &runs {
        match method(r) {
            Some(m) => groups.entry((r.window, r.remover_rewarded, m)).or_default().push(r),
            None => mixes.push(r),
        }
    }
    let fig_dir = cfg.out.join(&cfg.name);
    std::fs::create_dir_all(&fig_dir).map_err(Error::io("create", &fig_dir))?;

    let mut md = preamble(
        "Snowdrift: the RL baselines beside the empathic spiking brain (model-spec §5.3, Fig. 12b)",
        "baselines",
        "Drifts cleared per episode over the last {late} episodes of each run, pooled over seeds: mean ± sd; *per seed* lists each run's own mean.",
        &runs,
        cfg,
    );

    let views: BTreeSet<(u8, bool)> = groups.keys().map(|k| (k.0, k.1)).collect();
    for (w, paid) in &views {
        let world = if *paid { "the remover paid too (+2 net)" } else { "the remover unpaid (−4)" };
        let _ = writeln!(md, "## Drifts cleared per episode, {} view, {world}\n", view_name(*w));
        let _ = writeln!(md, "| method | paper | ours | per seed |\n|---|---|---|---|");
        let mut series = Vec::new();
        // Paper order first, then anything else.
        let mut names: Vec<&String> = groups.keys().filter(|k| (k.0, k.1) == (*w, *paid)).map(|k| &k.2).collect();
        names.sort_by_key(|m| {
            let key = if m.starts_with("proposed") { "proposed" } else { m.as_str() };
            (PAPER.iter().position(|(p, _, _)| *p == key).unwrap_or(PAPER.len()), (*m).clone())
        });
        let mean_of = |m: &str| groups.get(&(*w, *paid, m.to_string())).map(|rs| cleared(rs, late).0);
        for m in names.iter().copied() {
            let rs = &groups[&(*w, *paid, m.clone())];
            let paper = match paper_of(m) {
                Some((v, Some(sd))) => format!("{v} ± {sd}"),
                Some((v, None)) => format!("{v}"),
                None => "–".to_string(),
            };
            let per_seed: Vec<String> =
                rs.iter().map(|r| format!("{}: {:.2}", r.seed, cleared(&[r], late).0)).collect();
            let _ = writeln!(md, "| {m} | {paper} | {} | {} |", pm(cleared(rs, late)), per_seed.join(", "));
            series.push(Series {
                name: m.clone(),
                points: curve(rs, &|r, i| r.episodes.get(i).map(|e| f64::from(e.cleared))),
                markers: false,
            });
        }
        // The targets: the proposed model above every baseline, and
        // whether the paper's order of the four is reproduced (inequity
        // aversion: Hughes et al.'s variant, the paper's citation).
        let proposed: Vec<f64> =
            names.iter().filter(|m| m.starts_with("proposed")).filter_map(|m| mean_of(m)).collect();
        let baselines: Vec<(&String, f64)> =
            names.iter().filter(|m| !m.starts_with("proposed")).filter_map(|m| mean_of(m).map(|v| (*m, v))).collect();
        if let (Some(p), Some(best)) = (
            proposed.first(),
            baselines.iter().map(|b| b.1).fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.max(v)))),
        ) {
            let _ = writeln!(
                md,
                "\nThe proposed model ({p:.2}) clears more than every baseline (best {best:.2}): **{}**.",
                if *p > best { "yes" } else { "no" }
            );
        }
        let order = ["prosocial", "inequity-aversion", "empathic-dqn", "dqn"];
        let ours: Option<Vec<f64>> = order.iter().map(|m| mean_of(m)).collect();
        if let Some(v) = ours {
            let reproduced = v.windows(2).all(|p| p[0] > p[1]);
            let mut ranked: Vec<(&str, f64)> = order.iter().copied().zip(v.iter().copied()).collect();
            ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
            let ranked: Vec<String> = ranked.iter().map(|(m, v)| format!("{m} {v:.2}")).collect();
            let _ = writeln!(
                md,
                "The paper's order of the four baselines, prosocial > inequity aversion > empathic DQN > DQN: **{}** (ours: {}).",
                if reproduced { "reproduced" } else { "not reproduced" },
                ranked.join(" > ")
            );
        }
        let f = format!("learning-{}{}.svg", view_name(*w).replace('×', "x"), if *paid { "-remover-paid" } else { "" });
        lines(
            &fig_dir.join(&f),
            &format!("Drifts cleared per episode ({} view, {world}), mean per 10 episodes over seeds", view_name(*w)),
            "episode",
            "drifts cleared",
            &series,
            Some((0.0, 10.5)),
        )?;
        let _ = writeln!(md, "\n![learning curves]({}/{f})\n", cfg.name);
    }

    if !mixes.is_empty() {
        let _ = writeln!(md, "## Mixed worlds\n");
        let _ = writeln!(md, "| view | mood rule | seed | players (slot order) | drifts cleared | each slot's share |");
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        for r in &mixes {
            let shares: Vec<String> = (0..r.specs.len())
                .map(|s| {
                    let l = r.late(late);
                    let v: f64 = l.iter().map(|m| f64::from(m.shares.get(s).copied().unwrap_or(0.0))).sum::<f64>()
                        / l.len().max(1) as f64;
                    format!("{v:.2}")
                })
                .collect();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} |",
                view_name(r.window),
                r.crowded_above,
                r.seed,
                r.describe(),
                pm(cleared(&[r], late)),
                shares.join(" / ")
            );
        }
        md.push('\n');
    }
    super::write_page(md, &cfg.out, &cfg.name, cfg.notes.as_deref())
}
