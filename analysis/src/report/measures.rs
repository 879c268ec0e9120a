//! `recorder report measures`: any world's results page, from its own
//! description. Each session's headline measures ([`WorldDef::headlines`],
//! a world's scalars: cleanup's collective return, rescue's altruism, …)
//! averaged over its last `late` episodes; then, per cell of each sweep
//! (the values it gave its varied parameters), the mean ± sd over root
//! seeds; a table per sweep and a figure per measure against the first
//! varied parameter. A world needs no report of its own to have a page.

use super::mean_sd;
use super::page::{Figures, Inputs, Page};
use super::plot::{lines, Series};
use recorder::error::{Error, Result};
use recording::sweep_dir::PlannedRun;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use worlds::WorldDef;

/// One session, read: its world, seed, episodes, and its headline
/// measures' means over the last episodes.
#[derive(Debug, Clone)]
struct Session {
    def: &'static dyn WorldDef,
    seed: u64,
    episodes: usize,
    means: Vec<f64>,
    gaps: Vec<String>,
}

/// The mean of the finite values of the last `late` rows, per column.
fn late_means(rows: &[Vec<f64>], width: usize, late: usize) -> Vec<f64> {
    let tail = &rows[rows.len().saturating_sub(late)..];
    (0..width)
        .map(|i| {
            let xs: Vec<f64> = tail.iter().filter_map(|r| r.get(i).copied()).filter(|x| x.is_finite()).collect();
            if xs.is_empty() {
                f64::NAN
            } else {
                xs.iter().sum::<f64>() / xs.len() as f64
            }
        })
        .collect()
}

fn read(path: &Path, late: usize) -> Result<Session> {
    let (_, summary) = recorder::summary::read(path)?;
    let def = summary.def.ok_or_else(|| Error::NotASession {
        path: path.to_path_buf(),
        reason: format!("its world `{}` is none of this build's", summary.scenario.as_deref().unwrap_or("?")),
    })?;
    let rows: Vec<Vec<f64>> = summary.episodes.iter().filter_map(|m| def.headline(m)).collect();
    Ok(Session {
        def,
        seed: summary.seed.as_deref().and_then(|s| s.parse().ok()).unwrap_or(0),
        episodes: rows.len(),
        means: late_means(&rows, def.headlines().len(), late),
        gaps: summary.gaps.into_iter().chain(summary.mismatches).collect(),
    })
}

/// `value ± sd` with the digits a measure of this size needs.
fn pm(xs: &[f64]) -> String {
    let xs: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if xs.is_empty() {
        return "–".to_string();
    }
    let (m, sd) = mean_sd(&xs);
    let digits = if m.abs() >= 100.0 {
        1
    } else if m.abs() >= 1.0 {
        2
    } else {
        3
    };
    protocol::stats::pm(m, sd, digits)
}

/// A varied value as a table cell: an inline kind table shows its inside.
fn cell(v: &str) -> String {
    let v = v.trim();
    let inner = v.strip_prefix('{').and_then(|v| v.strip_suffix('}')).map_or(v, str::trim);
    inner.replace('|', "\\|")
}

/// The values a cell of a sweep gave its varied parameters, in plan order.
type Values = Vec<(String, String)>;

/// One sweep, read: its world, its varied parameters, and per cell the
/// sessions it ran (in plan order).
#[derive(Debug, Clone)]
struct SweepTable {
    name: String,
    def: &'static dyn WorldDef,
    params: Vec<String>,
    cells: Vec<(Values, Vec<Session>)>,
    /// Runs planned but not there, and each session's own gaps.
    gaps: Vec<String>,
}

impl SweepTable {
    fn sessions(&self) -> impl Iterator<Item = &Session> {
        self.cells.iter().flat_map(|(_, ss)| ss.iter())
    }

    /// Per cell, the mean ± sd over its sessions of measure `i`.
    fn column(&self, i: usize) -> Vec<String> {
        self.cells.iter().map(|(_, ss)| pm(&ss.iter().map(|s| s.means[i]).collect::<Vec<_>>())).collect()
    }
}

/// Reads one sweep directory into its table.
fn read_sweep(dir: &Path, late: usize) -> Result<Option<SweepTable>> {
    let planned = recording::sweep_dir::runs(dir)?;
    let runs: Vec<PlannedRun> = planned.iter().filter(|r| r.recording.exists()).cloned().collect();
    if runs.is_empty() {
        return Err(Error::Input(format!(
            "{}: none of the {} recordings its sweep.json plans is there",
            dir.display(),
            planned.len()
        )));
    }
    let mut gaps: Vec<String> = planned
        .iter()
        .filter(|r| !r.recording.exists())
        .map(|r| format!("{}: planned, but no recording", r.recording.display()))
        .collect();
    let paths: Vec<PathBuf> = runs.iter().map(|r| r.recording.clone()).collect();
    let sessions = super::read_all_as("measures", &paths, |p| read(p, late))?;
    let Some(def) = sessions.first().map(|s| s.def) else { return Ok(None) };
    if let Some(other) = sessions.iter().find(|s| s.def.name() != def.name()) {
        return Err(Error::Input(format!(
            "{}: a sweep of one world holds `{}` and `{}` sessions",
            dir.display(),
            def.name(),
            other.def.name()
        )));
    }
    let mut cells: Vec<(Values, Vec<Session>)> = Vec::new();
    for (run, s) in runs.iter().zip(sessions) {
        gaps.extend(s.gaps.iter().map(|g| format!("{}: {g}", run.recording.display())));
        match cells.iter_mut().find(|(v, _)| *v == run.values) {
            Some((_, ss)) => ss.push(s),
            None => cells.push((run.values.clone(), vec![s])),
        }
    }
    let params = cells.first().map(|(v, _)| v.iter().map(|(p, _)| p.clone()).collect()).unwrap_or_default();
    let name = dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
    Ok(Some(SweepTable { name, def, params, cells, gaps }))
}

/// Writes the page from `dirs` (sweep directories); returns its path.
pub fn report(dirs: &[PathBuf], late: usize, page: &Page) -> Result<PathBuf> {
    if dirs.is_empty() {
        return Err(Error::Input("no sweeps: give --sweep DIR".to_string()));
    }
    let mut tables = Vec::new();
    for dir in dirs {
        tables.extend(read_sweep(dir, late)?);
    }
    let figures = page.figures()?;
    let mut body = String::new();
    for t in &tables {
        render_table(&mut body, t);
        render_figures(&mut body, t, &figures)?;
    }
    let mut worlds: Vec<&'static dyn WorldDef> = Vec::new();
    for t in &tables {
        if !worlds.iter().any(|w| w.name() == t.def.name()) {
            worlds.push(t.def);
        }
    }
    let sessions: Vec<&Session> = tables.iter().flat_map(|t| t.sessions()).collect();
    let names: Vec<&str> = worlds.iter().map(|w| w.name()).collect();
    let inputs = Inputs {
        count: sessions.len(),
        unit: "sessions",
        seeds: sessions.iter().map(|s| s.seed).collect(),
        detail: format!("up to {} task episodes each", sessions.iter().map(|s| s.episodes).max().unwrap_or(0)),
        gaps: tables.iter().flat_map(|t| t.gaps.iter().cloned()).collect(),
    };
    let what = format!(
        "The worlds: {}. Each session's mean over its last {late} episodes, then the mean ± sd over root seeds \
         (population sd). The measures are the world's own (`agent worlds`; their definitions below).",
        names.join(", ")
    );
    let mut md = page.preamble("measures", &inputs, &what);
    for w in &worlds {
        let _ = writeln!(md, "The measures of `{}`:\n", w.name());
        for (name, about) in w.headlines() {
            let _ = writeln!(md, "- **{name}**: {about}");
        }
        md.push('\n');
    }
    md.push_str(&body);
    page.write(md)
}

/// The sweep's table: a row per cell, its varied values, seeds and each
/// measure's mean ± sd.
fn render_table(body: &mut String, t: &SweepTable) {
    let heads = t.def.headlines();
    let _ = writeln!(body, "## `{}` ({})\n", t.name, t.def.name());
    let mut head = String::from("|");
    let mut rule = String::from("|");
    for p in &t.params {
        let _ = write!(head, " `{p}` |");
        rule.push_str("---|");
    }
    head.push_str(" seeds |");
    rule.push_str("---|");
    for (name, _) in heads {
        let _ = write!(head, " {name} |");
        rule.push_str("---|");
    }
    let _ = writeln!(body, "{head}\n{rule}");
    let columns: Vec<Vec<String>> = (0..heads.len()).map(|i| t.column(i)).collect();
    for (c, (values, ss)) in t.cells.iter().enumerate() {
        let mut row = String::from("|");
        for (_, v) in values {
            let _ = write!(row, " {} |", cell(v));
        }
        let seeds: Vec<String> = ss.iter().map(|s| s.seed.to_string()).collect();
        let _ = write!(row, " {} |", seeds.join(", "));
        for col in &columns {
            let _ = write!(row, " {} |", col[c]);
        }
        let _ = writeln!(body, "{row}");
    }
    body.push('\n');
}

/// A figure per measure against the first varied parameter when its values
/// are numbers (a sweep of kinds is read from its table), one line per
/// combination of the others; a measure that is the same in every cell
/// (none feigned among honest players) is left out.
fn render_figures(body: &mut String, t: &SweepTable, figs: &Figures) -> Result<()> {
    let numeric = t.cells.iter().all(|(v, _)| v[0].1.trim().parse::<f64>().is_ok());
    let Some(first) = t.params.first().filter(|_| numeric) else { return Ok(()) };
    for (i, (name, about)) in t.def.headlines().iter().enumerate() {
        let mut lines_by_rest: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for (values, ss) in &t.cells {
            let x: f64 = values[0].1.trim().parse().unwrap_or(f64::NAN);
            let xs: Vec<f64> = ss.iter().map(|s| s.means[i]).filter(|x| x.is_finite()).collect();
            if xs.is_empty() || !x.is_finite() {
                continue;
            }
            let rest: Vec<String> = values[1..].iter().map(|(p, v)| format!("{p} = {}", cell(v))).collect();
            lines_by_rest.entry(rest.join(", ")).or_default().push((x, mean_sd(&xs).0));
        }
        let ys: Vec<f64> = lines_by_rest.values().flatten().map(|(_, y)| *y).collect();
        if ys.iter().all(|y| *y == ys[0]) {
            continue;
        }
        let series: Vec<Series> = lines_by_rest
            .into_iter()
            .map(|(name, points)| Series {
                name: if name.is_empty() { "mean".into() } else { name },
                points,
                markers: true,
            })
            .collect();
        let file = format!("{}-{name}.svg", t.name);
        lines(&figs.path(&file), about, first, name, &series, None)?;
        let _ = writeln!(body, "![{name}: {about}]({})\n", figs.link(&file));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn late_means_skip_what_is_undefined() {
        let rows = vec![vec![1.0, f64::NAN], vec![3.0, 4.0], vec![5.0, f64::NAN]];
        assert_eq!(late_means(&rows, 2, 2), vec![4.0, 4.0]);
        assert!(late_means(&rows[..1], 2, 5)[1].is_nan());
        assert_eq!(late_means(&rows, 2, 100), vec![3.0, 4.0]);
    }

    #[test]
    fn cells_and_numbers_read_as_a_person_would() {
        assert_eq!(cell("{ kind = \"dqn\" }"), "kind = \"dqn\"");
        assert_eq!(cell("0.25"), "0.25");
        assert_eq!(pm(&[1.0, 3.0]), "2.00 ± 1.00");
        assert_eq!(pm(&[f64::NAN]), "–");
        assert_eq!(pm(&[0.25, 0.25]), "0.250", "no spread, no ±");
    }
}
