//! A soak with faults: two worlds run for a while under a seeded schedule
//! of `kill -9`s, restarts and link cuts, and what must hold is checked at
//! the end from the recordings and the processes' logs.
//!
//! - World `rescue`: the demo's shape (env-server, helper, wanderer, a
//!   recorder with `--follow`), peer star on loopback.
//! - World `snow`: snowdrift with 8 players behind two routers, `a` (the
//!   env-server, players 1-4) and `b` (players 5-8 and the recorder), `b`
//!   linked to `a` through the test proxy, which the schedule cuts.
//!
//! Faults (one every 10-30 s, drawn from the seed): an agent, a recorder or
//! an env-server killed and started again 0.5-3 s later, router `b` killed
//! and started again, the link cut for 2-6 s. Each has a window (from the
//! fault to a little after its repair) in which the world may miss ticks
//! in the recordings or leave a slot empty; outside every window it may
//! not.
//!
//! Checked at the end and printed (`Report`): every tick of every session,
//! from 0 to the last one recorded, is in a recording or inside a window
//! (ticks a killed env-server counted after the last one any recorder got
//! are not known, so not checked); every recording reads (a cut one
//! only if its recorder was killed); no slot is empty outside a window; no
//! agent was refused; the resident memory of each long-lived process,
//! sampled every 5 s, shows no growth over the run's last two thirds.
//!
//! `cargo run --release -p integration-tests --bin soak -- --minutes 30`
//! runs the long one (docs/benchmarks.md); the `it` suite runs one minute.

use crate::proxy::Proxy;
use crate::{free_port, Proc, Scratch};
use protocol::keys;
use protocol::{decode, ActSource, Applied, SlotName, WorldId};
use rand::{Rng, SeedableRng};
use recording::reader::Recording;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// What a soak is asked to do.
#[derive(Debug, Clone)]
pub struct SoakConfig {
    pub duration: Duration,
    pub seed: u64,
}

/// A fault and the wall-clock window (ns since the epoch) it may cost.
#[derive(Debug, Clone)]
pub struct Fault {
    pub what: String,
    pub world: &'static str,
    pub from_ns: u64,
    pub to_ns: u64,
}

/// What the soak found.
#[derive(Debug, Default)]
pub struct Report {
    pub faults: Vec<Fault>,
    /// Per world: sessions, ticks recorded, ticks missing inside a window.
    pub ticks: BTreeMap<&'static str, (usize, u64, u64)>,
    pub recordings: usize,
    /// Every broken invariant, said in words.
    pub violations: Vec<String>,
    /// Per process role: (first, last, peak) resident MiB over the run's
    /// last two thirds, and its least-squares growth in MiB per minute.
    pub memory: BTreeMap<String, (f64, f64, f64, f64)>,
}

impl Report {
    pub fn print(&self) {
        println!("faults: {}", self.faults.len());
        for f in &self.faults {
            println!("  {} ({})", f.what, f.world);
        }
        for (w, (sessions, ticks, excused)) in &self.ticks {
            println!("world {w}: {sessions} sessions, {ticks} ticks recorded, {excused} missing inside fault windows");
        }
        println!("recordings read: {}", self.recordings);
        println!("resident memory over the last two thirds (MiB: first, last, peak; growth MiB/min):");
        for (role, (first, last, peak, slope)) in &self.memory {
            println!("  {role:18} {first:7.1} {last:7.1} {peak:7.1} {slope:+7.2}");
        }
        if self.violations.is_empty() {
            println!("every invariant held");
        }
        for v in &self.violations {
            println!("VIOLATION: {v}");
        }
    }
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// One restartable process of the soak: how to start it again, and its
/// current incarnation.
struct Part {
    role: String,
    world: &'static str,
    bin: &'static str,
    args: Vec<String>,
    proc: Option<Proc>,
    starts: u32,
}

impl Part {
    fn start(&mut self, s: &Scratch) {
        self.starts += 1;
        let name = format!("{}-{}", self.role.replace('/', "-"), self.starts);
        let args: Vec<&str> = self.args.iter().map(String::as_str).collect();
        self.proc = Some(Proc::spawn(s, &name, self.bin, &args));
    }

    fn kill9(&mut self) {
        if let Some(p) = self.proc.as_mut() {
            p.kill9();
        }
    }

    fn stop(&mut self) {
        if let Some(p) = self.proc.as_ref() {
            let _ = std::process::Command::new("kill").args(["-TERM", &p.pid().to_string()]).status();
        }
    }
}

/// The resident memory of `pid`, in MiB (`None` once it is gone).
fn rss_mib(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: f64 = status.lines().find(|l| l.starts_with("VmRSS:"))?.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn rescue_manifest(s: &Scratch, world: &str, port: u16) -> PathBuf {
    crate::demo_manifest(s, world, port, 1_000_000, "pace_ms = 5")
}

fn snow_manifest(s: &Scratch, world: &str, port: u16) -> PathBuf {
    let mut text = format!(
        "[world]\nid = \"{world}\"\nscenario = \"snowdrift\"\nseed = 3\nepisodes = 1000000\n\n\
         [network]\nendpoint = \"tcp/127.0.0.1:{port}\"\n\n[timing]\naction_deadline_ms = 2000\npace_ms = 10\nmissed_limit = 3\n\n\
         [recorder]\nrequired = true\n\n[self_experience]\nsteps = 0\n\n\
         [snowdrift]\ngrid = {{ w = 8, h = 8 }}\ndrifts = 10\nstep_limit = 100\n"
    );
    for i in 1..=8 {
        let kind = if i % 2 == 0 { "random" } else { "clearer" };
        text.push_str(&format!("\n[[slots]]\nname = \"p{i}\"\nrole = \"player\"\nagent = {{ kind = \"{kind}\" }}\n"));
    }
    let path = s.path(&format!("{world}.toml"));
    std::fs::write(&path, text).expect("write the snowdrift manifest");
    path
}

// Where each process is in the soak's list (the agents follow them).
const ROUTER_B: usize = 1;
const RESCUE_SERVER: usize = 2;
const RESCUE_RECORDER: usize = 3;
const SNOW_SERVER: usize = 4;
const SNOW_RECORDER: usize = 5;

/// Runs the soak; the scratch directory keeps every log and recording.
pub fn run(cfg: &SoakConfig, s: &Scratch) -> Report {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(cfg.seed);
    let tag = format!("{}-{}", std::process::id(), cfg.seed);
    let (rescue_w, snow_w) = (format!("soak-rescue-{tag}"), format!("soak-snow-{tag}"));
    let rescue_port = free_port();
    let rescue_ep = format!("tcp/127.0.0.1:{rescue_port}");
    let rescue_m = rescue_manifest(s, &rescue_w, rescue_port);
    let snow_m = snow_manifest(s, &snow_w, free_port());
    let (ra_port, rb_port) = (free_port(), free_port());
    let (ra, rb) = (format!("tcp/127.0.0.1:{ra_port}"), format!("tcp/127.0.0.1:{rb_port}"));
    let a_addr: std::net::SocketAddr = format!("127.0.0.1:{ra_port}").parse().expect("addr");
    let proxy = Proxy::start("127.0.0.1:0", a_addr);
    let (rescue_dir, snow_dir) = (s.path("rec-rescue"), s.path("rec-snow"));
    let strs = |v: &[&str]| v.iter().map(|a| a.to_string()).collect::<Vec<_>>();
    let part = |role: &str, world: &'static str, bin: &'static str, args: Vec<String>| Part {
        role: role.to_string(),
        world,
        bin,
        args,
        proc: None,
        starts: 0,
    };
    let rescue_client = ["--world", &rescue_w, "--connect", &rescue_ep];
    // The rescue world's slots, as its manifest names them.
    let rescue_slots: Vec<String> = worlds::Manifest::load(&rescue_m)
        .expect("the demo manifest")
        .slots
        .iter()
        .map(|x| x.name.to_string())
        .collect();
    let mut parts = vec![
        part("router-a", "snow", "env-server", strs(&["router", "--listen", &ra])),
        part("router-b", "snow", "env-server", strs(&["router", "--listen", &rb, "--connect", &proxy.endpoint()])),
        part("rescue/server", "rescue", "env-server", strs(&["serve", rescue_m.to_str().unwrap_or_default()])),
        part(
            "rescue/recorder",
            "rescue",
            "recorder",
            strs(
                &[&["record", "--follow", "--dir", rescue_dir.to_str().unwrap_or_default()][..], &rescue_client[..]]
                    .concat(),
            ),
        ),
        part(
            "snow/server",
            "snow",
            "env-server",
            strs(&["serve", snow_m.to_str().unwrap_or_default(), "--mode", "client", "--connect", &ra]),
        ),
        part(
            "snow/recorder",
            "snow",
            "recorder",
            strs(&[
                "record",
                "--follow",
                "--dir",
                snow_dir.to_str().unwrap_or_default(),
                "--world",
                &snow_w,
                "--mode",
                "client",
                "--connect",
                &rb,
            ]),
        ),
    ];
    for slot in &rescue_slots {
        let args = strs(&[&rescue_client[..], &["--slot", slot]].concat());
        parts.push(part(&format!("rescue/{slot}"), "rescue", "agent", args));
    }
    for i in 1..=8 {
        let router = if i <= 4 { &ra } else { &rb };
        let slot = format!("p{i}");
        let args = strs(&["--world", &snow_w, "--slot", &slot, "--mode", "client", "--connect", router]);
        parts.push(part(&format!("snow/{slot}"), "snow", "agent", args));
    }
    for p in parts.iter_mut() {
        p.start(s);
    }
    let started = Instant::now();
    let mut report = Report::default();
    let mut samples: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut next_sample = Instant::now();
    let mut next_fault = Instant::now() + Duration::from_secs(rng.gen_range(10..30));
    // The agents' and recorders' restarts are what may be killed; the
    // routers and servers too, by their own faults.
    while started.elapsed() < cfg.duration {
        if Instant::now() >= next_sample {
            let t = started.elapsed().as_secs_f64();
            for p in &parts {
                if let Some(mib) = p.proc.as_ref().and_then(|x| rss_mib(x.pid())) {
                    samples.entry(p.role.clone()).or_default().push((t, mib));
                }
            }
            next_sample += Duration::from_secs(5);
        }
        if Instant::now() >= next_fault {
            let pick = rng.gen_range(0..100u32);
            let from_ns = now_ns();
            let pause = Duration::from_millis(rng.gen_range(500..3000));
            let agents: Vec<usize> = (0..parts.len()).filter(|&i| parts[i].bin == "agent").collect();
            // kill -9 part `i`, start it again after `pause`: what it was,
            // its world, and how long after the restart its window lasts.
            let mut restart = |i: usize, after_s: u64| {
                parts[i].kill9();
                std::thread::sleep(pause);
                parts[i].start(s);
                (format!("kill -9 {} and restart after {:?}", parts[i].role, pause), parts[i].world, after_s)
            };
            let (what, world, extra) = if pick < 55 {
                // An agent.
                let i = agents[rng.gen_range(0..agents.len())];
                restart(i, 10)
            } else if pick < 70 {
                restart(if rng.gen_bool(0.5) { RESCUE_RECORDER } else { SNOW_RECORDER }, 10)
            } else if pick < 82 {
                restart(if rng.gen_bool(0.5) { RESCUE_SERVER } else { SNOW_SERVER }, 20)
            } else if pick < 91 {
                restart(ROUTER_B, 20)
            } else {
                let cut = Duration::from_millis(rng.gen_range(2000..6000));
                proxy.cut();
                std::thread::sleep(cut);
                proxy.heal();
                (format!("cut the link b-a for {cut:?}"), "snow", 20)
            };
            let to_ns = now_ns() + extra * 1_000_000_000;
            report.faults.push(Fault { what, world, from_ns, to_ns });
            next_fault = Instant::now() + Duration::from_secs(rng.gen_range(10..30));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    // The end: the servers first (their sessions end, the recorders close
    // their files), then everyone else.
    for i in [RESCUE_SERVER, SNOW_SERVER] {
        parts[i].stop();
    }
    std::thread::sleep(Duration::from_secs(8));
    for p in parts.iter_mut() {
        p.stop();
    }
    std::thread::sleep(Duration::from_secs(3));
    for p in parts.iter_mut() {
        p.kill9();
    }
    let rescue_slots: Vec<&str> = rescue_slots.iter().map(String::as_str).collect();
    check_recordings(&mut report, "rescue", &rescue_w, &rescue_dir, &rescue_slots);
    let players: Vec<String> = (1..=8).map(|i| format!("p{i}")).collect();
    let players: Vec<&str> = players.iter().map(String::as_str).collect();
    check_recordings(&mut report, "snow", &snow_w, &snow_dir, &players);
    check_logs(&mut report, s);
    check_memory(&mut report, &samples, cfg.duration);
    report
}

/// Whether `ns` lies in a fault window of `world`.
fn excused(faults: &[Fault], world: &str, ns: u64) -> bool {
    faults.iter().any(|f| f.world == world && f.from_ns <= ns && ns <= f.to_ns)
}

/// The recordings of one world: each reads; every session's ticks are
/// there but inside fault windows; no slot empty outside them.
fn check_recordings(report: &mut Report, name: &'static str, world: &str, dir: &Path, slots: &[&str]) {
    let w = WorldId::new(world).expect("id");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "mcap")).collect()
        })
        .unwrap_or_default();
    files.sort();
    // Per session: tick -> its log time.
    let mut sessions: BTreeMap<u64, BTreeMap<u64, u64>> = BTreeMap::new();
    for f in &files {
        let r = match Recording::read(f) {
            Ok(r) => r,
            Err(e) => {
                report.violations.push(format!("{}: {e}", f.display()));
                continue;
            }
        };
        report.recordings += 1;
        // The session's id, from the file's metadata (a late recorder's
        // file has no session start message).
        let Some(session) =
            r.meta("session").and_then(|m| m.get("session")).and_then(|s| u64::from_str_radix(s, 16).ok())
        else {
            report.violations.push(format!("{}: no session metadata", f.display()));
            continue;
        };
        let ticks = sessions.entry(session).or_default();
        for m in r.topic(&keys::truth(&w)) {
            if let Ok(t) = decode::<protocol::Truth>(&m.data) {
                ticks.entry(t.tick).or_insert(m.log_time_ns);
            }
        }
        // A slot empty (filled as vacant) outside every window.
        for slot in slots {
            let Ok(sn) = SlotName::new(*slot) else { continue };
            for m in r.topic(&keys::shown(&w, &sn)) {
                if let Ok(a) = decode::<Applied>(&m.data) {
                    if a.source == ActSource::Vacant && !excused(&report.faults, name, m.log_time_ns) {
                        report.violations.push(format!(
                            "world {name}: slot {slot} empty at tick {} outside every fault window ({})",
                            a.tick,
                            f.display()
                        ));
                        break;
                    }
                }
            }
        }
    }
    let mut recorded = 0u64;
    let mut missing_excused = 0u64;
    for (session, ticks) in &sessions {
        recorded += ticks.len() as u64;
        let ks: Vec<(u64, u64)> = ticks.iter().map(|(k, v)| (*k, *v)).collect();
        // From tick 0 (nothing is before it)...
        if let Some(&(first, ns)) = ks.first() {
            if first > 0 && !excused(&report.faults, name, ns) {
                report.violations.push(format!(
                    "world {name}, session {session}: ticks 0..{} missing outside every fault window",
                    first - 1
                ));
            } else {
                missing_excused += first;
            }
        }
        // ...through every gap to the last tick recorded (what a killed
        // env-server counted past it is not known).
        for pair in ks.windows(2) {
            let ((t0, ns0), (t1, ns1)) = (pair[0], pair[1]);
            if t1 > t0 + 1 {
                // The gap's time: between its neighbours.
                if excused(&report.faults, name, ns0) || excused(&report.faults, name, ns1) {
                    missing_excused += t1 - t0 - 1;
                } else {
                    report.violations.push(format!(
                        "world {name}, session {session}: ticks {}..{} missing outside every fault window",
                        t0 + 1,
                        t1 - 1
                    ));
                }
            }
        }
    }
    report.ticks.insert(name, (sessions.len(), recorded, missing_excused));
}

/// No agent was refused a join, and no process failed.
fn check_logs(report: &mut Report, s: &Scratch) {
    let Ok(entries) = std::fs::read_dir(&s.0) else { return };
    let mut refused = BTreeSet::new();
    for e in entries.flatten() {
        let p = e.path();
        if p.extension().is_none_or(|x| x != "err") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap_or_default();
        for ev in crate::events(&text) {
            // At the very end a restarted agent may ask a world whose
            // session is over: that refusal is true.
            let over = ev.field("reason").is_some_and(|r| r == "SessionOver");
            if (ev.is("refused") && !over) || ev.is("failed") || ev.is("panicked") {
                refused.insert(format!("{}: {} {}", p.display(), ev.name(), ev.field("message").unwrap_or_default()));
            }
        }
    }
    report.violations.extend(refused);
}

/// No growth in resident memory over the run's last two thirds.
fn check_memory(report: &mut Report, samples: &BTreeMap<String, Vec<(f64, f64)>>, run: Duration) {
    let from = run.as_secs_f64() / 3.0;
    for (role, series) in samples {
        let tail: Vec<(f64, f64)> = series.iter().copied().filter(|(t, _)| *t >= from).collect();
        if tail.len() < 3 {
            continue;
        }
        let n = tail.len() as f64;
        let (mt, mm) = (tail.iter().map(|x| x.0).sum::<f64>() / n, tail.iter().map(|x| x.1).sum::<f64>() / n);
        let cov: f64 = tail.iter().map(|(t, m)| (t - mt) * (m - mm)).sum();
        let var: f64 = tail.iter().map(|(t, _)| (t - mt) * (t - mt)).sum();
        let slope_per_min = if var > 0.0 { cov / var * 60.0 } else { 0.0 };
        let peak = tail.iter().map(|x| x.1).fold(0.0, f64::max);
        let (first, last) = (tail[0].1, tail[tail.len() - 1].1);
        report.memory.insert(role.clone(), (first, last, peak, slope_per_min));
        // Growth over the window worth saying: more than 8 MiB and 10 %.
        let grown = slope_per_min * (run.as_secs_f64() - from) / 60.0;
        if grown > 8.0_f64.max(mm * 0.10) {
            report.violations.push(format!(
                "{role}: resident memory grows {slope_per_min:+.2} MiB/min over the last two thirds ({first:.1} -> {last:.1} MiB)"
            ));
        }
    }
}
