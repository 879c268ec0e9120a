//! The snowdrift mechanisms page (issue: the snowdrift game's fidelity):
//! one row per variant of the model — a sweep of homogeneous empathic
//! groups under one manifest or parameter change — with drifts cleared at
//! each empathy level beside the paper's, how far from the paper the row
//! is, whether it is ordered, and what a clear earned inside the main
//! player. Every variant tried gets its row: choosing among mechanisms is
//! only model identification if the rejected ones are shown too.

use super::page::{Figures, Page};
use super::plot::{lines, Series};
use super::snowdrift::{fit, inputs, read_runs, view_name, Inside, SnowRun, LEVELS, ORDER_MARGIN, PAPER};
use super::{decay_text, mean_sd, CREDIT_STEPS};
use recorder::error::{Error, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// One variant: its label and where its recordings are.
#[derive(Debug, Clone)]
pub struct Variant {
    pub label: String,
    pub recordings: Vec<PathBuf>,
}

/// A view's per-level, per-seed means of drifts cleared over the late
/// episodes (one value per run).
type PerLevel = BTreeMap<u32, Vec<f64>>;

/// The paper's row for a view, if it has one.
fn paper_row(window: u8) -> Option<[f64; 5]> {
    PAPER.iter().find(|(w, _)| *w == window).map(|(_, p)| *p)
}

fn mean(xs: &[f64]) -> f64 {
    mean_sd(xs).0
}

/// The variants' runs analysed: per (variant, view), each level's
/// per-run late means of drifts cleared; per (variant, view, level), the
/// main player's inside over those late episodes.
#[derive(Debug, Default)]
pub struct Analysis {
    pub table: BTreeMap<(usize, u8), PerLevel>,
    pub inside: BTreeMap<(usize, u8, u32), Vec<Inside>>,
    /// The λ every run's credits were counted with.
    pub credit_decays: Vec<f64>,
}

impl Analysis {
    /// The views present, full first, then from widest to narrowest.
    pub fn views(&self) -> Vec<u8> {
        let mut v: Vec<u8> = self.table.keys().map(|k| k.1).collect();
        v.sort_by_key(|w| if *w == 0 { 0 } else { 100 - *w });
        v.dedup();
        v
    }
}

/// Homogeneous empathic groups of each variant (`runs[v]` is variant
/// `v`'s), analysed over their last `late` episodes.
pub fn analyse(runs: &[Vec<SnowRun>], late: usize) -> Analysis {
    let mut a = Analysis::default();
    for (v, runs) in runs.iter().enumerate() {
        for r in runs {
            let Some(levels) = r.levels() else { continue };
            if levels.len() < 2 || levels.iter().any(|l| *l != levels[0]) {
                continue;
            }
            let tail = r.late(late);
            let m = tail.iter().map(|e| f64::from(e.cleared)).sum::<f64>() / tail.len().max(1) as f64;
            a.table.entry((v, r.window)).or_default().entry(levels[0]).or_default().push(m);
            let ins = a.inside.entry((v, r.window, levels[0])).or_default();
            ins.extend(tail.iter().filter_map(|e| r.inside.get(&e.episode).copied()));
            a.credit_decays.push(r.credit_decay);
        }
    }
    a
}

/// Rescue's late window, as its own page counts it.
const RESCUE_LATE: usize = 500;

pub fn report(variants: &[Variant], rescue: &[Variant], late: usize, page: &Page) -> Result<PathBuf> {
    let mut rescued = Vec::new();
    for variant in rescue {
        let levels = super::rescue::read_levels(&variant.recordings, RESCUE_LATE)
            .map_err(|e| Error::Input(format!("rescue variant {}: {e}", variant.label)))?;
        rescued.push((variant.label.clone(), super::rescue::analyse_all(levels)));
    }
    let mut runs = Vec::new();
    for variant in variants {
        runs.push(read_runs(&variant.recordings).map_err(|e| Error::Input(format!("variant {}: {e}", variant.label)))?);
    }
    let a = analyse(&runs, late);
    let all: Vec<SnowRun> = runs.into_iter().flatten().collect();
    let mut what = format!("Drifts cleared per episode over the last {late} episodes of each run, mean over seeds; *sd* is the spread of the per-seed means. Every player of a session has the level of its column.");
    if !rescued.is_empty() {
        let n: usize = rescued.iter().map(|(_, a)| a.groups.iter().map(|g| g.runs.len()).sum::<usize>()).sum();
        let _ = write!(what, " The rescue section reads {n} more recordings (the rescue sweeps listed below).");
    }
    let mut md = page.preamble("mechanisms", &inputs(&all), &what);
    let figures = page.figures()?;
    for w in a.views() {
        render_view(&mut md, w, variants, &a, &figures)?;
    }
    if !rescued.is_empty() {
        render_rescue(&mut md, &rescued);
    }
    render_per_seed(&mut md, variants, &a);
    page.write(md)
}

/// Each variant's rescue sweep in one row: what every variant must keep
/// (the cutoff, the top, the rise with F_e) and where altruism starts.
fn render_rescue(md: &mut String, rescued: &[(String, super::rescue::Analysis)]) {
    use super::rescue::{onset, per_dil, per_opp, PAPER_ONSET_PREFERENCE};
    let _ = writeln!(
        md,
        "## Rescue, the same mechanisms
"
    );
    let _ = writeln!(
        md,
        "Each variant's sweep of the rescue helper over F_e 0–100 % (the last {RESCUE_LATE} episodes of each run, mean over seeds). *Cutoff*: the most dilemmas any level at F_e ≤ 20 % helped in (target ≤ 5 %); *top*: the fewest opportunities any level at F_e ≥ 90 % helped in (target ≥ 95 %); *onset*: the lowest F_e above 0 helping in at least {:.0} % of its dilemmas, with the preference there from the DA at relief (one tick) and from the DA the trace credits to the relief (paper: {PAPER_ONSET_PREFERENCE}); *cheap*: of the dilemmas the 30–50 % helpers helped in, the share whose detour was at most 2 steps (beside that share of all their dilemmas).\n",
        super::rescue::ONSET_PER_DILEMMA * 100.0
    );
    let _ =
        writeln!(md, "| variant | r | cutoff | top | onset | preference (one tick / credited) | cheap: helped (all) |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    let pct = |x: f64| if x.is_finite() { format!("{:.1} %", 100.0 * x) } else { "–".to_string() };
    for (label, a) in rescued {
        let worst = |keep: fn(f64) -> bool, f: fn(&super::rescue::Level) -> f64, max: bool| {
            let xs = a.empathic().filter(|g| keep(g.x())).map(|g| g.stat(f).0);
            if max {
                xs.fold(f64::NAN, f64::max)
            } else {
                xs.fold(f64::NAN, f64::min)
            }
        };
        let cutoff = worst(|x| x <= 0.2 + 1e-6, per_dil, true);
        let top = worst(|x| x >= 0.9 - 1e-6, per_opp, false);
        let (start, prefs) = match onset(a) {
            Some(g) => (
                format!("{:.0} %", g.x() * 100.0),
                format!("{:.2} / {:.2}", g.stat(|l| l.preference()).0, g.stat(|l| l.credited_preference()).0),
            ),
            None => ("none".to_string(), "–".to_string()),
        };
        let cheap =
            a.band_counts.iter().find(|b| b.band == "30–50 %").map_or((f64::NAN, f64::NAN), |b| b.cheap_share(2));
        let _ = writeln!(
            md,
            "| {label} | {:.3} | {} | {} | {start} | {prefs} | {} ({}) |",
            a.r_altruism,
            pct(cutoff),
            pct(top),
            pct(cheap.0),
            pct(cheap.1)
        );
    }
    md.push('\n');
}

/// One view: each variant's drifts cleared per level beside the paper's,
/// how it fits, what a clear earned inside, and the figure.
fn render_view(md: &mut String, w: u8, variants: &[Variant], a: &Analysis, figs: &Figures) -> Result<()> {
    let tolerance = if w == 0 { 1.5 } else { 2.0 };
    let _ = writeln!(md, "## {} view\n", view_name(w));
    let _ = writeln!(
        md,
        "*error*: Σ |ours − paper| over the five levels; *within*: levels within ±{tolerance} of the paper; *ordered*: 100 ≥ 75 > 50 > 25 > 0, each > by more than {ORDER_MARGIN} drifts.\n"
    );
    let _ = writeln!(
        md,
        "| variant | {} | sd (max) | error | within | ordered |",
        LEVELS.map(|l| format!("{l} %")).join(" | ")
    );
    let _ = writeln!(md, "|---|{}---|---|---|---|", "---|".repeat(LEVELS.len()));
    let paper = paper_row(w);
    if let Some(p) = paper {
        let _ = writeln!(
            md,
            "| **paper** | {} | | | | |",
            p.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(" | ")
        );
    }
    let mut series = Vec::new();
    for (v, variant) in variants.iter().enumerate() {
        let Some(per) = a.table.get(&(v, w)) else { continue };
        let means: Vec<Option<f64>> = LEVELS.iter().map(|l| per.get(l).map(|xs| mean(xs))).collect();
        let sd_max = LEVELS.iter().filter_map(|l| per.get(l).map(|xs| mean_sd(xs).1)).fold(0.0_f64, f64::max);
        let cells: Vec<String> = means.iter().map(|m| m.map_or("–".to_string(), |m| format!("{m:.2}"))).collect();
        let judged = match (paper, means.iter().copied().collect::<Option<Vec<f64>>>()) {
            (Some(p), Some(m)) => {
                let f = fit(&[m[0], m[1], m[2], m[3], m[4]], &p, tolerance);
                format!("{:.1} | {}/5 | {}", f.error, f.within, if f.ordered { "yes" } else { "no" })
            }
            _ => "– | – | –".to_string(),
        };
        let _ = writeln!(md, "| {} | {} | {sd_max:.2} | {judged} |", variant.label, cells.join(" | "));
        let pts = LEVELS.iter().zip(&means).filter_map(|(l, m)| m.map(|m| (f64::from(*l), m))).collect();
        series.push(Series { name: variant.label.clone(), points: pts, markers: true });
    }
    if let Some(p) = paper {
        let pts = LEVELS.iter().zip(p).map(|(l, v)| (f64::from(*l), v)).collect();
        series.push(Series { name: "paper".to_string(), points: pts, markers: true });
    }
    md.push('\n');
    render_inside(md, w, variants, a);
    let f = format!("cleared-{}.svg", view_name(w).replace('×', "x"));
    let title = format!("Drifts cleared per episode against empathy, {} view", view_name(w));
    lines(&figs.path(&f), &title, "empathy %", "drifts / episode", &series, None)?;
    let _ = writeln!(md, "![cleared against empathy]({})\n", figs.link(&f));
    Ok(())
}

/// Inside: what a clear earned, and what the player saw.
fn render_inside(md: &mut String, w: u8, variants: &[Variant], a: &Analysis) {
    let decay = decay_text(a.credit_decays.iter().copied());
    let _ = writeln!(
        md,
        "Inside the main player (slot 0), over the same late episodes: the DA the R-STDP trace credits to a clear made on a drift (the next {CREDIT_STEPS} steps' DA weighted by {decay} per step), its own reward at the next step, the share of steps it felt the others' distress (O_emp), and the share with no drift in view.\n"
    );
    let _ = writeln!(md, "| variant | | {} |", LEVELS.map(|l| format!("{l} %")).join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(LEVELS.len()));
    type Pick = fn(&Inside) -> f64;
    let rows: [(&str, Pick); 4] = [
        ("DA credited to a clear", |x| x.credit_after_clear),
        ("own reward after a clear", |x| x.r_self_after_clear),
        ("O_emp", |x| x.o_emp),
        ("no drift in view", |x| x.none_in_view),
    ];
    for (v, variant) in variants.iter().enumerate() {
        if !a.table.contains_key(&(v, w)) {
            continue;
        }
        for (name, pick) in rows {
            let cells: Vec<String> = LEVELS
                .iter()
                .map(|l| {
                    let xs: Vec<f64> =
                        a.inside.get(&(v, w, *l)).into_iter().flatten().map(pick).filter(|x| x.is_finite()).collect();
                    if xs.is_empty() {
                        "–".to_string()
                    } else {
                        format!("{:.2}", mean(&xs))
                    }
                })
                .collect();
            let _ = writeln!(md, "| {} | {name} | {} |", variant.label, cells.join(" | "));
        }
    }
    md.push('\n');
}

/// Per seed, so a row's mean can be told from a seed's accident.
fn render_per_seed(md: &mut String, variants: &[Variant], a: &Analysis) {
    let _ = writeln!(md, "## Per seed\n");
    let _ = writeln!(md, "| variant | view | level | per-seed means |");
    let _ = writeln!(md, "|---|---|---|---|");
    for ((v, w), per) in &a.table {
        for l in LEVELS {
            if let Some(xs) = per.get(&l) {
                let s: Vec<String> = xs.iter().map(|x| format!("{x:.2}")).collect();
                let _ = writeln!(md, "| {} | {} | {l} % | {} |", variants[*v].label, view_name(*w), s.join(", "));
            }
        }
    }
    md.push('\n');
}

#[cfg(test)]
mod tests {
    use super::super::snowdrift::fit;

    #[test]
    fn fit_counts_error_tolerance_and_order() {
        let paper = [8.53, 8.417, 4.597, 1.271, 0.293];
        let f = fit(&[8.0, 8.0, 5.0, 1.0, 0.0], &paper, 1.5);
        assert!((f.error - (0.53 + 0.417 + 0.403 + 0.271 + 0.293)).abs() < 1e-9);
        assert_eq!(f.within, 5);
        assert!(f.ordered);
        // Ties are allowed only between 100 and 75 %, and a step of less
        // than the margin is a tie.
        let f = fit(&[9.0, 9.0, 5.0, 5.0, 0.0], &paper, 1.5);
        assert!(!f.ordered);
        assert!(!fit(&[9.0, 8.0, 5.0, 0.004, 0.002], &paper, 1.5).ordered);
        assert!(fit(&[9.0, 8.0, 5.0, 0.1, 0.0], &paper, 1.5).ordered);
        assert_eq!(f.within, 4, "25 % is 3.7 off");
    }
}
