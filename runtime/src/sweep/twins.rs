//! The proof a local sweep carries: a sample of its sessions is re-run over
//! zenoh — the same manifest file, the env-server, a recorder and one agent
//! per slot as processes — and each twin's recording is diffed with the
//! in-process one (`recording::diff`, what `recorder diff` runs). Brains
//! both runs saved must be byte-identical too. A mismatch fails the sweep.
//!
//! Both runs of a session write the slot's `save_brain` path; the twin's
//! run moves the local file aside first and puts it back after, keeping the
//! twin's copy beside it (`<path>.zenoh`) only when the two differ.
//!
//! With `--check-episodes N` a twin holds only the first N task episodes
//! of its session: that manifest (`twins/<run>.capped.toml`, its brains
//! saved beside it) runs in-process again and over zenoh, and those two
//! recordings are compared. A zenoh tick costs 35-40 in-process ones, so a
//! whole long session's twin is most of a sweep's wall time; the engines'
//! agreement on a session's first episodes is the same proof, on fewer
//! ticks.
//!
//! A twin listens on a port of the host that runs it. A capped twin's
//! manifest takes a port free there when the twin starts, since both of its
//! runs read that manifest. A whole-session twin must record the plan's
//! manifest as it is, port included, so it can only check that port first:
//! a plan is written on one host and its shards may run on others
//! (`sweep-shard`), where another process may hold it.

use super::over_zenoh::launch_command;
use super::{Check, Run, SweepConfig};
use crate::error::{Error, Result};
use params::toml_path::{self, Missing};
use progress::Progress;
use recording::reader::Recording;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use worlds::Manifest;

/// `k` of `n` runs, spread evenly over the plan (the middle one for `k =
/// 1`), in plan order; all of them when `k ≥ n`.
pub fn sample(n: usize, k: usize) -> Vec<usize> {
    let k = k.min(n);
    let picked: BTreeSet<usize> = (0..k).map(|j| ((2 * j + 1) * n) / (2 * k)).collect();
    picked.into_iter().collect()
}

fn with_suffix(p: &Path, suffix: &str) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// Runs the twins of `sample` as their local sessions finish (their indices
/// arrive on `finished`), one at a time.
pub fn check_all(
    cfg: &SweepConfig,
    runs: &[Run],
    sample: &[usize],
    finished: Receiver<(usize, bool)>,
    stop: &AtomicBool,
    progress: &Progress,
) -> Vec<Check> {
    let mut done: Vec<Option<bool>> = vec![None; runs.len()];
    let mut checks = Vec::new();
    for &i in sample {
        while done[i].is_none() {
            match finished.recv() {
                Ok((j, ok)) => done[j] = Some(ok),
                Err(_) => break,
            }
        }
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let run = &runs[i];
        let check = match done[i] {
            Some(true) => {
                progress.println(format!("sweep: re-running {} over zenoh to check it", run.name));
                check_one(cfg, run, stop).unwrap_or_else(|e| Check {
                    run: run.name.clone(),
                    twin: PathBuf::new(),
                    matched: false,
                    differences: vec![format!("the twin could not run: {e:#}")],
                    seconds: 0.0,
                    episodes: None,
                })
            }
            _ => Check {
                run: run.name.clone(),
                twin: PathBuf::new(),
                matched: false,
                differences: vec!["the in-process session failed, so there is nothing to compare".to_string()],
                seconds: 0.0,
                episodes: None,
            },
        };
        progress.println(format!(
            "sweep: {} over zenoh {} its in-process run ({:.1} s){}",
            run.name,
            if check.matched { "matches" } else { "DOES NOT match" },
            check.seconds,
            check.differences.first().map_or(String::new(), |d| format!(": {d}"))
        ));
        checks.push(check);
    }
    checks
}

/// One twin: launch, wait, compare.
fn check_one(cfg: &SweepConfig, run: &Run, stop: &AtomicBool) -> Result<Check> {
    let started = Instant::now();
    let dir = cfg.out.join("twins");
    std::fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    let whole = Manifest::load(&run.manifest)?;
    let capped = cfg.check_episodes.filter(|&n| n < whole.world.episodes);
    let (manifest, local) = match capped {
        None => {
            let ep = &whole.network.endpoint;
            crate::launch::check_listenable(ep).map_err(|e| Error::Twin {
                run: run.name.clone(),
                how: format!(
                    "the plan's endpoint {ep} is not free on this host ({e}); a whole-session twin records the \
                     plan's manifest as it is, so free that port, or check with --check-episodes N, whose twins \
                     take a free port when they start"
                ),
            })?;
            (run.manifest.clone(), run.recording.clone())
        }
        Some(n) => capped_local(run, &whole, n, &dir, stop)?,
    };
    let m = Manifest::load(&manifest)?;
    let twin = dir.join(format!("{}.mcap", run.name));
    let results = dir.join(format!("{}.json", run.name));
    let log = cfg.out.join("logs").join(format!("{}.zenoh.log", run.name));
    let brains: Vec<(PathBuf, bool)> = m
        .slots
        .iter()
        .filter_map(|s| s.save_brain.clone())
        .map(|p| {
            let e = p.exists();
            (p, e)
        })
        .collect();
    for (p, _) in brains.iter().filter(|(_, saved)| *saved) {
        std::fs::rename(p, with_suffix(p, ".local")).map_err(Error::io("move aside", p))?;
    }
    let outcome = launch_and_wait(cfg, run, &manifest, &twin, &results, &log, stop);
    let mut differences = Vec::new();
    for (p, local_saved) in &brains {
        let (local, zenoh) = (with_suffix(p, ".local"), with_suffix(p, ".zenoh"));
        let twin_saved = p.exists();
        if twin_saved {
            std::fs::rename(p, &zenoh).map_err(Error::io("move aside", p))?;
        }
        if *local_saved {
            std::fs::rename(&local, p).map_err(Error::io("put back", p))?;
        }
        match (*local_saved, twin_saved) {
            (false, false) => {}
            (true, false) => differences.push(format!("the twin saved no brain to {}", p.display())),
            (false, true) => differences.push(format!("only the twin saved a brain ({})", zenoh.display())),
            (true, true)
                if std::fs::read(p).map_err(Error::io("read", p))?
                    == std::fs::read(&zenoh).map_err(Error::io("read", &zenoh))? =>
            {
                std::fs::remove_file(&zenoh).map_err(Error::io("remove", &zenoh))?
            }
            (true, true) => differences.push(format!(
                "the saved brains differ: {} (in-process) against {}",
                p.display(),
                zenoh.display()
            )),
        }
    }
    match outcome {
        Err(e) => differences.insert(0, format!("{e}; see {}", log.display())),
        Ok(()) => {
            let (a, b) = (Recording::read(&local)?, Recording::read(&twin)?);
            let d = recording::diff::diff(&a, &b);
            if !d.is_same() {
                let account = d.render(&local.display().to_string(), &twin.display().to_string());
                differences.splice(0..0, account.lines().map(str::to_string));
            }
        }
    }
    Ok(Check {
        run: run.name.clone(),
        twin,
        matched: differences.is_empty(),
        differences,
        seconds: started.elapsed().as_secs_f64(),
        episodes: capped,
    })
}

/// The first `n` task episodes of `run` (manifest `whole`) as a manifest of
/// their own beside the twin, its brains saved there too (not over the
/// sweep's), on a port free on this host now (the plan's was picked where
/// the plan was written), and that session run in-process: its manifest
/// and recording.
fn capped_local(run: &Run, whole: &Manifest, n: u32, dir: &Path, stop: &AtomicBool) -> Result<(PathBuf, PathBuf)> {
    let text = std::fs::read_to_string(&run.manifest).map_err(Error::io("read", &run.manifest))?;
    let mut doc: toml::Value =
        toml::from_str(&text).map_err(|e| Error::usage(format!("{}: {}", run.manifest.display(), e.message())))?;
    toml_path::set(&mut doc, "world.episodes", toml::Value::Integer(i64::from(n)), Missing::Create)?;
    let endpoint = format!("tcp/127.0.0.1:{}", super::plan::free_port()?);
    toml_path::set(&mut doc, "network.endpoint", toml::Value::String(endpoint), Missing::Create)?;
    for (i, slot) in whole.slots.iter().enumerate() {
        if slot.save_brain.is_some() {
            let to = dir.join(format!("{}.slot{i}.brain", run.name));
            let to = toml::Value::String(to.display().to_string());
            toml_path::set(&mut doc, &format!("slots.{i}.save_brain"), to, Missing::Create)?;
        }
    }
    let body = toml::to_string(&doc).map_err(|e| Error::usage(format!("run {}: {e}", run.name)))?;
    let path = dir.join(format!("{}.capped.toml", run.name));
    let text =
        format!("# the first {n} task episodes of {}: the session its twins hold\n{body}", run.manifest.display());
    let m =
        Manifest::parse(&text, &path).map_err(|e| Error::Run { run: run.name.clone(), source: Box::new(e.into()) })?;
    std::fs::write(&path, &text).map_err(Error::io("write", &path))?;
    let local = dir.join(format!("{}.local.mcap", run.name));
    let cfg = local_engine::LocalConfig {
        manifest: m,
        recording: Some(local.clone()),
        results_json: Some(dir.join(format!("{}.local.json", run.name))),
    };
    let report = local_engine::run(&cfg, Some(stop), |_| {})?;
    if report.end != protocol::EndReason::Completed {
        return Err(Error::Interrupted(format!("the in-process run of the first {n} episodes of {}", run.name)));
    }
    Ok((path, local))
}

fn launch_and_wait(
    cfg: &SweepConfig,
    run: &Run,
    manifest: &Path,
    twin: &Path,
    results: &Path,
    log: &Path,
    stop: &AtomicBool,
) -> Result<()> {
    if twin.exists() {
        std::fs::remove_file(twin).map_err(Error::io("remove", twin))?;
    }
    let mut child = launch_command(&cfg.bin_dir, manifest, twin, results, log)?
        .spawn()
        .map_err(|e| Error::Twin { run: run.name.clone(), how: format!("cannot start: {e}") })?;
    loop {
        let status =
            child.try_wait().map_err(|e| Error::Twin { run: run.name.clone(), how: format!("cannot wait: {e}") })?;
        if let Some(status) = status {
            return if status.success() {
                Ok(())
            } else {
                Err(Error::Twin { run: run.name.clone(), how: format!("exited with {status}") })
            };
        }
        if stop.load(Ordering::Relaxed) {
            crate::launch::sigterm(child.id());
            let _ = child.wait();
            return Err(Error::Interrupted(format!("the twin of {}", run.name)));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_spread_over_the_plan() {
        assert_eq!(sample(21, 1), vec![10]);
        assert_eq!(sample(10, 2), vec![2, 7]);
        assert_eq!(sample(3, 5), vec![0, 1, 2]);
        assert_eq!(sample(1, 1), vec![0]);
        assert!(sample(0, 1).is_empty());
    }
}
