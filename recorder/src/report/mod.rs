//! `recorder report`: the paper's tables and figures, computed from
//! recordings alone and drawn by our own code (SVG).
//!
//! - [`run`]: one recording read into what the reports need (episodes,
//!   brain telemetry by episode, the agents' kinds);
//! - [`plot`]: the few chart shapes we draw;
//! - [`rescue`]: the rescue results (model-spec §6: Fig. 5, 9, 10, 11);
//! - [`deception`]: the deception table (model-spec §5.2);
//! - [`snowdrift`]: the snowdrift tables (model-spec §5.3).
//! - [`baselines`]: the RL baselines beside the spiking brain (Fig. 12b).

pub mod baselines;
pub mod deception;
pub mod plot;
pub mod rescue;
pub mod run;
pub mod snowdrift;

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The recordings of a sweep, from its `sweep.json`, in run order.
pub fn sweep_recordings(dir: &Path) -> Result<Vec<PathBuf>> {
    let index = dir.join("sweep.json");
    let text = std::fs::read_to_string(&index).with_context(|| format!("cannot read {}", index.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", index.display()))?;
    let runs = v["runs"].as_array().with_context(|| format!("{}: no runs", index.display()))?;
    Ok(runs.iter().filter_map(|r| r["recording"].as_str().map(PathBuf::from)).filter(|p| p.exists()).collect())
}

/// Mean and (population) standard deviation.
pub fn mean_sd(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    (m, v.sqrt())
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
