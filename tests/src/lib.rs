//! Helpers for the end-to-end tests in `tests/it`: the workspace's binaries,
//! free loopback ports, scratch directories, manifests, child processes
//! with timeouts, and the Python environment for outside clients.
//!
//! Every wait has a timeout; every child is killed when its handle drops.

pub mod proxy;
pub mod soak;
pub mod tmux;

use std::io::Read;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The target directory the test binary runs from (`target/<profile>`).
pub fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current exe");
    // target/<profile>/deps/it-<hash> for a test, target/<profile>/soak
    // for the soak binary.
    let dir = exe.parent().expect("the binary lives in a directory");
    let dir = if dir.file_name().is_some_and(|n| n == "deps") { dir.parent().unwrap_or(dir) } else { dir };
    dir.to_path_buf()
}

/// A workspace binary, built by `cargo test --workspace`.
pub fn bin(name: &str) -> PathBuf {
    let p = target_dir().join(name);
    assert!(
        p.is_file(),
        "{} is missing: run the tests with `cargo test --workspace`, which builds every binary",
        p.display()
    );
    p
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("repo root").to_path_buf()
}

/// A loopback port nobody listens on right now.
pub fn free_port() -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    l.local_addr().expect("addr").port()
}

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A scratch directory under `target/test-scratch`, removed on drop unless
/// `KEEP_SCRATCH` is set.
#[derive(Debug)]
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Scratch {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = target_dir().join("test-scratch").join(format!("{name}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        Scratch(dir)
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::env::var_os("KEEP_SCRATCH").is_none() && !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A world id unique to this test run.
pub fn world(name: &str) -> String {
    format!("{name}-{}-{}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed))
}

/// The shipped demo manifest, moved to `world` on `port`, with `episodes`
/// and any extra TOML appended to the `[timing]` table.
pub fn demo_manifest(scratch: &Scratch, world: &str, port: u16, episodes: u32, timing: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/rescue-demo.toml")).expect("demo manifest");
    let text = text
        .replace("[world]\n", &format!("[world]\nid = \"{world}\"\n"))
        .replace("tcp/127.0.0.1:7460", &format!("tcp/127.0.0.1:{port}"))
        .replace("episodes = 20", &format!("episodes = {episodes}"))
        .replace("[timing]\n", &format!("[timing]\n{timing}\n"))
        .replace("pace_ms = 0\n", "");
    let text = if timing.contains("pace_ms") { text } else { text.replace("[timing]\n", "[timing]\npace_ms = 0\n") };
    let path = scratch.path(&format!("{world}.toml"));
    std::fs::write(&path, text).expect("write manifest");
    path
}

/// [`Demo::start`]'s `reach` when every process but the env-server
/// connects straight to the env-server's `endpoint`.
pub fn straight_to(endpoint: &str) -> impl Fn(&str) -> Vec<String> + '_ {
    move |name| if name == "env-server" { vec![] } else { vec!["--connect".to_string(), endpoint.to_string()] }
}

/// The demo world's four processes (scenarios/rescue-demo.toml: the
/// env-server, agents `helper` and `wanderer`, a recorder writing `rec`),
/// each started with the arguments `reach` gives for its name
/// (`env-server`, `helper`, `wanderer`, `recorder`): how it reaches the
/// others — an endpoint, a router, a zenoh config.
#[derive(Debug)]
pub struct Demo {
    pub server: Proc,
    pub helper: Proc,
    pub wanderer: Proc,
    pub recorder: Proc,
}

impl Demo {
    pub fn start(
        scratch: &Scratch,
        manifest: &Path,
        world: &str,
        rec: &Path,
        reach: impl Fn(&str) -> Vec<String>,
    ) -> Demo {
        let spawn = |name: &str, bin: &str, args: &[&str]| {
            let extra = reach(name);
            let mut all = args.to_vec();
            all.extend(extra.iter().map(String::as_str));
            Proc::spawn(scratch, name.trim_start_matches("env-"), bin, &all)
        };
        let (m, r) = (manifest.to_str().unwrap_or_default(), rec.to_str().unwrap_or_default());
        Demo {
            server: spawn("env-server", "env-server", &["serve", m]),
            helper: spawn("helper", "agent", &["--world", world, "--slot", "helper"]),
            wanderer: spawn("wanderer", "agent", &["--world", world, "--slot", "wanderer"]),
            recorder: spawn("recorder", "recorder", &["record", "--world", world, "--file", r]),
        }
    }

    /// All four.
    pub fn all(&mut self) -> [&mut Proc; 4] {
        [&mut self.server, &mut self.helper, &mut self.wanderer, &mut self.recorder]
    }

    /// Waits for all four to exit with zero within `timeout`; otherwise
    /// fails with every one's state and stderr, since the one that hangs
    /// is often waiting for another that went wrong (a server waiting for
    /// a recorder that never proved itself).
    pub fn succeed(&mut self, timeout: Duration) {
        let until = Instant::now() + timeout;
        let mut done: [Option<ExitStatus>; 4] = [None; 4];
        while done.iter().any(Option::is_none) && Instant::now() < until {
            for (d, p) in done.iter_mut().zip(self.all()) {
                if d.is_none() {
                    *d = p.child.as_mut().and_then(|c| c.try_wait().ok().flatten());
                }
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        if done.iter().all(|d| d.is_some_and(|s| s.success())) {
            return;
        }
        let mut report = String::new();
        for (d, p) in done.iter().zip(self.all()) {
            let state = d.map_or_else(|| format!("still running after {timeout:?}"), |s| s.to_string());
            report.push_str(&format!("\n== {}: {state}\n{}", p.name, p.stderr()));
        }
        panic!("the demo's processes did not all succeed:{report}");
    }
}

/// What the world applied for `slot`, tick by tick, as recorded.
pub fn shown(r: &recording::reader::Recording, w: &protocol::WorldId, slot: &str) -> Vec<protocol::Applied> {
    let slot = protocol::SlotName::new(slot).expect("slot name");
    r.topic(&protocol::keys::shown(w, &slot)).map(|m| protocol::decode(&m.data).expect("applied")).collect()
}

/// Launches `manifest` as the peer star (`env-server launch`), recording to
/// `out`, and asserts it ran through.
pub fn launch_star(scratch: &Scratch, manifest: &Path, out: &Path) {
    let (m, o) = (manifest.to_str().unwrap_or_default(), out.to_str().unwrap_or_default());
    let (status, _, err) = run(scratch, "star", "env-server", &["launch", m, "--out", o], Duration::from_secs(90));
    assert!(status.success(), "{err}");
}

/// `recorder diff A B`: whether it found them the same, and what it said.
pub fn recorder_diff(scratch: &Scratch, a: &Path, b: &Path) -> (bool, String) {
    let (a, b) = (a.to_str().unwrap_or_default(), b.to_str().unwrap_or_default());
    let (status, out, _) = run(scratch, "diff", "recorder", &["diff", a, b], Duration::from_secs(90));
    (status.success(), out)
}

/// The session end a recording of world `w` holds.
pub fn session_end(r: &recording::reader::Recording, w: &protocol::WorldId) -> protocol::SessionEnd {
    r.topic(&protocol::keys::session(w))
        .find_map(|m| match protocol::decode::<protocol::SessionEvent>(&m.data) {
            Ok(protocol::SessionEvent::End(e)) => Some(e),
            _ => None,
        })
        .expect("session end")
}

/// A child process whose stdout and stderr go to files, killed on drop.
#[derive(Debug)]
pub struct Proc {
    pub name: String,
    child: Option<Child>,
    stdout: PathBuf,
    stderr: PathBuf,
}

impl Proc {
    pub fn spawn(scratch: &Scratch, name: &str, bin_name: &str, args: &[&str]) -> Proc {
        Proc::spawn_with_env(scratch, name, bin_name, args, &[])
    }

    /// [`Proc::spawn`] with variables added to the inherited environment.
    pub fn spawn_with_env(scratch: &Scratch, name: &str, bin_name: &str, args: &[&str], env: &[(&str, &str)]) -> Proc {
        let stdout = scratch.path(&format!("{name}.out"));
        let stderr = scratch.path(&format!("{name}.err"));
        let child = Command::new(bin(bin_name))
            .args(args)
            .envs(env.iter().copied())
            // Structured events on stderr, which launched children inherit:
            // tests read events and exit codes, never the wording.
            .env("EMPATHY_LOG_FORMAT", "json")
            .current_dir(&scratch.0)
            .stdin(Stdio::null())
            .stdout(std::fs::File::create(&stdout).expect("stdout file"))
            .stderr(std::fs::File::create(&stderr).expect("stderr file"))
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        Proc { name: name.to_string(), child: Some(child), stdout, stderr }
    }

    pub fn pid(&self) -> u32 {
        self.child.as_ref().map_or(0, Child::id)
    }

    /// Waits for the exit, failing the test after `timeout`.
    pub fn wait(&mut self, timeout: Duration) -> ExitStatus {
        let until = Instant::now() + timeout;
        let child = self.child.as_mut().expect("not yet waited");
        loop {
            if let Some(s) = child.try_wait().expect("try_wait") {
                return s;
            }
            if Instant::now() > until {
                let _ = child.kill();
                let _ = child.wait();
                panic!("{} did not exit within {timeout:?}\nstderr:\n{}", self.name, self.stderr());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits and asserts a zero exit.
    pub fn succeed(&mut self, timeout: Duration) {
        let s = self.wait(timeout);
        assert!(s.success(), "{} failed with {s}\nstderr:\n{}", self.name, self.stderr());
    }

    pub fn stdout(&self) -> String {
        read(&self.stdout)
    }

    pub fn stderr(&self) -> String {
        read(&self.stderr)
    }

    /// The structured events it has logged so far.
    pub fn events(&self) -> Vec<Event> {
        events(&self.stderr())
    }

    /// Waits until it logs an event named `name` matching `pred`; returns it.
    pub fn wait_for_event_where(&self, name: &str, pred: impl Fn(&Event) -> bool, timeout: Duration) -> Event {
        let until = Instant::now() + timeout;
        loop {
            if let Some(e) = self.events().into_iter().find(|e| e.is(name) && pred(e)) {
                return e;
            }
            assert!(Instant::now() < until, "{} never logged event {name:?}\nstderr:\n{}", self.name, self.stderr());
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits until it logs an event named `name`; returns it.
    pub fn wait_for_event(&self, name: &str, timeout: Duration) -> Event {
        self.wait_for_event_where(name, |_| true, timeout)
    }

    /// `kill -9`.
    pub fn kill9(&mut self) {
        if let Some(c) = self.child.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Some(c) = self.child.as_mut() {
            if c.try_wait().ok().flatten().is_none() {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

/// One structured event a process logged (a JSON line on stderr, as
/// `protocol::log` writes them with `EMPATHY_LOG_FORMAT=json`).
#[derive(Debug, Clone)]
pub struct Event(pub serde_json::Value);

impl Event {
    pub fn name(&self) -> &str {
        self.0.get("event").and_then(serde_json::Value::as_str).unwrap_or("")
    }

    pub fn is(&self, name: &str) -> bool {
        self.name() == name
    }

    /// A field as text (strings as they are, numbers printed).
    pub fn field(&self, key: &str) -> Option<String> {
        self.0.get(key).map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string))
    }

    pub fn number(&self, key: &str) -> Option<f64> {
        self.0.get(key).and_then(serde_json::Value::as_f64)
    }

    /// Which process logged it (`agent helper`, `env-server`, ...).
    pub fn process(&self) -> String {
        self.field("process").unwrap_or_default()
    }
}

/// Every structured event in `stderr` (lines that are not JSON objects —
/// a panic, a child's raw output — are skipped).
pub fn events(stderr: &str) -> Vec<Event> {
    stderr
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l.trim()).ok())
        .filter(serde_json::Value::is_object)
        .map(Event)
        .collect()
}

/// The first event named `name` in `stderr`.
pub fn event(stderr: &str, name: &str) -> Option<Event> {
    events(stderr).into_iter().find(|e| e.is(name))
}

/// The process's exit code as one of ours.
pub fn code(s: ExitStatus) -> Option<protocol::exit::Code> {
    s.code().and_then(protocol::exit::Code::from_number)
}

fn read(p: &Path) -> String {
    let mut s = String::new();
    if let Ok(mut f) = std::fs::File::open(p) {
        let _ = f.read_to_string(&mut s);
    }
    s
}

/// Runs a binary to completion with a timeout; returns (status, stdout, stderr).
pub fn run(
    scratch: &Scratch,
    name: &str,
    bin_name: &str,
    args: &[&str],
    timeout: Duration,
) -> (ExitStatus, String, String) {
    let mut p = Proc::spawn(scratch, name, bin_name, args);
    let s = p.wait(timeout);
    (s, p.stdout(), p.stderr())
}

/// Asserts that every recording of a sweep directory is complete and agrees
/// with what its env-server reported (what `recorder summary` checks, and
/// what a results page drawn from them relies on).
pub fn assert_every_recording_complete(dir: &Path) {
    let recordings = recording::sweep_dir::recordings(dir).expect("the sweep's recordings");
    assert!(!recordings.is_empty(), "no recordings in {}", dir.display());
    for r in recordings {
        let rec = recording::reader::Recording::read(&r).expect("readable");
        let s = recorder::summary::summarize(&rec).expect("summarised");
        assert!(s.is_complete(), "{}: gaps {:?}, mismatches {:?}", r.display(), s.gaps, s.mismatches);
    }
}

/// Whether any process runs a binary of this workspace with `needle` in its
/// command line (to prove nothing was left behind).
///
/// Panics where /proc cannot be read: "nothing left behind" must not pass
/// because nothing could be looked at.
pub fn processes_mentioning(needle: &str) -> Vec<String> {
    let mut found = Vec::new();
    let dir = std::fs::read_dir("/proc").expect("/proc lists this machine's processes (the check needs it)");
    for e in dir.flatten() {
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        if cmd.contains(needle) && !cmd.contains("/deps/it-") {
            found.push(cmd);
        }
    }
    found
}

/// A Python with the `mcap` and `eclipse-zenoh` packages, and pandas with
/// pyarrow and matplotlib (to read `recorder export` as docs/analysis.md
/// does), in a virtual environment under the target directory (created
/// once, pinned versions).
pub fn python() -> PathBuf {
    static PY: OnceLock<PathBuf> = OnceLock::new();
    PY.get_or_init(|| {
        let venv = target_dir().join("py-env");
        let py = venv.join("bin/python");
        let marker =
            venv.join(".ready-mcap-1.6.0-zenoh-1.10.2-pandas-2.2.3-pyarrow-18.1.0-matplotlib-3.9.2-jsonschema-4.23.0");
        if !marker.exists() {
            let ok = Command::new("python3")
                .args(["-m", "venv"])
                .arg(&venv)
                .status()
                .expect("python3 must be installed to run the outside-client tests")
                .success();
            assert!(ok, "cannot create a Python virtual environment");
            let ok = Command::new(&py)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "-q",
                    "mcap==1.6.0",
                    "eclipse-zenoh==1.10.2",
                    "pandas==2.2.3",
                    "pyarrow==18.1.0",
                    "matplotlib==3.9.2",
                    "jsonschema==4.23.0",
                ])
                .status()
                .expect("pip")
                .success();
            assert!(ok, "cannot install mcap, eclipse-zenoh, pandas, pyarrow, matplotlib and jsonschema from PyPI");
            std::fs::write(&marker, "").expect("marker");
        }
        py
    })
    .clone()
}

/// Runs one of the scripts in `tests/py`.
pub fn run_python(script: &str, args: &[&str], timeout: Duration) -> (ExitStatus, String, String) {
    run_python_file(&repo().join("tests/py").join(script), args, timeout)
}

/// Runs a Python script (any path) with the tests' Python.
pub fn run_python_file(script: &Path, args: &[&str], timeout: Duration) -> (ExitStatus, String, String) {
    let py = python();
    let out_dir = Scratch::new("py");
    let stdout = out_dir.path("out");
    let stderr = out_dir.path("err");
    let mut child = Command::new(py)
        .arg(script)
        .args(args)
        .stdout(std::fs::File::create(&stdout).expect("file"))
        .stderr(std::fs::File::create(&stderr).expect("file"))
        .spawn()
        .expect("python");
    let until = Instant::now() + timeout;
    let status = loop {
        if let Some(s) = child.try_wait().expect("try_wait") {
            break s;
        }
        if Instant::now() > until {
            let _ = child.kill();
            panic!("{} did not finish within {timeout:?}: {}", script.display(), read(&stderr));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    (status, read(&stdout), read(&stderr))
}

/// Waits until `ok` holds, polling every 50 ms; fails the test, naming
/// `what`, after `timeout`.
pub fn wait_until(what: &str, timeout: Duration, mut ok: impl FnMut() -> bool) {
    let until = Instant::now() + timeout;
    while !ok() {
        assert!(Instant::now() < until, "timed out after {timeout:?} waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Waits until the recording being written at `path` holds at least `n`
/// messages on disk (what its flushes wrote: a file cut there keeps them).
pub fn wait_for_messages(path: &Path, n: usize, timeout: Duration) {
    wait_until(&format!("{} to hold {n} messages", path.display()), timeout, || {
        recording::reader::Recording::read(path).is_ok_and(|r| r.messages.len() >= n)
    });
}

/// Waits until no process mentions `needle` (children exiting after their
/// parent), failing after `timeout` with those still there.
pub fn wait_until_gone(needle: &str, timeout: Duration) {
    let until = Instant::now() + timeout;
    loop {
        let left = processes_mentioning(needle);
        if left.is_empty() {
            return;
        }
        assert!(Instant::now() < until, "left behind after {timeout:?}: {left:?}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// `env-server sweep BASE ARGS… --out <scratch>/sweep`, which must succeed
/// within `timeout` (a guard against a hang, not a speed target); returns
/// the sweep directory.
pub fn sweep(scratch: &Scratch, base: &Path, args: &[&str], timeout: Duration) -> PathBuf {
    let out = scratch.path("sweep");
    sweep_into(scratch, base, args, &out, timeout);
    out
}

/// [`sweep`] into `out` (a test with several sweeps).
pub fn sweep_into(scratch: &Scratch, base: &Path, args: &[&str], out: &Path, timeout: Duration) {
    let mut all = vec!["sweep", base.to_str().unwrap_or_default()];
    all.extend_from_slice(args);
    all.extend(["--out", out.to_str().unwrap_or_default()]);
    let name = format!("sweep-{}", out.file_name().and_then(|n| n.to_str()).unwrap_or("out"));
    let (status, _, err) = run(scratch, &name, "env-server", &all, timeout);
    assert!(status.success(), "env-server sweep {args:?}: {err}");
}

/// A sweep's arguments for the in-process engine with no zenoh twin: the
/// quick CI versions of the results pages, which check the pipeline and the
/// direction of an effect, not the twins (other tests do).
pub const IN_PROCESS_NO_TWIN: [&str; 4] = ["--engine", "local", "--check", "0"];

/// `recorder report KIND --sweep SWEEP --out <scratch>/docs ARGS…`, which
/// must succeed; returns the docs directory the page and its figures are in.
pub fn report(scratch: &Scratch, kind: &str, sweep: &Path, args: &[&str]) -> PathBuf {
    let docs = scratch.path("docs");
    let mut all = vec!["report", kind, "--sweep", sweep.to_str().unwrap_or_default()];
    all.extend(["--out", docs.to_str().unwrap_or_default()]);
    all.extend_from_slice(args);
    let (status, _, err) = run(scratch, "report", "recorder", &all, Duration::from_secs(120));
    assert!(status.success(), "recorder report {kind} {args:?}: {err}");
    docs
}
