//! The env-server's command line: serve one world, check a manifest,
//! launch a whole population, simulate, sweep, benchmark; and the map from
//! each outcome to its exit code ([`protocol::exit::Code`]).

use clap::{Args, Parser, Subcommand};
use protocol::exit::Code;
use protocol::log::LogArgs;
use protocol::net::{shutdown_signal, NetArgs};
use protocol::zenoh_threads::Layout;
use protocol::EndReason;
use runtime::error::{Error, Result};
use runtime::launch::{self, LaunchConfig};
use runtime::server::{self, ServeConfig};
use std::path::PathBuf;
use std::time::Duration;
use worlds::Manifest;

mod benchmarks;
mod deployment;

/// The world authority of the empathy runtime: it owns one world, steps it
/// in lockstep over zenoh and is the only source of ground truth.
#[derive(Debug, Parser)]
#[command(name = "env-server", version)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    #[command(flatten)]
    log: LogArgs,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Run one world: wait until its slots are filled (and a recorder is
    /// present, if the manifest asks), run every episode in lockstep, print
    /// a results table. Agents and the recorder may start before or after.
    Serve(ServeArgs),
    /// Start the env-server, a recorder and one agent per slot as child
    /// processes from one manifest; print the results; leave nothing behind
    Launch(LaunchArgs),
    /// Run a manifest's whole session in this one process, without zenoh:
    /// the same engine and brains as `launch`, writing the recording the
    /// recorder would have written (`recorder diff` shows they agree), the
    /// results, and every slot's save_brain
    Simulate(SimulateArgs),
    /// Run many sessions of a base manifest — varied along parameters and
    /// seeds, several at once, in-process (checked against zenoh twins) or
    /// each over zenoh — and write every recording, its manifest and
    /// sweep.json to one directory (read them with `recorder report`);
    /// with --plan-only, write the plan for sweep-shard and stop
    Sweep(SweepArgs),
    /// Run one shard of a planned sweep (`sweep … --plan-only`): the runs
    /// whose index in the plan is K−1 modulo N, skipping those complete and
    /// redoing those a killed job cut short, with their zenoh twins; for a
    /// cluster's scheduler (deploy/slurm/, deploy/submitit/)
    SweepShard(ShardArgs),
    /// Merge a sharded sweep's accounts into the sweep-done.json a
    /// one-machine sweep writes, once every run is complete (naming those
    /// that are not)
    SweepMerge {
        /// The sweep's directory (its sweep.json)
        dir: PathBuf,
    },
    /// Run a zenoh router (zenoh's own, embedded): for worlds across
    /// machines, one per host or site, linked to each other with --connect,
    /// every other process a client of its nearest (`--mode client
    /// --connect ROUTER`); see deploy/README.md. Runs until Ctrl-C/SIGTERM
    Router(deployment::RouterArgs),
    /// Carry zenoh's TCP links between hosts over mutual TLS 1.3 (zenoh's
    /// own TLS link is unusable in 1.10.2): an `accept` end before a
    /// router, a `dial` end on each host that links to it, and `certs` to
    /// issue their certificates; see deploy/README.md
    #[command(subcommand)]
    Tunnel(deployment::TunnelCmd),
    /// Write the access-control files of a world across routers from its
    /// manifest into DIR: router.json5 (authenticated links; zenoh's ACL
    /// allowing the env-server the world and each agent, named as its
    /// slot, only its own actions and presence), credentials.txt (a fresh
    /// password per identity) and one NAME.json5 per client (env-server,
    /// each agent, recorder), all readable by their owner only. Overwrites
    /// nothing; see deploy/README.md
    Acl(deployment::AclArgs),
    /// Validate a manifest and print what it describes (its world, its
    /// slots, and the world's own section with every default filled in),
    /// and the size its recording will have (a second of the session played
    /// in-process, writing nothing that stays; a warning past 1 GB); start
    /// nothing
    Check {
        /// The scenario manifest (TOML)
        manifest: PathBuf,
    },
    /// Measure lockstep ticks per second and per-tick latency of the
    /// two-agent rescue world over zenoh, beside a raw zenoh round trip
    /// between two processes measured in the same run (use a release build)
    Bench(benchmarks::BenchArgs),
    /// Ticks per second and per-tick latency of snowdrift worlds of 2 to 64
    /// random players over zenoh, every player its own process, the grid
    /// and drifts grown in proportion, each beside the machine's ceiling
    /// and a bare zenoh star of as many pong processes measured in the same
    /// run; prints markdown tables
    BenchScale(benchmarks::ScaleArgs),
    /// The two-agent rescue world's tick latency and ticks/s in the peer
    /// star, through one zenoh router, through two linked routers and
    /// through two linked over a TLS tunnel, each beside the raw round trip
    /// over the same path, in one run; prints a markdown table (use a
    /// release build)
    BenchRouters(benchmarks::BenchArgs),
    /// What `recorder watch` costs a running world: pairs of runs of a
    /// snowdrift world of random players, without and with the live view
    /// (in a pseudo-terminal of its own, util-linux `script`), alternating;
    /// prints each pair and the paired ratio of ticks/s with its 95 %
    /// confidence interval against the 5 % target
    BenchWatch(benchmarks::WatchArgs),
    /// What a tick costs in each engine, in one run on the same manifests:
    /// the brains' own decision time, the in-process engine with and
    /// without its recording, and the runtime over zenoh, for the rescue
    /// and snowdrift worlds; prints a markdown table (use a release build)
    BenchEngines(benchmarks::EnginesArgs),
    /// The echo side of `bench`'s raw round trip (started by `bench`)
    #[command(hide = true)]
    BenchPong {
        endpoint: String,
        /// Reach it as a client of the router there
        #[arg(long)]
        client: bool,
        /// Answer spoke I of `bench-scale`'s bare star
        #[arg(long)]
        index: Option<usize>,
    },
    /// The echo side of `bench`'s TCP floor (started by `bench`)
    #[command(hide = true)]
    BenchTcpPong { addr: String },
}

#[derive(Debug, Args)]
struct SweepArgs {
    /// The base manifest (TOML)
    manifest: PathBuf,
    /// A varied parameter: a dotted manifest path (array elements by index)
    /// and its values, as a list `a,b,c` or a range `start:end:step`, e.g.
    /// `slots.0.agent.empathy=0:1:0.05` (repeatable: runs are the product)
    #[arg(long = "param", value_name = "PATH=VALUES")]
    params: Vec<String>,
    /// A fixed setting for every run, `PATH=VALUE` (repeatable); strings in
    /// it and in --param may use {run}, {out}, {seed} and {KEY} (the value
    /// of the varied parameter whose path ends in KEY); a value that is just
    /// {KEY} takes that parameter's value, e.g. `slots.1.agent.empathy={empathy}`
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Root seeds, e.g. `1,2,3` [default: the manifest's]
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
    /// `local`: every session in this process, one per worker thread, a
    /// sample of them re-run over zenoh and diffed (see --check); `zenoh`:
    /// every session launched as processes over zenoh
    #[arg(long, default_value = "local", value_name = "ENGINE")]
    engine: runtime::sweep::Engine,
    /// Sessions run at once [default: the number of cores]
    #[arg(long, short)]
    jobs: Option<usize>,
    /// With --engine local: sessions re-run over zenoh and compared with
    /// their in-process twins, spread over the plan; any mismatch fails the
    /// sweep. 0 skips the proof (for quick exploration: the sweep's
    /// sweep-done.json and every page drawn from it then say so)
    #[arg(long, default_value_t = 1, value_name = "N")]
    check: usize,
    /// Twins hold only the first N task episodes of their session, run
    /// again in-process and over zenoh and compared: a long session's twin
    /// is otherwise most of a sweep's wall time (a zenoh tick costs 35-40
    /// in-process ones) [default: the whole session, compared with the
    /// sweep's own recording]
    #[arg(long, value_name = "N", env = "EMPATHY_CHECK_EPISODES", value_parser = clap::value_parser!(u32).range(1..))]
    check_episodes: Option<u32>,
    /// The directory for manifests, recordings, logs and sweep.json
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Where the binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
    /// Write the plan (sweep.json and every run's manifest) and print one
    /// line per run (index, name, seed, manifest), in the fixed order the
    /// shards split; run nothing. Plan into a directory every node sees,
    /// by a path that is the same on each (e.g. an absolute one)
    #[arg(long)]
    plan_only: bool,
}

#[derive(Debug, Args)]
struct ShardArgs {
    /// The planned sweep's directory
    dir: PathBuf,
    /// This shard, K/N (e.g. a Slurm array task's $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)
    #[arg(long, value_name = "K/N")]
    shard: runtime::sweep::shard::Shard,
    /// Sessions run at once [default: the number of cores]
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Of this shard's runs, how many are re-run over zenoh and compared
    /// (in-process plans); 0 skips the proof, which sweep-done.json says
    #[arg(long, default_value_t = 1, value_name = "N")]
    check: usize,
    /// Twins hold only the first N task episodes of their session, run
    /// again in-process and over zenoh and compared: a long session's twin
    /// is otherwise most of a sweep's wall time (a zenoh tick costs 35-40
    /// in-process ones) [default: the whole session, compared with the
    /// sweep's own recording]
    #[arg(long, value_name = "N", env = "EMPATHY_CHECK_EPISODES", value_parser = clap::value_parser!(u32).range(1..))]
    check_episodes: Option<u32>,
    /// Where the binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
}

/// Where a session's recording and results go (`launch` and `simulate`).
#[derive(Debug, Args)]
struct SessionOutputs {
    /// The recording to write [default: <recorder.dir>/<world>-<UTC time>-<random>.mcap]
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write no recording (`launch`: only for manifests with recorder.required = false)
    #[arg(long, conflicts_with = "out")]
    no_record: bool,
    /// Also write every episode's measures to this file as JSON
    #[arg(long, value_name = "FILE")]
    results_json: Option<PathBuf>,
}

impl SessionOutputs {
    /// The recording to write, if any.
    fn recording(&self, m: &Manifest) -> Option<PathBuf> {
        if self.no_record {
            None
        } else {
            Some(self.out.clone().unwrap_or_else(|| launch::default_recording(m)))
        }
    }
}

#[derive(Debug, Args)]
struct SimulateArgs {
    /// The scenario manifest (TOML)
    manifest: PathBuf,
    #[command(flatten)]
    outputs: SessionOutputs,
    /// Episodes listed one per row in the results table
    #[arg(long, default_value_t = 50, value_name = "N")]
    table_rows: usize,
}

#[derive(Debug, Args)]
struct ServeArgs {
    /// The scenario manifest (TOML)
    manifest: PathBuf,
    /// Give up if the population is not complete after this many seconds
    /// [default: wait for ever]
    #[arg(long, value_name = "SECS")]
    start_timeout: Option<f64>,
    /// Also write every episode's measures to this file as JSON
    #[arg(long, value_name = "FILE")]
    results_json: Option<PathBuf>,
    /// Episodes listed one per row in the results table; longer runs are
    /// summarised in as many blocks
    #[arg(long, default_value_t = 50, value_name = "N")]
    table_rows: usize,
    /// Seconds to wait at the end for the recorder and agents to leave
    #[arg(long, default_value_t = 10.0, value_name = "SECS")]
    linger: f64,
    /// Print nothing but errors (no progress, no table)
    #[arg(long)]
    quiet: bool,
    /// Where to write the world key, the operator's authority to replace a
    /// live agent (mode 0600; removed at exit) [default: $EMPATHY_KEY_DIR,
    /// else $XDG_RUNTIME_DIR/empathy, else ~/.cache/empathy/keys, /<WORLD>.key]
    #[arg(long, value_name = "FILE")]
    world_key: Option<std::path::PathBuf>,
    #[command(flatten)]
    net: NetArgs,
}

#[derive(Debug, Args)]
struct LaunchArgs {
    /// The scenario manifest (TOML)
    manifest: PathBuf,
    #[command(flatten)]
    outputs: SessionOutputs,
    /// Where the agent and recorder binaries are [default: next to this one]
    #[arg(long, value_name = "DIR")]
    bin_dir: Option<PathBuf>,
    /// Seconds the env-server waits for the children to join
    #[arg(long, default_value_t = 30.0, value_name = "SECS")]
    start_timeout: f64,
    /// Seconds between SIGTERM and SIGKILL when stopping children
    #[arg(long, default_value_t = 5.0, value_name = "SECS")]
    grace: f64,
}

fn bin_dir(given: Option<PathBuf>) -> Result<PathBuf> {
    match given {
        Some(d) => Ok(d),
        None => Ok(std::env::current_exe()
            .map_err(Error::io("locate", "this binary"))?
            .parent()
            .map(PathBuf::from)
            .unwrap_or_default()),
    }
}

fn seconds(flag: &str, v: f64) -> Result<Duration> {
    if v.is_finite() && (0.0..=86_400.0).contains(&v) {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(Error::usage(format!("--{flag} {v}: must be a number of seconds in [0, 86400]")))
    }
}

/// The manifest at `path`; a refusal names its file and field (exit 2).
fn load(path: &std::path::Path) -> Result<Manifest> {
    Ok(Manifest::load(path)?)
}

/// zenoh's threads for a subcommand (`protocol::zenoh_threads` says why):
/// the world's process as a hub, the pong as the agent it stands for, the
/// rest (routers, the launcher, sweeps, tools) zenoh's own.
fn layout(cmd: &Cmd) -> Layout {
    match cmd {
        Cmd::Serve(_)
        | Cmd::Bench(_)
        | Cmd::BenchScale(_)
        | Cmd::BenchRouters(_)
        | Cmd::BenchWatch(_)
        | Cmd::BenchEngines(_) => Layout::Hub,
        Cmd::BenchPong { .. } => Layout::Agent,
        _ => Layout::Zenoh,
    }
}

/// Parses the process's arguments, runs the command, and gives its exit
/// code: a [`Usage`] error is [`Code::Usage`], any other failure
/// [`Code::Failure`].
pub fn main() -> Code {
    let cli = Cli::parse();
    protocol::zenoh_threads::set(layout(&cli.cmd));
    protocol::log::init(
        "env-server",
        cli.log.log_format,
        "warn,env_server=info,runtime=info,bench=info,deploy=info,progress=info",
    );
    let rt = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            tracing::error!(event = "runtime", "cannot start the runtime: {e}");
            return Code::Failure;
        }
    };
    match rt.block_on(main_impl(cli)) {
        Ok(code) => code,
        Err(e) => {
            let code = e.code();
            match &e {
                Error::Usage { file, field, .. } => {
                    tracing::error!(event = "usage", file = file.as_deref(), field = field.as_deref(), "{e}")
                }
                _ if code == Code::Usage => tracing::error!(event = "usage", "{e}"),
                _ => tracing::error!(event = "failed", "{e}"),
            }
            code
        }
    }
}

async fn main_impl(cli: Cli) -> Result<Code> {
    match cli.cmd {
        Cmd::Check { manifest } => check(manifest),
        Cmd::Router(a) => deployment::router(a).await,
        Cmd::Acl(a) => deployment::acl(a),
        Cmd::Tunnel(t) => deployment::tunnel(t).await,
        Cmd::Serve(a) => serve(a).await,
        Cmd::Simulate(a) => simulate(a).await,
        Cmd::Sweep(a) => sweep(a).await,
        Cmd::SweepShard(a) => sweep_shard(a).await,
        Cmd::SweepMerge { dir } => sweep_merge(&dir),
        Cmd::BenchEngines(a) => benchmarks::engines(a).await,
        Cmd::BenchPong { endpoint, client, index } => {
            bench::pong::run(&endpoint, client, index).await?;
            Ok(Code::Done)
        }
        Cmd::BenchTcpPong { addr } => {
            bench::floor::pong(&addr)?;
            Ok(Code::Done)
        }
        Cmd::Bench(a) => benchmarks::bench(a).await,
        Cmd::BenchScale(a) => benchmarks::scale(a).await,
        Cmd::BenchRouters(a) => benchmarks::routers(a).await,
        Cmd::BenchWatch(a) => benchmarks::watch(a).await,
        Cmd::Launch(a) => launch(a).await,
    }
}

/// `check`: the manifest as it resolved, its world's section included.
fn check(manifest: PathBuf) -> Result<Code> {
    let m = load(&manifest)?;
    // Whether the brains can be saved; a brain to load may not be trained
    // yet (launch and simulate check that it is there).
    runtime::launch::check_brains_to_save(&m, protocol::durable::check_could_write)?;
    protocol::outln!(
        "{}: world {} ({}), seed {}, {} episodes, endpoint {}",
        manifest.display(),
        m.world.id,
        m.world.scenario,
        m.world.seed,
        m.world.episodes,
        m.network.endpoint
    );
    for s in &m.slots {
        protocol::outln!("  slot {} ({}): {}", s.name, s.role, s.agent);
    }
    // The world's own section as it resolved, defaults included,
    // under its name (so its own tables read as `[world.table]`).
    let rules: toml::Table = toml::from_str(&m.rules.describe()).unwrap_or_default();
    let section = toml::Table::from_iter([(m.world.scenario.to_string(), toml::Value::Table(rules))]);
    protocol::out!("\n{}", toml::to_string(&section).unwrap_or_default());
    recording_size(&m);
    Ok(Code::Done)
}

/// What `check` says of the recording's size: measured on a second's
/// sample of the session (`local_engine::recording_size`), and a warning past [`LARGE_RECORDING_BYTES`]. A
/// manifest whose sample cannot run in-process (a brain that is not there
/// yet) is not refused for it: serve and launch say why.
fn recording_size(m: &worlds::Manifest) {
    use local_engine::estimate::human_bytes;
    match local_engine::recording_size(m, std::time::Duration::from_secs(1)) {
        Ok(e) => {
            let expected = match (e.expected_bytes, e.episode_ticks) {
                (Some(b), Some(t)) => format!("about {} at the sample's {t:.0} ticks an episode, ", human_bytes(b)),
                _ => String::new(),
            };
            protocol::outln!(
                "# recording: about {} a tick (sampled {} task ticks); {expected}{} with every episode to its step limit",
                human_bytes(e.bytes_per_tick),
                e.sampled_ticks,
                human_bytes(e.max_bytes)
            );
            if e.expected_bytes.unwrap_or(e.max_bytes) > LARGE_RECORDING_BYTES {
                tracing::warn!(
                    event = "large_recording",
                    "the recording may take {}: fewer episodes or players, or a smaller grid, make it smaller",
                    human_bytes(e.expected_bytes.unwrap_or(e.max_bytes))
                );
            }
        }
        Err(e) => protocol::outln!("# recording: size not estimated ({e})"),
    }
}

/// Past this a recording's expected size is worth a warning [ours: 1 GB,
/// several minutes of `recorder report` here].
const LARGE_RECORDING_BYTES: f64 = 1e9;

/// `serve`: one world over zenoh, and its results table.
async fn serve(a: ServeArgs) -> Result<Code> {
    let m = load(&a.manifest)?;
    if a.net.listen.is_empty() && a.net.mode != Some(protocol::net::Mode::Client) {
        // Listening on the manifest's endpoint: refuse one that
        // cannot be listened on before anything starts.
        launch::check_listenable(&m.network.endpoint).map_err(|e| {
            let file = m.path.display().to_string();
            Error::manifest(&file, "network.endpoint", format!("{file}: `network.endpoint`: {e}"))
        })?;
    }
    let net = a.net.resolve(&[], std::slice::from_ref(&m.network.endpoint))?;
    let cfg = ServeConfig {
        manifest: m,
        net,
        start_timeout: a.start_timeout.map(|s| seconds("start-timeout", s)).transpose()?,
        results_json: a.results_json,
        linger: seconds("linger", a.linger)?,
        verbose: !a.quiet,
        world_key: a.world_key,
    };
    let quiet = a.quiet;
    let report = server::run(cfg, shutdown_signal()).await?;
    if !quiet {
        print_results(&report, a.table_rows);
    }
    Ok(match report.end {
        EndReason::Completed => Code::Done,
        EndReason::Interrupted => Code::Interrupted,
        EndReason::Failed(_) => Code::Failure,
    })
}

/// `sweep`: the plan of runs, run in-process or over zenoh.
async fn sweep(a: SweepArgs) -> Result<Code> {
    let params = a.params.iter().map(|p| runtime::sweep::parse_param(p)).collect::<std::result::Result<Vec<_>, _>>()?;
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    if jobs == 0 || jobs > 64 {
        return Err(Error::usage(format!("--jobs {jobs}: must be 1..=64")));
    }
    if a.check == 0 && a.engine == runtime::sweep::Engine::Local {
        tracing::warn!(
            event = "unchecked_sweep",
            "sweep: --check 0: no session will be re-run over zenoh; sweep-done.json, and any results page drawn from this sweep, will say so"
        );
    }
    let sets = a
        .sets
        .iter()
        .map(|s| params::toml_path::split_assignment(s).map(|(p, v)| (p.to_string(), v.to_string())))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let cfg = runtime::sweep::SweepConfig {
        base: a.manifest,
        params,
        sets,
        seeds: a.seeds,
        jobs,
        out: a.out,
        bin_dir: bin_dir(a.bin_dir)?,
        engine: a.engine,
        check: a.check,
        check_episodes: a.check_episodes,
    };
    if cfg.engine == runtime::sweep::Engine::Local {
        launch::check_binaries(&cfg.bin_dir)?;
    }
    let runs = runtime::sweep::plan(&cfg)?;
    if a.plan_only {
        runtime::sweep::write_index(&cfg, &runs)?;
        for (i, r) in runs.iter().enumerate() {
            protocol::outln!("{i}\t{}\t{}\t{}", r.name, r.seed, r.manifest.display());
        }
        tracing::info!(
            event = "sweep_planned",
            runs = runs.len(),
            "sweep: {} runs planned in {}; run them with `env-server sweep-shard {} --shard K/N`, then `env-server sweep-merge {}`",
            runs.len(),
            cfg.out.display(),
            cfg.out.display(),
            cfg.out.display()
        );
        return Ok(Code::Done);
    }
    tracing::info!(
        event = "sweep_planned",
        runs = runs.len(),
        "sweep: {} runs ({}), {} at a time, into {}",
        runs.len(),
        match cfg.engine {
            runtime::sweep::Engine::Local => format!("in-process, {} checked over zenoh", cfg.check.min(runs.len())),
            runtime::sweep::Engine::Zenoh => "over zenoh".to_string(),
        },
        cfg.jobs,
        cfg.out.display()
    );
    let done = runtime::sweep::run(&cfg, &runs, shutdown_signal()).await?;
    Ok(sweep_code(&done))
}

/// A sweep's (or a shard's) exit code: a failed run, then a twin that
/// did not match.
fn sweep_code(done: &runtime::sweep::Done) -> Code {
    if !done.failed.is_empty() {
        Code::Failure
    } else if !done.ok() {
        Code::Different
    } else {
        Code::Done
    }
}

/// `sweep-shard`: one shard of a planned sweep.
async fn sweep_shard(a: ShardArgs) -> Result<Code> {
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    if jobs == 0 || jobs > 64 {
        return Err(Error::usage(format!("--jobs {jobs}: must be 1..=64")));
    }
    let plan = runtime::sweep::shard::read_plan(&a.dir)?;
    let params = plan
        .params
        .iter()
        .map(|(path, values)| runtime::sweep::Param { path: path.clone(), values: values.clone() })
        .collect();
    let cfg = runtime::sweep::SweepConfig {
        base: plan.base.clone(),
        params,
        sets: Vec::new(),
        seeds: plan.seeds.clone(),
        jobs,
        out: a.dir.clone(),
        bin_dir: bin_dir(a.bin_dir)?,
        engine: plan.engine,
        check: a.check,
        check_episodes: a.check_episodes,
    };
    launch::check_binaries(&cfg.bin_dir)?;
    let done = runtime::sweep::shard::run(&cfg, a.shard, shutdown_signal()).await?;
    Ok(sweep_code(&done))
}

/// `sweep-merge`: the shards' accounts into sweep-done.json.
fn sweep_merge(dir: &std::path::Path) -> Result<Code> {
    let done = runtime::sweep::shard::merge(dir)?;
    protocol::outln!("{}", done.describe());
    Ok(sweep_code(&done))
}

/// `launch`: the whole population as child processes.
async fn launch(a: LaunchArgs) -> Result<Code> {
    let m = load(&a.manifest)?;
    let bin_dir = bin_dir(a.bin_dir)?;
    let recording = a.outputs.recording(&m);
    let cfg = LaunchConfig {
        manifest: m,
        bin_dir,
        recording,
        results_json: a.outputs.results_json,
        start_timeout: seconds("start-timeout", a.start_timeout)?,
        grace: seconds("grace", a.grace)?,
    };
    launch::preflight(&cfg)?;
    let report = launch::run(cfg, shutdown_signal()).await?;
    Ok(if report.interrupted { Code::Interrupted } else { Code::Done })
}

/// `simulate`: one session in this process, recorded like a launch.
async fn simulate(a: SimulateArgs) -> Result<Code> {
    let m = load(&a.manifest)?;
    launch::check_brain_files(&m)?;
    let recording = a.outputs.recording(&m);
    if let Some(rec) = &recording {
        if rec.exists() {
            return Err(Error::usage(format!("{} exists already: a recording is never overwritten", rec.display())));
        }
        if let Some(dir) = rec.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(Error::io("create", dir))?;
        }
    }
    let cfg = local_engine::LocalConfig { manifest: m.clone(), recording, results_json: a.outputs.results_json };
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (c, s) = (cfg.clone(), stop.clone());
    let work = tokio::task::spawn_blocking(move || {
        let progress = progress::Progress::new(
            format!("world {}", c.manifest.world.id),
            u64::from(c.manifest.world.episodes),
            "episodes",
        );
        let r = local_engine::run(&c, Some(&s), |_| progress.inc(1));
        progress.finish();
        r
    });
    tokio::pin!(work);
    let shutdown = shutdown_signal();
    tokio::pin!(shutdown);
    let joined = tokio::select! {
        j = &mut work => j,
        _ = &mut shutdown => {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
            work.await
        }
    };
    let report = joined.map_err(|e| Error::Worker("the session's thread", e.to_string()))??;
    protocol::outln!("{}", m.def().table(&report.results, a.table_rows).trim_end());
    for line in runtime::sweep::in_process::facts(&report) {
        tracing::info!(event = "session_fact", "{line}");
    }
    tracing::info!(
        event = "session_end",
        end = ?report.end,
        episodes = report.results.len(),
        "session {:?}: {} episodes",
        report.end,
        report.results.len()
    );
    Ok(if report.end == EndReason::Completed { Code::Done } else { Code::Interrupted })
}

/// Prints a served session's results table (stdout) and its end (an event).
fn print_results(r: &server::ServeReport, rows: usize) {
    let (stats, timing, end) = (&r.stats, &r.timing, &r.end);
    let s = timing.summary();
    protocol::outln!("{}", r.world.table(&r.results, rows).trim_end());
    tracing::info!(
        event = "session_end",
        end = ?end,
        episodes = r.results.len(),
        ticks = s.ticks,
        secs = timing.wall.as_secs_f64(),
        ticks_per_s = s.ticks_per_s,
        max_tick_us = s.max_us,
        "session {}: {} ticks in {:.2} s ({:.0} ticks/s; tick latency median {:.0} µs, p99 {:.0} µs)",
        match end {
            EndReason::Completed => "completed",
            EndReason::Interrupted => "interrupted",
            EndReason::Failed(_) => "failed",
        },
        s.ticks,
        timing.wall.as_secs_f64(),
        s.ticks_per_s,
        s.median_us,
        s.p99_us
    );
    let dropped = stats.malformed
        + stats.unauthorized
        + stats.unknown_agent
        + stats.stale
        + stats.duplicate
        + stats.oversized
        + stats.overflow;
    tracing::info!(
        event = "session_stats",
        accepted = stats.accepted,
        dropped,
        unauthorized = stats.unauthorized,
        malformed = stats.malformed,
        unknown_agent = stats.unknown_agent,
        oversized = stats.oversized,
        overflow = stats.overflow,
        refused_joins = stats.refused_joins,
        missed = stats.missed,
        vacant = stats.vacant,
        "{} actions accepted; dropped {dropped} (malformed {}, unauthorized {}, unknown agent {}, stale {}, duplicate {}, oversized {}, past a sender's queue {}); {} joins refused; filled {} missed, {} vacant; {} invalid acts",
        stats.accepted,
        stats.malformed,
        stats.unauthorized,
        stats.unknown_agent,
        stats.stale,
        stats.duplicate,
        stats.oversized,
        stats.overflow,
        stats.refused_joins,
        stats.missed,
        stats.vacant,
        stats.invalid_act
    );
}
