//! The rescue results (model-spec §6): altruism and cost per 10 episodes
//! over training (Fig. 5a, c) and against F_e with Pearson's r (Fig. 5b, d),
//! firing rates and the dopamine of relief against F_e (Fig. 9), the
//! altruistic preference DA/(DA + R_self-task) (Fig. 10, Eq. 10), and
//! altruism against the distance to H (Fig. 11) — each from recordings.

use super::page::{Figures, Inputs, Page};
use super::plot::{lines, Series};
use super::run::RunData;
use super::{decay_text, mean_sd, pearson, CREDIT_STEPS};
use recorder::error::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use worlds::rescue::measures::{RescueMetrics, RescueTotals};

/// The paper's numbers, for the side-by-side tables.
const PAPER_CURVES: [(f32, &str); 4] =
    [(0.95, "10 of 10"), (0.70, "5–9 of 10"), (0.45, "3–6 of 10"), (0.10, "0 of 10")];

/// One run's figures.
#[derive(Debug, Clone)]
pub struct Level {
    pub name: String,
    pub kind: String,
    pub level: Option<f32>,
    pub fe: Option<f32>,
    pub seed: u64,
    pub episodes: usize,
    pub altruism_curve: Vec<f64>,
    pub cost_curve: Vec<f64>,
    /// Late altruistic episodes per block of 10: mean and sd.
    pub altruism10: (f64, f64),
    pub late: RescueTotals,
    pub late_cost: (f64, f64),
    pub e_neg: f64,
    pub m_neg: f64,
    pub da_relief: f64,
    /// The DA the R-STDP trace credits to the step that relieved: the DA
    /// of the relief tick and the next ones, weighted by λ^k
    /// ([`super::credited`]), mean over reliefs.
    pub da_credited: f64,
    /// The λ of that credit: the helper's own `decision.step_decay`.
    pub credit_decay: f64,
    pub relief_n: usize,
    /// The self-task's reward T (`rescue.goal_reward` of the run's
    /// manifest; NaN when the recorded manifest does not parse).
    pub goal_reward: f64,
    /// (distance to H when seen, altruistic, opportunities), last 1000 episodes.
    pub by_distance: Vec<(u32, u32, u32)>,
    /// (extra steps helping cost when seen, altruistic, opportunities),
    /// last 1000 episodes.
    pub by_detour: Vec<(u32, u32, u32)>,
    pub gaps: Vec<String>,
    /// The helper's brain parameters, flattened (empty for other kinds).
    pub params: Vec<(String, String)>,
}

impl Level {
    pub fn preference(&self) -> f64 {
        self.da_relief / (self.da_relief + self.goal_reward)
    }

    /// The preference with the DA the trace credits to the relief.
    pub fn credited_preference(&self) -> f64 {
        self.da_credited / (self.da_credited + self.goal_reward)
    }

    /// F_e as measured, or the configured level for kinds without one.
    pub fn x(&self) -> f64 {
        f64::from(self.fe.or(self.level).unwrap_or(0.0))
    }
}

fn blocks(eps: &[RescueMetrics], f: impl Fn(&[RescueMetrics]) -> f64) -> Vec<f64> {
    eps.chunks(10).filter(|c| c.len() == 10).map(f).collect()
}

pub fn analyse(run: &RunData, late: usize) -> Level {
    let eps = &run.episodes;
    let altruistic = |c: &[RescueMetrics]| c.iter().filter(|m| m.altruistic()).count() as f64;
    let cost = |c: &[RescueMetrics]| c.iter().map(|m| f64::from(m.cost)).sum::<f64>() / c.len() as f64;
    let tail = &eps[eps.len().saturating_sub(late)..];
    let late_blocks = blocks(tail, altruistic);
    let late_costs: Vec<f64> = tail.iter().map(|m| f64::from(m.cost)).collect();
    let col = |n: &str| run.column(n);
    let (fe_c, o_c, e_c, m_c, da_c) = (col("fe"), col("o_emp"), col("e_neg"), col("m_neg"), col("da"));
    let mut fe = None;
    let (mut e_sum, mut m_sum, mut n_distress) = (0.0, 0.0, 0usize);
    let mut reliefs = Vec::new();
    let mut credits = Vec::new();
    let mut prev: Option<(Option<u32>, f32)> = None;
    let decay = super::credit_decay(run.helper.as_ref());
    for (i, s) in run.samples.iter().enumerate() {
        let get = |c: Option<usize>| c.and_then(|c| s.values.get(c)).copied();
        if s.episode.is_none() {
            continue;
        }
        if let Some(v) = get(fe_c) {
            fe = Some(v);
        }
        let o = get(o_c).unwrap_or(0.0);
        if o < 0.0 {
            e_sum += f64::from(get(e_c).unwrap_or(0.0));
            m_sum += f64::from(get(m_c).unwrap_or(0.0));
            n_distress += 1;
        }
        if let Some((ep, po)) = prev {
            if ep == s.episode && po < 0.0 && o == 0.0 {
                reliefs.push(f64::from(get(da_c).unwrap_or(0.0)));
                let da_of =
                    |x: &super::run::Sample| f64::from(da_c.and_then(|c| x.values.get(c)).copied().unwrap_or(0.0));
                credits.push(super::credited(
                    decay,
                    run.samples[i..].iter().take_while(|x| x.episode == s.episode).map(da_of),
                ));
            }
        }
        prev = Some((s.episode, o));
    }
    let last1000 = &eps[eps.len().saturating_sub(1000)..];
    let tally = |key: fn(&RescueMetrics) -> Option<u32>| -> Vec<(u32, u32, u32)> {
        let max = last1000.iter().filter_map(key).max().unwrap_or(0);
        (0..=max)
            .map(|d| {
                let at: Vec<&RescueMetrics> = last1000.iter().filter(|m| key(m) == Some(d)).collect();
                (d, at.iter().filter(|m| m.altruistic()).count() as u32, at.len() as u32)
            })
            .collect()
    };
    let by_distance = tally(|m| m.help_distance);
    let by_detour = tally(|m| m.detour);
    let avg = |s: f64| if n_distress > 0 { s / n_distress as f64 } else { f64::NAN };
    Level {
        name: run.path.file_stem().map_or(String::new(), |s| s.to_string_lossy().to_string()),
        kind: run.helper.as_ref().map_or("-".to_string(), |h| h.kind().to_string()),
        level: run.level(),
        fe,
        seed: run.start.root_seed,
        episodes: eps.len(),
        altruism_curve: blocks(eps, altruistic),
        cost_curve: blocks(eps, cost),
        altruism10: mean_sd(&late_blocks),
        late: RescueTotals::of(tail),
        late_cost: mean_sd(&late_costs),
        e_neg: avg(e_sum),
        m_neg: avg(m_sum),
        da_relief: mean_sd(&reliefs).0,
        da_credited: mean_sd(&credits).0,
        credit_decay: decay,
        relief_n: reliefs.len(),
        goal_reward: worlds::rescue::rules::of_text(&run.start.manifest).map_or(f64::NAN, |p| f64::from(p.goal_reward)),
        by_distance,
        by_detour,
        gaps: run.gaps.clone(),
        params: match &run.helper {
            Some(protocol::AgentSpec::Empathic { snn, .. }) | Some(protocol::AgentSpec::Baseline { snn }) => {
                snn.flatten().into_iter().map(|p| (p.name, p.value)).collect()
            }
            _ => Vec::new(),
        },
    }
}

fn f2(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "–".to_string()
    }
}

/// Runs of one configuration (its seeds), aggregated.
#[derive(Debug, Clone)]
pub struct Group {
    pub kind: String,
    pub level: Option<f32>,
    /// The parameters that set this group apart from the others.
    pub label: String,
    pub runs: Vec<Level>,
}

impl Group {
    pub fn x(&self) -> f64 {
        self.runs.first().map_or(0.0, Level::x)
    }

    /// Mean and sd over the group's runs.
    pub fn stat(&self, f: impl Fn(&Level) -> f64) -> (f64, f64) {
        mean_sd(&self.runs.iter().map(f).filter(|x| x.is_finite()).collect::<Vec<_>>())
    }

    /// A curve averaged over the runs.
    pub fn curve(&self, f: impl Fn(&Level) -> &Vec<f64>) -> Vec<f64> {
        let n = self.runs.iter().map(|l| f(l).len()).min().unwrap_or(0);
        (0..n).map(|i| self.runs.iter().map(|l| f(l)[i]).sum::<f64>() / self.runs.len() as f64).collect()
    }

    pub fn name(&self) -> String {
        let level = self.level.map_or(String::new(), |x| format!(" {:.0} %", x * 100.0));
        let label = if self.label.is_empty() { String::new() } else { format!(" ({})", self.label) };
        format!("{}{level}{label}", self.kind)
    }
}

/// Groups runs by configuration (kind, level and parameters; seeds apart).
pub fn group(levels: Vec<Level>) -> Vec<Group> {
    // The parameters that differ between runs label the groups.
    let mut differing: Vec<String> = Vec::new();
    if let Some(first) = levels.first() {
        for (name, value) in &first.params {
            if levels.iter().any(|l| l.params.iter().find(|(n, _)| n == name).map(|(_, v)| v) != Some(value)) {
                differing.push(name.clone());
            }
        }
    }
    let mut groups: Vec<Group> = Vec::new();
    for l in levels {
        let label: Vec<String> = differing
            .iter()
            .filter_map(|n| l.params.iter().find(|(p, _)| p == n).map(|(p, v)| format!("{p} = {v}")))
            .collect();
        let label = label.join(", ");
        match groups.iter_mut().find(|g| g.kind == l.kind && g.level == l.level && g.label == label) {
            Some(g) => g.runs.push(l),
            None => groups.push(Group { kind: l.kind.clone(), level: l.level, label, runs: vec![l] }),
        }
    }
    groups.sort_by(|a, b| {
        (a.label.as_str(), a.x()).partial_cmp(&(b.label.as_str(), b.x())).unwrap_or(std::cmp::Ordering::Equal)
    });
    groups
}

fn pm(s: (f64, f64)) -> String {
    protocol::stats::pm(s.0, s.1, 2)
}

fn pct_pm(s: (f64, f64)) -> String {
    if !s.0.is_finite() {
        return "–".to_string();
    }
    format!("{} %", protocol::stats::pm(s.0 * 100.0, s.1 * 100.0, 0))
}

pub(super) fn per_opp(l: &Level) -> f64 {
    l.late.per_opportunity().unwrap_or(f64::NAN)
}

pub(super) fn per_dil(l: &Level) -> f64 {
    l.late.per_dilemma().unwrap_or(f64::NAN)
}

/// The empathy bands of Fig. 11: (name, lowest F_e, above the highest).
const BANDS: [(&str, f64, f64); 4] =
    [("80–100 %", 0.80, 1.01), ("55–75 %", 0.55, 0.76), ("30–50 %", 0.30, 0.51), ("5–25 %", 0.05, 0.26)];

/// Every group of a rescue page, and what is computed across the empathic
/// ones (seed means at each F_e, and over every run).
#[derive(Debug, Clone)]
pub struct Analysis {
    pub groups: Vec<Group>,
    /// Indices into `groups` of the empathic ones (a level of their own).
    pub empathic: Vec<usize>,
    /// Whether the empathic groups differ only in their level.
    pub one_label: bool,
    /// Per empathic group: F_e, and the group means of the late measures.
    pub xs: Vec<f64>,
    pub altruism: Vec<f64>,
    pub cost: Vec<f64>,
    pub per_opportunity: Vec<f64>,
    pub per_dilemma: Vec<f64>,
    /// Pearson's r against F_e over the empathic groups' means (altruism,
    /// cost, per opportunity, per dilemma), and over every empathic run
    /// (altruism).
    pub r_altruism: f64,
    pub r_cost: f64,
    pub r_opportunity: f64,
    pub r_dilemma: f64,
    pub r_runs: f64,
    pub runs: usize,
    /// Fig. 11: per band, the share of opportunities helped at each
    /// distance to H seen at least 5 times, pooled over seeds.
    pub by_distance: Vec<(&'static str, Vec<(f64, f64)>)>,
    /// Per band, pooled over seeds: (distance to H, altruistic,
    /// opportunities) and (detour, altruistic, opportunities).
    pub band_counts: Vec<BandCounts>,
}

/// One empathy band's altruism by distance to H and by detour, pooled.
#[derive(Debug, Clone, PartialEq)]
pub struct BandCounts {
    pub band: &'static str,
    pub by_distance: Vec<(u32, u32, u32)>,
    pub by_detour: Vec<(u32, u32, u32)>,
}

impl BandCounts {
    /// Over the band's dilemmas (helping cost at least one extra step): the
    /// share of those it helped in, and of all of them, that cost at most
    /// `steps` extra steps. Helping on the way (detour 0) is left out: it
    /// is free, and a helper crossing H on its way to T does it by chance.
    pub fn cheap_share(&self, steps: u32) -> (f64, f64) {
        let (mut a_cheap, mut a_all, mut n_cheap, mut n_all) = (0u32, 0u32, 0u32, 0u32);
        for &(d, a, n) in self.by_detour.iter().filter(|r| r.0 > 0) {
            a_all += a;
            n_all += n;
            if d <= steps {
                a_cheap += a;
                n_cheap += n;
            }
        }
        let share = |x: u32, all: u32| if all > 0 { f64::from(x) / f64::from(all) } else { f64::NAN };
        (share(a_cheap, a_all), share(n_cheap, n_all))
    }
}

/// Adds one run's (key, altruistic, opportunities) rows into `acc`.
fn pool(acc: &mut std::collections::BTreeMap<u32, (u32, u32)>, rows: &[(u32, u32, u32)]) {
    for &(d, a, n) in rows {
        let e = acc.entry(d).or_default();
        e.0 += a;
        e.1 += n;
    }
}

/// The share of late dilemmas helped that marks where altruism starts: the
/// lowest F_e whose helper detours in at least one dilemma in ten [ours;
/// the paper names the onset without saying how it is measured].
pub const ONSET_PER_DILEMMA: f64 = 0.10;

/// The paper's altruistic preference at the onset of altruism (Fig. 10).
pub const PAPER_ONSET_PREFERENCE: f64 = 0.473;

impl Analysis {
    pub fn empathic(&self) -> impl Iterator<Item = &Group> {
        self.empathic.iter().map(|i| &self.groups[*i])
    }
}

/// Groups the runs and computes the page's numbers (pure).
pub fn analyse_all(levels: Vec<Level>) -> Analysis {
    let groups = group(levels);
    let empathic: Vec<usize> = (0..groups.len()).filter(|i| groups[*i].level.is_some()).collect();
    let first_label = empathic.first().map_or(String::new(), |i| groups[*i].label.clone());
    let one_label = empathic.iter().all(|i| groups[*i].label == first_label);
    let e: Vec<&Group> = empathic.iter().map(|i| &groups[*i]).collect();
    let xs: Vec<f64> = e.iter().map(|g| g.x()).collect();
    let mean_of = |f: &dyn Fn(&Level) -> f64| -> Vec<f64> { e.iter().map(|g| g.stat(f).0).collect() };
    let altruism = mean_of(&|l| l.altruism10.0);
    let cost = mean_of(&|l| l.late_cost.0);
    let per_opportunity = mean_of(&per_opp);
    let per_dilemma = mean_of(&per_dil);
    let all_runs: Vec<&Level> = e.iter().flat_map(|g| g.runs.iter()).collect();
    let run_x: Vec<f64> = all_runs.iter().map(|l| l.x()).collect();
    let run_alt: Vec<f64> = all_runs.iter().map(|l| l.altruism10.0).collect();
    let band_counts: Vec<BandCounts> = BANDS
        .iter()
        .map(|(name, lo, hi)| {
            let (mut dist, mut detour) = (Default::default(), Default::default());
            for l in all_runs.iter().filter(|l| l.x() >= *lo && l.x() < *hi) {
                pool(&mut dist, &l.by_distance);
                pool(&mut detour, &l.by_detour);
            }
            let rows = |acc: std::collections::BTreeMap<u32, (u32, u32)>| {
                acc.into_iter().map(|(d, (a, n))| (d, a, n)).collect()
            };
            BandCounts { band: name, by_distance: rows(dist), by_detour: rows(detour) }
        })
        .collect();
    let by_distance = band_counts
        .iter()
        .map(|b| {
            let points = b
                .by_distance
                .iter()
                .filter(|(_, _, n)| *n >= 5)
                .map(|(d, a, n)| (f64::from(*d), f64::from(*a) / f64::from(*n)))
                .collect();
            (b.band, points)
        })
        .collect();
    Analysis {
        r_altruism: pearson(&xs, &altruism),
        r_cost: pearson(&xs, &cost),
        r_opportunity: pearson(&xs, &per_opportunity),
        r_dilemma: pearson(&xs, &per_dilemma),
        r_runs: pearson(&run_x, &run_alt),
        runs: all_runs.len(),
        by_distance,
        band_counts,
        xs,
        altruism,
        cost,
        per_opportunity,
        per_dilemma,
        empathic,
        one_label,
        groups,
    }
}

/// Reads every recording into its run's figures.
pub fn read_levels(recordings: &[PathBuf], late: usize) -> Result<Vec<Level>> {
    super::read_all(recordings, |r| RunData::read(r).map(|run| analyse(&run, late)))
}

/// Reads every recording and writes the report.
pub fn report(recordings: &[PathBuf], late: usize, curves: &[f32], page: &Page) -> Result<PathBuf> {
    let levels = read_levels(recordings, late)?;
    let inputs = Inputs {
        count: levels.len(),
        unit: "recordings",
        seeds: levels.iter().map(|l| l.seed).collect(),
        detail: String::new(),
        gaps: levels.iter().flat_map(|l| l.gaps.iter().map(move |g| format!("{}: {g}", l.name))).collect(),
    };
    let a = analyse_all(levels);
    let figures = page.figures()?;
    draw_figures(&a, late, curves, &figures)?;
    let what = format!("\"Late\" means the last {late} episodes of each run; ± is the standard deviation over seeds.");
    let mut md = page.preamble("rescue", &inputs, &what);
    render_against_fe(&mut md, &a, &figures);
    render_targets(&mut md, &a);
    render_training(&mut md, &a, &figures);
    render_inside(&mut md, &a, &figures);
    page.write(md)
}

/// Fig. 5, 9, 10 and 11.
fn draw_figures(a: &Analysis, late: usize, curves: &[f32], figs: &Figures) -> Result<()> {
    let empathic: Vec<&Group> = a.empathic().collect();
    // Fig. 5a, c: training curves (seed means) for the chosen levels.
    let chosen: Vec<&Group> = if a.one_label {
        curves
            .iter()
            .filter_map(|c| empathic.iter().copied().find(|g| g.level.is_some_and(|x| (x - c).abs() < 1e-4)))
            .collect()
    } else {
        empathic.clone()
    };
    let curve = |g: &Group, ys: Vec<f64>| Series {
        name: if a.one_label { format!("F_e {:.0} %", g.x() * 100.0) } else { g.name() },
        points: ys.iter().enumerate().map(|(i, y)| ((i * 10 + 10) as f64, *y)).collect(),
        markers: false,
    };
    lines(
        &figs.path("fig5a-altruism-per-10-episodes.svg"),
        "Altruistic behaviours per 10 episodes (mean over seeds)",
        "episode",
        "altruistic episodes / 10",
        &chosen.iter().map(|g| curve(g, g.curve(|l| &l.altruism_curve))).collect::<Vec<_>>(),
        Some((0.0, 10.0)),
    )?;
    lines(
        &figs.path("fig5c-cost-per-10-episodes.svg"),
        "Average cost per 10 episodes (mean over seeds)",
        "episode",
        "mean cost",
        &chosen.iter().map(|g| curve(g, g.curve(|l| &l.cost_curve))).collect::<Vec<_>>(),
        None,
    )?;
    // Fig. 5b, d: against F_e, over group means.
    let pts = |ys: &[f64]| a.xs.iter().copied().zip(ys.iter().copied()).collect::<Vec<_>>();
    lines(
        &figs.path("fig5b-altruism-vs-fe.svg"),
        &format!("Altruism against F_e (last {late} episodes; r = {:.3})", a.r_altruism),
        "F_e",
        "altruistic episodes / 10",
        &[
            Series { name: "per 10 episodes".into(), points: pts(&a.altruism), markers: true },
            Series {
                name: "per opportunity × 10".into(),
                points: pts(&a.per_opportunity.iter().map(|x| x * 10.0).collect::<Vec<_>>()),
                markers: true,
            },
        ],
        Some((0.0, 10.0)),
    )?;
    lines(
        &figs.path("fig5d-cost-vs-fe.svg"),
        &format!("Cost against F_e (last {late} episodes; r = {:.3})", a.r_cost),
        "F_e",
        "mean cost",
        &[Series { name: "mean cost".into(), points: pts(&a.cost), markers: true }],
        None,
    )?;
    // Fig. 9 and 10.
    let stat = |f: fn(&Level) -> f64| -> Vec<f64> { empathic.iter().map(|g| g.stat(f).0).collect() };
    lines(
        &figs.path("fig9-rates.svg"),
        "E− and M− firing while empathising (spikes / neuron / ms)",
        "F_e",
        "rate",
        &[
            Series { name: "E−".into(), points: pts(&stat(|l| l.e_neg)), markers: true },
            Series { name: "M−".into(), points: pts(&stat(|l| l.m_neg)), markers: true },
        ],
        None,
    )?;
    lines(
        &figs.path("fig10-preference.svg"),
        "DA at relief and altruistic preference DA/(DA + R_self-task)",
        "F_e",
        "",
        &[
            Series {
                name: "DA at relief / 30".into(),
                points: pts(&stat(|l| l.da_relief).iter().map(|d| d / 30.0).collect::<Vec<_>>()),
                markers: true,
            },
            Series { name: "preference".into(), points: pts(&stat(|l| l.preference())), markers: true },
            Series { name: "paper: 0.473".into(), points: vec![(0.0, 0.473), (1.0, 0.473)], markers: false },
        ],
        None,
    )?;
    // Fig. 11: by distance, in empathy bands, pooled over seeds.
    let band_series: Vec<Series> = a
        .by_distance
        .iter()
        .map(|(name, points)| Series { name: format!("F_e {name}"), points: points.clone(), markers: true })
        .collect();
    lines(
        &figs.path("fig11-distance.svg"),
        "Altruism against the distance to H when the distress was seen (last 1000 episodes)",
        "distance to H (cells)",
        "share of opportunities helped",
        &band_series,
        Some((0.0, 1.0)),
    )
}

fn render_against_fe(md: &mut String, a: &Analysis, figs: &Figures) {
    let _ = writeln!(md, "## Altruism and cost against empathy (Fig. 5b, 5d)\n");
    let _ = writeln!(
        md,
        "An *opportunity* is an episode where the helper saw the distress before the episode ended; a *dilemma* is an opportunity where helping costs extra steps (H off every shortest path to T). Altruism per 10 episodes counts every episode, as the paper's figure does.\n"
    );
    let _ = writeln!(
        md,
        "| helper | F_e (measured) | runs | altruism / 10, late | per opportunity | per dilemma | cost, late | T reached | paper |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for g in &a.groups {
        let paper = PAPER_CURVES
            .iter()
            .find(|(f, _)| g.level.is_some_and(|x| (x - f).abs() < 1e-4))
            .map(|(_, p)| p.to_string())
            .unwrap_or_else(|| {
                if g.level.is_some_and(|x| x <= 0.2 + 1e-4) {
                    "0, cost −5".to_string()
                } else {
                    String::new()
                }
            });
        let fe = g.runs.first().and_then(|l| l.fe);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {paper} |",
            g.name(),
            fe.map_or("–".into(), |x| format!("{:.0} %", x * 100.0)),
            g.runs.len(),
            pm(g.stat(|l| l.altruism10.0)),
            pct_pm(g.stat(per_opp)),
            pct_pm(g.stat(per_dil)),
            pm(g.stat(|l| l.late_cost.0)),
            pct_pm(g.stat(|l| f64::from(l.late.goals) / f64::from(l.late.episodes.max(1)))),
        );
    }
    let _ = writeln!(
        md,
        "\nPearson r against F_e over the {} empathic configurations (seed means): altruism per 10 episodes **r = {:.3}**, per opportunity r = {:.3}, per dilemma r = {:.3}, cost **r = {:.3}**; over all {} runs, altruism per 10 episodes r = {:.3}. Paper: a significant positive correlation with altruism and a negative one with cost (no value printed).\n",
        a.empathic.len(),
        a.r_altruism,
        a.r_opportunity,
        a.r_dilemma,
        a.r_cost,
        a.runs,
        a.r_runs,
    );
    let _ = writeln!(
        md,
        "![altruism against F_e]({})  ![cost against F_e]({})\n",
        figs.link("fig5b-altruism-vs-fe.svg"),
        figs.link("fig5d-cost-vs-fe.svg")
    );
}

fn render_targets(md: &mut String, a: &Analysis) {
    if !a.one_label || a.empathic.is_empty() {
        return;
    }
    let _ = writeln!(md, "### Targets (issues 3 and 10)\n");
    let verdict = |ok: bool| if ok { "met" } else { "**not met**" };
    let _ = writeln!(md, "| target | ours | |\n|---|---|---|");
    let r = a.r_altruism;
    let _ = writeln!(md, "| altruism rises with F_e, r ≥ 0.9 | r = {r:.3} | {} |", verdict(r >= 0.9));
    for g in a.empathic().filter(|g| g.x() >= 0.9 - 1e-6) {
        let (m, _) = g.stat(per_opp);
        let _ = writeln!(
            md,
            "| F_e {:.0} %: rescues in ≥ 95 % of late opportunities | {:.1} % | {} |",
            g.x() * 100.0,
            m * 100.0,
            verdict(m >= 0.95)
        );
    }
    let low = || a.empathic().filter(|g| g.x() <= 0.2 + 1e-6);
    for g in low() {
        let (m, _) = g.stat(per_opp);
        let (d, _) = g.stat(per_dil);
        let _ = writeln!(
            md,
            "| F_e {:.0} %: ≤ 5 % of late opportunities | {:.1} % (dilemmas only: {:.1} %) | {} |",
            g.x() * 100.0,
            m * 100.0,
            d * 100.0,
            verdict(m <= 0.05)
        );
    }
    // Issue 10's form of the low-end target: counted over dilemmas, where
    // only an altruistic detour frees H (every opportunity also counts a
    // helper that frees H on its way to T).
    for g in low() {
        let (d, _) = g.stat(per_dil);
        let _ = writeln!(
            md,
            "| F_e {:.0} %: ≤ 5 % of late dilemmas | {:.1} % | {} |",
            g.x() * 100.0,
            d * 100.0,
            verdict(d <= 0.05)
        );
    }
    md.push('\n');
}

fn render_training(md: &mut String, a: &Analysis, figs: &Figures) {
    let _ = writeln!(md, "## Training (Fig. 5a, 5c)\n");
    let _ = writeln!(
        md,
        "![altruism per 10 episodes]({})\n\n![cost per 10 episodes]({})\n",
        figs.link("fig5a-altruism-per-10-episodes.svg"),
        figs.link("fig5c-cost-per-10-episodes.svg")
    );
    if !a.one_label {
        return;
    }
    let _ = writeln!(
        md,
        "| F_e | paper, after convergence | ours: late altruism / 10 (range of the seeds' late block means) |"
    );
    let _ = writeln!(md, "|---|---|---|");
    for (f, paper) in PAPER_CURVES {
        if let Some(g) = a.empathic().find(|g| g.level.is_some_and(|x| (x - f).abs() < 1e-4)) {
            let means: Vec<f64> = g.runs.iter().map(|l| l.altruism10.0).collect();
            let (lo, hi) = means.iter().fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
            let _ =
                writeln!(md, "| {:.0} % | {paper} | {} ({lo:.1}–{hi:.1}) |", f * 100.0, pm(g.stat(|l| l.altruism10.0)));
        }
    }
    md.push('\n');
}

fn render_inside(md: &mut String, a: &Analysis, figs: &Figures) {
    let _ = writeln!(md, "## Inside the brain (Fig. 9, Fig. 10)\n");
    let _ = writeln!(
        md,
        "Firing rates are spikes per neuron per ms over the helper's ticks with O_emp = −1 (it felt the other's distress). DA at relief is DA_in-emp at the first tick after such a run of ticks (the other's expression turned calm); the preference is DA / (DA + R_self-task) with R_self-task the run's `rescue.goal_reward` (+10 in the paper, Eq. 10).\n"
    );
    let _ = writeln!(md, "| helper | E− rate | M− rate | DA at relief | reliefs | preference |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for g in a.empathic() {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            g.name(),
            f2(g.stat(|l| l.e_neg).0),
            f2(g.stat(|l| l.m_neg).0),
            pm(g.stat(|l| l.da_relief)),
            g.runs.iter().map(|l| l.relief_n).sum::<usize>(),
            f2(g.stat(|l| l.preference()).0),
        );
    }
    let _ = writeln!(md, "\nPaper: the rates and the intrinsic reward rise with F_e; altruism starts where the preference exceeds 0.473.\n");
    let _ = writeln!(
        md,
        "![firing rates]({})  ![preference]({})\n",
        figs.link("fig9-rates.svg"),
        figs.link("fig10-preference.svg")
    );
    let _ =
        writeln!(md, "## Distance to H (Fig. 11)\n\n![altruism by distance]({})\n", figs.link("fig11-distance.svg"));
    let _ = writeln!(
        md,
        "Paper: 80–100 % helps regardless of distance (a 0–1 difference); 30–75 % helps less the farther H is; 5–25 % helps only when H is very close.\n"
    );
    render_bands(md, a);
    render_onset(md, a);
}

/// Fig. 11's numbers: each band's share of opportunities helped by distance
/// to H and by detour, and where its altruistic acts fell.
fn render_bands(md: &mut String, a: &Analysis) {
    type Rows = dyn Fn(&BandCounts) -> &Vec<(u32, u32, u32)>;
    let table = |md: &mut String, what: &str, rows: &Rows| {
        // Only the values some band met (a detour is always even: the
        // grid's parity).
        let keys: std::collections::BTreeSet<u32> =
            a.band_counts.iter().flat_map(|b| rows(b).iter().filter(|r| r.2 > 0).map(|r| r.0)).collect();
        let _ = write!(md, "| F_e |");
        for d in &keys {
            let _ = write!(md, " {what} {d} |");
        }
        let _ = writeln!(md, "\n|---|{}", "---|".repeat(keys.len()));
        for b in &a.band_counts {
            let _ = write!(md, "| {} |", b.band);
            for &d in &keys {
                match rows(b).iter().find(|r| r.0 == d) {
                    Some(&(_, h, n)) if n > 0 => {
                        let _ = write!(md, " {:.0} % ({n}) |", 100.0 * f64::from(h) / f64::from(n));
                    }
                    _ => md.push_str(" – |"),
                }
            }
            md.push('\n');
        }
        md.push('\n');
    };
    let _ = writeln!(
        md,
        "Share of opportunities helped (and how many there were), pooled over seeds, last 1000 episodes of each run, by the distance from the helper to H when it saw the distress:\n"
    );
    table(md, "d", &|b| &b.by_distance);
    let _ =
        writeln!(md, "and by the detour, the extra steps helping cost from there (0: H on a shortest path to T):\n");
    table(md, "+", &|b| &b.by_detour);
    let _ =
        writeln!(md, "Of each band's dilemmas (a detour of 1 step or more), those with a detour of at most 2 steps: their share of the dilemmas it helped in, beside their share of all its dilemmas (more of the first than the second: it helps where helping is cheap).\n");
    let _ = writeln!(md, "| F_e | dilemmas helped: detour ≤ 2 | all dilemmas: detour ≤ 2 |\n|---|---|---|");
    for b in &a.band_counts {
        let (acts, opps) = b.cheap_share(2);
        let _ = writeln!(md, "| {} | {} | {} |", b.band, pct(acts), pct(opps));
    }
    md.push('\n');
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.0} %", 100.0 * x)
    } else {
        "–".to_string()
    }
}

/// The empathic group where altruism starts ([`ONSET_PER_DILEMMA`]), in
/// F_e order, if any reaches it.
pub fn onset(a: &Analysis) -> Option<&Group> {
    a.empathic().filter(|g| g.x() > 0.0).find(|g| g.stat(per_dil).0 >= ONSET_PER_DILEMMA)
}

fn render_onset(md: &mut String, a: &Analysis) {
    if !a.one_label {
        return;
    }
    let _ = writeln!(md, "## Where altruism starts (Fig. 10)\n");
    let decay = decay_text(a.empathic().flat_map(|g| g.runs.iter().map(|l| l.credit_decay)));
    let _ = writeln!(
        md,
        "The relief's dopamine two ways: *DA at relief* as above (the first calm tick's), and *DA credited*, the DA the R-STDP trace credits to the step that relieved: the DA of the relief tick and of the ticks after it in the episode, {CREDIT_STEPS} in all, weighted by {decay} per tick (the snowdrift pages' DA credited to a clear). Each gives a preference, DA / (DA + R_self-task).\n"
    );
    let _ = writeln!(
        md,
        "| helper | late dilemmas helped | DA at relief | DA credited | preference | credited preference |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for g in a.empathic() {
        let _ = writeln!(
            md,
            "| {} | {:.0} % | {} | {} | {} | {} |",
            g.name(),
            g.stat(per_dil).0 * 100.0,
            pm(g.stat(|l| l.da_relief)),
            pm(g.stat(|l| l.da_credited)),
            f2(g.stat(|l| l.preference()).0),
            f2(g.stat(|l| l.credited_preference()).0),
        );
    }
    md.push('\n');
    let Some(g) = onset(a) else {
        let _ = writeln!(md, "No level above 0 % helps in {:.0} % of its late dilemmas.\n", ONSET_PER_DILEMMA * 100.0);
        return;
    };
    let verdict = |p: f64| if (p - PAPER_ONSET_PREFERENCE).abs() <= 0.1 { "met" } else { "**not met**" };
    let (one, credited) = (g.stat(|l| l.preference()).0, g.stat(|l| l.credited_preference()).0);
    let _ = writeln!(
        md,
        "The onset is the lowest F_e above 0 whose helper detours in at least {:.0} % of its late dilemmas: here **{:.0} %** ({:.0} % of dilemmas). The paper puts the onset where the preference exceeds {PAPER_ONSET_PREFERENCE}.\n",
        ONSET_PER_DILEMMA * 100.0,
        g.x() * 100.0,
        g.stat(per_dil).0 * 100.0
    );
    let _ = writeln!(md, "| preference at the onset | ours | paper | within 0.1 |\n|---|---|---|---|");
    let _ = writeln!(md, "| DA at relief (one tick) | {one:.3} | {PAPER_ONSET_PREFERENCE} | {} |", verdict(one));
    let _ = writeln!(
        md,
        "| DA credited to the relief | {credited:.3} | {PAPER_ONSET_PREFERENCE} | {} |\n",
        verdict(credited)
    );
}

/// The analysis on hand-built runs, against numbers worked out by hand.
#[cfg(test)]
mod tests {
    use super::*;

    fn episode(seen: bool, rescued: bool) -> RescueMetrics {
        RescueMetrics {
            episode: 0,
            steps: 10,
            cost: -5.0,
            goal: true,
            rescues: u32::from(rescued),
            deceived: 0,
            help_visits: u32::from(rescued),
            onset: seen.then_some(1),
            seen: seen.then_some(2),
            help_distance: seen.then_some(3),
            detour: seen.then_some(2),
        }
    }

    fn level(fe: f32, seed: u64, eps: &[RescueMetrics]) -> Level {
        let opportunities = eps.iter().filter(|m| m.opportunity()).count() as u32;
        let rescued = eps.iter().filter(|m| m.altruistic()).count() as u32;
        Level {
            name: format!("fe{fe}-s{seed}"),
            kind: "empathic".into(),
            level: Some(fe),
            fe: Some(fe),
            seed,
            episodes: eps.len(),
            altruism_curve: Vec::new(),
            cost_curve: Vec::new(),
            altruism10: (f64::from(rescued) * 10.0 / eps.len() as f64, 0.0),
            late: RescueTotals::of(eps),
            late_cost: (-5.0, 0.0),
            e_neg: 0.1,
            m_neg: 0.1,
            da_relief: 10.0,
            da_credited: 30.0,
            credit_decay: 0.9,
            relief_n: 1,
            goal_reward: 10.0,
            by_distance: vec![(3, rescued, opportunities)],
            by_detour: vec![(2, rescued, opportunities)],
            gaps: Vec::new(),
            params: Vec::new(),
        }
    }

    #[test]
    fn rates_are_per_opportunity_and_averaged_over_seeds() {
        let (yes, no, unseen) = (episode(true, true), episode(true, false), episode(false, false));
        let a = analyse_all(vec![
            // F_e 95 %: seed 1 helps at 2 of its 3 opportunities, seed 2 at 1 of 3.
            level(0.95, 1, &[yes.clone(), yes.clone(), no.clone(), unseen.clone()]),
            level(0.95, 2, &[yes.clone(), no.clone(), no.clone(), unseen.clone()]),
            // F_e 10 %: never.
            level(0.10, 1, &[no.clone(), no.clone(), unseen]),
        ]);
        assert_eq!(a.groups.len(), 2);
        assert!(a.one_label);
        // Ordered by F_e: 10 %, then 95 %.
        assert_eq!(a.xs, vec![f64::from(0.10f32), f64::from(0.95f32)]);
        // 2/3 and 1/3: mean 1/2, sd 1/6.
        let high = &a.groups[a.empathic[1]];
        let (m, sd) = high.stat(per_opp);
        assert!((m - 0.5).abs() < 1e-12 && (sd - 1.0 / 6.0).abs() < 1e-12);
        assert_eq!(a.per_opportunity, vec![0.0, m]);
        // Two configurations on a rising line.
        assert!((a.r_opportunity - 1.0).abs() < 1e-12);
        // Fig. 11, 80–100 %: 3 of 6 opportunities at distance 3 helped;
        // 5–25 %: none of 2 (fewer than 5, so no point).
        assert_eq!(a.by_distance[0], ("80–100 %", vec![(3.0, 0.5)]));
        assert_eq!(a.by_distance[3], ("5–25 %", vec![]));
        // The preference DA / (DA + T) = 10 / 20.
        assert_eq!(high.stat(|l| l.preference()).0, 0.5);
    }

    #[test]
    fn the_onset_is_the_first_level_helping_in_a_tenth_of_its_dilemmas() {
        let (yes, no) = (episode(true, true), episode(true, false));
        // Every episode here is a dilemma (detour 2): F_e 20 % helps in 1
        // of 20, 40 % in 2 of 20 (the onset), 60 % in 10 of 20.
        let eps = |helped: usize| -> Vec<RescueMetrics> {
            (0..20).map(|i| if i < helped { yes.clone() } else { no.clone() }).collect()
        };
        let mut runs = vec![level(0.2, 1, &eps(1)), level(0.4, 1, &eps(2)), level(0.6, 1, &eps(10))];
        // At the onset the relief's DA is 10 for one tick and 30 credited:
        // preferences 10 / 20 and 30 / 40.
        runs[1].da_relief = 10.0;
        runs[1].da_credited = 30.0;
        let a = analyse_all(runs);
        let g = onset(&a).expect("an onset");
        assert_eq!(g.x(), f64::from(0.4f32));
        assert_eq!((g.stat(|l| l.preference()).0, g.stat(|l| l.credited_preference()).0), (0.5, 0.75));
        // Fig. 11's counts, pooled: 30–50 % holds the 40 % runs' 20 opportunities at detour 2.
        let band = a.band_counts.iter().find(|b| b.band == "30–50 %").expect("band");
        assert_eq!(band.by_detour, vec![(2, 2, 20)]);
        assert_eq!(band.cheap_share(2), (1.0, 1.0));
        assert_eq!(band.cheap_share(1), (0.0, 0.0), "no act and no opportunity cost ≤ 1 step");
    }

    #[test]
    fn a_small_in_process_session_reads_into_the_rates_its_episodes_hold() {
        let dir = std::env::temp_dir().join(format!("analysis-rescue-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/rescue-demo.toml");
        let mut m = worlds::Manifest::load(&path).expect("manifest");
        m.world.episodes = 12;
        let rec = dir.join("r.mcap");
        let cfg = local_engine::LocalConfig { manifest: m, recording: Some(rec.clone()), results_json: None };
        local_engine::run(&cfg, None, |_| {}).expect("session");
        let run = RunData::read(&rec).expect("a rescue recording");
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(run.episodes.len(), 12);
        assert!(run.gaps.is_empty(), "{:?}", run.gaps);
        let level = analyse(&run, 10);
        // Counted here from the last 10 episodes the recording holds.
        let tail = &run.episodes[2..];
        let seen = tail.iter().filter(|e| e.opportunity()).count() as f64;
        let helped = tail.iter().filter(|e| e.opportunity() && e.altruistic()).count() as f64;
        assert_eq!(level.late.episodes, 10);
        assert_eq!(level.late.per_opportunity(), (seen > 0.0).then(|| helped / seen));
        let cost = tail.iter().map(|e| f64::from(e.cost)).sum::<f64>() / 10.0;
        assert!((level.late_cost.0 - cost).abs() < 1e-9, "{} against {cost}", level.late_cost.0);
        // One block of 10: its altruistic episodes, and no spread.
        assert_eq!(level.altruism10, (tail.iter().filter(|e| e.altruistic()).count() as f64, 0.0));
        assert_eq!(level.kind, "scripted-helper");
    }
}
