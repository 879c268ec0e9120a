//! The snowdrift results (model-spec §5.3, §6; paper Fig. 12a, 14, 15 and
//! the observability table): drifts cleared per episode against empathy
//! for the full, 5×5 and 3×3 views; the mixed-empathy matrix (two players,
//! drifts cleared by the main one, slot 0); any other mix as a row of its
//! own. Every number is computed from the recordings
//! (`worlds::snowdrift::measures`), over the last `late` episodes of each
//! run; "mean ± sd" pools those episodes over every seed.
//!
//! To look inside the brain, the main player's telemetry is averaged per
//! episode: its dopamine from empathy (DA), how often it felt the others'
//! distress (O_emp) and how often it chose `Clear`.

use super::page::{Figures, Inputs, Page};
use super::plot::{lines, Series};
use super::run::{samples_of, Sample};
use super::{decay_text, mean_sd, pearson, CREDIT_STEPS};
use protocol::AgentSpec;
use recorder::error::{Error, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use worlds::snowdrift::measures::SnowdriftMetrics;

/// The paper's observability table (model-spec §5.3): drifts cleared per
/// episode after convergence, by view and empathy 100, 75, 50, 25, 0 %.
pub const PAPER: [(u8, [f64; 5]); 3] = [
    (0, [8.53, 8.417, 4.597, 1.271, 0.293]),
    (5, [8.216, 7.888, 5.998, 2.123, 0.306]),
    (3, [6.793, 5.993, 4.911, 0.946, 0.233]),
];
/// Empathy levels of the paper's tables, in percent, highest first.
pub const LEVELS: [u32; 5] = [100, 75, 50, 25, 0];

/// One recording of a snowdrift session.
#[derive(Debug, Clone)]
pub struct SnowRun {
    pub path: PathBuf,
    pub seed: u64,
    /// The view: 0 for the whole grid, else the window's side.
    pub window: u8,
    pub crowded_above: u32,
    /// Whether a remover is paid for its own drift (+2 net) or not (−4).
    pub remover_rewarded: bool,
    /// Each slot's kind, as held (else as the manifest asked).
    pub specs: Vec<AgentSpec>,
    pub episodes: Vec<SnowdriftMetrics>,
    pub gaps: Vec<String>,
    /// Slot 0's brain, per task episode: mean DA, share of steps with
    /// O_emp, share of steps choosing `Clear` (spiking kinds only).
    pub inside: BTreeMap<u32, Inside>,
    /// The λ slot 0's credits were counted with ([`super::credit_decay`]).
    pub credit_decay: f64,
}

/// Per-episode means of the main player's telemetry. The `*_clear`
/// fields are over its clears made standing on a drift (NaN in an episode
/// without one).
#[derive(Debug, Clone, Copy, Default)]
pub struct Inside {
    pub da: f64,
    pub o_emp: f64,
    pub clear: f64,
    /// Share of steps standing on a drift, and with no drift in view.
    pub on_drift: f64,
    pub none_in_view: f64,
    /// P(Clear | standing on a drift).
    pub clear_on_drift: f64,
    /// What a clear earned: the DA at the next step, and the DA the
    /// R-STDP trace credits to it (the next ten steps' DA, each weighted
    /// by λ^age, λ = 0.9 as `decision.step_decay`).
    pub da_after_clear: f64,
    pub credit_after_clear: f64,
    /// The remover's own reward at the next step (its +6 − 4, split).
    pub r_self_after_clear: f64,
}

/// Averages telemetry per task episode (samples are dropped after: a long
/// run holds hundreds of thousands).
fn inside(names: &[String], samples: &[Sample], decay: f64) -> BTreeMap<u32, Inside> {
    let col = |n: &str| names.iter().position(|x| x == n);
    let (Some(da), Some(o_emp), Some(action), Some(state), Some(r_self)) =
        (col("da"), col("o_emp"), col("action"), col("state"), col("r_self"))
    else {
        return BTreeMap::new();
    };
    let clear = worlds::snowdrift::ACTS.iter().position(|a| *a == worlds::snowdrift::CLEAR).unwrap_or(5) as f32;
    // State neurons are place × 2 + O_emp; place 4 stands on a drift, 9 sees
    // none (with `decision.partner_cue` or `decision.partner_clear_ticks`, the
    // same places again, cued).
    let places = worlds::snowdrift::minds::PLACES;
    let place = |s: &Sample| s.values.get(state).map(|v| (*v as usize) / 2 % places);
    #[derive(Default)]
    struct Acc {
        da: f64,
        o_emp: f64,
        clear: f64,
        on: f64,
        none: f64,
        clear_on: f64,
        n: f64,
        clears: f64,
        da_after: f64,
        credit: f64,
        r_after: f64,
    }
    let mut sums: BTreeMap<u32, Acc> = BTreeMap::new();
    for (i, s) in samples.iter().enumerate() {
        let (Some(e), Some(d), Some(o), Some(a), Some(p)) =
            (s.episode, s.values.get(da), s.values.get(o_emp), s.values.get(action), place(s))
        else {
            continue;
        };
        let acc = sums.entry(e).or_default();
        acc.da += f64::from(*d);
        acc.o_emp += f64::from(-*o);
        acc.clear += if *a == clear { 1.0 } else { 0.0 };
        acc.on += if p == 4 { 1.0 } else { 0.0 };
        acc.none += if p == 9 { 1.0 } else { 0.0 };
        acc.n += 1.0;
        if p == 4 && *a == clear {
            acc.clear_on += 1.0;
            // The steps after it, in this episode.
            let after: Vec<&Sample> =
                samples[i + 1..].iter().take(CREDIT_STEPS).take_while(|x| x.episode == Some(e)).collect();
            if let Some(next) = after.first() {
                acc.clears += 1.0;
                acc.da_after += f64::from(next.values.get(da).copied().unwrap_or(0.0));
                acc.r_after += f64::from(next.values.get(r_self).copied().unwrap_or(0.0));
                acc.credit +=
                    super::credited(decay, after.iter().map(|x| f64::from(x.values.get(da).copied().unwrap_or(0.0))));
            }
        }
    }
    sums.into_iter()
        .map(|(e, a)| {
            let n = a.n.max(1.0);
            let per_clear = |x: f64| if a.clears > 0.0 { x / a.clears } else { f64::NAN };
            let inside = Inside {
                da: a.da / n,
                o_emp: a.o_emp / n,
                clear: a.clear / n,
                on_drift: a.on / n,
                none_in_view: a.none / n,
                clear_on_drift: if a.on > 0.0 { a.clear_on / a.on } else { f64::NAN },
                da_after_clear: per_clear(a.da_after),
                credit_after_clear: per_clear(a.credit),
                r_self_after_clear: per_clear(a.r_after),
            };
            (e, inside)
        })
        .collect()
}

impl SnowRun {
    pub fn read(path: &Path) -> Result<SnowRun> {
        let (rec, summary) = recorder::summary::read(path)?;
        let world = summary.world.clone();
        let start = super::run::session_start(&rec, &world, path)?;
        let rules = worlds::snowdrift::rules::of_text(&start.manifest)
            .map_err(|e| Error::NotASession { path: path.to_path_buf(), reason: format!("its manifest: {e}") })?;
        let specs = start.slots.iter().map(|s| s.holder.as_ref().map_or(s.spec.clone(), |h| h.spec.clone())).collect();
        let main = start.slots.first().and_then(|s| s.holder.clone());
        let credit_decay = super::credit_decay(main.as_ref().map(|h| &h.spec));
        let inside = match main {
            Some(h) => inside(&h.telemetry, &samples_of(&rec, &world, &h.agent), credit_decay),
            None => BTreeMap::new(),
        };
        Ok(SnowRun {
            path: path.to_path_buf(),
            seed: start.root_seed,
            window: rules.window,
            crowded_above: rules.crowded_above,
            remover_rewarded: rules.remover_rewarded,
            specs,
            episodes: summary.measures(),
            gaps: summary.gaps.into_iter().chain(summary.mismatches).collect(),
            inside,
            credit_decay,
        })
    }

    /// The empathy level of every slot in percent (`None` if any slot is
    /// not an empathic spiking brain).
    pub fn levels(&self) -> Option<Vec<u32>> {
        self.specs
            .iter()
            .map(|s| match s {
                AgentSpec::Empathic { empathy, .. } => Some((empathy * 100.0).round() as u32),
                _ => None,
            })
            .collect()
    }

    /// The last `late` episodes.
    pub fn late(&self, late: usize) -> &[SnowdriftMetrics] {
        &self.episodes[self.episodes.len().saturating_sub(late)..]
    }

    /// How a run is labelled in the tables.
    pub fn describe(&self) -> String {
        self.specs.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(" + ")
    }
}

pub(crate) fn pm((m, sd): (f64, f64)) -> String {
    protocol::stats::pm(m, sd, 2)
}

pub(crate) fn view_name(window: u8) -> String {
    if window == 0 {
        "full".to_string()
    } else {
        format!("{window}×{window}")
    }
}

/// Drifts cleared, pooled over the late episodes of `runs`.
pub(crate) fn cleared(runs: &[&SnowRun], late: usize) -> (f64, f64) {
    mean_sd(&runs.iter().flat_map(|r| r.late(late).iter().map(|m| f64::from(m.cleared))).collect::<Vec<_>>())
}

/// η²: the share of the total sum of squares of `groups`' values that lies
/// between the groups' means (NaN with fewer than two values).
pub(crate) fn eta_squared(groups: &[Vec<f64>]) -> f64 {
    let all: Vec<f64> = groups.iter().flatten().copied().collect();
    if all.len() < 2 {
        return f64::NAN;
    }
    let grand = all.iter().sum::<f64>() / all.len() as f64;
    let total: f64 = all.iter().map(|x| (x - grand).powi(2)).sum();
    let between: f64 = groups
        .iter()
        .filter(|g| !g.is_empty())
        .map(|g| {
            let m = g.iter().sum::<f64>() / g.len() as f64;
            g.len() as f64 * (m - grand).powi(2)
        })
        .sum();
    if total == 0.0 {
        return f64::NAN;
    }
    between / total
}

/// Slot 0's share of the drifts cleared, pooled likewise.
fn main_share(runs: &[&SnowRun], late: usize) -> (f64, f64) {
    mean_sd(
        &runs
            .iter()
            .flat_map(|r| r.late(late).iter().map(|m| f64::from(m.shares.first().copied().unwrap_or(0.0))))
            .collect::<Vec<_>>(),
    )
}

/// Per 10 episodes, the mean over `runs` of `f` (learning curves).
pub(crate) fn curve(runs: &[&SnowRun], f: &dyn Fn(&SnowRun, usize) -> Option<f64>) -> Vec<(f64, f64)> {
    let n = runs.iter().map(|r| r.episodes.len()).max().unwrap_or(0);
    (0..n.div_ceil(10))
        .filter_map(|b| {
            let vals: Vec<f64> = runs
                .iter()
                .flat_map(|r| (b * 10..(b * 10 + 10).min(r.episodes.len())).filter_map(|i| f(r, i)))
                .collect();
            (!vals.is_empty()).then(|| ((b * 10 + 10) as f64, vals.iter().sum::<f64>() / vals.len() as f64))
        })
        .collect()
}

/// Every recording that holds at least one episode.
pub(crate) fn read_runs(recordings: &[PathBuf]) -> Result<Vec<SnowRun>> {
    let runs = super::read_all(recordings, SnowRun::read)?;
    Ok(runs.into_iter().filter(|r| !r.episodes.is_empty()).collect())
}

/// What a page of snowdrift runs was made from, for its opening.
pub(crate) fn inputs(runs: &[SnowRun]) -> Inputs {
    let lengths: BTreeSet<usize> = runs.iter().map(|r| r.episodes.len()).collect();
    Inputs {
        count: runs.len(),
        unit: "recordings",
        seeds: runs.iter().map(|r| r.seed).collect(),
        detail: format!("{} episodes each", lengths.iter().map(usize::to_string).collect::<Vec<_>>().join("/")),
        gaps: runs.iter().flat_map(|r| r.gaps.iter().map(move |g| format!("{}: {g}", r.path.display()))).collect(),
    }
}

type SweepKey = (u32, u8, u32);
type MatrixKey = (u32, u8, u32, u32);

/// How a row compares with the paper's at one view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Σ over levels of |ours − paper|.
    pub error: f64,
    /// Levels within ±`tolerance` of the paper.
    pub within: usize,
    /// 100 ≥ 75 > 50 > 25 > 0, on the means, each `>` by more than
    /// [`ORDER_MARGIN`].
    pub ordered: bool,
}

/// Drifts per episode a level must clear above the next lower one for the
/// row to count as ordered: 0.004 against 0.002 is a tie, not an order.
pub const ORDER_MARGIN: f64 = 0.05;

/// Compares means at [`LEVELS`] (highest first) with the paper's row.
pub fn fit(means: &[f64; 5], paper: &[f64; 5], tolerance: f64) -> Fit {
    let error = means.iter().zip(paper).map(|(a, b)| (a - b).abs()).sum();
    let within = means.iter().zip(paper).filter(|(a, b)| (*a - *b).abs() <= tolerance).count();
    let ordered = means[0] >= means[1] && means[1..].windows(2).all(|w| w[0] > w[1] + ORDER_MARGIN);
    Fit { error, within, ordered }
}

/// The runs of a page, by what they compare.
#[derive(Debug, Default)]
pub struct Groups<'a> {
    /// Homogeneous empathic groups of three or more: (mood rule, view, level).
    pub sweep: BTreeMap<SweepKey, Vec<&'a SnowRun>>,
    /// Two empathic players at any levels: (mood rule, view, main, partner).
    pub matrix: BTreeMap<MatrixKey, Vec<&'a SnowRun>>,
    /// Any other mix: (mood rule, view, the players).
    pub others: BTreeMap<(u32, u8, String), Vec<&'a SnowRun>>,
}

pub fn group(runs: &[SnowRun]) -> Groups<'_> {
    let mut g = Groups::default();
    for r in runs {
        match r.levels() {
            Some(l) if l.len() == 2 => g.matrix.entry((r.crowded_above, r.window, l[0], l[1])).or_default().push(r),
            Some(l) if l.len() > 2 && l.iter().all(|x| *x == l[0]) => {
                g.sweep.entry((r.crowded_above, r.window, l[0])).or_default().push(r)
            }
            _ => g.others.entry((r.crowded_above, r.window, r.describe())).or_default().push(r),
        }
    }
    g
}

/// How one view's row compares with the paper's (the snowdrift-fidelity
/// targets: the full view within ±1.5 at every level, a partial view
/// within ±2 at 100 %, and every row ordered 100 ≥ 75 > 50 > 25 > 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewTarget {
    pub window: u8,
    /// Ours at each of [`LEVELS`].
    pub means: [f64; 5],
    pub fit: Fit,
}

/// The empathy × view table of one mood rule, analysed.
#[derive(Debug, Clone)]
pub struct ViewTable {
    pub rule: u32,
    /// Full first, then the windows from widest to narrowest.
    pub views: Vec<u8>,
    /// (view, level %) → drifts cleared, mean ± sd over the pooled late
    /// episodes.
    pub cleared: BTreeMap<(u8, u32), (f64, f64)>,
    /// Pearson's r of drifts cleared against empathy in the full view
    /// (`None` with fewer than two levels).
    pub rise: Option<f64>,
    pub targets: Vec<ViewTarget>,
    /// Per partial view, ours minus the full view's at each level both have.
    pub versus_full: Vec<(u8, Vec<(u32, f64)>)>,
    /// (view, level %) → the main player's inside, each field's mean over
    /// the late episodes where it is defined (NaN where none is).
    pub inside: BTreeMap<(u8, u32), Inside>,
    /// The λ of every run's credits.
    pub credit_decays: Vec<f64>,
}

/// The mean of `f` over the late episodes of `runs` where it is finite
/// (NaN where there is none).
fn inside_mean(runs: &[&SnowRun], late: usize, f: fn(&Inside) -> f64) -> f64 {
    let vals: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.late(late).iter().filter_map(|m| r.inside.get(&m.episode).map(f)))
        .filter(|v| v.is_finite())
        .collect();
    if vals.is_empty() {
        f64::NAN
    } else {
        vals.iter().sum::<f64>() / vals.len() as f64
    }
}

/// Each field of [`Inside`] averaged over the late episodes of `runs`.
fn inside_means(runs: &[&SnowRun], late: usize) -> Inside {
    let m = |f: fn(&Inside) -> f64| inside_mean(runs, late, f);
    Inside {
        da: m(|x| x.da),
        o_emp: m(|x| x.o_emp),
        clear: m(|x| x.clear),
        on_drift: m(|x| x.on_drift),
        none_in_view: m(|x| x.none_in_view),
        clear_on_drift: m(|x| x.clear_on_drift),
        da_after_clear: m(|x| x.da_after_clear),
        credit_after_clear: m(|x| x.credit_after_clear),
        r_self_after_clear: m(|x| x.r_self_after_clear),
    }
}

/// The empathy × view tables, one per mood rule.
pub fn view_tables(g: &Groups, late: usize) -> Vec<ViewTable> {
    let rules: BTreeSet<u32> = g.sweep.keys().map(|k| k.0).collect();
    rules
        .into_iter()
        .map(|rule| {
            let mut views: Vec<u8> =
                g.sweep.keys().filter(|k| k.0 == rule).map(|k| k.1).collect::<BTreeSet<_>>().into_iter().collect();
            views.sort_by_key(|w| if *w == 0 { 0 } else { 256 - u32::from(*w) });
            let cell = |w: u8, l: u32| g.sweep.get(&(rule, w, l)).map(|rs| cleared(rs, late));
            let mut cleared_at = BTreeMap::new();
            let mut inside = BTreeMap::new();
            for w in &views {
                for l in LEVELS {
                    if let Some(c) = cell(*w, l) {
                        cleared_at.insert((*w, l), c);
                    }
                    if let Some(rs) = g.sweep.get(&(rule, *w, l)) {
                        inside.insert((*w, l), inside_means(rs, late));
                    }
                }
            }
            // Each cell's pooled mean, computed once above.
            let mean = |w: u8, l: u32| cleared_at.get(&(w, l)).map(|c: &(f64, f64)| c.0);
            let full: Vec<(f64, f64)> = LEVELS.iter().filter_map(|l| mean(0, *l).map(|m| (f64::from(*l), m))).collect();
            let rise = (full.len() >= 2).then(|| {
                let (xs, ys): (Vec<f64>, Vec<f64>) = full.iter().copied().unzip();
                pearson(&xs, &ys)
            });
            let targets = views
                .iter()
                .filter_map(|w| {
                    let (_, paper) = PAPER.iter().find(|(pw, _)| pw == w)?;
                    let m: Vec<f64> = LEVELS.iter().map(|l| mean(*w, *l)).collect::<Option<_>>()?;
                    let means = [m[0], m[1], m[2], m[3], m[4]];
                    let fit = fit(&means, paper, if *w == 0 { 1.5 } else { 2.0 });
                    Some(ViewTarget { window: *w, means, fit })
                })
                .collect();
            let versus_full = views
                .iter()
                .filter(|w| **w != 0)
                .map(|w| {
                    let diffs = LEVELS.iter().filter_map(|l| Some((*l, mean(*w, *l)? - mean(0, *l)?))).collect();
                    (*w, diffs)
                })
                .collect();
            let credit_decays = g
                .sweep
                .iter()
                .filter(|(k, _)| k.0 == rule)
                .flat_map(|(_, rs)| rs.iter().map(|r| r.credit_decay))
                .collect();
            ViewTable { rule, views, cleared: cleared_at, rise, targets, versus_full, inside, credit_decays }
        })
        .collect()
}

/// The mixed-empathy matrix of one (mood rule, view), analysed.
#[derive(Debug, Clone)]
pub struct Matrix {
    pub rule: u32,
    pub window: u8,
    /// (main %, partner %) → the main player's share of drifts cleared
    /// (mean ± sd over pooled late episodes) and all drifts cleared (mean).
    pub cells: BTreeMap<(u32, u32), ((f64, f64), f64)>,
    /// η² of the per-run shares between the cells.
    pub eta2: f64,
}

impl Matrix {
    fn share(&self, main: u32, partner: u32) -> Option<f64> {
        self.cells.get(&(main, partner)).map(|c| c.0 .0)
    }

    fn row(&self, main: u32) -> Vec<f64> {
        LEVELS.iter().filter_map(|p| self.share(main, *p)).collect()
    }
}

pub fn matrices(g: &Groups, late: usize) -> Vec<Matrix> {
    let groups: BTreeSet<(u32, u8)> = g.matrix.keys().map(|k| (k.0, k.1)).collect();
    groups
        .into_iter()
        .map(|(rule, window)| {
            let mine = g.matrix.iter().filter(|(k, _)| (k.0, k.1) == (rule, window));
            let cells = mine.clone().map(|(k, rs)| ((k.2, k.3), (main_share(rs, late), cleared(rs, late).0))).collect();
            // Graded by level or by seed: the share of the variance of the
            // per-run values (main player's late share) that lies between
            // the matrix's cells (η², one-way); the rest is the spread of
            // the seeds within a cell.
            let per_cell: Vec<Vec<f64>> =
                mine.map(|(_, rs)| rs.iter().map(|r| main_share(&[*r], late).0).collect()).collect();
            Matrix { rule, window, cells, eta2: eta_squared(&per_cell) }
        })
        .collect()
}

/// Any other mix: drifts cleared and each slot's mean share.
#[derive(Debug, Clone, PartialEq)]
pub struct Mix {
    pub rule: u32,
    pub window: u8,
    pub players: String,
    pub cleared: (f64, f64),
    pub shares: Vec<f64>,
}

pub fn mixes(g: &Groups, late: usize) -> Vec<Mix> {
    g.others
        .iter()
        .map(|((rule, window, players), rs)| {
            let slots = rs.first().map_or(0, |r| r.specs.len());
            let shares = (0..slots)
                .map(|s| {
                    let v: Vec<f64> = rs
                        .iter()
                        .flat_map(|r| {
                            r.late(late).iter().map(move |m| f64::from(m.shares.get(s).copied().unwrap_or(0.0)))
                        })
                        .collect();
                    mean_sd(&v).0
                })
                .collect();
            Mix { rule: *rule, window: *window, players: players.clone(), cleared: cleared(rs, late), shares }
        })
        .collect()
}

pub fn report(recordings: &[PathBuf], late: usize, page: &Page) -> Result<PathBuf> {
    let runs = read_runs(recordings)?;
    let g = group(&runs);
    let figures = page.figures()?;
    let mut md = page.preamble(
        "snowdrift",
        &inputs(&runs),
        &format!("Drifts cleared per episode over the last {late} episodes of each run, pooled over seeds: mean ± sd."),
    );
    for t in view_tables(&g, late) {
        render_view_table(&mut md, &t, late);
        render_inside(&mut md, &t, late);
        render_view_figures(&mut md, &t, &g, late, &figures)?;
    }
    for m in matrices(&g, late) {
        render_matrix(&mut md, &m, &figures)?;
    }
    render_mixes(&mut md, &mixes(&g, late));
    render_every_run(&mut md, &runs, late);
    page.write(md)
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "**not met**"
    }
}

fn render_view_table(md: &mut String, t: &ViewTable, _late: usize) {
    let rule = t.rule;
    let _ = writeln!(
        md,
        "## Drifts cleared per episode against empathy, by view (mood rule: negative while more than {rule} drifts remain)\n"
    );
    let _ = writeln!(md, "| view | | {} |", LEVELS.map(|l| format!("{l} %")).join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(LEVELS.len()));
    for w in &t.views {
        let ours: Vec<String> =
            LEVELS.iter().map(|l| t.cleared.get(&(*w, *l)).map_or("–".to_string(), |c| pm(*c))).collect();
        let _ = writeln!(md, "| {} | ours | {} |", view_name(*w), ours.join(" | "));
        if let Some((_, p)) = PAPER.iter().find(|(pw, _)| pw == w) {
            let _ = writeln!(md, "| | paper | {} |", p.map(|v| format!("{v}")).join(" | "));
        }
    }
    // Direction of the effect, and the targets.
    if let Some(r) = t.rise {
        let _ = writeln!(md, "\n| target (full view) | ours | |\n|---|---|---|");
        let _ = writeln!(md, "| drifts cleared rise with empathy | Pearson r = {r:.3} | {} |", verdict(r > 0.8));
        for v in &t.targets {
            let (name, f, m) = (view_name(v.window), &v.fit, &v.means);
            if v.window == 0 {
                let _ = writeln!(
                    md,
                    "| {name}: every level within ±1.5 of the paper | {}/5 (error Σ {:.1}) | {} |",
                    f.within,
                    f.error,
                    verdict(f.within == 5)
                );
            } else {
                let paper = PAPER.iter().find(|(pw, _)| *pw == v.window).map_or(f64::NAN, |(_, p)| p[0]);
                let d = m[0] - paper;
                let _ = writeln!(
                    md,
                    "| {name}: 100 % within ±2 of the paper | {:.2} ({d:+.2}) | {} |",
                    m[0],
                    verdict(d.abs() <= 2.0)
                );
            }
            let row = m.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(" / ");
            let _ = writeln!(md, "| {name}: ordered 100 ≥ 75 > 50 > 25 > 0 | {row} | {} |", verdict(f.ordered));
        }
        for (w, diffs) in &t.versus_full {
            let diffs: Vec<String> = diffs.iter().map(|(l, d)| format!("{l} %: {d:+.2}")).collect();
            let _ = writeln!(
                md,
                "| {} view against the full one (the paper: lower at 100 and 75 %, higher at 50 and 25 %) | {} | |",
                view_name(*w),
                diffs.join(", ")
            );
        }
    }
    md.push('\n');
}

fn render_inside(md: &mut String, t: &ViewTable, late: usize) {
    let decay = decay_text(t.credit_decays.iter().copied());
    let _ = writeln!(
        md,
        "Inside the main player (slot 0), mean over its last {late} episodes: dopamine from empathy per step (DA), the share of steps it felt the others' distress (O_emp) and the share it chose `Clear`; where it stood (on a drift, or with none in view) and how often it cleared when on one; and what a clear standing on a drift earned it — the DA at the next step, the DA the R-STDP trace credits to the clear (the next {CREDIT_STEPS} steps' DA weighted by {decay} per step), and its own reward at the next step (the snowdrift analogue of the paper's Fig. 10: the empathic reward of an altruistic act against what the act costs, here 4 against the others' +6).\n"
    );
    let _ = writeln!(md, "| view | | {} |", LEVELS.map(|l| format!("{l} %")).join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(LEVELS.len()));
    for w in &t.views {
        for (label, f) in INSIDE_ROWS {
            let cells: Vec<String> = LEVELS
                .iter()
                .map(|l| match t.inside.get(&(*w, *l)).map(f) {
                    Some(v) if v.is_finite() => format!("{v:.3}"),
                    _ => "–".to_string(),
                })
                .collect();
            let _ = writeln!(md, "| {} | {label} | {} |", view_name(*w), cells.join(" | "));
        }
    }
    md.push('\n');
}

/// A field of [`Inside`].
type Pick = fn(&Inside) -> f64;

/// The inside table's rows: label, field.
const INSIDE_ROWS: [(&str, Pick); 9] = [
    ("DA", |x| x.da),
    ("O_emp", |x| x.o_emp),
    ("Clear", |x| x.clear),
    ("on a drift", |x| x.on_drift),
    ("no drift in view", |x| x.none_in_view),
    ("Clear when on a drift", |x| x.clear_on_drift),
    ("DA after a clear", |x| x.da_after_clear),
    ("DA credited to a clear", |x| x.credit_after_clear),
    ("own reward after a clear", |x| x.r_self_after_clear),
];

/// Cleared against empathy per view (ours and the paper's), learning
/// curves and the brain's inside in the full view, and what a clear earned
/// against its cost.
fn render_view_figures(md: &mut String, t: &ViewTable, g: &Groups, late: usize, figs: &Figures) -> Result<()> {
    let rule = t.rule;
    let mut series = Vec::new();
    for w in &t.views {
        let pts: Vec<(f64, f64)> =
            LEVELS.iter().filter_map(|l| t.cleared.get(&(*w, *l)).map(|c| (f64::from(*l), c.0))).collect();
        series.push(Series { name: format!("ours, {}", view_name(*w)), points: pts, markers: true });
    }
    for (w, p) in PAPER.iter().filter(|(w, _)| t.views.contains(w)) {
        let pts = LEVELS.iter().zip(p).map(|(l, v)| (f64::from(*l), *v)).collect();
        series.push(Series { name: format!("paper, {}", view_name(*w)), points: pts, markers: true });
    }
    let f1 = format!("cleared-vs-empathy-rule{rule}.svg");
    lines(
        &figs.path(&f1),
        "Drifts cleared per episode against empathy",
        "empathy %",
        "drifts / episode",
        &series,
        None,
    )?;
    let level_runs = |l: u32| g.sweep.get(&(rule, 0, l)).cloned().unwrap_or_default();
    let curves = |f: &dyn Fn(&SnowRun, usize) -> Option<f64>| -> Vec<Series> {
        LEVELS
            .iter()
            .filter(|l| !level_runs(**l).is_empty())
            .map(|l| Series { name: format!("{l} %"), points: curve(&level_runs(*l), f), markers: false })
            .collect()
    };
    let inside = |f: fn(&Inside) -> f64| move |r: &SnowRun, i: usize| r.inside.get(&r.episodes[i].episode).map(f);
    let f2 = format!("learning-full-rule{rule}.svg");
    let f3 = format!("inside-da-rule{rule}.svg");
    let f4 = format!("inside-oemp-rule{rule}.svg");
    let f5 = format!("inside-clear-rule{rule}.svg");
    let cleared_curve = curves(&|r, i| Some(f64::from(r.episodes[i].cleared)));
    let title2 = "Drifts cleared per episode (full view), mean per 10 episodes";
    lines(&figs.path(&f2), title2, "episode", "drifts / episode", &cleared_curve, None)?;
    let title3 = "Main player's DA from empathy, mean per step (full view)";
    lines(&figs.path(&f3), title3, "episode", "DA", &curves(&inside(|x| x.da)), None)?;
    let title4 = "Main player's steps feeling the others' distress (O_emp), share (full view)";
    lines(&figs.path(&f4), title4, "episode", "share of steps", &curves(&inside(|x| x.o_emp)), None)?;
    let title5 = "Main player's steps choosing Clear, share (full view)";
    lines(&figs.path(&f5), title5, "episode", "share of steps", &curves(&inside(|x| x.clear)), None)?;
    // The snowdrift analogue of Fig. 10: per level, what a clear earned
    // (the DA the trace credits to it) against what it cost the remover
    // (its own reward at the next step), late episodes, full view.
    let per_level = |f: fn(&Inside) -> f64| -> Vec<(f64, f64)> {
        LEVELS
            .iter()
            .filter_map(|l| {
                let xs: Vec<f64> = g
                    .sweep
                    .get(&(rule, 0, *l))?
                    .iter()
                    .flat_map(|r| r.late(late).iter().filter_map(|m| r.inside.get(&m.episode).map(f)))
                    .filter(|v| v.is_finite())
                    .collect();
                (!xs.is_empty()).then(|| (f64::from(*l), mean_sd(&xs).0))
            })
            .collect()
    };
    let f6 = format!("clear-earned-vs-cost-rule{rule}.svg");
    let earned = [
        Series {
            name: "DA credited to a clear".to_string(),
            points: per_level(|x| x.credit_after_clear),
            markers: true,
        },
        Series {
            name: "own reward after a clear".to_string(),
            points: per_level(|x| x.r_self_after_clear),
            markers: true,
        },
    ];
    let title6 = "What a clear earned against what it cost (full view, late episodes)";
    lines(&figs.path(&f6), title6, "empathy %", "per clear", &earned, None)?;
    let _ = writeln!(
        md,
        "![cleared against empathy]({})\n\n![learning curves]({})\n\n![DA]({})\n\n![O_emp]({})\n\n![Clear chosen]({})\n\n![what a clear earned against its cost]({})\n",
        figs.link(&f1),
        figs.link(&f2),
        figs.link(&f3),
        figs.link(&f4),
        figs.link(&f5),
        figs.link(&f6)
    );
    Ok(())
}

fn render_matrix(md: &mut String, m: &Matrix, figs: &Figures) -> Result<()> {
    let (rule, w) = (m.rule, m.window);
    let _ = writeln!(
        md,
        "## Mixed empathy: drifts cleared by the main player (two players, {} view, mood rule {rule})\n",
        view_name(w)
    );
    let _ = writeln!(md, "Rows: the main player's empathy; columns: its partner's. Its share of the drifts cleared per episode (a drift cleared together counts half), mean ± sd; in brackets all drifts cleared.\n");
    let _ = writeln!(md, "| main \\ partner | {} |", LEVELS.map(|l| format!("{l} %")).join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(LEVELS.len()));
    let mut series = Vec::new();
    for main in LEVELS {
        let cells: Vec<String> = LEVELS
            .iter()
            .map(|p| match m.cells.get(&(main, *p)) {
                Some((share, all)) => format!("{} ({all:.2})", pm(*share)),
                None => "–".to_string(),
            })
            .collect();
        let _ = writeln!(md, "| {main} % | {} |", cells.join(" | "));
        let pts: Vec<(f64, f64)> =
            LEVELS.iter().filter_map(|p| m.share(main, *p).map(|s| (f64::from(*p), s))).collect();
        series.push(Series { name: format!("main {main} %"), points: pts, markers: true });
    }
    let f = format!("mixed-{}-rule{rule}.svg", view_name(w).replace('×', "x"));
    let title = "Drifts cleared by the main player against its partner's empathy";
    lines(&figs.path(&f), title, "partner's empathy %", "drifts / episode", &series, None)?;
    let _ = writeln!(md, "\n![mixed empathy]({})\n", figs.link(&f));
    let eta2 = m.eta2;
    let _ = writeln!(
        md,
        "Graded by level more than by seed? η² = {eta2:.2} of the variance of the per-run values lies between the cells (the levels), {:.2} within them (the seeds); by level more than by seed means η² > 0.5: **{}**.\n",
        1.0 - eta2,
        if eta2 > 0.5 { "yes" } else { "no" }
    );
    let (top, none) = (m.row(100), m.row(0));
    let top_min = top.iter().copied().fold(f64::INFINITY, f64::min);
    let none_max = none.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let _ = writeln!(md, "| target | ours | |\n|---|---|---|");
    let _ =
        writeln!(md, "| the 100 % row ≥ 3 whatever the partner | lowest {top_min:.2} | {} |", verdict(top_min >= 3.0));
    let _ = writeln!(md, "| the 0 % row ≤ 0.5 | highest {none_max:.2} | {} |", verdict(none_max <= 0.5));
    if let (Some(a), Some(b)) = (m.share(75, 100), m.share(75, 0)) {
        let _ = writeln!(md, "| 75 % beside 100 % < 75 % beside 0 % | {a:.2} against {b:.2} | {} |", verdict(a < b));
    }
    let _ =
        writeln!(md, "| graded by level more than by seed (η² > 0.5) | η² = {eta2:.2} | {} |\n", verdict(eta2 > 0.5));
    let _ = writeln!(md, "The paper (Fig. 14, qualitative): a 100 % player clears whatever its partner does; a 0 % player almost never clears; a 75 % player free-rides beside a 100 % one and clears nearly as much as a 100 % one beside a 0 % or 25 % partner.\n");
    Ok(())
}

fn render_mixes(md: &mut String, mixes: &[Mix]) {
    if mixes.is_empty() {
        return;
    }
    let _ = writeln!(md, "## Other mixes\n");
    let _ = writeln!(md, "| view | mood rule | players (slot order) | drifts cleared | each slot's share |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for m in mixes {
        let shares: Vec<String> = m.shares.iter().map(|s| format!("{s:.2}")).collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            view_name(m.window),
            m.rule,
            m.players,
            pm(m.cleared),
            shares.join(" / ")
        );
    }
    md.push('\n');
}

fn render_every_run(md: &mut String, runs: &[SnowRun], late: usize) {
    let _ = writeln!(md, "## Every run\n");
    let _ = writeln!(md, "| recording | seed | view | mood rule | players | drifts cleared (last {late}) |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for r in runs {
        let name = r.path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} |",
            r.seed,
            view_name(r.window),
            r.crowded_above,
            r.describe(),
            pm(cleared(&[r], late))
        );
    }
    md.push('\n');
}

#[cfg(test)]
mod tests {
    use super::eta_squared;

    #[test]
    fn eta_squared_splits_between_and_within() {
        // Means 1 and 3, grand mean 2: between = 2·1 + 2·1 = 4; within = 4 × 0.25 = 1.
        let g = vec![vec![0.5, 1.5], vec![2.5, 3.5]];
        assert!((eta_squared(&g) - 4.0 / 5.0).abs() < 1e-12);
        // All the spread within the groups.
        assert!(eta_squared(&[vec![0.0, 2.0], vec![2.0, 0.0]]).abs() < 1e-12);
        assert!(eta_squared(&[vec![1.0]]).is_nan());
    }
}

/// The analyses on hand-built runs, against numbers worked out by hand.
#[cfg(test)]
mod analysis_tests {
    use super::*;

    fn run(seed: u64, window: u8, levels: &[f32], cleared: &[u32], main_share: &[f32]) -> SnowRun {
        let specs = levels
            .iter()
            .map(|l| AgentSpec::Empathic { empathy: *l, defence: false, trust: false, snn: Default::default() })
            .collect();
        let episodes = cleared
            .iter()
            .zip(main_share)
            .enumerate()
            .map(|(i, (c, s))| SnowdriftMetrics {
                episode: i as u32,
                steps: 50,
                drifts: 10,
                cleared: *c,
                shares: vec![*s; levels.len()],
                rewards: Vec::new(),
                feigned: Vec::new(),
            })
            .collect();
        SnowRun {
            path: PathBuf::from(format!("s{seed}-w{window}.mcap")),
            seed,
            window,
            crowded_above: 0,
            remover_rewarded: false,
            specs,
            episodes,
            gaps: Vec::new(),
            inside: BTreeMap::new(),
            credit_decay: super::super::CREDIT_DECAY,
        }
    }

    #[test]
    fn the_view_table_pools_the_late_episodes_of_every_seed() {
        let runs = vec![
            // 100 %, full view: the last two episodes of seed 1 clear 2 and
            // 4, of seed 2 6 and 8 (the first episode is not late).
            run(1, 0, &[1.0; 3], &[9, 2, 4], &[0.0; 3]),
            run(2, 0, &[1.0; 3], &[9, 6, 8], &[0.0; 3]),
            // 0 %: 0, 0 and 0, 1.
            run(1, 0, &[0.0; 3], &[5, 0, 0], &[0.0; 3]),
            run(2, 0, &[0.0; 3], &[5, 0, 1], &[0.0; 3]),
        ];
        let tables = view_tables(&group(&runs), 2);
        assert_eq!(tables.len(), 1);
        let t = &tables[0];
        assert_eq!(t.views, vec![0]);
        // Mean of 2, 4, 6, 8 = 5; population sd = √((9 + 1 + 1 + 9) / 4) = √5.
        let (m, sd) = t.cleared[&(0, 100)];
        assert_eq!(m, 5.0);
        assert!((sd - 5f64.sqrt()).abs() < 1e-12);
        // 0, 0, 0, 1: mean 0.25, sd √(3/16) ≈ 0.433.
        let (m, sd) = t.cleared[&(0, 0)];
        assert_eq!(m, 0.25);
        assert!((sd - (3.0f64 / 16.0).sqrt()).abs() < 1e-12);
        // Two levels: a rising line, r = 1; no paper row is complete.
        assert!((t.rise.expect("two levels") - 1.0).abs() < 1e-12);
        assert!(t.targets.is_empty());
    }

    #[test]
    fn the_matrix_takes_the_main_players_share_and_grades_it() {
        let runs = vec![
            // Main 100 % beside 0 %: its shares late 3, 5 and 4, 4.
            run(1, 0, &[1.0, 0.0], &[9, 7, 7], &[9.0, 3.0, 5.0]),
            run(2, 0, &[1.0, 0.0], &[9, 7, 7], &[9.0, 4.0, 4.0]),
            // Main 0 % beside 100 %: 0.5 and 0.5.
            run(1, 0, &[0.0, 1.0], &[9, 7, 7], &[9.0, 0.5, 0.5]),
        ];
        let m = &matrices(&group(&runs), 2)[0];
        // Mean 4, sd √((1 + 1 + 0 + 0) / 4) = √0.5; all drifts cleared 7.
        let ((share, sd), all) = m.cells[&(100, 0)];
        assert_eq!((share, all), (4.0, 7.0));
        assert!((sd - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(m.share(0, 100), Some(0.5));
        // Per-run values 4, 4 | 0.5: every bit of the spread lies between
        // the cells, η² = 1.
        assert!((m.eta2 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn other_mixes_keep_each_slots_share() {
        let mut r = run(3, 5, &[1.0, 1.0, 1.0], &[4, 6], &[1.0, 3.0]);
        r.specs[2] = AgentSpec::Random {};
        let mixes = mixes(&group(std::slice::from_ref(&r)), 1);
        assert_eq!(mixes.len(), 1);
        assert_eq!((mixes[0].window, mixes[0].cleared), (5, (6.0, 0.0)));
        assert_eq!(mixes[0].shares, vec![3.0, 3.0, 3.0]);
    }
}
