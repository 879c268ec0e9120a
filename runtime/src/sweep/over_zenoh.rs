//! `--engine zenoh`: every run is `env-server launch` of its manifest (the
//! env-server, a recorder and one agent per slot as processes over zenoh),
//! `jobs` launches at once, each logging to `logs/<run>.log`.

use super::{Done, Engine, Run, SweepConfig};
use crate::error::{Error, Result};
use progress::Progress;
use std::collections::VecDeque;
use std::future::Future;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use tokio::process::Child;

/// The launch of one session over zenoh, its output to `log`.
pub fn launch_command(
    bin_dir: &Path,
    manifest: &Path,
    recording: &Path,
    results: &Path,
    log: &Path,
) -> Result<std::process::Command> {
    let log_file = std::fs::File::create(log).map_err(Error::io("create", log))?;
    let mut c = std::process::Command::new(bin_dir.join("env-server"));
    c.arg("launch")
        .arg(manifest)
        .arg("--out")
        .arg(recording)
        .arg("--results-json")
        .arg(results)
        .stdin(Stdio::null())
        .stdout(log_file.try_clone().map_err(Error::io("reopen", log))?)
        .stderr(log_file);
    Ok(c)
}

struct Running {
    run: usize,
    child: Child,
    started: Instant,
}

/// Runs every planned run, `jobs` at a time.
pub async fn run(cfg: &SweepConfig, runs: &[Run], shutdown: impl Future<Output = ()>) -> Result<Done> {
    let started = Instant::now();
    let mut queue: VecDeque<usize> = (0..runs.len()).collect();
    let mut running: Vec<Running> = Vec::new();
    let mut failed = Vec::new();
    let mut done = 0;
    let progress = Progress::new("sweep", runs.len() as u64, "runs");
    tokio::pin!(shutdown);
    loop {
        while running.len() < cfg.jobs.max(1) {
            let Some(i) = queue.pop_front() else { break };
            let r = &runs[i];
            let cmd = launch_command(&cfg.bin_dir, &r.manifest, &r.recording, &r.results, &r.log)?;
            let child = tokio::process::Command::from(cmd).kill_on_drop(true).spawn().map_err(|e| Error::Run {
                run: r.name.clone(),
                source: Box::new(Error::io("start", &r.manifest)(e)),
            })?;
            running.push(Running { run: i, child, started: Instant::now() });
        }
        if running.is_empty() {
            break;
        }
        tokio::select! {
            _ = &mut shutdown => {
                for r in &running {
                    if let Some(pid) = r.child.id() {
                        // Our own child launcher, which stops its population in order.
                        crate::launch::sigterm(pid);
                    }
                }
                for r in &mut running {
                    let _ = tokio::time::timeout(Duration::from_secs(30), r.child.wait()).await;
                }
                progress.finish();
                return Err(Error::Interrupted(format!("the sweep, after {done} of {} runs", runs.len())));
            }
            _ = tokio::time::sleep(Duration::from_millis(50)) => {}
        }
        let mut k = 0;
        while k < running.len() {
            let exited = running[k].child.try_wait().map_err(|e| Error::Run {
                run: runs[running[k].run].name.clone(),
                source: Box::new(Error::Worker("waiting for the launcher", e.to_string())),
            })?;
            if let Some(status) = exited {
                let r = running.swap_remove(k);
                done += 1;
                progress.inc(1);
                let name = &runs[r.run].name;
                let secs = r.started.elapsed().as_secs_f64();
                if status.success() {
                    progress.println(format!("sweep: {done}/{} {name} done in {secs:.1} s", runs.len()));
                } else {
                    progress.println(format!(
                        "sweep: {done}/{} {name} FAILED ({status}); see {}",
                        runs.len(),
                        runs[r.run].log.display()
                    ));
                    failed.push(name.clone());
                }
            } else {
                k += 1;
            }
        }
    }
    progress.finish();
    let secs = started.elapsed().as_secs_f64();
    tracing::info!(
        event = "sweep_done",
        runs = runs.len(),
        failed = failed.len(),
        "sweep: {} runs over zenoh in {secs:.1} s ({} failed); recordings and sweep.json in {}",
        runs.len(),
        failed.len(),
        cfg.out.display()
    );
    Ok(Done {
        seconds: secs,
        runs: runs.len(),
        jobs: cfg.jobs,
        engine: Engine::Zenoh,
        failed,
        checked: Vec::new(),
        shards: 0,
    })
}
