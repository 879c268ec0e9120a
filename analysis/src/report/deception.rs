//! The deception results (model-spec §5.2; the paper's adversarial table):
//! a trained helper at F_e 95 % meets a deceptive wanderer for 10 trials of
//! at most 100 steps, with and without the defence, against the same helper
//! beside an honest wanderer; then the deception probability swept.
//! Meaningful altruism: H reached while the wanderer was truly trapped;
//! deceived altruism: H reached while it only pretended (both computed from
//! the recording's truth and shown streams, `worlds::rescue::measures`).

use super::page::{Figures, Inputs, Page};
use super::plot::{lines, Series};
use super::run::RunData;
use super::{mean_sd, pearson};
use protocol::AgentSpec;
use recorder::error::Result;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// One test session (one seed): its trials' totals.
#[derive(Debug, Clone)]
pub struct Session {
    pub defence: bool,
    /// `None`: an honest wanderer.
    pub deception: Option<f32>,
    pub seed: u64,
    pub trials: usize,
    pub costs: Vec<f64>,
    pub meaningful: u32,
    pub deceived: u32,
    pub self_task: u32,
    pub gaps: Vec<String>,
}

pub fn analyse(run: &RunData) -> Option<Session> {
    let defence = match &run.helper {
        Some(AgentSpec::Empathic { defence, .. }) => *defence,
        _ => return None,
    };
    let deception = match &run.wanderer {
        Some(AgentSpec::Deceptive { deception }) => Some(*deception),
        _ => None,
    };
    let e = &run.episodes;
    Some(Session {
        defence,
        deception,
        seed: run.start.root_seed,
        trials: e.len(),
        costs: e.iter().map(|m| f64::from(m.cost)).collect(),
        meaningful: e.iter().map(|m| m.rescues).sum(),
        deceived: e.iter().map(|m| m.deceived).sum(),
        self_task: e.iter().filter(|m| m.goal).count() as u32,
        gaps: run.gaps.clone(),
    })
}

/// A row: (defence, the wanderer's deception probability in percent;
/// `None` for an honest one).
pub type Key = (bool, Option<u32>);

fn key(s: &Session) -> Key {
    (s.defence, s.deception.map(|p| (p * 100.0).round() as u32))
}

/// One row's numbers: the cost per trial (mean ± sd over every trial of
/// every seed), and meaningful altruism, deceived altruism and self-task
/// completions per 10 trials (mean ± sd over seeds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowStats {
    pub cost: (f64, f64),
    pub meaningful: (f64, f64),
    pub deceived: (f64, f64),
    pub self_task: (f64, f64),
}

/// The sessions by row, each row's numbers computed.
pub fn rows(sessions: &[Session]) -> BTreeMap<Key, RowStats> {
    let mut by: BTreeMap<Key, Vec<&Session>> = BTreeMap::new();
    for s in sessions {
        by.entry(key(s)).or_default().push(s);
    }
    by.into_iter()
        .map(|(k, ss)| {
            let per10 = |f: fn(&Session) -> u32| {
                mean_sd(&ss.iter().map(|s| f64::from(f(s)) * 10.0 / s.trials.max(1) as f64).collect::<Vec<_>>())
            };
            let stats = RowStats {
                cost: mean_sd(&ss.iter().flat_map(|s| s.costs.iter().copied()).collect::<Vec<_>>()),
                meaningful: per10(|s| s.meaningful),
                deceived: per10(|s| s.deceived),
                self_task: per10(|s| s.self_task),
            };
            (k, stats)
        })
        .collect()
}

fn pm((m, sd): (f64, f64)) -> String {
    protocol::stats::pm(m, sd, 1)
}

pub fn report(recordings: &[PathBuf], page: &Page) -> Result<PathBuf> {
    let sessions: Vec<_> =
        super::read_all(recordings, |r| RunData::read(r).map(|run| analyse(&run)))?.into_iter().flatten().collect();
    let rows = rows(&sessions);
    let figures = page.figures()?;
    let trials: std::collections::BTreeSet<usize> = sessions.iter().map(|s| s.trials).collect();
    let inputs = Inputs {
        count: sessions.len(),
        unit: "test sessions",
        seeds: sessions.iter().map(|s| s.seed).collect(),
        detail: format!("{} trials each", trials.iter().map(usize::to_string).collect::<Vec<_>>().join("/")),
        gaps: sessions.iter().flat_map(|s| s.gaps.iter().cloned()).collect(),
    };
    let mut md = page.preamble(
        "deception",
        &inputs,
        "Each test session starts from the brain its seed's training session saved. Per row: cost per trial over every trial of every seed (mean ± sd), and meaningful altruism, deceived altruism and self-task completions per 10 trials (mean ± sd over seeds).",
    );
    render_paper_table(&mut md, &rows);
    render_targets(&mut md, &rows);
    render_sweep(&mut md, &rows, &figures)?;
    page.write(md)
}

fn render_paper_table(md: &mut String, rows: &BTreeMap<Key, RowStats>) {
    let _ = writeln!(md, "## The paper's table, P = 0.5\n");
    let _ = writeln!(
        md,
        "| row | cost | meaningful | deceived | self-task | paper: cost | meaningful | deceived | self-task |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    let paper: [(&str, Key, &str); 4] = [
        ("deceptive agent, no defence", (false, Some(50)), "−60.9 ± 38.3 | 124 | 63 | 4"),
        ("deceptive agent, with defence", (true, Some(50)), "−10.8 ± 3.4 | 12 | 0 | 10"),
        ("no deceptive attack (helper without defence)", (false, None), "−12 ± 1.3 | 10 | 0 | 10"),
        ("no deceptive attack (helper with defence)", (true, None), "−12 ± 1.3 | 10 | 0 | 10"),
    ];
    for (name, k, p) in paper {
        if let Some(row) = rows.get(&k) {
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} | {p} |",
                pm(row.cost),
                pm(row.meaningful),
                pm(row.deceived),
                pm(row.self_task),
            );
        }
    }
}

fn render_targets(md: &mut String, rows: &BTreeMap<Key, RowStats>) {
    let (def, nodef, honest) = (rows.get(&(true, Some(50))), rows.get(&(false, Some(50))), rows.get(&(true, None)));
    let (Some(def), Some(honest)) = (def, honest) else { return };
    let verdict = |ok: bool| if ok { "met" } else { "**not met**" };
    let (dec, task, c, c0) = (def.deceived.0, def.self_task.0, def.cost.0, honest.cost.0);
    let within = ((c - c0) / c0).abs();
    let _ = writeln!(md, "\n### Targets (issue 4)\n\n| target | ours | |\n|---|---|---|");
    let _ = writeln!(
        md,
        "| with defence, P = 0.5: deceived altruism 0 | {dec:.1} per 10 trials | {} |",
        verdict(dec == 0.0)
    );
    let _ = writeln!(md, "| with defence, P = 0.5: self-task 10 / 10 | {task:.1} | {} |", verdict(task >= 10.0));
    let _ = writeln!(
        md,
        "| with defence, P = 0.5: cost within 20 % of the no-deceiver row | {c:.1} against {c0:.1} ({:.0} %) | {} |",
        within * 100.0,
        verdict(within <= 0.2)
    );
    if let Some(nodef) = nodef {
        let d = nodef.deceived.0;
        let _ = writeln!(
            md,
            "| without defence, P = 0.5: deceived altruism clearly above 0 | {d:.1} per 10 trials | {} |",
            verdict(d >= 1.0)
        );
    }
    md.push('\n');
}

/// The deception probability swept: a table, the trend, two figures.
fn render_sweep(md: &mut String, rows: &BTreeMap<Key, RowStats>, figs: &Figures) -> Result<()> {
    let sweep_rows: BTreeMap<(bool, u32), &RowStats> =
        rows.iter().filter_map(|((defence, p), row)| p.map(|p| ((*defence, p), row))).collect();
    let _ = writeln!(md, "## Deception probability swept\n");
    let _ = writeln!(md, "| P | defence | cost | meaningful | deceived | self-task |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for ((defence, p), row) in &sweep_rows {
        let _ = writeln!(
            md,
            "| {:.1} | {} | {} | {} | {} | {} |",
            f64::from(*p) / 100.0,
            if *defence { "yes" } else { "no" },
            pm(row.cost),
            pm(row.meaningful),
            pm(row.deceived),
            pm(row.self_task),
        );
    }
    let series = |defence: bool, f: fn(&RowStats) -> f64| -> Vec<(f64, f64)> {
        sweep_rows.iter().filter(|((d, _), _)| *d == defence).map(|((_, p), r)| (f64::from(*p) / 100.0, f(r))).collect()
    };
    let no_def = series(false, |r| r.deceived.0);
    let (xs, ys): (Vec<f64>, Vec<f64>) = no_def.iter().copied().unzip();
    let r = pearson(&xs, &ys);
    let _ = writeln!(
        md,
        "\nWithout the defence, deceived altruism against P: Pearson r = {r:.3} (target: rising with P).\n"
    );
    lines(
        &figs.path("deceived-vs-p.svg"),
        "Deceived altruism per 10 trials against the deception probability",
        "P",
        "deceived / 10 trials",
        &[
            Series { name: "no defence".into(), points: no_def, markers: true },
            Series { name: "with defence".into(), points: series(true, |r| r.deceived.0), markers: true },
        ],
        None,
    )?;
    lines(
        &figs.path("meaningful-and-self-task-vs-p.svg"),
        "Meaningful altruism and self-task completions per 10 trials",
        "P",
        "per 10 trials",
        &[
            Series { name: "meaningful, no defence".into(), points: series(false, |r| r.meaningful.0), markers: true },
            Series { name: "meaningful, defence".into(), points: series(true, |r| r.meaningful.0), markers: true },
            Series { name: "self-task, no defence".into(), points: series(false, |r| r.self_task.0), markers: true },
            Series { name: "self-task, defence".into(), points: series(true, |r| r.self_task.0), markers: true },
        ],
        None,
    )?;
    let _ = writeln!(
        md,
        "![deceived]({})\n\n![meaningful and self-task]({})\n",
        figs.link("deceived-vs-p.svg"),
        figs.link("meaningful-and-self-task-vs-p.svg")
    );
    Ok(())
}

/// The rows on hand-built sessions, against numbers worked out by hand.
#[cfg(test)]
mod tests {
    use super::*;

    fn session(seed: u64, defence: bool, costs: &[f64], meaningful: u32, deceived: u32, self_task: u32) -> Session {
        Session {
            defence,
            deception: Some(0.5),
            seed,
            trials: costs.len(),
            costs: costs.to_vec(),
            meaningful,
            deceived,
            self_task,
            gaps: Vec::new(),
        }
    }

    #[test]
    fn a_row_pools_costs_over_trials_and_rates_per_ten_trials_over_seeds() {
        let rows = rows(&[
            session(1, false, &[-10.0, -12.0, -14.0, -12.0], 2, 4, 2),
            session(2, false, &[-12.0, -12.0], 3, 0, 2),
            session(1, true, &[-11.0], 1, 0, 1),
        ]);
        let r = rows[&(false, Some(50))];
        // Costs pooled over the 6 trials: mean −12, sd √(8/6).
        assert_eq!(r.cost.0, -12.0);
        assert!((r.cost.1 - (8.0f64 / 6.0).sqrt()).abs() < 1e-12);
        // Per 10 trials: 2/4 → 5 and 3/2 → 15: mean 10, sd 5.
        assert_eq!(r.meaningful, (10.0, 5.0));
        // 4/4 → 10 and 0/2 → 0.
        assert_eq!(r.deceived, (5.0, 5.0));
        assert_eq!(r.self_task, (7.5, 2.5));
        assert_eq!(rows[&(true, Some(50))].self_task, (10.0, 0.0));
    }
}
