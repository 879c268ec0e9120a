//! `recorder report`: the paper's tables and figures, computed from
//! recordings alone and drawn by our own code (SVG).
//!
//! - [`run`]: one recording read into what the reports need (episodes,
//!   brain telemetry by episode, the agents' kinds);
//! - [`plot`]: the few chart shapes we draw;
//! - [`rescue`]: the rescue results (model-spec §6: Fig. 5, 9, 10, 11);
//! - [`deception`]: the deception table (model-spec §5.2);
//! - [`deception_learning`]: a learning liar against the defences, any world;
//! - [`snowdrift`]: the snowdrift tables (model-spec §5.3).
//! - [`baselines`]: the RL baselines beside the spiking brain (Fig. 12b);
//! - [`mechanisms`]: the snowdrift model's variants, each beside the paper;
//! - [`resonance`]: the robot experiment simulated (model-spec §5.4);
//! - [`measures`]: any world's page from its own headline measures, by the
//!   sweeps' varied values (a new world's page needs no report of its own).

pub mod baselines;
pub mod deception;
pub mod deception_learning;
pub mod measures;
pub mod mechanisms;
pub mod page;
pub mod plot;
pub mod rescue;
pub mod resonance;
pub mod run;
pub mod snowdrift;

use recorder::error::{Error, Result};
use recording::sweep_dir::Done;

/// The R-STDP trace's per-step decay for a brain without one of its own
/// (`decision.step_decay`'s default).
pub const CREDIT_DECAY: f64 = 0.9;
/// Steps the credit is summed over (0.9^10 ≈ 0.35).
pub const CREDIT_STEPS: usize = 10;

/// The per-step decay λ a brain's R-STDP trace credits an act's DA with:
/// its own `decision.step_decay`, so a variant of λ is measured through its
/// own trace, not the default's; [`CREDIT_DECAY`] for a kind without one.
/// Read through its shortest decimal form, so the 0.9 a manifest says is
/// 0.9 here, not the f32's 0.89999998.
pub fn credit_decay(spec: Option<&protocol::AgentSpec>) -> f64 {
    use protocol::AgentSpec;
    match spec {
        Some(AgentSpec::Empathic { snn, .. }) | Some(AgentSpec::Baseline { snn }) => {
            snn.decision.step_decay.to_string().parse().unwrap_or(CREDIT_DECAY)
        }
        _ => CREDIT_DECAY,
    }
}

/// The DA the R-STDP trace credits to the act just before `das` (the DA of
/// the steps from the act on, in order): each step's DA weighted by
/// λ^k (`decay` = λ), over at most [`CREDIT_STEPS`] steps.
pub fn credited(decay: f64, das: impl IntoIterator<Item = f64>) -> f64 {
    das.into_iter().take(CREDIT_STEPS).enumerate().map(|(k, da)| decay.powi(k as i32) * da).sum()
}

/// How a page names the λ its credits used: the one value every run had,
/// or each brain's own.
pub fn decay_text(decays: impl IntoIterator<Item = f64>) -> String {
    let mut all: Vec<f64> = decays.into_iter().collect();
    all.sort_by(f64::total_cmp);
    all.dedup();
    match all.as_slice() {
        [] => format!("λ = {CREDIT_DECAY}"),
        [one] => format!("λ = {one}"),
        many => format!(
            "λ = each brain's own `decision.step_decay` ({})",
            many.iter().map(f64::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}
use std::path::{Path, PathBuf};

/// The recordings of a sweep, from its `sweep.json`, in run order.
pub fn sweep_recordings(dir: &Path) -> Result<Vec<PathBuf>> {
    Ok(recording::sweep_dir::recordings(dir)?)
}

/// Each sweep a report read, with how it went (`None`: unfinished, or no
/// `sweep-done.json`).
pub type Sweeps = Vec<(String, Option<Done>)>;

/// Reads how each sweep directory went.
pub fn sweeps(dirs: &[PathBuf]) -> Sweeps {
    dirs.iter().map(|d| (d.display().to_string(), Done::read(d))).collect()
}

/// A results page's list of its sweeps: wall time, engine, and the twins
/// checked over zenoh with their outcome.
pub fn sweep_lines(sweeps: &Sweeps) -> String {
    let mut s = String::new();
    for (dir, done) in sweeps {
        match done {
            Some(d) => s.push_str(&format!(
                "- sweep `{dir}`: {}
",
                d.describe()
            )),
            None => s.push_str(&format!(
                "- sweep `{dir}`: unfinished (no {})
",
                recording::sweep_dir::DONE
            )),
        }
    }
    s
}

/// Reads every recording with `read`, on every core, in order, with a
/// progress bar (ETA) over the files: a report of a whole reproduction
/// reads hundreds of recordings.
pub fn read_all<T: Send>(recordings: &[PathBuf], read: impl Fn(&Path) -> Result<T> + Sync) -> Result<Vec<T>> {
    read_all_as("report", recordings, read)
}

/// [`read_all`], its progress labelled `label`.
pub fn read_all_as<T: Send>(
    label: &str,
    recordings: &[PathBuf],
    read: impl Fn(&Path) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let progress = progress::Progress::new(label, recordings.len() as u64, "recordings");
    let next = std::sync::atomic::AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()).min(recordings.len().max(1));
    let mut slots: Vec<Option<Result<T>>> = (0..recordings.len()).map(|_| None).collect();
    let done: Vec<Vec<(usize, Result<T>)>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(p) = recordings.get(i) else { break };
                        mine.push((i, read(p)));
                        progress.inc(1);
                    }
                    mine
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap_or_default()).collect()
    });
    progress.finish();
    for (i, r) in done.into_iter().flatten() {
        slots[i] = Some(r);
    }
    slots
        .into_iter()
        .zip(recordings)
        .map(|(r, p)| r.unwrap_or_else(|| Err(Error::Input(format!("{} was not read", p.display())))))
        .collect()
}

/// Writes a results page: `md`, then the notes file if there is one, to
/// `<out>/<name>.md`; returns its path.
pub fn write_page(mut md: String, out: &Path, name: &str, notes: Option<&Path>) -> Result<PathBuf> {
    if let Some(notes) = notes {
        md.push_str(&std::fs::read_to_string(notes).map_err(Error::io("read", notes))?);
    }
    let path = out.join(format!("{name}.md"));
    std::fs::write(&path, md).map_err(Error::io("write", &path))?;
    Ok(path)
}

/// Mean and (population) standard deviation ([`protocol::stats`]); a
/// report shows `–` (NaN) where there is no data.
pub fn mean_sd(xs: &[f64]) -> (f64, f64) {
    protocol::stats::mean_sd(xs.iter().copied()).unwrap_or((f64::NAN, f64::NAN))
}

/// Pearson's correlation coefficient (`NaN` when undefined).
pub fn pearson(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len().min(ys.len());
    if n < 2 {
        return f64::NAN;
    }
    let (mx, _) = mean_sd(&xs[..n]);
    let (my, _) = mean_sd(&ys[..n]);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (dx, dy) = (xs[i] - mx, ys[i] - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    sxy / (sxx * syy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_by_hand() {
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((sd - 1.118034).abs() < 1e-6);
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
        assert!((pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert!(pearson(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
    }
}

#[cfg(test)]
mod credit_tests {
    #[test]
    fn credit_weights_each_later_step_by_lambda_and_stops_after_ten() {
        // 10 + 0.9·10 + 0.81·10 = 27.1 for three steps of DA 10.
        assert!((super::credited(0.9, [10.0, 10.0, 10.0]) - 27.1).abs() < 1e-12);
        // The eleventh step and later are not credited.
        let ones = super::credited(0.9, std::iter::repeat_n(1.0, 50));
        assert!((ones - (1.0 - 0.9f64.powi(10)) / 0.1).abs() < 1e-12, "{ones}");
        // Another λ weighs by its own powers: 10 + 0.5·10 + 0.25·10.
        assert!((super::credited(0.5, [10.0, 10.0, 10.0]) - 17.5).abs() < 1e-12);
    }

    #[test]
    fn a_spiking_brain_is_credited_with_its_own_lambda() {
        use params::brain_config::SnnConfig;
        use protocol::AgentSpec;
        let mut snn = SnnConfig::default();
        let default = AgentSpec::Baseline { snn: snn.clone() };
        assert_eq!(super::credit_decay(Some(&default)), 0.9, "the f32 0.9 reads as 0.9");
        snn.decision.step_decay = 0.7;
        let empathic = AgentSpec::Empathic { empathy: 0.5, defence: false, trust: false, snn };
        assert_eq!(super::credit_decay(Some(&empathic)), 0.7);
        assert_eq!(super::credit_decay(Some(&AgentSpec::Random {})), super::CREDIT_DECAY, "a kind without a trace");
        assert_eq!(super::credit_decay(None), super::CREDIT_DECAY);
    }

    #[test]
    fn a_page_names_one_lambda_or_each_brains_own() {
        assert_eq!(super::decay_text([0.9, 0.9]), "λ = 0.9");
        assert_eq!(super::decay_text([]), "λ = 0.9");
        assert_eq!(super::decay_text([0.9, 0.7, 0.9]), "λ = each brain's own `decision.step_decay` (0.7, 0.9)");
    }
}
