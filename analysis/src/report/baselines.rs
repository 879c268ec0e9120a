//! The RL baselines against the empathic spiking brain in the snowdrift
//! game (model-spec §5.3, paper Fig. 12b): drifts cleared per episode by
//! groups of one method each (mean ± sd over the last `late` episodes,
//! pooled over seeds), beside the paper's numbers, and the learning curves
//! of every method in one figure. Any run that mixes kinds gets a row of
//! its own.

use super::page::{Figures, Page};
use super::plot::{lines, Series};
use super::snowdrift::{cleared, curve, inputs, pm, read_runs, view_name, SnowRun};
use protocol::AgentSpec;
use recorder::error::Result;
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

/// One method's row: its runs' drifts cleared, pooled, and per seed.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRow {
    pub method: String,
    pub paper: Option<(f64, Option<f64>)>,
    pub cleared: (f64, f64),
    /// (root seed, that run's late mean).
    pub per_seed: Vec<(u64, f64)>,
    /// Mean per 10 episodes over the runs.
    pub curve: Vec<(f64, f64)>,
}

/// The methods of one world (view, whether the remover is paid), analysed.
#[derive(Debug, Clone)]
pub struct MethodTable {
    pub window: u8,
    pub paid: bool,
    /// In the paper's order, then anything else by name.
    pub rows: Vec<MethodRow>,
    /// The proposed model's mean and the best baseline's, when both ran.
    pub proposed_vs_best: Option<(f64, f64)>,
    /// The four baselines' means in the paper's order (prosocial,
    /// inequity aversion, empathic DQN, DQN), when all four ran.
    pub order: Option<[f64; 4]>,
}

/// The paper's order of the four baselines.
const ORDER: [&str; 4] = ["prosocial", "inequity-aversion", "empathic-dqn", "dqn"];

/// Runs of one method each, by world; the rest are mixes.
pub fn analyse(runs: &[SnowRun], late: usize) -> (Vec<MethodTable>, Vec<&SnowRun>) {
    // (view, remover paid, method) → runs
    let mut groups: BTreeMap<(u8, bool, String), Vec<&SnowRun>> = BTreeMap::new();
    let mut mixes: Vec<&SnowRun> = Vec::new();
    for r in runs {
        match method(r) {
            Some(m) => groups.entry((r.window, r.remover_rewarded, m)).or_default().push(r),
            None => mixes.push(r),
        }
    }
    let views: BTreeSet<(u8, bool)> = groups.keys().map(|k| (k.0, k.1)).collect();
    let tables = views
        .into_iter()
        .map(|(window, paid)| {
            let mut names: Vec<&String> =
                groups.keys().filter(|k| (k.0, k.1) == (window, paid)).map(|k| &k.2).collect();
            names.sort_by_key(|m| {
                let key = if m.starts_with("proposed") { "proposed" } else { m.as_str() };
                (PAPER.iter().position(|(p, _, _)| *p == key).unwrap_or(PAPER.len()), (*m).clone())
            });
            let mean_of = |m: &str| groups.get(&(window, paid, m.to_string())).map(|rs| cleared(rs, late).0);
            let rows = names
                .iter()
                .map(|m| {
                    let rs = &groups[&(window, paid, (*m).clone())];
                    MethodRow {
                        method: (*m).clone(),
                        paper: paper_of(m),
                        cleared: cleared(rs, late),
                        per_seed: rs.iter().map(|r| (r.seed, cleared(&[r], late).0)).collect(),
                        curve: curve(rs, &|r, i| r.episodes.get(i).map(|e| f64::from(e.cleared))),
                    }
                })
                .collect();
            let proposed = names.iter().filter(|m| m.starts_with("proposed")).find_map(|m| mean_of(m));
            let best = names
                .iter()
                .filter(|m| !m.starts_with("proposed"))
                .filter_map(|m| mean_of(m))
                .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.max(v))));
            let order =
                ORDER.iter().map(|m| mean_of(m)).collect::<Option<Vec<f64>>>().map(|v| [v[0], v[1], v[2], v[3]]);
            MethodTable { window, paid, rows, proposed_vs_best: proposed.zip(best), order }
        })
        .collect();
    (tables, mixes)
}

pub fn report(recordings: &[PathBuf], late: usize, page: &Page) -> Result<PathBuf> {
    let runs = read_runs(recordings)?;
    let (tables, mixes) = analyse(&runs, late);
    let figures = page.figures()?;
    let mut md = page.preamble(
        "baselines",
        &inputs(&runs),
        &format!("Drifts cleared per episode over the last {late} episodes of each run, pooled over seeds: mean ± sd; *per seed* lists each run's own mean."),
    );
    for t in &tables {
        render_table(&mut md, t, &figures)?;
    }
    render_mixes(&mut md, &mixes, late);
    page.write(md)
}

fn render_table(md: &mut String, t: &MethodTable, figs: &Figures) -> Result<()> {
    let world = if t.paid { "the remover paid too (+2 net)" } else { "the remover unpaid (−4)" };
    let _ = writeln!(md, "## Drifts cleared per episode, {} view, {world}\n", view_name(t.window));
    let _ = writeln!(md, "| method | paper | ours | per seed |\n|---|---|---|---|");
    let mut series = Vec::new();
    for row in &t.rows {
        let paper = match row.paper {
            Some((v, Some(sd))) => format!("{v} ± {sd}"),
            Some((v, None)) => format!("{v}"),
            None => "–".to_string(),
        };
        let per_seed: Vec<String> = row.per_seed.iter().map(|(seed, v)| format!("{seed}: {v:.2}")).collect();
        let _ = writeln!(md, "| {} | {paper} | {} | {} |", row.method, pm(row.cleared), per_seed.join(", "));
        series.push(Series { name: row.method.clone(), points: row.curve.clone(), markers: false });
    }
    // The targets: the proposed model above every baseline, and whether
    // the paper's order of the four is reproduced (inequity aversion:
    // Hughes et al.'s variant, the paper's citation).
    if let Some((p, best)) = t.proposed_vs_best {
        let _ = writeln!(
            md,
            "\nThe proposed model ({p:.2}) clears more than every baseline (best {best:.2}): **{}**.",
            if p > best { "yes" } else { "no" }
        );
    }
    if let Some(v) = t.order {
        let reproduced = v.windows(2).all(|p| p[0] > p[1]);
        let mut ranked: Vec<(&str, f64)> = ORDER.iter().copied().zip(v.iter().copied()).collect();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
        let ranked: Vec<String> = ranked.iter().map(|(m, v)| format!("{m} {v:.2}")).collect();
        let _ = writeln!(
            md,
            "The paper's order of the four baselines, prosocial > inequity aversion > empathic DQN > DQN: **{}** (ours: {}).",
            if reproduced { "reproduced" } else { "not reproduced" },
            ranked.join(" > ")
        );
    }
    let f =
        format!("learning-{}{}.svg", view_name(t.window).replace('×', "x"), if t.paid { "-remover-paid" } else { "" });
    lines(
        &figs.path(&f),
        &format!("Drifts cleared per episode ({} view, {world}), mean per 10 episodes over seeds", view_name(t.window)),
        "episode",
        "drifts cleared",
        &series,
        Some((0.0, 10.5)),
    )?;
    let _ = writeln!(md, "\n![learning curves]({})\n", figs.link(&f));
    Ok(())
}

fn render_mixes(md: &mut String, mixes: &[&SnowRun], late: usize) {
    if mixes.is_empty() {
        return;
    }
    let _ = writeln!(md, "## Mixed worlds\n");
    let _ = writeln!(md, "| view | mood rule | seed | players (slot order) | drifts cleared | each slot's share |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for r in mixes {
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
