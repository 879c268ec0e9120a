//! `--engine local`: every run is one in-process session (`local-engine`)
//! on one of `jobs` worker threads, writing the recording, results and
//! saved brains its launch over zenoh would, and a log with its results
//! table and timing. The sessions to be checked run first, so their zenoh
//! twins ([`super::twins`]) run beside the rest of the sweep.

use super::{twins, Done, Engine, Run, SweepConfig};
use crate::error::{Error, Result};
use local_engine::{LocalConfig, LocalReport};
use progress::Progress;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::Mutex;
use std::time::Instant;
use worlds::Manifest;

/// Runs every planned run in-process, `cfg.jobs` at a time, and the twins
/// of `cfg.check` of them over zenoh.
pub fn run(cfg: &SweepConfig, runs: &[Run], stop: &AtomicBool) -> Result<Done> {
    let started = Instant::now();
    let manifests = runs
        .iter()
        .map(|r| {
            Manifest::load(&r.manifest).map_err(|e| Error::Run { run: r.name.clone(), source: Box::new(e.into()) })
        })
        .collect::<Result<Vec<_>>>()?;
    let sample = twins::sample(runs.len(), cfg.check);
    let order: Vec<usize> = sample.iter().copied().chain((0..runs.len()).filter(|i| !sample.contains(i))).collect();
    let total: u64 = manifests.iter().map(|m| u64::from(m.world.episodes)).sum();
    let progress = Progress::new("sweep", total, "episodes");
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let failed: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let (tx, rx) = mpsc::channel::<(usize, bool)>();
    let checked = std::thread::scope(|s| {
        for _ in 0..cfg.jobs.max(1) {
            let tx = tx.clone();
            let (next, finished, failed, progress, order, manifests) =
                (&next, &finished, &failed, &progress, &order, &manifests);
            s.spawn(move || loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= order.len() || stop.load(Ordering::Relaxed) {
                    break;
                }
                let i = order[k];
                let r = &runs[i];
                let t = Instant::now();
                let outcome = run_one(r, &manifests[i], stop, progress);
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                let ok = outcome.is_ok();
                match outcome {
                    Ok(line) => progress.println(format!(
                        "sweep: {n}/{} {} done in {:.1} s ({line})",
                        runs.len(),
                        r.name,
                        t.elapsed().as_secs_f64()
                    )),
                    Err(e) => {
                        progress.println(format!("sweep: {n}/{} {} FAILED: {e:#}", runs.len(), r.name));
                        let _ = std::fs::write(&r.log, format!("FAILED: {e:#}\n"));
                        if let Ok(mut f) = failed.lock() {
                            f.push(r.name.clone());
                        }
                    }
                }
                progress.set_message(format!("{n}/{} runs", runs.len()));
                let _ = tx.send((i, ok));
            });
        }
        drop(tx);
        twins::check_all(cfg, runs, &sample, rx, stop, &progress)
    });
    progress.finish();
    let failed = failed.into_inner().unwrap_or_default();
    let secs = started.elapsed().as_secs_f64();
    let matched = checked.iter().filter(|c| c.matched).count();
    tracing::info!(
        event = "sweep_done",
        runs = runs.len(),
        failed = failed.len(),
        checked = checked.len(),
        matched,
        "sweep: {} runs in-process in {secs:.1} s ({} failed); {} of {} checked over zenoh matched; recordings and sweep.json in {}",
        runs.len(),
        failed.len(),
        matched,
        checked.len(),
        cfg.out.display()
    );
    Ok(Done { seconds: secs, runs: runs.len(), jobs: cfg.jobs, engine: Engine::Local, failed, checked, shards: 0 })
}

/// One session: its recording, results and brains, and a log of what it
/// printed; returns a one-line summary.
fn run_one(r: &Run, m: &Manifest, stop: &AtomicBool, progress: &Progress) -> Result<String> {
    let cfg = LocalConfig {
        manifest: m.clone(),
        recording: Some(r.recording.clone()),
        results_json: Some(r.results.clone()),
    };
    let report = local_engine::run(&cfg, Some(stop), |_| progress.inc(1))?;
    std::fs::write(&r.log, log_text(m, &report)).map_err(Error::io("write", &r.log))?;
    if report.end != protocol::EndReason::Completed {
        return Err(Error::Interrupted(format!("after {} episodes", report.results.len())));
    }
    Ok(format!(
        "{} ticks, {:.1} µs/tick, of which brains {:.1}",
        report.ticks,
        per_tick_us(report.wall, report.ticks),
        per_tick_us(report.brain, report.ticks)
    ))
}

fn per_tick_us(d: std::time::Duration, ticks: u64) -> f64 {
    d.as_secs_f64() * 1e6 / ticks.max(1) as f64
}

/// What a run's log holds: the results table the env-server prints, then
/// [`facts`].
pub fn log_text(m: &Manifest, r: &LocalReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "in-process session of {} ({}), seed {}", m.world.id, m.path.display(), m.world.seed);
    let _ = writeln!(s, "{}", m.def().table(&r.results, 50).trim_end());
    for line in facts(r) {
        let _ = writeln!(s, "{line}");
    }
    s
}

/// The engine's timing and counts, the recording and the brains saved.
pub fn facts(r: &LocalReport) -> Vec<String> {
    let mut out = vec![format!(
        "session {}: {} ticks in {:.2} s ({:.1} µs/tick; in the brains {:.1} µs/tick, {} calls)",
        match r.end {
            protocol::EndReason::Completed => "completed",
            protocol::EndReason::Interrupted => "interrupted",
            protocol::EndReason::Failed(_) => "failed",
        },
        r.ticks,
        r.wall.as_secs_f64(),
        per_tick_us(r.wall, r.ticks),
        per_tick_us(r.brain, r.ticks),
        r.decisions
    )];
    let st = &r.stats;
    out.push(format!(
        "{} actions accepted; malformed {}, unauthorized {}, stale {}, duplicate {}; filled {} missed, {} vacant; {} invalid acts",
        st.accepted, st.malformed, st.unauthorized, st.stale, st.duplicate, st.missed, st.vacant, st.invalid_act
    ));
    if let Some((path, n)) = &r.recording {
        out.push(format!(
            "recording {} ({n} messages; read it with `recorder summary {}`)",
            path.display(),
            path.display()
        ));
    }
    for b in &r.saved {
        out.push(if b.written {
            format!("slot {}: saved its brain to {}", b.slot, b.path.display())
        } else {
            format!("slot {}: its kind cannot save what it learned; nothing written to {}", b.slot, b.path.display())
        });
    }
    out
}
