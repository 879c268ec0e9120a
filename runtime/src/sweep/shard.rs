//! A sweep beyond one machine: the plan written without running it
//! (`env-server sweep … --plan-only`), then any number of shards, each a
//! process a cluster's scheduler starts (`env-server sweep-shard DIR
//! --shard K/N`, a Slurm array task, a submitit job), then one merge
//! (`env-server sweep-merge DIR`) into the `sweep-done.json` a
//! one-machine sweep writes, so every results page reads it unchanged.
//!
//! A shard is the runs whose index in the plan is `K − 1` modulo `N`: the
//! plan's order is fixed when it is written, so every shard of a plan
//! agrees on it without talking to the others. A shard is resumable: a run
//! whose log says it completed is not redone; a run a killed job cut short
//! (its log missing, or `FAILED`) is cleared and run again. Each shard
//! re-runs `--check` of its own runs over zenoh, as a whole sweep does.
//! What a shard did goes to `shards/K-of-N.json`; the merge refuses a
//! sweep with a run not complete, naming it.

use super::{Done, Run, SweepConfig};
use crate::error::{Error, Result};
use serde::Deserialize;
use std::future::Future;
use std::path::{Path, PathBuf};

/// `K/N`: the `K`-th of `N` shards, `1 ≤ K ≤ N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || format!("`{s}`: a shard is K/N with 1 <= K <= N, e.g. 3/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl Shard {
    /// Whether the plan's run at `index` is this shard's.
    pub fn has(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    /// Where this shard says what it did.
    pub fn done_path(&self, dir: &Path) -> PathBuf {
        dir.join(SHARDS).join(format!("{}-of-{}.json", self.k, self.n))
    }
}

/// The directory of the shards' accounts, inside the sweep's.
pub const SHARDS: &str = "shards";

/// What a shard needs of the plan: the base and its parameters (for the
/// config), and every run.
#[derive(Debug, Deserialize)]
pub struct Plan {
    pub base: PathBuf,
    pub engine: super::Engine,
    pub params: Vec<(String, Vec<String>)>,
    pub seeds: Vec<u64>,
    pub runs: Vec<Run>,
}

/// Reads `DIR/sweep.json`, every run's files found under `dir` by their
/// names (the plan's layout), wherever the directory was planned from.
pub fn read_plan(dir: &Path) -> Result<Plan> {
    let index = dir.join(recording::sweep_dir::INDEX);
    let text = std::fs::read_to_string(&index).map_err(Error::io("read the sweep's plan", &index))?;
    let mut plan: Plan = serde_json::from_str(&text)
        .map_err(|e| Error::usage(format!("{}: not a sweep's plan: {e}", index.display())))?;
    for r in &mut plan.runs {
        r.manifest = dir.join("manifests").join(format!("{}.toml", r.name));
        r.recording = dir.join(format!("{}.mcap", r.name));
        r.results = dir.join(format!("{}.json", r.name));
        r.log = dir.join("logs").join(format!("{}.log", r.name));
    }
    Ok(plan)
}

/// A run is complete when its recording, results and log are there and
/// its log does not say it failed: the log is the last file a run writes.
pub fn complete(r: &Run) -> bool {
    let log_ok = std::fs::read_to_string(&r.log).is_ok_and(|l| !l.starts_with("FAILED"));
    log_ok && r.recording.is_file() && r.results.is_file()
}

/// Clears what a cut run left (a recording is never overwritten).
fn clear(dir: &Path, r: &Run) -> Result<()> {
    let twins = dir.join("twins");
    for p in [
        r.recording.clone(),
        r.results.clone(),
        r.log.clone(),
        twins.join(format!("{}.mcap", r.name)),
        twins.join(format!("{}.json", r.name)),
    ] {
        match std::fs::remove_file(&p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io("clear the cut run's", &p)(e)),
        }
    }
    Ok(())
}

/// The shard's account of an earlier attempt, if any.
fn earlier(dir: &Path, shard: Shard) -> Option<Done> {
    std::fs::read_to_string(shard.done_path(dir)).ok().and_then(|t| serde_json::from_str(&t).ok())
}

/// The runs of `shard` still to do, their leftovers cleared; and how many
/// of its runs were complete already. A run an earlier attempt of the
/// shard counted as failed is redone whatever its files say (over zenoh
/// a failed launch leaves a log of its own, not a `FAILED` one).
pub fn to_do(dir: &Path, plan: &Plan, shard: Shard) -> Result<(Vec<Run>, usize)> {
    let failed = earlier(dir, shard).map(|d| d.failed).unwrap_or_default();
    let mine: Vec<&Run> = plan.runs.iter().enumerate().filter(|(i, _)| shard.has(*i)).map(|(_, r)| r).collect();
    let mut todo = Vec::new();
    let mut done = 0;
    for r in mine {
        if complete(r) && !failed.contains(&r.name) {
            done += 1;
        } else {
            clear(dir, r)?;
            todo.push(r.clone());
        }
    }
    Ok((todo, done))
}

/// Runs the shard's remaining runs with `cfg` (its `out` the sweep's
/// directory) and writes its account, folded into the account of any
/// earlier attempt of the same shard (whose checks stand, and whose
/// failures a later success clears).
pub async fn run(cfg: &SweepConfig, shard: Shard, shutdown: impl Future<Output = ()>) -> Result<Done> {
    let dir = &cfg.out;
    let plan = read_plan(dir)?;
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(Error::io("create", &logs))?;
    let (todo, complete) = to_do(dir, &plan, shard)?;
    tracing::info!(
        event = "shard_planned",
        runs = todo.len(),
        "sweep: shard {shard} of {}: {} runs to do, {complete} complete already",
        dir.display(),
        todo.len()
    );
    let path = shard.done_path(dir);
    let before = earlier(dir, shard);
    let now = super::execute(cfg, &todo, shutdown).await?;
    let done = match before {
        None => now,
        Some(mut e) => {
            let redone: Vec<&str> = todo.iter().map(|r| r.name.as_str()).collect();
            e.failed.retain(|f| !redone.contains(&f.as_str()));
            e.failed.extend(now.failed);
            e.checked.retain(|c| !redone.contains(&c.run.as_str()));
            e.checked.extend(now.checked);
            Done { seconds: e.seconds + now.seconds, runs: e.runs.max(now.runs), jobs: e.jobs.max(now.jobs), ..e }
        }
    };
    let runs_of_shard = plan.runs.iter().enumerate().filter(|(i, _)| shard.has(*i)).count();
    let done = Done { runs: runs_of_shard, ..done };
    let shards = dir.join(SHARDS);
    std::fs::create_dir_all(&shards).map_err(Error::io("create", &shards))?;
    std::fs::write(&path, serde_json::to_string_pretty(&done).unwrap_or_default())
        .map_err(Error::io("write", &path))?;
    Ok(done)
}

/// Folds every shard's account into `sweep-done.json`; refuses while a run
/// of the plan is not complete (naming them), or when the shards' accounts
/// disagree on N.
pub fn merge(dir: &Path) -> Result<Done> {
    let plan = read_plan(dir)?;
    let missing: Vec<&str> = plan.runs.iter().filter(|r| !complete(r)).map(|r| r.name.as_str()).collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(10).copied().collect();
        return Err(Error::usage(format!(
            "{}: {} of {} runs are not complete ({}{}); run their shards again (a shard redoes only what is missing)",
            dir.display(),
            missing.len(),
            plan.runs.len(),
            shown.join(", "),
            if missing.len() > shown.len() { ", …" } else { "" }
        )));
    }
    let shards = dir.join(SHARDS);
    let mut accounts = Vec::new();
    for e in std::fs::read_dir(&shards).map_err(Error::io("read the shards' accounts in", &shards))?.flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "json") {
            let text = std::fs::read_to_string(&p).map_err(Error::io("read", &p))?;
            let d: Done = serde_json::from_str(&text)
                .map_err(|e| Error::usage(format!("{}: not a shard's account: {e}", p.display())))?;
            let n =
                p.file_stem().and_then(|s| s.to_str()).and_then(|s| s.rsplit_once("-of-")).map(|(_, n)| n.to_string());
            accounts.push((n, d));
        }
    }
    let ns: std::collections::BTreeSet<_> = accounts.iter().map(|(n, _)| n.clone()).collect();
    if ns.len() > 1 {
        return Err(Error::usage(format!(
            "{}: shard accounts of different shardings ({:?}); keep one",
            shards.display(),
            ns.into_iter().flatten().collect::<Vec<_>>()
        )));
    }
    let mut done = Done {
        seconds: 0.0,
        runs: plan.runs.len(),
        jobs: 0,
        engine: plan.engine,
        failed: Vec::new(),
        checked: Vec::new(),
        shards: accounts.len(),
    };
    for (_, d) in accounts {
        done.seconds += d.seconds;
        done.jobs = done.jobs.max(d.jobs);
        done.failed.extend(d.failed);
        done.checked.extend(d.checked);
    }
    // In the plan's order, as a one-machine sweep lists them.
    let order = |name: &str| plan.runs.iter().position(|r| r.name == name).unwrap_or(usize::MAX);
    done.checked.sort_by_key(|c| order(&c.run));
    done.failed.sort_by_key(|f| order(f));
    let path = dir.join(recording::sweep_dir::DONE);
    std::fs::write(&path, serde_json::to_string_pretty(&done).unwrap_or_default())
        .map_err(Error::io("write", &path))?;
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_read_as_k_of_n_and_split_the_plan_between_them() {
        let s: Shard = "2/3".parse().expect("a shard");
        assert_eq!(s, Shard { k: 2, n: 3 });
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let shards: Vec<Shard> = (1..=3).map(|k| Shard { k, n: 3 }).collect();
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.has(i)).count(), 1, "run {i} is in exactly one shard");
        }
        assert!(Shard { k: 1, n: 1 }.has(7));
        assert_eq!(s.done_path(Path::new("d")), Path::new("d/shards/2-of-3.json"));
    }

    /// Complete runs are skipped; a cut one, a `FAILED` one and one an
    /// earlier attempt counted as failed are cleared and redone.
    #[test]
    fn a_shard_redoes_what_is_cut_or_failed_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("shard-to-do-{}-{:x}", std::process::id(), rand_suffix()));
        std::fs::create_dir_all(dir.join("logs")).expect("dir");
        let run = |name: &str| Run {
            name: name.to_string(),
            manifest: dir.join("manifests").join(format!("{name}.toml")),
            recording: dir.join(format!("{name}.mcap")),
            results: dir.join(format!("{name}.json")),
            log: dir.join("logs").join(format!("{name}.log")),
            seed: 1,
            values: Vec::new(),
        };
        let names = ["done", "cut", "failed", "failed-before"];
        let runs: Vec<Run> = names.iter().map(|n| run(n)).collect();
        for r in &runs {
            std::fs::write(&r.recording, b"mcap").expect("write");
            if r.name != "cut" {
                std::fs::write(&r.results, b"[]").expect("write");
                std::fs::write(&r.log, if r.name == "failed" { "FAILED: no\n" } else { "ok\n" }).expect("write");
            }
        }
        let shard = Shard { k: 1, n: 1 };
        std::fs::create_dir_all(dir.join(SHARDS)).expect("dir");
        let account = Done {
            seconds: 1.0,
            runs: 4,
            jobs: 1,
            engine: super::super::Engine::Zenoh,
            failed: vec!["failed-before".to_string()],
            checked: Vec::new(),
            shards: 0,
        };
        std::fs::write(shard.done_path(&dir), serde_json::to_string(&account).expect("json")).expect("write");
        let plan = Plan {
            base: PathBuf::from("base.toml"),
            engine: super::super::Engine::Zenoh,
            params: Vec::new(),
            seeds: vec![1],
            runs: runs.clone(),
        };
        let (todo, complete) = to_do(&dir, &plan, shard).expect("to do");
        let todo: Vec<&str> = todo.iter().map(|r| r.name.as_str()).collect();
        assert_eq!((todo, complete), (vec!["cut", "failed", "failed-before"], 1));
        assert!(runs[0].recording.exists(), "a complete run is left alone");
        assert!(runs[1..].iter().all(|r| !r.recording.exists() && !r.log.exists()), "the others are cleared");
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn rand_suffix() -> u64 {
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
    }
}
