//! The benchmark commands: `bench`, `bench-engines`, `bench-scale`,
//! `bench-routers` and `bench-watch` (docs/benchmarks.md).

use super::bin_dir;
use clap::Args;
use protocol::exit::Code;
use runtime::error::{Error, Result};
use runtime::launch;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub(super) struct BenchArgs {
    /// Round trips timed for the raw figure
    #[arg(long, default_value_t = 20_000)]
    pings: usize,
    /// Rescue episodes to run (about 7 ticks each with the greedy helper)
    #[arg(long, default_value_t = 3_000)]
    episodes: u32,
    /// Also run a recorder, as a real session would
    #[arg(long)]
    recorder: bool,
    /// A free loopback port for the run
    #[arg(long, default_value_t = 7470)]
    port: u16,
    /// Where the agent and recorder binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub(super) struct EnginesArgs {
    /// The rescue manifest measured
    #[arg(long, default_value = "scenarios/rescue-empathic.toml", value_name = "FILE")]
    rescue: PathBuf,
    /// Its episodes
    #[arg(long, default_value_t = 2000, value_name = "N")]
    rescue_episodes: u32,
    /// The snowdrift manifest measured
    #[arg(long, default_value = "scenarios/snowdrift.toml", value_name = "FILE")]
    snowdrift: PathBuf,
    /// Its episodes (100 steps each)
    #[arg(long, default_value_t = 200, value_name = "N")]
    snowdrift_episodes: u32,
    /// Where the agent and recorder binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub(super) struct ScaleArgs {
    /// World sizes, in players
    #[arg(long, value_delimiter = ',', default_value = "2,4,8,16,32,64")]
    agents: Vec<usize>,
    /// Lockstep ticks per world
    #[arg(long, default_value_t = 3_000)]
    ticks: u32,
    /// The observation window: 0 for the whole grid, else odd (e.g. 5)
    #[arg(long, default_value_t = 0)]
    window: u8,
    /// Also run a recorder, as a real session would
    #[arg(long)]
    recorder: bool,
    /// Round trips timed for the raw figure
    #[arg(long, default_value_t = 10_000)]
    pings: usize,
    /// A free loopback port for the run
    #[arg(long, default_value_t = 7473)]
    port: u16,
    /// Where the agent and recorder binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub(super) struct WatchArgs {
    /// Players in the world
    #[arg(long, default_value_t = 64)]
    agents: usize,
    /// Lockstep ticks per run
    #[arg(long, default_value_t = 2_000)]
    ticks: u32,
    /// Pairs of runs (without, with the view); runs here vary by 10-20 %
    /// from one to the next, so the interval needs several
    #[arg(long, default_value_t = 8)]
    pairs: usize,
    /// A free loopback port for the run
    #[arg(long, default_value_t = 7473)]
    port: u16,
    /// Where the agent and recorder binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
}

impl BenchArgs {
    fn config(self) -> Result<bench::zenoh::BenchConfig> {
        Ok(bench::zenoh::BenchConfig {
            bin_dir: bin_dir(self.bin_dir)?,
            port: self.port,
            pings: self.pings.max(10),
            episodes: self.episodes.max(1),
            recorder: self.recorder,
        })
    }
}

pub(super) async fn engines(a: EnginesArgs) -> Result<Code> {
    let cfg = bench::engines::EnginesConfig {
        bin_dir: bin_dir(a.bin_dir)?,
        worlds: vec![(a.rescue, a.rescue_episodes.max(1)), (a.snowdrift, a.snowdrift_episodes.max(1))],
    };
    launch::check_binaries(&cfg.bin_dir)?;
    protocol::out!("{}", bench::engines::TABLE_HEAD);
    let same = bench::engines::run(&cfg, |r| protocol::outln!("{}", r.table_row())).await?;
    for (world, same) in same {
        protocol::outln!("{}", bench::engines::verdict(&world, same));
    }
    Ok(Code::Done)
}

pub(super) async fn bench(a: BenchArgs) -> Result<Code> {
    let cfg = a.config()?;
    let recorder = cfg.recorder;
    let r = bench::zenoh::run(cfg).await?;
    protocol::out!("{}", r.render(recorder));
    Ok(Code::Done)
}

pub(super) async fn scale(a: ScaleArgs) -> Result<Code> {
    if a.agents.iter().any(|n| !(2..=255).contains(n)) {
        return Err(Error::usage(format!("--agents {:?}: each size must be 2..=255", a.agents)));
    }
    if a.window != 0 && a.window.is_multiple_of(2) {
        return Err(Error::usage(format!("--window {}: must be 0 or odd", a.window)));
    }
    let cfg = bench::zenoh::ScaleConfig {
        bin_dir: bin_dir(a.bin_dir)?,
        port: a.port,
        pings: a.pings.max(10),
        agents: a.agents,
        ticks: a.ticks.max(100),
        window: a.window,
        recorder: a.recorder,
    };
    let (window, recorder) = (a.window, a.recorder);
    protocol::out!("{}", bench::zenoh::SCALE_HEAD);
    let (raw, rows) = bench::zenoh::scale(cfg, |r| protocol::outln!("{}", r.table_row())).await?;
    protocol::outln!("{}", bench::zenoh::scale_footer(window, recorder, &raw));
    protocol::outln!("\nWhere the CPU went (a player's from its start to its exit, its join included):\n");
    protocol::out!("{}", bench::zenoh::SCALE_CPU_HEAD);
    for r in &rows {
        protocol::outln!("{}", r.cpu_row());
    }
    protocol::outln!(
        "\nA bare zenoh star of as many pong processes in the same run (no world, no codec, no signatures: what zenoh alone reaches):\n"
    );
    protocol::out!("{}", bench::zenoh::STAR_HEAD);
    for r in &rows {
        protocol::outln!("{}", r.star_row());
    }
    Ok(Code::Done)
}

pub(super) async fn routers(a: BenchArgs) -> Result<Code> {
    let cfg = a.config()?;
    protocol::outln!(
        "rescue, greedy helper and wanderer, {} episodes{}; raw: a 28-byte message and its echo between the same two sides",
        cfg.episodes,
        if cfg.recorder { ", with a recorder on the far side" } else { "" }
    );
    protocol::out!("{}", bench::routers::HEAD);
    for t in bench::routers::Topology::ALL {
        let r = bench::routers::measure(&cfg, t).await?;
        protocol::outln!("{}", bench::routers::row(t, &r));
    }
    Ok(Code::Done)
}

pub(super) async fn watch(a: WatchArgs) -> Result<Code> {
    if !(2..=255).contains(&a.agents) {
        return Err(Error::usage(format!("--agents {}: must be 2..=255", a.agents)));
    }
    if a.pairs == 0 {
        return Err(Error::usage("--pairs 0: at least one pair is needed (two for an interval)"));
    }
    let cfg = bench::zenoh::ScaleConfig {
        bin_dir: bin_dir(a.bin_dir)?,
        port: a.port,
        pings: 0,
        agents: vec![a.agents],
        ticks: a.ticks.max(100),
        window: 0,
        recorder: false,
    };
    protocol::outln!(
        "snowdrift, {} random players, full view, {} ticks a run; `recorder watch` in a pseudo-terminal of its own",
        a.agents,
        cfg.ticks
    );
    protocol::out!("{}", bench::zenoh::WATCH_HEAD);
    let pairs = bench::zenoh::watch_cost(cfg, a.agents, a.pairs, |i, p| protocol::outln!("{}", p.table_row(i))).await?;
    protocol::outln!("{}", bench::zenoh::watch_footer(&pairs));
    Ok(Code::Done)
}
