//! `env-server bench-engines`: what a tick costs in each engine, measured
//! in one run on the same manifests — the brains' own decision time, the
//! in-process engine with and without its recording, and the runtime over
//! zenoh (this process serving, one agent process per slot and a recorder)
//! — for the rescue world (an empathic helper and a wanderer) and the
//! snowdrift world (three empathic players). The zenoh session's recording
//! is also diffed with the in-process one, so the figures compare the same
//! session.

use local_engine::LocalConfig;
use params::toml_path::{self, Missing};
use protocol::net::NetArgs;
use recording::reader::Recording;
use runtime::error::{Error, Result};
use runtime::server::{self, ServeConfig};
use runtime::sweep::plan::free_port;
use std::path::{Path, PathBuf};
use std::time::Duration;
use worlds::Manifest;

#[derive(Debug, Clone)]
pub struct EnginesConfig {
    pub bin_dir: PathBuf,
    /// `(manifest, episodes)` per world measured (labelled by its world).
    pub worlds: Vec<(PathBuf, u32)>,
}

/// One engine's figures for one world.
#[derive(Debug, Clone)]
pub struct EngineRow {
    pub world: String,
    pub engine: &'static str,
    pub ticks: u64,
    pub seconds: f64,
    /// Time inside the brains (in-process rows only).
    pub brain_seconds: Option<f64>,
    pub decisions: Option<u64>,
    /// Median tick latency (zenoh rows only).
    pub median_tick_us: Option<f64>,
    /// CPU time of this process over the run, every thread's (in-process
    /// rows only: the recording's writer runs on a thread of its own, so
    /// wall time alone would hide what it costs).
    pub cpu_seconds: Option<f64>,
}

/// The markdown table's head (`bench-engines` prints a row per measure).
pub const TABLE_HEAD: &str = "| world | engine | ticks | ticks/s | µs/tick | CPU µs/tick | brains µs/tick | µs/decision | engine ÷ brains | tick latency median |\n|---|---|---|---|---|---|---|---|---|---|\n";

/// Whether a world's zenoh recording matched its in-process one, in a line.
pub fn verdict(world: &str, same: bool) -> String {
    format!(
        "{world}: the zenoh recording {} the in-process one",
        if same { "holds the same session as" } else { "DIFFERS from" }
    )
}

impl EngineRow {
    /// Its row of [`TABLE_HEAD`]'s table.
    pub fn table_row(&self) -> String {
        let brains = self.brain_us_per_tick();
        let opt = |v: Option<f64>, unit: &str| v.map_or("–".to_string(), |v| format!("{v:.1}{unit}"));
        format!(
            "| {} | {} | {} | {:.0} | {:.1} | {} | {} | {} | {} | {} |",
            self.world,
            self.engine,
            self.ticks,
            self.ticks_per_s(),
            self.us_per_tick(),
            opt(self.cpu_seconds.map(|c| c * 1e6 / self.ticks.max(1) as f64), ""),
            opt(brains, ""),
            opt(self.brain_seconds.zip(self.decisions).map(|(b, n)| b * 1e6 / n.max(1) as f64), ""),
            opt(brains.map(|b| self.us_per_tick() / b), "×"),
            opt(self.median_tick_us, " µs"),
        )
    }

    pub fn us_per_tick(&self) -> f64 {
        self.seconds * 1e6 / self.ticks.max(1) as f64
    }
    pub fn ticks_per_s(&self) -> f64 {
        self.ticks as f64 / self.seconds.max(1e-9)
    }
    pub fn brain_us_per_tick(&self) -> Option<f64> {
        self.brain_seconds.map(|b| b * 1e6 / self.ticks.max(1) as f64)
    }
}

/// The manifest at `path` with `episodes`, a world id and a free port of its own.
fn manifest(path: &Path, label: &str, episodes: u32, dir: &Path) -> Result<Manifest> {
    let text = std::fs::read_to_string(path).map_err(Error::io("read", path))?;
    let mut doc: toml::Value =
        toml::from_str(&text).map_err(|e| Error::usage(format!("{}: {}", path.display(), e.message())))?;
    let port = free_port()?;
    for (key, v) in [
        ("world.id", toml::Value::String(format!("bench-{label}"))),
        ("world.episodes", toml::Value::Integer(i64::from(episodes))),
        ("network.endpoint", toml::Value::String(format!("tcp/127.0.0.1:{port}"))),
        ("recorder.required", toml::Value::Boolean(true)),
    ] {
        toml_path::set(&mut doc, key, v, Missing::Create)?;
    }
    // Brains are not saved or loaded here: only the ticks are measured.
    if let Some(slots) = doc.get_mut("slots").and_then(|s| s.as_array_mut()) {
        for s in slots.iter_mut().filter_map(|s| s.as_table_mut()) {
            s.remove("save_brain");
            s.remove("load_brain");
        }
    }
    let out = dir.join(format!("{label}.toml"));
    let text = toml::to_string(&doc).map_err(|e| Error::usage(format!("{}: {e}", out.display())))?;
    std::fs::write(&out, &text).map_err(Error::io("write", &out))?;
    Ok(Manifest::parse(&text, &out)?)
}

fn local_row(label: &str, m: &Manifest, recording: Option<PathBuf>) -> Result<EngineRow> {
    let engine = if recording.is_some() { "in-process, recorded" } else { "in-process, no recording" };
    let cfg = LocalConfig { manifest: m.clone(), recording, results_json: None };
    let cpu = crate::procfs::cpu_seconds("self");
    let r = local_engine::run(&cfg, None, |_| {})?;
    let cpu_seconds = cpu.zip(crate::procfs::cpu_seconds("self")).map(|(a, b)| b - a);
    Ok(EngineRow {
        world: label.to_string(),
        engine,
        ticks: r.ticks,
        seconds: r.wall.as_secs_f64(),
        brain_seconds: Some(r.brain.as_secs_f64()),
        decisions: Some(r.decisions),
        median_tick_us: None,
        cpu_seconds,
    })
}

async fn zenoh_row(label: &str, m: &Manifest, bin_dir: &Path, file: &Path) -> Result<EngineRow> {
    let endpoint = m.network.endpoint.clone();
    let children = crate::zenoh::spawn_population(bin_dir, m, Some(file))?;
    let net = NetArgs { listen: vec![endpoint.clone()], ..Default::default() }.resolve(&[], &[])?;
    let serve = ServeConfig {
        net,
        manifest: m.clone(),
        start_timeout: Some(Duration::from_secs(60)),
        results_json: None,
        linger: Duration::from_secs(10),
        verbose: false,
        world_key: None,
    };
    let report = server::run(serve, std::future::pending()).await?;
    for mut c in children {
        let _ = tokio::time::timeout(Duration::from_secs(10), c.wait()).await;
    }
    let s = report.timing.summary();
    Ok(EngineRow {
        world: label.to_string(),
        engine: "zenoh: env-server + agents + recorder",
        ticks: s.ticks,
        seconds: report.timing.wall.as_secs_f64(),
        brain_seconds: None,
        decisions: None,
        median_tick_us: Some(s.median_us),
        cpu_seconds: None,
    })
}

/// Runs every world in every engine; `each` sees every row as it is
/// measured. Returns, per world, whether the two recordings held the same
/// session.
pub async fn run(cfg: &EnginesConfig, mut each: impl FnMut(&EngineRow)) -> Result<Vec<(String, bool)>> {
    let dir = std::env::temp_dir().join(format!("empathy-bench-engines-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    let mut same = Vec::new();
    for (path, episodes) in &cfg.worlds {
        // Validated first, so a bad file is refused with its field.
        let label = &Manifest::load(path)?.def().name().to_string();
        let m = manifest(path, label, *episodes, &dir)?;
        let local = dir.join(format!("{label}-local.mcap"));
        let zenoh = dir.join(format!("{label}-zenoh.mcap"));
        let (m2, l2) = (m.clone(), local.clone());
        let label2 = label.clone();
        each(&tokio::task::spawn_blocking(move || local_row(&label2, &m2, Some(l2))).await??);
        let (m2, label2) = (m.clone(), label.clone());
        each(&tokio::task::spawn_blocking(move || local_row(&label2, &m2, None)).await??);
        each(&zenoh_row(label, &m, &cfg.bin_dir, &zenoh).await?);
        let d = recording::diff::diff(&Recording::read(&local)?, &Recording::read(&zenoh)?);
        same.push((label.clone(), d.is_same()));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(same)
}
