//! How large a manifest's recording will be, measured rather than guessed:
//! a short sample of its task episodes is played in-process and recorded
//! (to a scratch file, removed after), and its bytes a tick are scaled to
//! the session. A world's size a tick depends on its grid, its players and
//! how compressible its states are, which no formula of ours would keep
//! true for every world; the recorder's own writer does.

use crate::error::LocalError;
use crate::session::Stepper;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use worlds::Manifest;

/// A recording's size as a sample predicts it.
#[derive(Debug, Clone, PartialEq)]
pub struct SizeEstimate {
    /// Task ticks the sample played.
    pub sampled_ticks: u64,
    /// Bytes of recording a task tick (the file's fixed parts included, so
    /// a short sample errs high).
    pub bytes_per_tick: f64,
    /// Bytes a tick of the self-experience phase (its room is small, but
    /// its learning brains report more), if the manifest has one.
    pub phase_bytes_per_tick: Option<f64>,
    /// Mean ticks of the task episodes the sample finished, if any.
    pub episode_ticks: Option<f64>,
    /// The session with every episode played to its step limit.
    pub max_bytes: f64,
    /// The session at the sample's episode length, if it finished one.
    pub expected_bytes: Option<f64>,
}

/// Plays `m`'s task episodes in-process for up to `budget` of wall time (at
/// least one tick; half of it for the self-experience phase, if any, on its
/// own) and scales what they recorded. The samples load no brain and save
/// none, and the task's plays untrained brains: trained ones may move more
/// and compress less (a 24×24 snowdrift world: 419 kB written against 376 kB
/// estimated), so this is a size to expect, not a bound.
pub fn recording_size(m: &Manifest, budget: Duration) -> Result<SizeEstimate, LocalError> {
    let phase_ticks = u64::from(m.self_experience.steps);
    let mut task = m.clone();
    task.core.self_experience.steps = 0;
    for s in &mut task.core.slots {
        s.load_brain = None;
        s.save_brain = None;
    }
    let phase_bytes_per_tick = if phase_ticks == 0 {
        None
    } else {
        let mut phase = task.clone();
        phase.core.self_experience.steps = m.self_experience.steps;
        // The phase's ticks only: the task's first tick comes after them.
        let s = sample(&phase, budget / 2, Some(phase_ticks))?;
        Some(s.bytes as f64 / s.ticks.max(1) as f64)
    };
    let s = sample(&task, budget.saturating_sub(budget / 2 * u32::from(phase_ticks > 0)), None)?;
    let bytes_per_tick = s.bytes as f64 / s.ticks.max(1) as f64;
    let phase_bytes = phase_bytes_per_tick.unwrap_or(0.0) * phase_ticks as f64;
    let episodes = f64::from(m.world.episodes);
    // An episode's first tick shows its start; its step limit's steps follow.
    let task_ticks = episodes * (f64::from(m.rules.step_limit()) + 1.0);
    let episode_ticks = (s.episodes > 0).then(|| s.in_episodes as f64 / s.episodes as f64);
    Ok(SizeEstimate {
        sampled_ticks: s.ticks,
        bytes_per_tick,
        phase_bytes_per_tick,
        episode_ticks,
        max_bytes: bytes_per_tick * task_ticks + phase_bytes,
        expected_bytes: episode_ticks.map(|t| bytes_per_tick * t * episodes + phase_bytes),
    })
}

/// What a sample played and wrote.
struct Sample {
    ticks: u64,
    /// Task episodes finished,
    episodes: u64,
    /// in this many ticks (the rest is the one cut by the budget).
    in_episodes: u64,
    bytes: u64,
}

/// Plays `m` into a scratch recording for `budget` or `max_ticks`, whichever
/// comes first, and removes the file.
fn sample(m: &Manifest, budget: Duration, max_ticks: Option<u64>) -> Result<Sample, LocalError> {
    let path = scratch_path();
    let played = play(m, &path, budget, max_ticks);
    let bytes = std::fs::metadata(&path).map(|md| md.len());
    let _ = std::fs::remove_file(&path);
    let (ticks, episodes, in_episodes) = played?;
    let bytes = bytes.map_err(|source| LocalError::Write { path, source })?;
    Ok(Sample { ticks, episodes, in_episodes, bytes })
}

fn play(
    m: &Manifest,
    path: &std::path::Path,
    budget: Duration,
    max_ticks: Option<u64>,
) -> Result<(u64, u64, u64), LocalError> {
    let started = Instant::now();
    let mut st = Stepper::start(m, &[], Some(path))?;
    let (mut ticks, mut episodes, mut in_episodes) = (0u64, 0u64, 0u64);
    while st.running() && (ticks == 0 || started.elapsed() < budget) && max_ticks.is_none_or(|n| ticks < n) {
        st.advance()?;
        ticks += 1;
        if st.episode_just_ended() {
            episodes += 1;
            in_episodes = ticks;
        }
    }
    if st.running() {
        st.interrupt()?;
    }
    st.finish()?;
    Ok((ticks, episodes, in_episodes))
}

/// A file name nobody else picks: the process id and a random number.
fn scratch_path() -> PathBuf {
    let n: u64 = rand::random();
    std::env::temp_dir().join(format!("empathy-size-sample-{}-{n:016x}.mcap", std::process::id()))
}

/// `bytes` for a person: `777.0 MB`, `12.3 kB`.
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["B", "kB", "MB", "GB", "TB"];
    let mut v = bytes;
    let mut unit = 0;
    while v >= 1000.0 && unit + 1 < UNITS.len() {
        v /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{v:.0} B")
    } else {
        format!("{v:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate against the file the session really writes: the
    /// demo's rescue world and a snowdrift world on a larger grid, each
    /// within 30 % of the prediction (untrained brains play the task's sample;
    /// see [`recording_size`]).
    #[test]
    fn the_estimate_is_near_the_recording_the_session_writes() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let snow = std::fs::read_to_string(dir.join("snowdrift.toml"))
            .expect("snowdrift.toml")
            .replace("episodes = 1000", "episodes = 12")
            .replace("grid = { w = 8, h = 8 }", "grid = { w = 24, h = 24 }")
            .replace("drifts = 10", "drifts = 40");
        let demo = std::fs::read_to_string(dir.join("rescue-demo.toml")).expect("rescue-demo.toml");
        for (name, text) in [("rescue-demo", demo), ("snowdrift-24", snow)] {
            let m = Manifest::parse(&text, &dir.join(format!("{name}.toml"))).expect("the manifest");
            let e = recording_size(&m, Duration::from_millis(300)).expect("an estimate");
            let path = scratch_path();
            let cfg = crate::LocalConfig { manifest: m, recording: Some(path.clone()), results_json: None };
            crate::run(&cfg, None, |_| {}).expect("the session");
            let real = std::fs::metadata(&path).expect("the recording").len() as f64;
            let _ = std::fs::remove_file(&path);
            let expected = e.expected_bytes.unwrap_or(e.max_bytes);
            eprintln!("{name}: real {real}, expected {expected:.0}, at most {:.0}, {e:?}", e.max_bytes);
            assert!(real <= 1.3 * e.max_bytes, "{name}: {real} far past every episode's limit {e:?}");
            assert!((real / expected - 1.0).abs() < 0.3, "{name}: {real} against {expected:.0}");
        }
    }

    #[test]
    fn bytes_read_for_a_person() {
        assert_eq!(human_bytes(512.0), "512 B");
        assert_eq!(human_bytes(12_345.0), "12.3 kB");
        assert_eq!(human_bytes(777_000_000.0), "777.0 MB");
    }
}
