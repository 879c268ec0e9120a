//! The recorder's command line: record a world's sessions to MCAP;
//! summarise, diff and dump recordings; and the map from each outcome to
//! its exit code ([`protocol::exit::Code`]). `report`, `export` and `watch`
//! are handed, arguments unchanged, to `recorder-analysis` beside this
//! binary (crate `analysis`), so the recording process links none of what
//! they need.

use crate::error::{Error, Result};
use crate::record::{self, RecordConfig, RecordEnd};
use clap::{Parser, Subcommand};
use protocol::exit::Code;
use protocol::ids::DEFAULT_WORLD;
use protocol::log::LogArgs;
use protocol::net::{shutdown_signal, NetArgs};
use protocol::WorldId;
use recording::reader::Recording;
use std::path::PathBuf;
use std::time::Duration;

/// Records everything a world publishes into one MCAP file per session, and
/// computes per-episode results from recordings alone.
#[derive(Debug, Parser)]
#[command(name = "recorder", version)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    #[command(flatten)]
    log: LogArgs,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Record one session of a world (start it before or after the
    /// env-server: the world waits for a recorder when its manifest says
    /// so), or with --follow every session it runs
    Record {
        /// The world to record
        #[arg(long, default_value = DEFAULT_WORLD)]
        world: WorldId,
        /// The file to write [default: <DIR>/<world>-<UTC time>-<session>.mcap]
        #[arg(long, value_name = "FILE")]
        file: Option<PathBuf>,
        /// The directory for files named by default
        #[arg(long, default_value = "recordings", value_name = "DIR")]
        dir: PathBuf,
        /// This recorder's id (several may record one world)
        #[arg(long, default_value = "main")]
        id: String,
        /// Longest time, in seconds, between flushes to disk
        #[arg(long, default_value_t = 1.0, value_name = "SECS")]
        flush_every: f64,
        /// Give up if no session starts within this many seconds (with
        /// --follow: between two sessions) [default: wait]
        #[arg(long, value_name = "SECS")]
        wait: Option<f64>,
        /// Keep recording: after a session ends or its env-server is lost,
        /// wait for the world's next session (a restarted env-server's)
        /// and record it into a new file (--file F: then F-2, F-3, ...).
        /// The run ends on Ctrl-C, or when --wait passes with no session;
        /// its exit code is then its last session's
        #[arg(long)]
        follow: bool,
        /// The world key, to refuse what the env-server did not send (it
        /// writes the key when it starts) [default: its default path for
        /// the world; without a readable key messages are kept unverified,
        /// and the file's end record counts them]
        #[arg(long, value_name = "FILE")]
        world_key: Option<PathBuf>,
        #[command(flatten)]
        net: NetArgs,
    },
    /// Per-episode results of a recording (altruism, cost, T reached,
    /// distress onset, distance to H), checked against the env-server's own
    /// and for completeness
    Summary {
        /// The recording (.mcap)
        file: PathBuf,
        /// Print the per-episode measures as JSON instead of a table
        #[arg(long)]
        json: bool,
        /// Episodes listed one per row; longer runs are summarised in blocks
        #[arg(long, default_value_t = 50, value_name = "N")]
        rows: usize,
    },
    /// Whether two recordings hold the same session: the same messages on
    /// every channel, in order, and the same metadata, apart from the
    /// session id, the wall-clock times and the engine that produced each.
    /// Prints the first difference of every channel that differs. Exit 0:
    /// the same; 7: they differ; 1: a file cannot be read
    Diff {
        /// The first recording (.mcap)
        left: PathBuf,
        /// The second recording (.mcap)
        right: PathBuf,
    },
    /// The paper's tables and figures from recordings: writes
    /// <OUT>/<NAME>.md and its SVG figures in <OUT>/<NAME>/ (`recorder
    /// report --help` lists the reports)
    #[command(disable_help_flag = true)]
    Report(HandedOver),
    /// Recordings as tidy tables for pandas, polars or R (Parquet or CSV),
    /// or as copies MCAP viewers decode (`recorder export --help`)
    #[command(disable_help_flag = true)]
    Export(HandedOver),
    /// A live terminal view of a running world, or the replay of a
    /// recording (`recorder watch --help`)
    #[command(disable_help_flag = true)]
    Watch(HandedOver),
    /// Print a recording's messages as JSON lines (topic, time, message)
    Dump {
        /// The recording (.mcap)
        file: PathBuf,
        /// Only topics starting with this prefix
        #[arg(long)]
        topic: Option<String>,
    },
}

/// The arguments of a command `recorder-analysis` runs, as given.
#[derive(Debug, clap::Args)]
struct HandedOver {
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0.., value_name = "ARGS")]
    args: Vec<std::ffi::OsString>,
}

/// The binary that runs the analysis commands.
pub const ANALYSIS_BIN: &str = "recorder-analysis";

/// Replaces this process with `recorder-analysis <command> <args>`: the one
/// beside this binary, else the one on `PATH`. Returns only if it cannot
/// be started.
fn hand_over(command: &str, h: HandedOver, log: protocol::log::LogFormat) -> Code {
    use std::os::unix::process::CommandExt;
    let beside = std::env::current_exe().ok().and_then(|e| e.parent().map(|d| d.join(ANALYSIS_BIN)));
    let exe = beside.filter(|p| p.is_file()).unwrap_or_else(|| PathBuf::from(ANALYSIS_BIN));
    let format = match log {
        protocol::log::LogFormat::Human => "human",
        protocol::log::LogFormat::Json => "json",
    };
    let e = std::process::Command::new(&exe).arg(command).args(h.args).env("EMPATHY_LOG_FORMAT", format).exec();
    tracing::error!(
        event = "failed",
        "recorder {command} is run by {ANALYSIS_BIN}, which cannot be started ({}: {e}); build it with `cargo build --release -p analysis`, beside this recorder",
        exe.display()
    );
    Code::Failure
}

/// A command line refused before anything starts (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum UsageError {
    #[error("--id {0}: ids may hold only ASCII letters, digits, `-` and `_`")]
    Id(String),
    #[error("--{0} {1}: must be a number of seconds in (0, 86400]")]
    Seconds(&'static str, f64),
    #[error(transparent)]
    Net(#[from] protocol::net::NetError),
    #[error("--file {0}: exists already; the recorder never overwrites")]
    Exists(PathBuf),
}

fn seconds(flag: &'static str, v: f64) -> Result<Duration, UsageError> {
    if v.is_finite() && v > 0.0 && v <= 86_400.0 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(UsageError::Seconds(flag, v))
    }
}

/// Checks `record`'s flags.
#[allow(clippy::too_many_arguments)]
fn record_config(
    world: WorldId,
    file: Option<PathBuf>,
    dir: PathBuf,
    id: String,
    flush_every: f64,
    wait: Option<f64>,
    world_key: Option<PathBuf>,
    follow: bool,
    net: NetArgs,
) -> Result<RecordConfig, UsageError> {
    if protocol::AgentId::new(id.clone()).is_err() {
        return Err(UsageError::Id(id));
    }
    let flush_every = seconds("flush-every", flush_every)?;
    let wait = wait.map(|w| seconds("wait", w)).transpose()?;
    let net = net.resolve_client_side()?;
    if let Some(f) = file.as_ref().filter(|f| f.exists()) {
        return Err(UsageError::Exists(f.clone()));
    }
    Ok(RecordConfig { world, net, file, dir, id, flush_every, wait, world_key, follow })
}

/// How a recording run's end maps to the exit code.
pub fn record_code(end: &RecordEnd) -> Code {
    match end {
        RecordEnd::SessionEnded => Code::Done,
        RecordEnd::ServerLost | RecordEnd::NoSession => Code::ServerLost,
        RecordEnd::Interrupted => Code::Interrupted,
    }
}

fn failed(e: Error) -> Code {
    let code = e.code();
    tracing::error!(event = if code == Code::Usage { "usage" } else { "failed" }, "{e}");
    code
}

/// Parses the process's arguments, runs the command, and gives its exit
/// code.
pub fn main() -> Code {
    // Not on the tick's path: zenoh's own threads, whatever a parent ran.
    protocol::zenoh_threads::set(protocol::zenoh_threads::Layout::Zenoh);
    let cli = Cli::parse();
    protocol::log::init("recorder", cli.log.log_format, "info");
    match cli.cmd {
        Cmd::Record { world, file, dir, id, flush_every, wait, world_key, follow, net } => {
            let cfg = match record_config(world, file, dir, id, flush_every, wait, world_key, follow, net) {
                Ok(c) => c,
                Err(e) => {
                    tracing::error!(event = "usage", "{e}");
                    return Code::Usage;
                }
            };
            let rt = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
                Ok(rt) => rt,
                Err(e) => return failed(Error::Writer(format!("cannot start the runtime: {e}"))),
            };
            match rt.block_on(record::run(cfg, shutdown_signal())) {
                Ok(r) => record_code(&r.end),
                Err(e) => failed(e),
            }
        }
        Cmd::Summary { file, json, rows } => match summary(&file, json, rows) {
            Ok(true) => Code::Done,
            Ok(false) => Code::Incomplete,
            Err(e) => failed(e),
        },
        Cmd::Diff { left, right } => match diff(&left, &right) {
            Ok(true) => Code::Done,
            Ok(false) => Code::Different,
            Err(e) => failed(e),
        },
        Cmd::Report(h) => hand_over("report", h, cli.log.log_format),
        Cmd::Export(h) => hand_over("export", h, cli.log.log_format),
        Cmd::Watch(h) => hand_over("watch", h, cli.log.log_format),
        Cmd::Dump { file, topic } => match dump(&file, topic.as_deref()) {
            Ok(()) => Code::Done,
            Err(e) => failed(e),
        },
    }
}

/// Prints the summary; `Ok(false)` when the recording is incomplete or
/// disagrees with the env-server (exit 5, after printing what it could).
fn summary(file: &std::path::Path, json: bool, rows: usize) -> Result<bool> {
    let (_, s) = crate::summary::read(file)?;
    if json {
        // Plain numbers and strings: serialising them cannot fail.
        protocol::outln!("{}", serde_json::to_string_pretty(&s.measures_json()).unwrap_or_default());
        for g in &s.gaps {
            tracing::warn!(event = "incomplete", "incomplete: {g}");
        }
        for m in &s.mismatches {
            tracing::warn!(event = "mismatch", "mismatch: {m}");
        }
    } else {
        protocol::outln!("recording: {}", file.display());
        protocol::out!("{}", s.render(rows));
    }
    Ok(s.is_complete())
}

/// Prints how `left` and `right` compare; `Ok(true)` when they hold the
/// same session.
fn diff(left: &std::path::Path, right: &std::path::Path) -> Result<bool> {
    let (a, b) = (Recording::read(left)?, Recording::read(right)?);
    for (rec, path) in [(&a, left), (&b, right)] {
        if rec.meta("session").is_none() {
            return Err(Error::NotASession {
                path: path.to_path_buf(),
                reason: "no session metadata: not a recording of a session".to_string(),
            });
        }
    }
    let d = recording::diff::diff(&a, &b);
    protocol::out!("{}", d.render(&left.display().to_string(), &right.display().to_string()));
    Ok(d.is_same())
}

fn dump(file: &std::path::Path, topic: Option<&str>) -> Result<()> {
    use std::io::Write;
    let rec = Recording::read(file)?;
    let mut out = std::io::stdout().lock();
    // A closed pipe (`| head`) ends the dump quietly.
    macro_rules! line {
        ($v:expr) => {
            if writeln!(out, "{}", $v).is_err() {
                return Ok(());
            }
        };
    }
    let world = rec.world();
    let def = rec.def();
    for (name, fields) in &rec.metadata {
        line!(serde_json::json!({ "metadata": name, "fields": fields }));
    }
    for m in &rec.messages {
        if topic.is_some_and(|t| !m.topic.starts_with(t)) {
            continue;
        }
        let stream = world.as_ref().and_then(|w| protocol::keys::parse(w, &m.topic));
        let msg = recording::json::message_json(def, stream.as_ref(), &m.data);
        line!(serde_json::json!({ "topic": &*m.topic, "log_time_ns": m.log_time_ns, "msg": msg }));
    }
    if let Some(t) = &rec.truncated {
        tracing::warn!(event = "cut_short", "the file is cut short: {t}");
    }
    Ok(())
}
