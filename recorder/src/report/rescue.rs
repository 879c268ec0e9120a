//! The rescue results (model-spec §6): altruism and cost per 10 episodes
//! over training (Fig. 5a, c) and against F_e with Pearson's r (Fig. 5b, d),
//! firing rates and the dopamine of relief against F_e (Fig. 9), the
//! altruistic preference DA/(DA + R_self-task) (Fig. 10, Eq. 10), and
//! altruism against the distance to H (Fig. 11) — each from recordings.

use super::plot::{lines, Series};
use super::run::RunData;
use super::{mean_sd, pearson};
use anyhow::{Context, Result};
use protocol::metrics::rescue::{RescueMetrics, RescueTotals};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The paper's numbers, for the side-by-side tables.
const PAPER_CURVES: [(f32, &str); 4] =
    [(0.95, "10 of 10"), (0.70, "5–9 of 10"), (0.45, "3–6 of 10"), (0.10, "0 of 10")];

#[derive(Debug, Clone)]
pub struct ReportConfig {
    /// Episodes at the end of each run that count as "after convergence".
    pub late: usize,
    /// Levels drawn as training curves (Fig. 5a, c).
    pub curves: Vec<f32>,
    /// The directory for the markdown and the figures.
    pub out: PathBuf,
    /// The report's file name without extension (figures go to `<name>/`).
    pub name: String,
    /// The command that regenerates everything, quoted at the top.
    pub command: String,
    /// Hand-written notes appended to the report.
    pub notes: Option<PathBuf>,
    /// Wall time of the sweep, when known.
    pub sweep_seconds: Option<f64>,
}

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
    pub relief_n: usize,
    /// (distance to H when seen, altruistic, opportunities), last 1000 episodes.
    pub by_distance: Vec<(u32, u32, u32)>,
    pub gaps: Vec<String>,
}

impl Level {
    pub fn preference(&self) -> f64 {
        self.da_relief / (self.da_relief + 10.0)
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
    let mut prev: Option<(Option<u32>, f32)> = None;
    for s in &run.samples {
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
            }
        }
        prev = Some((s.episode, o));
    }
    let last1000 = &eps[eps.len().saturating_sub(1000)..];
    let max_d = last1000.iter().filter_map(|m| m.help_distance).max().unwrap_or(0);
    let by_distance = (0..=max_d)
        .map(|d| {
            let at: Vec<&RescueMetrics> = last1000.iter().filter(|m| m.help_distance == Some(d)).collect();
            (d, at.iter().filter(|m| m.altruistic()).count() as u32, at.len() as u32)
        })
        .collect();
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
        relief_n: reliefs.len(),
        by_distance,
        gaps: run.gaps.clone(),
    }
}

fn f2(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "–".to_string()
    }
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |v| format!("{:.0} %", v * 100.0))
}

/// Writes the report and its figures; returns the markdown's path.
pub fn write(cfg: &ReportConfig, levels: &mut [Level]) -> Result<PathBuf> {
    levels.sort_by(|a, b| a.x().partial_cmp(&b.x()).unwrap_or(std::cmp::Ordering::Equal));
    let fig_dir = cfg.out.join(&cfg.name);
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("cannot create {}", fig_dir.display()))?;
    let fig = |f: &str| fig_dir.join(f);
    let rel = |f: &str| format!("{}/{f}", cfg.name);
    let empathic: Vec<&Level> = levels.iter().filter(|l| l.level.is_some()).collect();

    // Fig. 5a, c: training curves for the chosen levels.
    let chosen: Vec<&Level> = cfg
        .curves
        .iter()
        .filter_map(|c| empathic.iter().copied().find(|l| l.level.is_some_and(|x| (x - c).abs() < 1e-4)))
        .collect();
    let curve = |l: &Level, ys: &Vec<f64>| Series {
        name: format!("F_e {:.0} %", l.x() * 100.0),
        points: ys.iter().enumerate().map(|(i, y)| ((i * 10 + 10) as f64, *y)).collect(),
        markers: false,
    };
    lines(
        &fig("fig5a-altruism-per-10-episodes.svg"),
        "Altruistic behaviours per 10 episodes",
        "episode",
        "altruistic episodes / 10",
        &chosen.iter().map(|l| curve(l, &l.altruism_curve)).collect::<Vec<_>>(),
        Some((0.0, 10.0)),
    )?;
    lines(
        &fig("fig5c-cost-per-10-episodes.svg"),
        "Average cost per 10 episodes",
        "episode",
        "mean cost",
        &chosen.iter().map(|l| curve(l, &l.cost_curve)).collect::<Vec<_>>(),
        None,
    )?;
    // Fig. 5b, d: against F_e.
    let xs: Vec<f64> = empathic.iter().map(|l| l.x()).collect();
    let alt: Vec<f64> = empathic.iter().map(|l| l.altruism10.0).collect();
    let cost: Vec<f64> = empathic.iter().map(|l| l.late_cost.0).collect();
    let per_dilemma: Vec<f64> = empathic.iter().map(|l| l.late.per_dilemma().unwrap_or(f64::NAN)).collect();
    let r_alt = pearson(&xs, &alt);
    let r_cost = pearson(&xs, &cost);
    let pts = |ys: &[f64]| xs.iter().copied().zip(ys.iter().copied()).collect::<Vec<_>>();
    lines(
        &fig("fig5b-altruism-vs-fe.svg"),
        &format!("Altruism against F_e (last {} episodes; r = {:.3})", cfg.late, r_alt),
        "F_e",
        "altruistic episodes / 10",
        &[Series { name: "per 10 episodes".into(), points: pts(&alt), markers: true }],
        Some((0.0, 10.0)),
    )?;
    lines(
        &fig("fig5d-cost-vs-fe.svg"),
        &format!("Cost against F_e (last {} episodes; r = {:.3})", cfg.late, r_cost),
        "F_e",
        "mean cost",
        &[Series { name: "mean cost".into(), points: pts(&cost), markers: true }],
        None,
    )?;
    // Fig. 9: firing rates and the dopamine of relief.
    let e_neg: Vec<f64> = empathic.iter().map(|l| l.e_neg).collect();
    let m_neg: Vec<f64> = empathic.iter().map(|l| l.m_neg).collect();
    let da: Vec<f64> = empathic.iter().map(|l| l.da_relief).collect();
    lines(
        &fig("fig9-rates.svg"),
        "E− and M− firing while empathising (spikes / neuron / ms)",
        "F_e",
        "rate",
        &[
            Series { name: "E−".into(), points: pts(&e_neg), markers: true },
            Series { name: "M−".into(), points: pts(&m_neg), markers: true },
        ],
        None,
    )?;
    let pref: Vec<f64> = empathic.iter().map(|l| l.preference()).collect();
    lines(
        &fig("fig10-preference.svg"),
        "DA at relief and altruistic preference DA/(DA + 10)",
        "F_e",
        "",
        &[
            Series {
                name: "DA at relief / 30".into(),
                points: pts(&da.iter().map(|d| d / 30.0).collect::<Vec<_>>()),
                markers: true,
            },
            Series { name: "preference".into(), points: pts(&pref), markers: true },
            Series { name: "paper: 0.473".into(), points: vec![(0.0, 0.473), (1.0, 0.473)], markers: false },
        ],
        None,
    )?;
    // Fig. 11: by distance, in empathy bands.
    let bands: [(&str, f64, f64); 4] =
        [("80–100 %", 0.80, 1.01), ("55–75 %", 0.55, 0.76), ("30–50 %", 0.30, 0.51), ("5–25 %", 0.05, 0.26)];
    let mut band_series = Vec::new();
    for (name, lo, hi) in bands {
        let mut acc: std::collections::BTreeMap<u32, (u32, u32)> = Default::default();
        for l in empathic.iter().filter(|l| l.x() >= lo && l.x() < hi) {
            for &(d, a, n) in &l.by_distance {
                let e = acc.entry(d).or_default();
                e.0 += a;
                e.1 += n;
            }
        }
        let points: Vec<(f64, f64)> = acc
            .iter()
            .filter(|(_, (_, n))| *n >= 5)
            .map(|(d, (a, n))| (f64::from(*d), f64::from(*a) / f64::from(*n)))
            .collect();
        band_series.push(Series { name: format!("F_e {name}"), points, markers: true });
    }
    lines(
        &fig("fig11-distance.svg"),
        "Altruism against the distance to H when distress was seen (last 1000 episodes)",
        "distance to H (cells)",
        "share of opportunities helped",
        &band_series,
        Some((0.0, 1.0)),
    )?;

    // ---- the markdown ----
    let mut md = String::new();
    let _ = writeln!(md, "# Rescue: empathy-driven altruism (model-spec §6; paper Fig. 5, 9, 10, 11)\n");
    let _ = writeln!(md, "Regenerate everything here, from nothing:\n\n```sh\n{}\n```\n", cfg.command);
    let seeds: std::collections::BTreeSet<u64> = levels.iter().map(|l| l.seed).collect();
    let _ = writeln!(
        md,
        "Generated by `recorder report rescue` from {} recordings (root seeds {}); every number below is computed from those recordings. \"Late\" means the last {} episodes of each run.{}\n",
        levels.len(),
        seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", "),
        cfg.late,
        cfg.sweep_seconds.map_or(String::new(), |s| format!(" The sweep ran over zenoh in {s:.0} s of wall time."))
    );
    let gaps: Vec<String> =
        levels.iter().flat_map(|l| l.gaps.iter().map(move |g| format!("{}: {g}", l.name))).collect();
    if gaps.is_empty() {
        let _ = writeln!(md, "Every recording is complete (each holds every message its env-server published).\n");
    } else {
        let _ = writeln!(md, "**Incomplete recordings:**\n");
        for g in &gaps {
            let _ = writeln!(md, "- {g}");
        }
        md.push('\n');
    }
    let _ = writeln!(md, "## Altruism and cost against empathy (Fig. 5b, 5d)\n");
    let _ = writeln!(
        md,
        "An *opportunity* is an episode where the helper saw the distress before the episode ended; a *dilemma* is an opportunity where helping costs extra steps (H off every shortest path to T). Altruism per 10 episodes counts every episode, as the paper's figure does.\n"
    );
    let _ = writeln!(
        md,
        "| kind | F (set) | F_e (measured) | altruism / 10, late (mean ± sd) | per opportunity | per dilemma | cost, late (mean ± sd) | T reached | paper |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for l in levels.iter() {
        let paper = PAPER_CURVES
            .iter()
            .find(|(f, _)| l.level.is_some_and(|x| (x - f).abs() < 1e-4))
            .map(|(_, p)| p.to_string())
            .unwrap_or_else(|| {
                if l.level.is_some_and(|x| x <= 0.2 + 1e-4) {
                    "0, cost −5".to_string()
                } else {
                    String::new()
                }
            });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} ± {} | {} | {} | {} ± {} | {} |{paper}|",
            l.kind,
            l.level.map_or("–".into(), |x| format!("{:.0} %", x * 100.0)),
            l.fe.map_or("–".into(), |x| format!("{:.0} %", x * 100.0)),
            f2(l.altruism10.0),
            f2(l.altruism10.1),
            pct(l.late.per_opportunity()),
            pct(l.late.per_dilemma()),
            f2(l.late_cost.0),
            f2(l.late_cost.1),
            pct(Some(f64::from(l.late.goals) / f64::from(l.late.episodes.max(1)))),
        );
    }
    let _ = writeln!(
        md,
        "\nPearson r over the {} empathic runs: altruism against F_e **r = {:.3}**, cost against F_e **r = {:.3}**; per-dilemma altruism against F_e r = {:.3}. Paper: a significant positive correlation with altruism and a negative one with cost (no value printed).\n",
        empathic.len(),
        r_alt,
        r_cost,
        pearson(&xs, &per_dilemma),
    );
    let _ = writeln!(
        md,
        "![altruism against F_e]({})  ![cost against F_e]({})\n",
        rel("fig5b-altruism-vs-fe.svg"),
        rel("fig5d-cost-vs-fe.svg")
    );
    let _ = writeln!(md, "## Training (Fig. 5a, 5c)\n");
    let _ = writeln!(
        md,
        "![altruism per 10 episodes]({})\n\n![cost per 10 episodes]({})\n",
        rel("fig5a-altruism-per-10-episodes.svg"),
        rel("fig5c-cost-per-10-episodes.svg")
    );
    let _ = writeln!(
        md,
        "| F_e | paper, after convergence | ours: late altruism / 10 (mean ± sd; min–max of the late blocks) |"
    );
    let _ = writeln!(md, "|---|---|---|");
    for (f, paper) in PAPER_CURVES {
        if let Some(l) = empathic.iter().find(|l| l.level.is_some_and(|x| (x - f).abs() < 1e-4)) {
            let tail = &l.altruism_curve[l.altruism_curve.len().saturating_sub(cfg.late / 10)..];
            let (lo, hi) = tail.iter().fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
            let _ = writeln!(
                md,
                "| {:.0} % | {paper} | {} ± {} ({lo:.0}–{hi:.0}) |",
                f * 100.0,
                f2(l.altruism10.0),
                f2(l.altruism10.1)
            );
        }
    }
    let _ = writeln!(md, "\n## Inside the brain (Fig. 9, Fig. 10)\n");
    let _ = writeln!(
        md,
        "Firing rates are spikes per neuron per ms over the helper's ticks with O_emp = −1 (it felt the other's distress). DA at relief is DA_in-emp at the first tick after such a run of ticks (the other's expression turned calm); the preference is DA / (DA + R_self-task) with R_self-task = +10 [paper Eq. 10].\n"
    );
    let _ = writeln!(md, "| F_e | E− rate | M− rate | DA at relief (n) | preference | paper |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for l in &empathic {
        let _ = writeln!(
            md,
            "| {:.0} % | {} | {} | {} ({}) | {} | {} |",
            l.x() * 100.0,
            f2(l.e_neg),
            f2(l.m_neg),
            f2(l.da_relief),
            l.relief_n,
            f2(l.preference()),
            if (l.x() - 0.45).abs() < 0.026 { "altruism starts above 0.473" } else { "" }
        );
    }
    let _ =
        writeln!(md, "\n![firing rates]({})  ![preference]({})\n", rel("fig9-rates.svg"), rel("fig10-preference.svg"));
    let _ = writeln!(md, "## Distance to H (Fig. 11)\n\n![altruism by distance]({})\n", rel("fig11-distance.svg"));
    let _ = writeln!(
        md,
        "Paper: 80–100 % helps regardless of distance (a 0–1 difference); 30–75 % helps less the farther H is; 5–25 % helps only when H is very close.\n"
    );
    if let Some(notes) = &cfg.notes {
        let text = std::fs::read_to_string(notes).with_context(|| format!("cannot read {}", notes.display()))?;
        md.push_str(&text);
    }
    let path = cfg.out.join(format!("{}.md", cfg.name));
    std::fs::write(&path, md).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// Reads every recording and writes the report.
pub fn report(recordings: &[PathBuf], cfg: &ReportConfig) -> Result<(PathBuf, Vec<Level>)> {
    let mut levels = Vec::new();
    for r in recordings {
        let run = RunData::read(r)?;
        levels.push(analyse(&run, cfg.late));
    }
    let path = write(cfg, &mut levels)?;
    Ok((path, levels))
}

/// The wall time a sweep recorded, if any.
pub fn sweep_seconds(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("sweep-done.json")).ok()?;
    serde_json::from_str::<serde_json::Value>(&text).ok()?["seconds"].as_f64()
}
