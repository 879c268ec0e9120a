//! A bare zenoh star, `bench-scale`'s yardstick beside each world: this
//! process (the hub, listening as the env-server does) and N pong processes
//! (the spokes, connected as agents, `env-server bench-pong --index I`),
//! each on a key of its own. A tick is one 28-byte ping to every spoke and
//! all N answers back: no world, no codec, no signatures. What zenoh alone
//! lets N players reach on this machine, measured in the same run as the
//! world (docs/benchmarks.md: the worlds measured beside it reached 63-73 %
//! of its ticks/s).

use crate::pong::{net, spoke_key, PING, PONG};
use crate::procfs::cpu_seconds;
use runtime::error::{Error, Result};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use tokio::process::{Child, Command};
use zenoh::qos::CongestionControl;

/// One bare star's figures.
#[derive(Debug, Clone, Copy)]
pub struct StarRow {
    pub spokes: usize,
    /// Timed ticks (a tenth more ran first, to warm up).
    pub ticks: u64,
    pub ticks_per_s: f64,
    /// The hub's CPU seconds over the timed ticks (`None` off Linux).
    pub hub_cpu_s: Option<f64>,
    /// The spokes' CPU seconds over the timed ticks, summed.
    pub spokes_cpu_s: Option<f64>,
}

impl StarRow {
    /// The hub's CPU per spoke and tick, in µs.
    pub fn hub_cpu_per_spoke_us(&self) -> Option<f64> {
        self.hub_cpu_s.map(|c| self.per_spoke_tick_us(c))
    }

    /// One spoke's CPU per tick, in µs.
    pub fn spoke_cpu_per_tick_us(&self) -> Option<f64> {
        self.spokes_cpu_s.map(|c| self.per_spoke_tick_us(c))
    }

    fn per_spoke_tick_us(&self, cpu_s: f64) -> f64 {
        cpu_s * 1e6 / (self.ticks as f64 * self.spokes as f64)
    }
}

/// Runs a star of `spokes` pong processes for `ticks` timed ticks, the hub
/// listening on `port`.
pub async fn run(bin_dir: &Path, port: u16, spokes: usize, ticks: u64) -> Result<StarRow> {
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let session = net(Some(&endpoint), None)?.open().await?;
    let err = Error::zenoh;
    let mut pubs = Vec::with_capacity(spokes);
    for i in 0..spokes {
        let p = session
            .declare_publisher(spoke_key(PING, Some(i)))
            .congestion_control(CongestionControl::Block)
            .express(true)
            .await
            .map_err(err("the bare star"))?;
        pubs.push(p);
    }
    let sub = session.declare_subscriber(format!("{PONG}/*")).await.map_err(err("the bare star"))?;
    let mut children: Vec<Child> = Vec::with_capacity(spokes);
    for i in 0..spokes {
        let c = Command::new(bin_dir.join("env-server"))
            .args(["bench-pong", &endpoint, "--index", &i.to_string()])
            .stdin(Stdio::null())
            .kill_on_drop(true)
            .spawn()
            .map_err(Error::io("start a pong process", bin_dir.join("env-server")))?;
        children.push(c);
    }
    let started = Instant::now();
    for p in &pubs {
        while !p.matching_status().await.map_err(err("the bare star"))?.matching() {
            if started.elapsed() > Duration::from_secs(60) {
                return Err(Error::Worker("the bare star", format!("{spokes} pongs did not all connect within 60 s")));
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }
    let pids: Vec<String> = children.iter().filter_map(|c| c.id()).map(|p| p.to_string()).collect();
    let spokes_cpu = || pids.iter().map(|p| cpu_seconds(p)).sum::<Option<f64>>();
    let payload = vec![1u8; 28];
    let mut timed = None;
    for t in 0..ticks + ticks / 10 {
        if t == ticks / 10 {
            timed = Some((Instant::now(), cpu_seconds("self"), spokes_cpu()));
        }
        for p in &pubs {
            p.put(payload.clone()).await.map_err(err("the bare star"))?;
        }
        for _ in 0..spokes {
            tokio::time::timeout(Duration::from_secs(5), sub.recv_async())
                .await
                .map_err(|_| Error::Worker("the bare star", "a pong did not answer within 5 s".to_string()))?
                .map_err(err("the bare star"))?;
        }
    }
    let (t0, hub0, spokes0) = timed.expect("at least one timed tick");
    let wall = t0.elapsed().as_secs_f64();
    let (hub1, spokes1) = (cpu_seconds("self"), spokes_cpu());
    for p in &pubs {
        p.put(vec![0xff]).await.map_err(err("the bare star"))?;
    }
    for mut c in children {
        let _ = tokio::time::timeout(Duration::from_secs(5), c.wait()).await;
    }
    session.close().await.map_err(err("the bare star"))?;
    Ok(StarRow {
        spokes,
        ticks,
        ticks_per_s: ticks as f64 / wall,
        hub_cpu_s: hub0.zip(hub1).map(|(a, b)| b - a),
        spokes_cpu_s: spokes0.zip(spokes1).map(|(a, b)| b - a),
    })
}
