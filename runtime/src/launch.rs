//! The launcher: one command that starts a whole population from one
//! manifest — the env-server, a recorder and one agent per slot, each its
//! own child process, exactly as a person would start them by hand — and
//! leaves no process behind.
//!
//! Policy: children inherit the terminal (the env-server's progress and
//! results table show through). When every child has exited 0 the launch
//! succeeded. When any child fails, or on Ctrl-C / SIGTERM, the others get
//! SIGTERM, then SIGKILL after a grace period. Every child also gets
//! `PR_SET_PDEATHSIG`, so even a `kill -9` of the launcher takes them down.

use crate::error::{Error, Result};
use std::future::Future;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{ExitStatus, Stdio};
use std::time::Duration;
use tokio::process::{Child, Command};
use worlds::Manifest;

/// What `launch` needs, validated.
#[derive(Debug, Clone)]
pub struct LaunchConfig {
    pub manifest: Manifest,
    /// Where the env-server, agent and recorder binaries are.
    pub bin_dir: PathBuf,
    /// The recording to write; `None` for no recorder.
    pub recording: Option<PathBuf>,
    pub results_json: Option<PathBuf>,
    /// Seconds the env-server waits for its population.
    pub start_timeout: Duration,
    /// Grace between SIGTERM and SIGKILL when stopping children.
    pub grace: Duration,
}

/// How the launch went.
#[derive(Debug)]
pub struct LaunchReport {
    pub recording: Option<PathBuf>,
    pub interrupted: bool,
}

/// The default recording path: `<recorder.dir>/<world>-<UTC time>-<random>.mcap`,
/// unique even for launches within the same second.
pub fn default_recording(m: &Manifest) -> PathBuf {
    use rand::RngCore;
    recording::session_file::fresh_path(
        Path::new(&m.recorder.dir),
        &m.world.id,
        protocol::stamp::now_unix_secs(),
        || rand::rngs::OsRng.next_u32(),
    )
}

/// Checks everything that can be checked before a process starts: the
/// binaries exist, the recording can be written, the endpoint can be
/// listened on.
pub fn preflight(cfg: &LaunchConfig) -> Result<()> {
    check_binaries(&cfg.bin_dir)?;
    let m = &cfg.manifest;
    let file = m.path.display().to_string();
    if m.recorder.required && cfg.recording.is_none() {
        return Err(Error::manifest(
            &file,
            "recorder.required",
            format!(
                "{file}: the manifest requires a recorder (recorder.required = true), so --no-record cannot be used"
            ),
        ));
    }
    check_listenable(&m.network.endpoint)
        .map_err(|e| Error::manifest(&file, "network.endpoint", format!("{file}: `network.endpoint`: {e}")))?;
    check_brain_files(m)?;
    // Last, as it is the one check that changes something.
    if let Some(rec) = &cfg.recording {
        if rec.exists() {
            return Err(Error::usage(format!(
                "{} exists already: the launcher never overwrites a recording",
                rec.display()
            )));
        }
        let dir = rec.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(Error::io("create the recording directory", dir))?;
    }
    Ok(())
}

/// Every slot's `load_brain` is a file, and every `save_brain` can be
/// written (its directory made if missing): refused up front, naming the
/// field, so a session never runs to its end only to lose what it learned.
pub fn check_brain_files(m: &Manifest) -> Result<()> {
    check_brains_to_save(m, protocol::durable::check_writable_file)?;
    let file = m.path.display().to_string();
    for (i, s) in m.slots.iter().enumerate() {
        if let Some(p) = s.load_brain.as_ref().filter(|p| !p.is_file()) {
            return Err(Error::manifest(
                &file,
                format!("slots[{i}].load_brain"),
                format!(
                    "{file}: `slots[{i}].load_brain`: {} is not a file (train it first, with save_brain)",
                    p.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Every slot's `save_brain` can be written, as `check` (one of
/// `protocol::durable`'s) judges it.
pub fn check_brains_to_save(m: &Manifest, check: impl Fn(&Path) -> std::io::Result<()>) -> Result<()> {
    let file = m.path.display().to_string();
    for (i, s) in m.slots.iter().enumerate() {
        if let Some(p) = &s.save_brain {
            check(p).map_err(|e| {
                Error::manifest(
                    &file,
                    format!("slots[{i}].save_brain"),
                    format!("{file}: `slots[{i}].save_brain`: cannot write {}: {e}", p.display()),
                )
            })?;
        }
    }
    Ok(())
}

/// The binaries a launch starts are all in `bin_dir`.
pub fn check_binaries(bin_dir: &Path) -> Result<()> {
    for bin in ["env-server", "agent", "recorder"] {
        let p = bin_dir.join(bin);
        if !p.is_file() {
            return Err(Error::usage(format!(
                "cannot find the `{bin}` binary in {}: build the whole workspace first (cargo build --release --workspace)",
                bin_dir.display()
            )));
        }
    }
    Ok(())
}

/// The endpoint's address must be local and free (the env-server will
/// listen there; agents and the recorder connect to it).
pub fn check_listenable(endpoint: &str) -> Result<(), Unlistenable> {
    let addrs = protocol::endpoint::TcpEndpoint::parse(endpoint).and_then(|e| e.resolve())?;
    let first = addrs[0];
    if first.port() == 0 {
        return Err(Unlistenable::NoPort);
    }
    TcpListener::bind(first).map(drop).map_err(Unlistenable::Bind)
}

/// Why the env-server could not listen on an endpoint.
#[derive(Debug, thiserror::Error)]
pub enum Unlistenable {
    #[error(transparent)]
    Endpoint(#[from] protocol::endpoint::EndpointError),
    #[error("the launcher needs a fixed port so the agents can find the env-server")]
    NoPort,
    #[error("cannot listen there (is another env-server running there, or is the address not this machine's?): {0}")]
    Bind(std::io::Error),
}

/// What a launched child is: the order of stopping and the end of a
/// session depend on it, not on where it sits in the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Server,
    Recorder,
    Agent,
}

struct Proc {
    name: String,
    part: Part,
    child: Child,
    status: Option<ExitStatus>,
}

fn command(bin: &Path, args: &[String]) -> Command {
    let mut c = Command::new(bin);
    // Their own process group: a Ctrl-C at the terminal reaches only the
    // launcher, which then stops the children in order (server first, so
    // the session's end is published and recorded).
    c.args(args).stdin(Stdio::null()).kill_on_drop(true).process_group(0);
    // SAFETY: the closure runs between fork and exec; prctl is
    // async-signal-safe and touches only this child.
    unsafe {
        c.pre_exec(|| {
            // Die with the launcher, whatever kills it.
            nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGTERM).map_err(std::io::Error::from)
        });
    }
    c
}

/// Starts the population and supervises it until everyone exits, a child
/// fails, or `shutdown` resolves.
pub async fn run(cfg: LaunchConfig, shutdown: impl Future<Output = ()>) -> Result<LaunchReport> {
    preflight(&cfg)?;
    let mut procs = Vec::new();
    let started = spawn_population(&cfg, &mut procs);
    let (interrupted, failure) = match started {
        Ok(()) => supervise(&mut procs, cfg.grace, shutdown).await?,
        Err(e) => (false, Some(e)),
    };
    stop_all(&mut procs, cfg.grace).await;
    if interrupted {
        tracing::warn!(event = "launch_interrupted", "interrupted; stopped every process");
    } else if let Some(f) = failure {
        return Err(f);
    }
    if let Some(rec) = &cfg.recording {
        if rec.exists() {
            tracing::info!(
                event = "recording_written",
                path = %rec.display(),
                "recording {} (read it with `recorder summary {}`)",
                rec.display(),
                rec.display()
            );
        }
    }
    Ok(LaunchReport { recording: cfg.recording.clone(), interrupted })
}

/// Starts the env-server, the recorder (if one records) and one agent per
/// slot, each into `procs` as it starts.
fn spawn_population(cfg: &LaunchConfig, procs: &mut Vec<Proc>) -> Result<()> {
    let m = &cfg.manifest;
    let endpoint = m.network.endpoint.clone();
    let world = m.world.id.to_string();
    let manifest_path = m.path.display().to_string();
    let mut spawn = |name: String, part: Part, bin: &str, args: Vec<String>| -> Result<()> {
        let path = cfg.bin_dir.join(bin);
        let child = command(&path, &args).spawn().map_err(Error::io("start", &path))?;
        procs.push(Proc { name, part, child, status: None });
        Ok(())
    };
    let mut server_args = vec![
        "serve".to_string(),
        manifest_path,
        "--start-timeout".to_string(),
        cfg.start_timeout.as_secs_f64().to_string(),
    ];
    if let Some(j) = &cfg.results_json {
        server_args.extend(["--results-json".to_string(), j.display().to_string()]);
    }
    spawn("env-server".to_string(), Part::Server, "env-server", server_args)?;
    if let Some(rec) = &cfg.recording {
        let args = ["record", "--world", &world, "--connect", &endpoint, "--file", &rec.display().to_string()]
            .map(String::from)
            .to_vec();
        spawn("recorder".to_string(), Part::Recorder, "recorder", args)?;
    }
    for s in &m.slots {
        if s.agent.class() == protocol::Class::Human {
            // A person plays it at a terminal of their own: the world
            // waits for them, up to --start-timeout.
            tracing::info!(
                event = "human_slot",
                slot = %s.name,
                "slot {} is a person's: in another terminal run `agent human --world {world} --slot {} --connect \
                 {endpoint}`",
                s.name,
                s.name
            );
            continue;
        }
        if s.agent.class() == protocol::Class::External {
            // Its player is a program of the user's (a Python policy): the
            // world waits for it, up to --start-timeout.
            tracing::info!(
                event = "external_slot",
                slot = %s.name,
                "slot {} is played from outside: start `python -m empathy_runtime agent --world {world} --slot {} \
                 --connect {endpoint} --policy MODULE:FUNCTION`",
                s.name,
                s.name
            );
            continue;
        }
        let mut args =
            ["--world", &world, "--slot", s.name.as_str(), "--connect", &endpoint].map(String::from).to_vec();
        if let Some(p) = &s.load_brain {
            args.extend(["--load-brain".to_string(), p.display().to_string()]);
        }
        if let Some(p) = &s.save_brain {
            args.extend(["--save-brain".to_string(), p.display().to_string()]);
        }
        spawn(format!("agent {}", s.name), Part::Agent, "agent", args)?;
    }
    Ok(())
}

/// Waits until everyone exited, or until the first failure or `shutdown`
/// (`(interrupted, failure)`); the others are stopped by the caller.
async fn supervise(
    procs: &mut [Proc],
    grace: Duration,
    shutdown: impl Future<Output = ()>,
) -> Result<(bool, Option<Error>)> {
    tokio::pin!(shutdown);
    while procs.iter().any(|p| p.status.is_none()) {
        let waits = procs
            .iter_mut()
            .enumerate()
            .filter(|(_, p)| p.status.is_none())
            .map(|(i, p)| Box::pin(async move { (i, p.child.wait().await) }));
        let next = futures_select_all(waits);
        tokio::select! {
            _ = &mut shutdown => return Ok((true, None)),
            (i, status) = next => {
                let status = status.map_err(Error::io("wait for", &procs[i].name))?;
                procs[i].status = Some(status);
                if !status.success() {
                    tracing::error!(
                        event = "child_failed",
                        process = %procs[i].name,
                        code = status.code(),
                        "{} exited with {}",
                        procs[i].name,
                        describe(status)
                    );
                    let how = format!("exited with {}", describe(status));
                    return Ok((false, Some(Error::ChildFailed { process: procs[i].name.clone(), how })));
                }
                if procs[i].part == Part::Server {
                    return Ok((false, after_the_server(procs, grace).await));
                }
            }
        }
    }
    Ok((false, None))
}

/// The session is over once the env-server is done: the others get a grace
/// period to finish on their own; the first that fails or does not exit is
/// the failure.
async fn after_the_server(procs: &mut [Proc], grace: Duration) -> Option<Error> {
    let until = tokio::time::Instant::now() + grace + Duration::from_secs(5);
    let mut failure = None;
    for p in procs.iter_mut().filter(|p| p.status.is_none()) {
        match tokio::time::timeout_at(until, p.child.wait()).await {
            Ok(Ok(s)) => {
                p.status = Some(s);
                if !s.success() && failure.is_none() {
                    failure = Some(Error::ChildFailed {
                        process: p.name.clone(),
                        how: format!("exited with {}", describe(s)),
                    });
                }
            }
            _ => {
                if failure.is_none() {
                    failure = Some(Error::ChildFailed {
                        process: p.name.clone(),
                        how: "did not exit after the session ended".to_string(),
                    });
                }
            }
        }
    }
    failure
}

fn terminate(p: &Proc) {
    if let Some(pid) = p.child.id() {
        sigterm(pid);
    }
}

/// Sends SIGTERM to the process `pid`: a child this crate spawned and has
/// not reaped (the launcher's population, a sweep's launchers), so the pid
/// cannot have been reused. The one place this crate signals a process.
pub(crate) fn sigterm(pid: u32) {
    let Ok(pid) = i32::try_from(pid) else { return };
    // A child that already exited is no error: it is what we wanted.
    let _ = nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid), nix::sys::signal::Signal::SIGTERM);
}

/// Stops the children in order: SIGTERM to the env-server (it ends the
/// session; agents and recorder then leave by themselves), SIGTERM to
/// whoever is left after `grace`, SIGKILL after another `grace`; reaps all.
async fn stop_all(procs: &mut [Proc], grace: Duration) {
    if let Some(server) = procs.iter().find(|p| p.part == Part::Server && p.status.is_none()) {
        terminate(server);
        let until = tokio::time::Instant::now() + grace;
        for p in procs.iter_mut().filter(|p| p.status.is_none()) {
            if let Ok(Ok(s)) = tokio::time::timeout_at(until, p.child.wait()).await {
                p.status = Some(s);
            }
        }
    }
    for p in procs.iter().filter(|p| p.status.is_none()) {
        terminate(p);
    }
    let until = tokio::time::Instant::now() + grace;
    for p in procs.iter_mut().filter(|p| p.status.is_none()) {
        match tokio::time::timeout_at(until, p.child.wait()).await {
            Ok(Ok(s)) => p.status = Some(s),
            _ => {
                let _ = p.child.kill().await;
                p.status = p.child.wait().await.ok();
                tracing::warn!(event = "killed", process = %p.name, "killed {} after {:?}", p.name, grace);
            }
        }
    }
}

fn describe(s: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (s.code(), s.signal()) {
        (Some(c), _) => format!("status {c}"),
        (None, Some(sig)) => format!("signal {sig}"),
        _ => "an unknown status".to_string(),
    }
}

/// The first of several futures to finish (a tiny `select_all`, so the
/// launcher needs no futures crate).
async fn futures_select_all<F, T>(futs: impl Iterator<Item = F>) -> T
where
    F: Future<Output = T> + Unpin,
{
    let mut futs: Vec<F> = futs.collect();
    std::future::poll_fn(move |cx| {
        for f in futs.iter_mut() {
            if let std::task::Poll::Ready(v) = std::pin::Pin::new(f).poll(cx) {
                return std::task::Poll::Ready(v);
            }
        }
        std::task::Poll::Pending
    })
    .await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_that_cannot_be_listened_on_are_refused() {
        // Held port.
        let held = TcpListener::bind("127.0.0.1:0").expect("bind");
        let port = held.local_addr().expect("addr").port();
        let e = check_listenable(&format!("tcp/127.0.0.1:{port}")).expect_err("in use");
        assert!(matches!(&e, Unlistenable::Bind(io) if io.kind() == std::io::ErrorKind::AddrInUse), "{e}");
        // An address that is not this machine's (TEST-NET-1).
        assert!(check_listenable("tcp/192.0.2.1:7460").is_err());
        assert!(check_listenable("tcp/127.0.0.1:0").is_err());
        drop(held);
    }
}
