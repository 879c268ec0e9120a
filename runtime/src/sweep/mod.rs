//! `env-server sweep`: many sessions of one base manifest, varied along
//! parameters and seeds, several at once, every recording, manifest and
//! result in one directory that `recorder report` reads.
//!
//! - [`plan`]: the generated manifests (one per run), validated up front;
//! - [`over_zenoh`]: each run is a launch — env-server, recorder and
//!   agents as processes (`--engine zenoh`);
//! - [`in_process`]: each run is one in-process session on a worker thread,
//!   `--jobs` at once (`--engine local`, the default for speed);
//! - [`twins`]: a local sweep re-runs a sample of its sessions over zenoh
//!   and diffs the two recordings; a mismatch fails the sweep;
//! - [`shard`]: a plan written without running it, run a shard at a time
//!   (on a cluster's nodes, by its scheduler), resumably, and merged.
//!
//! The directory holds `sweep.json` (the plan) and, at the end,
//! `sweep-done.json` ([`Done`]: wall time, engine, failures, and every twin
//! check with its outcome), which the results pages quote; both formats
//! are `recording::sweep_dir`'s.

pub mod in_process;
pub mod over_zenoh;
pub mod param;
pub mod plan;
pub mod shard;
pub mod twins;

pub use param::{parse_param, Param};
pub use plan::{plan, Run};
pub use recording::session_file::EngineKind as Engine;
pub use recording::sweep_dir::{Check, Done};

use crate::error::{Error, Result};
use serde::Serialize;
use std::future::Future;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct SweepConfig {
    pub base: PathBuf,
    pub params: Vec<Param>,
    /// Fixed settings applied to every run (not part of the run names);
    /// strings may name the run as varied values do.
    pub sets: Vec<(String, String)>,
    pub seeds: Vec<u64>,
    /// Sessions run at once.
    pub jobs: usize,
    pub out: PathBuf,
    /// Where the env-server, agent and recorder binaries are (the zenoh
    /// engine and the twins start them).
    pub bin_dir: PathBuf,
    pub engine: Engine,
    /// Local sweeps: how many sessions are re-run over zenoh and diffed.
    pub check: usize,
    /// Twins of only the first N task episodes of their session (`None`:
    /// the whole session), see [`twins`].
    pub check_episodes: Option<u32>,
}

#[derive(Debug, Serialize)]
struct Index<'a> {
    base: String,
    engine: Engine,
    params: Vec<(String, Vec<String>)>,
    seeds: &'a [u64],
    runs: &'a [Run],
}

/// Writes the plan, `sweep.json` (before any run starts).
pub fn write_index(cfg: &SweepConfig, runs: &[Run]) -> Result<()> {
    let index = Index {
        base: cfg.base.display().to_string(),
        engine: cfg.engine,
        params: cfg.params.iter().map(|p| (p.path.clone(), p.values.clone())).collect(),
        seeds: &cfg.seeds,
        runs,
    };
    // Plain data: serialising it cannot fail.
    let index_path = cfg.out.join(recording::sweep_dir::INDEX);
    std::fs::write(&index_path, serde_json::to_string_pretty(&index).unwrap_or_default())
        .map_err(Error::io("write", &index_path))
}

/// Runs every planned run with the configured engine; writes `sweep.json`
/// first and `sweep-done.json` at the end. `shutdown` stops the sweep:
/// running sessions are ended as interrupted, their recordings closed.
pub async fn run(cfg: &SweepConfig, runs: &[Run], shutdown: impl Future<Output = ()>) -> Result<Done> {
    write_index(cfg, runs)?;
    let done = execute(cfg, runs, shutdown).await?;
    let done_path = cfg.out.join(recording::sweep_dir::DONE);
    std::fs::write(&done_path, serde_json::to_string_pretty(&done).unwrap_or_default())
        .map_err(Error::io("write", &done_path))?;
    Ok(done)
}

/// Runs `runs` with the configured engine (a whole sweep's, or a shard's).
pub async fn execute(cfg: &SweepConfig, runs: &[Run], shutdown: impl Future<Output = ()>) -> Result<Done> {
    let done = match cfg.engine {
        Engine::Zenoh => over_zenoh::run(cfg, runs, shutdown).await?,
        Engine::Local => {
            let stop = Arc::new(AtomicBool::new(false));
            let (c, r, s) = (cfg.clone(), runs.to_vec(), stop.clone());
            let work = tokio::task::spawn_blocking(move || in_process::run(&c, &r, &s));
            tokio::pin!(work);
            tokio::pin!(shutdown);
            let joined = tokio::select! {
                j = &mut work => j,
                _ = &mut shutdown => {
                    stop.store(true, Ordering::Relaxed);
                    work.await
                }
            };
            let done = joined.map_err(|e| Error::Worker("the sweep's worker", e.to_string()))??;
            if stop.load(Ordering::Relaxed) {
                return Err(Error::Interrupted(format!(
                    "the sweep; finished sessions and their recordings are in {}",
                    cfg.out.display()
                )));
            }
            done
        }
    };
    Ok(done)
}
