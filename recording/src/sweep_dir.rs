//! A sweep's directory, as `env-server sweep` writes it and `recorder
//! report` reads it: `sweep.json` (the plan: every run's manifest,
//! recording and varied values) before anything runs, and
//! `sweep-done.json` ([`Done`]) at the end.

use crate::error::{Error, Result};
use crate::session_file::EngineKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The plan, written before any run starts.
pub const INDEX: &str = "sweep.json";
/// How the sweep went, written at its end.
pub const DONE: &str = "sweep-done.json";

/// One local session re-run over zenoh (its *twin*) and compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub run: String,
    /// The twin's recording.
    pub twin: PathBuf,
    /// The two recordings hold the same session (`recorder diff` says
    /// so), and every brain both saved is byte-identical.
    pub matched: bool,
    /// What differed (the diff's account), or why the twin could not run.
    pub differences: Vec<String>,
    pub seconds: f64,
    /// The twin held only the session's first N task episodes, run again
    /// in-process and over zenoh and compared (`None`: the whole session,
    /// against the sweep's own recording).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episodes: Option<u32>,
}

/// `sweep-done.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Done {
    /// Wall time of the whole sweep.
    pub seconds: f64,
    pub runs: usize,
    pub jobs: usize,
    /// Sweeps written before the local engine existed have no such field:
    /// they ran over zenoh.
    #[serde(default = "over_zenoh")]
    pub engine: EngineKind,
    pub failed: Vec<String>,
    #[serde(default)]
    pub checked: Vec<Check>,
    /// A sharded sweep's number of shards (`seconds` is then their summed
    /// time, not a wall time); 0 for a sweep run whole. Written only when
    /// sharded, so a whole sweep's file reads as before.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub shards: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn over_zenoh() -> EngineKind {
    EngineKind::Zenoh
}

impl Done {
    /// Reads `<dir>/sweep-done.json` (`None`: the sweep did not finish).
    pub fn read(dir: &Path) -> Option<Done> {
        let text = std::fs::read_to_string(dir.join(DONE)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Every run succeeded and every check matched.
    pub fn ok(&self) -> bool {
        self.failed.is_empty() && self.checked.iter().all(|c| c.matched)
    }

    /// One line for a results page: wall time, engine, and the checks.
    /// What the twins held, when not their whole session.
    fn twins_held(&self) -> String {
        let capped: BTreeSet<u32> = self.checked.iter().filter_map(|c| c.episodes).collect();
        match capped.iter().map(u32::to_string).collect::<Vec<_>>().join(" or ") {
            n if n.is_empty() => String::new(),
            n => format!(" (their first {n} task episodes, in both engines)"),
        }
    }

    pub fn describe(&self) -> String {
        let checks = match (self.engine, self.checked.len(), self.checked.iter().filter(|c| c.matched).count()) {
            (EngineKind::Zenoh, _, _) => String::new(),
            (EngineKind::Local, 0, _) => "; no session was checked over zenoh".to_string(),
            (EngineKind::Local, n, m) if n == m => format!(
                "; {n} of its {} sessions re-run over zenoh{}, and {} its in-process twin byte for byte",
                self.runs,
                self.twins_held(),
                if n == 1 { "it matched" } else { "each matched" }
            ),
            (EngineKind::Local, n, m) => {
                format!(
                    "; {n} of its {} sessions re-run over zenoh{}: {} did NOT match",
                    self.runs,
                    self.twins_held(),
                    n - m
                )
            }
        };
        let engine = match self.engine {
            EngineKind::Zenoh => "over zenoh",
            EngineKind::Local => "in-process",
        };
        if self.shards > 0 {
            return format!(
                "{:.0} s of the shards' summed time {engine} ({} runs in {} shards, up to {} at once in each){checks}",
                self.seconds, self.runs, self.shards, self.jobs
            );
        }
        format!("{:.0} s of wall time {engine} ({} runs, {} at once){checks}", self.seconds, self.runs, self.jobs)
    }
}

/// The recordings of a sweep, from its `sweep.json`, in run order (runs
/// that left no recording are skipped).
pub fn recordings(dir: &Path) -> Result<Vec<PathBuf>> {
    Ok(runs(dir)?.into_iter().map(|r| r.recording).filter(|p| p.exists()).collect())
}

/// One run of a sweep's plan: its name, recording, root seed, and the
/// values the sweep gave its varied parameters (in the plan's order).
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub struct PlannedRun {
    pub name: String,
    pub recording: PathBuf,
    pub seed: u64,
    pub values: Vec<(String, String)>,
}

/// Every run of a sweep's `sweep.json`, in run order.
pub fn runs(dir: &Path) -> Result<Vec<PlannedRun>> {
    #[derive(Deserialize)]
    struct Index {
        runs: Vec<PlannedRun>,
    }
    let index = dir.join(INDEX);
    let text =
        std::fs::read_to_string(&index).map_err(|source| Error::Io { what: "read", path: index.clone(), source })?;
    let parsed: Index = serde_json::from_str(&text)
        .map_err(|e| Error::SweepIndex { path: index.clone(), reason: format!("not a sweep's plan: {e}") })?;
    // The plan names each recording as the sweep's command line gave its
    // directory; a sweep directory moved or read from elsewhere still holds
    // it under its own name, so that is where it is looked for then.
    Ok(parsed
        .runs
        .into_iter()
        .map(|mut r| {
            if !r.recording.exists() {
                if let Some(name) = r.recording.file_name() {
                    r.recording = dir.join(name);
                }
            }
            r
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_old_sweep_reads_as_over_zenoh_and_checks_are_described() {
        let old: Done =
            serde_json::from_str(r#"{"seconds": 219.4, "runs": 21, "jobs": 3, "failed": []}"#).expect("old");
        assert_eq!(old.engine, EngineKind::Zenoh);
        assert_eq!(old.describe(), "219 s of wall time over zenoh (21 runs, 3 at once)");
        let mut new = Done { engine: EngineKind::Local, ..old };
        new.checked.push(Check {
            run: "a".into(),
            twin: "t.mcap".into(),
            matched: true,
            differences: vec![],
            seconds: 1.0,
            episodes: None,
        });
        assert!(new.ok());
        assert!(
            new.describe()
                .ends_with("1 of its 21 sessions re-run over zenoh, and it matched its in-process twin byte for byte"),
            "{}",
            new.describe()
        );
        new.checked[0].episodes = Some(40);
        assert!(
            new.describe().ends_with(
                "1 of its 21 sessions re-run over zenoh (their first 40 task episodes, in both engines), and it matched its in-process twin byte for byte"
            ),
            "{}",
            new.describe()
        );
        new.checked[0].matched = false;
        assert!(!new.ok());
        assert!(new.describe().contains("1 did NOT match"));
    }

    #[test]
    fn a_moved_sweep_directory_still_finds_its_recordings() {
        let dir = std::env::temp_dir().join(format!("sweep-moved-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        std::fs::write(dir.join("a-seed1.mcap"), b"x").expect("write");
        let plan = r#"{"runs": [{"name": "a-seed1", "recording": "/elsewhere/old/a-seed1.mcap", "seed": 1,
            "values": [["p", "1"]]}]}"#;
        std::fs::write(dir.join(INDEX), plan).expect("write");
        let runs = runs(&dir).expect("runs");
        assert_eq!(runs[0].recording, dir.join("a-seed1.mcap"));
        assert_eq!(recordings(&dir).expect("recordings"), vec![dir.join("a-seed1.mcap")]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
