//! `env-server bench`: lockstep ticks per second and per-tick latency of the
//! two-agent rescue world over zenoh, beside a raw zenoh round trip measured
//! in the same run between the same kind of processes.
//!
//! The raw round trip: this process (listening, as the env-server does)
//! publishes a 28-byte message; a child process (`env-server bench-pong`,
//! connected like an agent) answers each one; we time the answers. The world:
//! this process serves a generated manifest (greedy helper, wanderer) while
//! two agent child processes play it, optionally with a recorder.
//!
//! `env-server bench-scale`: the same figures for `snowdrift` worlds of N
//! players, every player its own `agent` process, with the grid and the
//! drifts grown in proportion to the paper's 3 players on 8×8 with 10
//! drifts (about 21 cells and 3.3 drifts per player).

use crate::pong::{net, PING, PONG};
use crate::procfs::{cpu_seconds, is_running, tree_cpu_seconds};
use runtime::error::{Error, Result};
use runtime::server::{self, ServeConfig};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};
use tokio::process::{Child, Command};
use worlds::Manifest;
use zenoh::qos::CongestionControl;

#[derive(Debug, Clone)]
pub struct BenchConfig {
    pub bin_dir: PathBuf,
    pub port: u16,
    pub pings: usize,
    pub episodes: u32,
    pub recorder: bool,
}

#[derive(Debug, Clone, Copy)]
pub struct Quantiles {
    pub median_us: f64,
    pub p99_us: f64,
}

/// The median and p99 of some durations, the way tick latencies are
/// summarised (`timing::TickTiming`).
fn quantiles(v: Vec<Duration>) -> Quantiles {
    let mut t = runtime::timing::TickTiming::default();
    for d in v {
        t.push(d);
    }
    let s = t.summary();
    Quantiles { median_us: s.median_us, p99_us: s.p99_us }
}

/// How the far side of a benchmark (the pong, the agents) reaches the near
/// side (the pinger, the env-server): straight to its endpoint as peers, or
/// as clients of a router.
#[derive(Debug, Clone)]
pub(crate) struct Far {
    pub endpoint: String,
    pub client: bool,
}

impl Far {
    fn args(&self) -> Vec<String> {
        let mut a = vec!["--connect".to_string(), self.endpoint.clone()];
        if self.client {
            a.extend(["--mode".to_string(), "client".to_string()]);
        }
        a
    }
}

async fn raw_round_trip(cfg: &BenchConfig) -> Result<Quantiles> {
    Ok(raw(&cfg.bin_dir, cfg.port, cfg.pings).await?.0)
}

async fn raw(bin_dir: &Path, port: u16, pings: usize) -> Result<(Quantiles, Option<f64>)> {
    let endpoint = format!("tcp/127.0.0.1:{port}");
    raw_via(bin_dir, net(Some(&endpoint), None)?, &Far { endpoint, client: false }, pings).await
}

/// The raw round trip between this process (`near`) and a pong process
/// reaching it as `far` says; also the CPU time the pong process spent per
/// timed round trip, in µs (one wake, one receive and one send: what an
/// agent process spends on a tick's messages), `None` off Linux.
pub(crate) async fn raw_via(
    bin_dir: &Path,
    near: protocol::net::NetConfig,
    far: &Far,
    pings: usize,
) -> Result<(Quantiles, Option<f64>)> {
    let session = near.open().await?;
    let publisher = session
        .declare_publisher(PING)
        .congestion_control(CongestionControl::Block)
        .express(std::env::var_os("BENCH_NO_EXPRESS").is_none())
        .await
        .map_err(Error::zenoh("the raw round trip"))?;
    let sub = session.declare_subscriber(PONG).await.map_err(Error::zenoh("the raw round trip"))?;
    let mut pong_args = vec!["bench-pong".to_string(), far.endpoint.clone()];
    if far.client {
        pong_args.push("--client".to_string());
    }
    let mut child = Command::new(bin_dir.join("env-server"))
        .args(&pong_args)
        .stdin(Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .map_err(Error::io("start the pong process", bin_dir.join("env-server")))?;
    // Wait until the child's subscription has arrived.
    let started = Instant::now();
    loop {
        if publisher.matching_status().await.map_err(Error::zenoh("the raw round trip"))?.matching() {
            break;
        }
        if started.elapsed() > Duration::from_secs(10) {
            return Err(Error::Worker("the pong process", "did not connect within 10 s".to_string()));
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let payload = vec![1u8; 28];
    let mut rtts = Vec::with_capacity(pings);
    let pong_cpu = || child.id().and_then(|pid| cpu_seconds(&pid.to_string()));
    let mut cpu_start = None;
    for i in 0..pings + pings / 10 {
        if i == pings / 10 {
            cpu_start = pong_cpu();
        }
        let t = Instant::now();
        publisher.put(payload.clone()).await.map_err(Error::zenoh("the raw round trip"))?;
        tokio::time::timeout(Duration::from_secs(5), sub.recv_async())
            .await
            .map_err(|_| Error::Worker("the pong process", "sent no pong within 5 s".to_string()))?
            .map_err(Error::zenoh("the raw round trip"))?;
        if i >= pings / 10 {
            rtts.push(t.elapsed()); // the first tenth warms up
        }
    }
    let cpu_per_trip = cpu_start.zip(pong_cpu()).map(|(a, b)| (b - a) * 1e6 / rtts.len().max(1) as f64);
    publisher.put(vec![0xff]).await.map_err(Error::zenoh("the raw round trip"))?;
    let _ = tokio::time::timeout(Duration::from_secs(5), child.wait()).await;
    session.close().await.map_err(Error::zenoh("the raw round trip"))?;
    Ok((quantiles(rtts), cpu_per_trip))
}

fn bench_manifest(cfg: &BenchConfig, dir: &Path) -> Result<Manifest> {
    let text = format!(
        r#"# generated by env-server bench
[world]
id = "bench"
scenario = "rescue"
seed = 1
episodes = {episodes}
[network]
endpoint = "tcp/127.0.0.1:{port}"
[recorder]
required = {recorder}
[rescue]
step_limit = 50
[[slots]]
name = "helper"
role = "helper"
agent = {{ kind = "greedy" }}
[[slots]]
name = "wanderer"
role = "wanderer"
agent = {{ kind = "wanderer" }}
"#,
        episodes = cfg.episodes,
        port = cfg.port,
        recorder = cfg.recorder
    );
    let path = dir.join("bench.toml");
    std::fs::write(&path, &text).map_err(Error::io("write", &path))?;
    Ok(Manifest::parse(&text, &path)?)
}

/// One `agent` process per slot of `m` and, with `recording`, a `recorder`
/// writing there, all connected to the manifest's endpoint, their output
/// discarded (the benchmarks' populations).
pub(crate) fn spawn_population(bin_dir: &Path, m: &Manifest, recording: Option<&Path>) -> Result<Vec<Child>> {
    let far = Far { endpoint: m.network.endpoint.clone(), client: false };
    spawn_population_via(bin_dir, m, recording, &far)
}

/// [`spawn_population`], every process reaching the env-server as `far`
/// says.
pub(crate) fn spawn_population_via(
    bin_dir: &Path,
    m: &Manifest,
    recording: Option<&Path>,
    far: &Far,
) -> Result<Vec<Child>> {
    let world = m.world.id.to_string();
    let mut children = Vec::new();
    for s in &m.slots {
        children.push(
            Command::new(bin_dir.join("agent"))
                .args(["--world", &world, "--slot", s.name.as_str()])
                .args(far.args())
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .kill_on_drop(true)
                .spawn()
                .map_err(Error::io("start", bin_dir.join("agent")))?,
        );
    }
    if let Some(file) = recording {
        children.push(
            Command::new(bin_dir.join("recorder"))
                .args(["record", "--world", &world])
                .args(far.args())
                .arg("--file")
                .arg(file)
                .stdin(Stdio::null())
                .stderr(Stdio::null())
                .kill_on_drop(true)
                .spawn()
                .map_err(Error::io("start", bin_dir.join("recorder")))?,
        );
    }
    Ok(children)
}

/// What one bench run measured.
#[derive(Debug, Clone, Copy)]
pub struct BenchResult {
    /// The machine's floor: a raw TCP ping-pong between two processes.
    pub tcp: Option<Quantiles>,
    pub raw: Quantiles,
    pub ticks: u64,
    pub ticks_per_s: f64,
    pub tick: Quantiles,
}

impl BenchResult {
    /// The markdown table `env-server bench` prints.
    pub fn render(&self, recorder: bool) -> String {
        let floor = self.tcp.map_or(String::new(), |t| {
            format!(
                "| raw TCP round trip (the floor), process <-> process, 28 B | {:.1} µs | {:.1} µs |\n",
                t.median_us, t.p99_us
            )
        });
        let over_floor = self.tcp.map_or(String::new(), |t| {
            format!(
                "tick latency / TCP floor: {:.2}× (median), {:.2}× (p99); zenoh round trip / TCP floor: {:.2}× (median)\n",
                self.tick.median_us / t.median_us,
                self.tick.p99_us / t.p99_us,
                self.raw.median_us / t.median_us
            )
        });
        format!(
            "| what | median | p99 |\n|---|---|---|\n\
             {floor}\
             | raw zenoh round trip, peer <-> peer, 28 B | {:.1} µs | {:.1} µs |\n\
             | lockstep tick, rescue, 2 agents{} | {:.1} µs | {:.1} µs |\n\
             ticks: {} at {:.0} ticks/s; tick latency / raw round trip: {:.2}× (median), {:.2}× (p99)\n\
             {over_floor}",
            self.raw.median_us,
            self.raw.p99_us,
            if recorder { " + recorder" } else { "" },
            self.tick.median_us,
            self.tick.p99_us,
            self.ticks,
            self.ticks_per_s,
            self.tick.median_us / self.raw.median_us,
            self.tick.p99_us / self.raw.p99_us
        )
    }
}

pub async fn run(cfg: BenchConfig) -> Result<BenchResult> {
    let (bin_dir, pings) = (cfg.bin_dir.clone(), cfg.pings);
    let tcp = tokio::task::spawn_blocking(move || crate::floor::tcp_round_trips(&bin_dir, pings))
        .await
        .map_err(|e| Error::Worker("the TCP floor", e.to_string()))??;
    let tcp = Some(quantiles(tcp));
    let raw = raw_round_trip(&cfg).await?;
    let endpoint = format!("tcp/127.0.0.1:{}", cfg.port);
    let tick = world_via(&cfg, net(Some(&endpoint), None)?, &Far { endpoint, client: false }).await?;
    Ok(BenchResult { tcp, raw, ..tick })
}

/// The two-agent world served here (`near`), its agents (and recorder)
/// reaching it as `far` says; `raw` is left at zero for the caller.
pub(crate) async fn world_via(cfg: &BenchConfig, near: protocol::net::NetConfig, far: &Far) -> Result<BenchResult> {
    let dir = std::env::temp_dir().join(format!("empathy-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    let m = bench_manifest(cfg, &dir)?;
    let file = dir.join("bench.mcap");
    let _ = std::fs::remove_file(&file);
    let children = spawn_population_via(&cfg.bin_dir, &m, cfg.recorder.then_some(file.as_path()), far)?;
    let serve = ServeConfig {
        net: near,
        manifest: m,
        start_timeout: Some(Duration::from_secs(30)),
        results_json: None,
        linger: Duration::from_secs(5),
        verbose: false,
        world_key: None,
    };
    let report = server::run(serve, std::future::pending()).await?;
    for mut c in children {
        let _ = tokio::time::timeout(Duration::from_secs(5), c.wait()).await;
    }
    let _ = std::fs::remove_dir_all(&dir);
    let s = report.timing.summary();
    Ok(BenchResult {
        tcp: None,
        raw: Quantiles { median_us: 0.0, p99_us: 0.0 },
        ticks: s.ticks,
        ticks_per_s: s.ticks_per_s,
        tick: Quantiles { median_us: s.median_us, p99_us: s.p99_us },
    })
}

#[derive(Debug, Clone)]
pub struct ScaleConfig {
    pub bin_dir: PathBuf,
    pub port: u16,
    pub pings: usize,
    /// World sizes (players).
    pub agents: Vec<usize>,
    /// Lockstep ticks per world.
    pub ticks: u32,
    /// The observation window (0: the whole grid).
    pub window: u8,
    pub recorder: bool,
}

/// `recorder watch` on `world`, in a pseudo-terminal of its own (util-linux
/// `script`, which keeps it running when its own input ends); killed when
/// dropped.
fn spawn_watch(bin_dir: &Path, world: &str, endpoint: &str) -> Result<Child> {
    let cmd = format!("{} watch --world {world} --connect {endpoint}", bin_dir.join("recorder").display());
    Command::new("script")
        .args(["-q", "-f", "-e", "-c", &cmd, "/dev/null"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .map_err(Error::io("start `script` (util-linux) for", bin_dir.join("recorder")))
}

/// One world size's figures.
#[derive(Debug, Clone, Copy)]
pub struct ScaleRow {
    pub agents: usize,
    pub side: u8,
    pub drifts: u32,
    pub ticks: u64,
    pub ticks_per_s: f64,
    pub tick: Quantiles,
    /// CPU seconds the env-server used in the run (`None` off Linux).
    pub server_cpu_s: Option<f64>,
    /// CPU seconds the player processes used, summed over them, from
    /// their start to their exit (their zenoh session's opening and the
    /// join included; `None` off Linux or if one could not be read).
    pub players_cpu_s: Option<f64>,
    /// The CPU one bare zenoh round trip cost the pong process in the same
    /// run, in µs (what the ceiling is made of).
    pub bare_cpu_us: Option<f64>,
    /// A bare zenoh star of as many pong processes, run after the world
    /// (what zenoh alone reaches: `crate::star`).
    pub star: Option<crate::star::StarRow>,
}

impl ScaleRow {
    /// The machine's ceiling for this many players, in ticks/s: its cores
    /// over the players' CPU for one bare zenoh round trip each (the pong
    /// process's, measured in the same run).
    pub fn ceiling(&self) -> Option<f64> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
        self.bare_cpu_us.filter(|c| *c > 0.0).map(|c| cores * 1e6 / (self.agents as f64 * c))
    }

    /// The env-server's CPU time per tick, in µs.
    pub fn server_cpu_per_tick_us(&self) -> Option<f64> {
        self.server_cpu_s.filter(|_| self.ticks > 0).map(|c| c * 1e6 / self.ticks as f64)
    }

    /// One player's CPU time per tick, in µs (start-up included: see
    /// [`ScaleRow::players_cpu_s`]).
    pub fn player_cpu_per_tick_us(&self) -> Option<f64> {
        let player_ticks = self.ticks as f64 * self.agents as f64;
        self.players_cpu_s.filter(|_| self.ticks > 0).map(|c| c * 1e6 / player_ticks)
    }
}

/// The head of `bench-scale`'s second table: where each tick's CPU went.
pub const SCALE_CPU_HEAD: &str =
    "| players | env-server CPU per tick | one player's CPU per tick | ÷ a bare round trip's |\n|---|---|---|---|\n";

impl ScaleRow {
    /// Its row of [`SCALE_CPU_HEAD`]'s table: the env-server's CPU per
    /// tick, one player's, that over the CPU of one bare zenoh round trip
    /// (1: the player costs the floor the ceiling is made of).
    pub fn cpu_row(&self) -> String {
        let us = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.0} µs"));
        let player = self.player_cpu_per_tick_us();
        let ratio = player.zip(self.bare_cpu_us.filter(|b| *b > 0.0)).map(|(p, b)| p / b);
        format!(
            "| {} | {} | {} | {} |",
            self.agents,
            us(self.server_cpu_per_tick_us()),
            us(player),
            ratio.map_or("–".to_string(), |r| format!("{r:.1}×")),
        )
    }
}

/// The head of `bench-scale`'s third table: the bare zenoh star beside
/// each world.
pub const STAR_HEAD: &str = "| players | bare star ticks/s | of the ceiling | the world ÷ the bare star | hub CPU per spoke | a spoke's CPU per tick | ÷ a bare round trip's |\n|---|---|---|---|---|---|---|\n";

impl ScaleRow {
    /// Its row of [`STAR_HEAD`]'s table (dashes if no star ran).
    pub fn star_row(&self) -> String {
        let Some(star) = self.star else {
            return format!("| {} | – | – | – | – | – | – |", self.agents);
        };
        let us = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.1} µs"));
        let share = self.ceiling().map_or("–".to_string(), |c| format!("{:.0} %", 100.0 * star.ticks_per_s / c));
        let spoke = star.spoke_cpu_per_tick_us();
        let ratio = spoke.zip(self.bare_cpu_us.filter(|b| *b > 0.0)).map(|(p, b)| p / b);
        format!(
            "| {} | {:.0} | {} | {:.0} % | {} | {} | {} |",
            self.agents,
            star.ticks_per_s,
            share,
            100.0 * self.ticks_per_s / star.ticks_per_s,
            us(star.hub_cpu_per_spoke_us()),
            us(spoke),
            ratio.map_or("–".to_string(), |r| format!("{r:.1}×")),
        )
    }
}

/// The head of `bench-scale`'s markdown table.
pub const SCALE_HEAD: &str = "| players | grid | drifts | ticks | ticks/s | ceiling ticks/s | of the ceiling | tick median | tick p99 | median per player |\n|---|---|---|---|---|---|---|---|---|---|\n";

impl ScaleRow {
    /// Its row of [`SCALE_HEAD`]'s table.
    pub fn table_row(&self) -> String {
        format!(
            "| {} | {}×{} | {} | {} | {:.0} | {} | {} | {:.0} µs | {:.0} µs | {:.1} µs |",
            self.agents,
            self.side,
            self.side,
            self.drifts,
            self.ticks,
            self.ticks_per_s,
            self.ceiling().map_or("–".to_string(), |c| format!("{c:.0}")),
            self.ceiling().map_or("–".to_string(), |c| format!("{:.0} %", 100.0 * self.ticks_per_s / c)),
            self.tick.median_us,
            self.tick.p99_us,
            self.tick.median_us / self.agents as f64
        )
    }
}

/// The line under `bench-scale`'s table: the view and the raw round trip
/// (the ceiling column: the machine's cores over N × the CPU one bare
/// zenoh round trip cost the pong process in that run).
pub fn scale_footer(window: u8, recorder: bool, raw: &Quantiles) -> String {
    let view = if window == 0 { "full view".to_string() } else { format!("{0}×{0} view", window) };
    format!(
        "snowdrift, random players, {view}{}; raw zenoh round trip in the same run: median {:.1} µs, p99 {:.1} µs",
        if recorder { ", with a recorder" } else { "" },
        raw.median_us,
        raw.p99_us
    )
}

/// The grid side and drifts for `n` players, in proportion to 3 players on
/// 8×8 with 10 drifts.
pub fn scaled_world(n: usize) -> (u8, u32) {
    let side = ((64.0 * n as f64 / 3.0).sqrt().ceil() as u32).clamp(3, 255) as u8;
    let drifts = ((10.0 * n as f64 / 3.0).round() as u32).max(1);
    (side, drifts)
}

fn scale_manifest(cfg: &ScaleConfig, n: usize, dir: &Path) -> Result<Manifest> {
    let (side, drifts) = scaled_world(n);
    let mut text = format!(
        r#"# generated by env-server bench-scale
[world]
id = "bench-scale-{n}"
scenario = "snowdrift"
seed = 1
episodes = {episodes}
[network]
endpoint = "tcp/127.0.0.1:{port}"
[recorder]
required = {recorder}
[self_experience]
steps = 0
[snowdrift]
grid = {{ w = {side}, h = {side} }}
drifts = {drifts}
window = {window}
step_limit = 100
"#,
        episodes = cfg.ticks.div_ceil(100),
        port = cfg.port,
        recorder = cfg.recorder,
        window = cfg.window,
    );
    for i in 0..n {
        text.push_str(&format!("[[slots]]\nname = \"p{i}\"\nrole = \"player\"\nagent = {{ kind = \"random\" }}\n"));
    }
    let path = dir.join(format!("scale-{n}.toml"));
    std::fs::write(&path, &text).map_err(Error::io("write", &path))?;
    Ok(Manifest::parse(&text, &path)?)
}

/// One run of the `n`-player world, with `recorder watch` on it or not;
/// also the CPU seconds the view used.
async fn scale_run(cfg: &ScaleConfig, n: usize, dir: &Path, watch: bool) -> Result<(ScaleRow, Option<f64>)> {
    let m = scale_manifest(cfg, n, dir)?;
    let endpoint = m.network.endpoint.clone();
    let file = dir.join(format!("scale-{n}.mcap"));
    let _ = std::fs::remove_file(&file);
    let children = spawn_population(&cfg.bin_dir, &m, cfg.recorder.then_some(file.as_path()))?;
    let view = if watch { Some(spawn_watch(&cfg.bin_dir, m.world.id.as_str(), &endpoint)?) } else { None };
    let serve = ServeConfig {
        net: net(Some(&endpoint), None)?,
        manifest: m,
        start_timeout: Some(Duration::from_secs(120)),
        results_json: None,
        linger: Duration::from_secs(5),
        verbose: false,
        world_key: None,
    };
    let cpu_before = cpu_seconds("self");
    let report = server::run(serve, std::future::pending()).await?;
    // This process is the env-server (its zenoh threads included).
    let server_cpu_s = cpu_before.zip(cpu_seconds("self")).map(|(a, b)| b - a);
    // Read before they are reaped (an exited child's times stay in /proc
    // until then): every player's CPU from its start to its exit.
    let mut players_cpu_s = Some(0.0);
    for mut c in children {
        let _ = tokio::time::timeout(Duration::from_secs(10), async {
            // Not `try_wait`, which would reap it.
            while is_running(c.id()) {
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
        })
        .await;
        let cpu = c.id().and_then(|pid| cpu_seconds(&pid.to_string()));
        players_cpu_s = players_cpu_s.zip(cpu).map(|(a, b)| a + b);
        let _ = tokio::time::timeout(Duration::from_secs(10), c.wait()).await;
    }
    if cfg.recorder {
        // The sum holds the recorder's CPU too: not the players'.
        players_cpu_s = None;
    }
    let mut view_cpu_s = None;
    if let Some(mut w) = view {
        view_cpu_s = w.id().and_then(tree_cpu_seconds);
        let _ = w.kill().await;
    }
    let s = report.timing.summary();
    let (side, drifts) = scaled_world(n);
    let row = ScaleRow {
        agents: n,
        side,
        drifts,
        ticks: s.ticks,
        ticks_per_s: s.ticks_per_s,
        tick: Quantiles { median_us: s.median_us, p99_us: s.p99_us },
        server_cpu_s,
        players_cpu_s,
        bare_cpu_us: None,
        star: None,
    };
    Ok((row, view_cpu_s))
}

/// Runs one world per size in `cfg.agents`, after one raw round trip.
pub async fn scale(cfg: ScaleConfig, mut each: impl FnMut(&ScaleRow)) -> Result<(Quantiles, Vec<ScaleRow>)> {
    let (raw, pong_cpu_us) = raw(&cfg.bin_dir, cfg.port, cfg.pings).await?;
    let dir = std::env::temp_dir().join(format!("empathy-bench-scale-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    let mut rows = Vec::new();
    for &n in &cfg.agents {
        let (mut row, _) = scale_run(&cfg, n, &dir, false).await?;
        row.bare_cpu_us = pong_cpu_us;
        row.star = Some(crate::star::run(&cfg.bin_dir, cfg.port, n, u64::from(cfg.ticks)).await?);
        each(&row);
        rows.push(row);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok((raw, rows))
}

/// One pair of `bench-watch`: the same world without the view and with it.
#[derive(Debug, Clone, Copy)]
pub struct WatchPair {
    pub without: ScaleRow,
    pub with: ScaleRow,
    /// CPU seconds the view (`script` and `recorder watch`) used in its run.
    pub view_cpu_s: Option<f64>,
}

impl WatchPair {
    /// Ticks/s with the view as a fraction of ticks/s without it.
    pub fn ratio(&self) -> f64 {
        self.with.ticks_per_s / self.without.ticks_per_s
    }
}

/// What `recorder watch` costs an `n`-player world: `pairs` pairs of runs,
/// without and with the view, their order alternating so that a drift in
/// the machine's load falls on both sides. Runs on a shared machine vary
/// by 10-20 % from one to the next, more than the effect measured, so one
/// pair says little: the paired ratios' mean and its confidence interval
/// are the figure.
pub async fn watch_cost(
    cfg: ScaleConfig,
    n: usize,
    pairs: usize,
    mut each: impl FnMut(usize, &WatchPair),
) -> Result<Vec<WatchPair>> {
    let dir = std::env::temp_dir().join(format!("empathy-bench-watch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    let mut out = Vec::new();
    for i in 0..pairs {
        let (without, (with, view_cpu_s)) = if i % 2 == 0 {
            let (a, _) = scale_run(&cfg, n, &dir, false).await?;
            (a, scale_run(&cfg, n, &dir, true).await?)
        } else {
            let b = scale_run(&cfg, n, &dir, true).await?;
            (scale_run(&cfg, n, &dir, false).await?.0, b)
        };
        let p = WatchPair { without, with, view_cpu_s };
        each(i + 1, &p);
        out.push(p);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(out)
}

/// The head of `bench-watch`'s markdown table.
pub const WATCH_HEAD: &str = "| pair | ticks/s without | ticks/s with | with / without | env-server CPU per tick without | with | the view's CPU |\n|---|---|---|---|---|---|---|\n";

impl WatchPair {
    /// Its row of [`WATCH_HEAD`]'s table.
    pub fn table_row(&self, i: usize) -> String {
        format!(
            "| {i} | {:.0} | {:.0} | {:.3} | {} | {} | {} |",
            self.without.ticks_per_s,
            self.with.ticks_per_s,
            self.ratio(),
            us(self.without.server_cpu_per_tick_us()),
            us(self.with.server_cpu_per_tick_us()),
            self.view_share()
                .map_or("–".to_string(), |(s, share)| format!("{s:.2} s, {:.1} % of one core", 100.0 * share))
        )
    }

    /// The view's CPU seconds and their share of one core over the run
    /// with it (the run's ticks at its rate).
    pub fn view_share(&self) -> Option<(f64, f64)> {
        let cpu = self.view_cpu_s?;
        let wall = self.with.ticks as f64 / self.with.ticks_per_s;
        (wall > 0.0).then_some((cpu, cpu / wall))
    }
}

fn us(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |x| format!("{x:.0} µs"))
}

/// The lines under `bench-watch`'s table: means, the paired ratio with its
/// 95 % confidence interval, and whether the 5 % target holds.
pub fn watch_footer(pairs: &[WatchPair]) -> String {
    let mean = |f: &dyn Fn(&WatchPair) -> f64| protocol::stats::mean_sd(pairs.iter().map(f)).map_or(f64::NAN, |m| m.0);
    let ratios: Vec<f64> = pairs.iter().map(WatchPair::ratio).collect();
    let mut out = format!(
        "mean ticks/s: {:.1} without the view, {:.1} with it, over {} pairs",
        mean(&|p| p.without.ticks_per_s),
        mean(&|p| p.with.ticks_per_s),
        pairs.len()
    );
    if let Some((m, h)) = protocol::stats::mean_ci95(&ratios) {
        let verdict = if m - h >= 0.95 {
            "within 5 % (the whole interval above 0.95)"
        } else if m + h < 0.95 {
            "more than 5 % slower (the whole interval below 0.95)"
        } else if m >= 0.95 {
            "within 5 % on the mean, but the interval reaches below 0.95: more pairs would decide"
        } else {
            "more than 5 % slower on the mean, but the interval reaches above 0.95: more pairs would decide"
        };
        out.push_str(&format!("\npaired ratio with / without: {m:.3}, 95 % CI {:.3}–{:.3}: {verdict}", m - h, m + h));
    }
    let server =
        |f: &dyn Fn(&WatchPair) -> Option<f64>| protocol::stats::mean_sd(pairs.iter().filter_map(f)).map(|m| m.0);
    if let (Some(a), Some(b)) =
        (server(&|p| p.without.server_cpu_per_tick_us()), server(&|p| p.with.server_cpu_per_tick_us()))
    {
        out.push_str(&format!("\nthe env-server's CPU per tick: {a:.0} µs without the view, {b:.0} µs with it"));
    }
    let shares: Vec<f64> = pairs.iter().filter_map(|p| p.view_share().map(|s| s.1)).collect();
    if let Some((m, _)) = protocol::stats::mean_sd(shares.iter().copied()) {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        out.push_str(&format!(
            "\nthe view's own CPU: {:.1} % of one core on average ({:.1} % of this machine's {cores}): what it takes from a world bound by the CPU, beside the env-server's copying",
            100.0 * m,
            100.0 * m / cores as f64
        ));
    }
    out
}
