//! `env-server bench-routers`: the two-agent rescue world's tick latency
//! and ticks/s in the peer star, through one zenoh router and through two
//! linked routers, each beside the raw round trip over the same path,
//! measured in one run.
//!
//! The near side (this process: the pinger, then the env-server) and the
//! far side (the pong process, then the agents) are the same in each
//! topology; only the path between them changes: straight (peers), via
//! router A (both clients of A), via A and B (near a client of A, far of B,
//! B linked to A; then the same with that link carried over mutual TLS by a
//! pair of `env-server tunnel` ends). The routers and tunnel ends are child
//! processes on loopback.

use crate::pong::client_net;
use crate::zenoh::{raw_via, world_via, BenchConfig, BenchResult, Far, Quantiles};
use runtime::error::{Error, Result};
use std::process::Stdio;
use tokio::process::{Child, Command};

/// The path between the two sides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topology {
    Star,
    OneRouter,
    TwoRouters,
    TwoRoutersTls,
}

impl Topology {
    pub const ALL: [Topology; 4] = [Topology::Star, Topology::OneRouter, Topology::TwoRouters, Topology::TwoRoutersTls];

    pub fn label(self) -> &'static str {
        match self {
            Topology::Star => "peer star (no router)",
            Topology::OneRouter => "through one router",
            Topology::TwoRouters => "through two linked routers",
            Topology::TwoRoutersTls => "through two routers linked over a TLS tunnel",
        }
    }
}

fn router(cfg: &BenchConfig, listen: &str, link: Option<&str>) -> Result<Child> {
    let mut args = vec!["router".to_string(), "--listen".to_string(), listen.to_string()];
    if let Some(l) = link {
        args.extend(["--connect".to_string(), l.to_string()]);
    }
    child(cfg, &args)
}

/// The two ends of a TLS tunnel from `dial` (`HOST:PORT`, plain TCP) to
/// `forward` through `accept`, with certificates issued into `pki`.
fn tunnel(cfg: &BenchConfig, pki: &std::path::Path, dial: &str, accept: &str, forward: &str) -> Result<Vec<Child>> {
    let _ = std::fs::remove_dir_all(pki);
    deploy::tls::issue(pki, &["a".into(), "b".into()], 1)
        .map_err(|e| Error::usage(format!("the benchmark's certificates: {e}")))?;
    let files = |name: &str| {
        let f = |file: String| pki.join(file).display().to_string();
        [
            "--cert".into(),
            f(format!("{name}.pem")),
            "--key".into(),
            f(format!("{name}.key")),
            "--ca".into(),
            f("ca.pem".into()),
        ]
    };
    let s = |x: &str| x.to_string();
    let mut a = vec![s("tunnel"), s("accept"), s("--listen"), s(accept), s("--forward"), s(forward)];
    a.extend(files("a"));
    let mut d = vec![s("tunnel"), s("dial"), s("--listen"), s(dial), s("--to"), s(accept), s("--server-name"), s("a")];
    d.extend(files("b"));
    Ok(vec![child(cfg, &a)?, child(cfg, &d)?])
}

fn child(cfg: &BenchConfig, args: &[String]) -> Result<Child> {
    Command::new(cfg.bin_dir.join("env-server"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .kill_on_drop(true)
        .spawn()
        .map_err(Error::io("start", cfg.bin_dir.join("env-server")))
}

/// One topology's figures: the raw round trip and the world, both over
/// the same path.
pub async fn measure(cfg: &BenchConfig, t: Topology) -> Result<BenchResult> {
    let ep = |offset: u16| format!("tcp/127.0.0.1:{}", cfg.port + offset);
    let mut routers = Vec::new();
    let pki = std::env::temp_dir().join(format!("bench-routers-pki-{}", std::process::id()));
    let (near, far) = match t {
        // `env-server bench` itself.
        Topology::Star => return crate::zenoh::run(cfg.clone()).await,
        Topology::OneRouter => {
            routers.push(router(cfg, &ep(1), None)?);
            (client_net(&ep(1))?, Far { endpoint: ep(1), client: true })
        }
        Topology::TwoRouters => {
            routers.push(router(cfg, &ep(1), None)?);
            routers.push(router(cfg, &ep(2), Some(&ep(1)))?);
            (client_net(&ep(1))?, Far { endpoint: ep(2), client: true })
        }
        Topology::TwoRoutersTls => {
            let addr = |offset: u16| format!("127.0.0.1:{}", cfg.port + offset);
            routers.extend(tunnel(cfg, &pki, &addr(3), &addr(4), &addr(1))?);
            routers.push(router(cfg, &ep(1), None)?);
            routers.push(router(cfg, &ep(2), Some(&ep(3)))?);
            (client_net(&ep(1))?, Far { endpoint: ep(2), client: true })
        }
    };
    let measured = async {
        let raw = raw_via(&cfg.bin_dir, near.clone(), &far, cfg.pings).await?.0;
        let world = world_via(cfg, near, &far).await?;
        Ok(BenchResult { raw, ..world })
    }
    .await;
    for mut r in routers {
        let _ = r.kill().await;
    }
    let _ = std::fs::remove_dir_all(&pki);
    measured
}

/// The head of `bench-routers`' markdown table.
pub const HEAD: &str = "| path | raw round trip median | raw p99 | tick median | tick p99 | ticks/s | tick / raw (median) |\n|---|---|---|---|---|---|---|\n";

/// Its row of [`HEAD`]'s table.
pub fn row(t: Topology, r: &BenchResult) -> String {
    let q = |x: &Quantiles| (x.median_us, x.p99_us);
    let ((rm, rp), (tm, tp)) = (q(&r.raw), q(&r.tick));
    format!(
        "| {} | {rm:.1} µs | {rp:.1} µs | {tm:.1} µs | {tp:.1} µs | {:.0} | {:.2}× |",
        t.label(),
        r.ticks_per_s,
        tm / rm
    )
}
