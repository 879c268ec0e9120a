//! `recorder`: record a world's sessions to MCAP; summarise and dump
//! recordings (thin main over the library).

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use protocol::manifest::DEFAULT_WORLD;
use protocol::net::{shutdown_signal, NetArgs};
use protocol::WorldId;
use recorder::record::{self, RecordConfig, RecordEnd};
use recorder::summary::summarize;
use recording::reader::Recording;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Records everything a world publishes into one MCAP file per session, and
/// computes per-episode results from recordings alone.
#[derive(Debug, Parser)]
#[command(name = "recorder", version)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Record one session of a world (start it before or after the
    /// env-server: the world waits for a recorder when its manifest says so)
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
        /// Give up if no session starts within this many seconds [default: wait]
        #[arg(long, value_name = "SECS")]
        wait: Option<f64>,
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
    /// The paper's tables and figures from recordings: writes
    /// <OUT>/<NAME>.md and its SVG figures in <OUT>/<NAME>/
    Report {
        #[command(subcommand)]
        what: ReportKind,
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
    /// Print a recording's messages as JSON lines (topic, time, message)
    Dump {
        /// The recording (.mcap)
        file: PathBuf,
        /// Only topics starting with this prefix
        #[arg(long)]
        topic: Option<String>,
    },
}

#[derive(Debug, Subcommand)]
enum ReportKind {
    /// The deception results (the paper's adversarial table and the
    /// deception probability swept) from test sessions
    Deception {
        /// Sweep directories of test sessions (repeatable)
        #[arg(long, value_name = "DIR")]
        sweep: Vec<PathBuf>,
        /// Recordings, instead of (or beside) sweeps
        recordings: Vec<PathBuf>,
        /// Where the report and its figures go
        #[arg(long, default_value = "docs/results", value_name = "DIR")]
        out: PathBuf,
        /// The report's name: <OUT>/<NAME>.md and <OUT>/<NAME>/*.svg
        #[arg(long, default_value = "deception")]
        name: String,
        /// The command that regenerates the report, quoted at its top
        #[arg(long, default_value = "bash scripts/reproduce-deception.sh")]
        command: String,
        /// A markdown file of notes appended to the report
        #[arg(long, value_name = "FILE")]
        notes: Option<PathBuf>,
    },
    /// The snowdrift results (paper Fig. 12a, 14, the observability
    /// table): drifts cleared against empathy and view, the mixed-empathy
    /// matrix, any other mix
    Snowdrift {
        /// A sweep directory (with sweep.json), as `env-server sweep`
        /// writes (repeatable)
        #[arg(long, value_name = "DIR")]
        sweep: Vec<PathBuf>,
        /// Recordings, instead of (or beside) a sweep
        recordings: Vec<PathBuf>,
        /// Where the report and its figures go
        #[arg(long, default_value = "docs/results", value_name = "DIR")]
        out: PathBuf,
        /// The report's name: <OUT>/<NAME>.md and <OUT>/<NAME>/*.svg
        #[arg(long, default_value = "snowdrift")]
        name: String,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 100)]
        late: usize,
        /// The command that regenerates the report, quoted at its top
        #[arg(long, default_value = "bash scripts/reproduce-snowdrift.sh")]
        command: String,
        /// A markdown file of notes appended to the report
        #[arg(long, value_name = "FILE")]
        notes: Option<PathBuf>,
    },
    /// The snowdrift mechanisms page: one row per model variant (a sweep
    /// of homogeneous empathic groups), drifts cleared per level beside
    /// the paper, the error, the order, and what a clear earned inside
    Mechanisms {
        /// A variant: its label and its sweep directory, LABEL=DIR
        /// (repeatable; rows keep this order)
        #[arg(long, value_name = "LABEL=DIR", required = true)]
        variant: Vec<String>,
        /// Where the report and its figures go
        #[arg(long, default_value = "docs/results", value_name = "DIR")]
        out: PathBuf,
        /// The report's name: <OUT>/<NAME>.md and <OUT>/<NAME>/*.svg
        #[arg(long, default_value = "snowdrift-mechanisms")]
        name: String,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 100)]
        late: usize,
        /// The command that regenerates the report, quoted at its top
        #[arg(long, default_value = "bash scripts/reproduce-mechanisms.sh")]
        command: String,
        /// A markdown file of notes appended to the report
        #[arg(long, value_name = "FILE")]
        notes: Option<PathBuf>,
    },
    /// The RL baselines beside the empathic spiking brain in snowdrift
    /// (paper Fig. 12b): drifts cleared by method, learning curves, mixes
    Baselines {
        /// A sweep directory (with sweep.json), as `env-server sweep`
        /// writes (repeatable)
        #[arg(long, value_name = "DIR")]
        sweep: Vec<PathBuf>,
        /// Recordings, instead of (or beside) a sweep
        recordings: Vec<PathBuf>,
        /// Where the report and its figures go
        #[arg(long, default_value = "docs/results", value_name = "DIR")]
        out: PathBuf,
        /// The report's name: <OUT>/<NAME>.md and <OUT>/<NAME>/*.svg
        #[arg(long, default_value = "baselines")]
        name: String,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 100)]
        late: usize,
        /// The command that regenerates the report, quoted at its top
        #[arg(long, default_value = "bash scripts/reproduce-baselines.sh")]
        command: String,
        /// A markdown file of notes appended to the report
        #[arg(long, value_name = "FILE")]
        notes: Option<PathBuf>,
    },
    /// The rescue results (paper Fig. 5, 9, 10, 11) from a sweep over
    /// empathy levels
    Rescue {
        /// A sweep directory (with sweep.json), as `env-server sweep`
        /// writes (repeatable)
        #[arg(long, value_name = "DIR")]
        sweep: Vec<PathBuf>,
        /// Recordings, instead of (or beside) a sweep
        recordings: Vec<PathBuf>,
        /// Where the report and its figures go
        #[arg(long, default_value = "docs/results", value_name = "DIR")]
        out: PathBuf,
        /// The report's name: <OUT>/<NAME>.md and <OUT>/<NAME>/*.svg
        #[arg(long, default_value = "rescue")]
        name: String,
        /// The report's title
        #[arg(long, default_value = "Rescue: empathy-driven altruism (model-spec §6; paper Fig. 5, 9, 10, 11)")]
        title: String,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 500)]
        late: usize,
        /// Empathy levels drawn as training curves
        #[arg(long, value_delimiter = ',', default_value = "0.95,0.7,0.45,0.1")]
        curves: Vec<f32>,
        /// The command that regenerates the report, quoted at its top
        #[arg(long, default_value = "bash scripts/reproduce-rescue.sh")]
        command: String,
        /// A markdown file of notes appended to the report
        #[arg(long, value_name = "FILE")]
        notes: Option<PathBuf>,
    },
}

fn report(what: ReportKind) -> Result<()> {
    let baselines = matches!(what, ReportKind::Baselines { .. });
    match what {
        ReportKind::Deception { sweep, mut recordings, out, name, command, notes } => {
            for dir in &sweep {
                recordings.extend(recorder::report::sweep_recordings(dir)?);
            }
            if recordings.is_empty() {
                anyhow::bail!("no recordings: give --sweep DIR or recording files");
            }
            let cfg = recorder::report::deception::DeceptionConfig {
                out,
                name,
                command,
                notes,
                sweeps: recorder::report::sweeps(&sweep),
            };
            let path = recorder::report::deception::report(&recordings, &cfg)?;
            eprintln!("recorder: wrote {} from {} recordings", path.display(), recordings.len());
            Ok(())
        }
        ReportKind::Snowdrift { sweep, mut recordings, out, name, late, command, notes }
        | ReportKind::Baselines { sweep, mut recordings, out, name, late, command, notes } => {
            for dir in &sweep {
                recordings.extend(recorder::report::sweep_recordings(dir)?);
            }
            if recordings.is_empty() {
                anyhow::bail!("no recordings: give --sweep DIR or recording files");
            }
            let cfg = recorder::report::snowdrift::SnowdriftConfig {
                out,
                name,
                command,
                notes,
                late: late.max(1),
                sweeps: recorder::report::sweeps(&sweep),
            };
            let path = if baselines {
                recorder::report::baselines::report(&recordings, &cfg)?
            } else {
                recorder::report::snowdrift::report(&recordings, &cfg)?
            };
            eprintln!("recorder: wrote {} from {} recordings", path.display(), recordings.len());
            Ok(())
        }
        ReportKind::Mechanisms { variant, out, name, late, command, notes } => {
            let mut variants = Vec::new();
            let mut dirs = Vec::new();
            for v in &variant {
                let Some((label, dir)) = v.split_once('=') else {
                    anyhow::bail!("--variant {v:?}: expected LABEL=DIR");
                };
                let dir = PathBuf::from(dir);
                let recordings = recorder::report::sweep_recordings(&dir)
                    .with_context(|| format!("--variant {label}: {}", dir.display()))?;
                variants.push(recorder::report::mechanisms::Variant { label: label.to_string(), recordings });
                dirs.push(dir);
            }
            let cfg = recorder::report::snowdrift::SnowdriftConfig {
                out,
                name,
                command,
                notes,
                late: late.max(1),
                sweeps: recorder::report::sweeps(&dirs),
            };
            let path = recorder::report::mechanisms::report(&variants, &cfg)?;
            eprintln!("recorder: wrote {} from {} variants", path.display(), variants.len());
            Ok(())
        }
        ReportKind::Rescue { sweep, mut recordings, out, name, title, late, curves, command, notes } => {
            for dir in &sweep {
                recordings.extend(recorder::report::sweep_recordings(dir)?);
            }
            if recordings.is_empty() {
                anyhow::bail!("no recordings: give --sweep DIR or recording files");
            }
            let cfg = recorder::report::rescue::ReportConfig {
                late: late.max(10),
                curves,
                out,
                name,
                title,
                command,
                notes,
                sweeps: recorder::report::sweeps(&sweep),
            };
            let path = recorder::report::rescue::report(&recordings, &cfg)?;
            eprintln!("recorder: wrote {} from {} recordings", path.display(), recordings.len());
            Ok(())
        }
    }
}

fn seconds(flag: &str, v: f64) -> Result<Duration, String> {
    if v.is_finite() && v > 0.0 && v <= 86_400.0 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(format!("--{flag} {v}: must be a number of seconds in (0, 86400]"))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    protocol::net::init_logging("warn");
    match cli.cmd {
        Cmd::Record { world, file, dir, id, flush_every, wait, net } => {
            let bad = |e: String| {
                eprintln!("recorder: {e}");
                ExitCode::from(2)
            };
            if protocol::AgentId::new(id.clone()).is_err() {
                return bad(format!("--id {id}: ids may hold only ASCII letters, digits, `-` and `_`"));
            }
            let flush_every = match seconds("flush-every", flush_every) {
                Ok(d) => d,
                Err(e) => return bad(e),
            };
            let wait = match wait.map(|w| seconds("wait", w)).transpose() {
                Ok(w) => w,
                Err(e) => return bad(e),
            };
            let net = match net.resolve_client_side() {
                Ok(n) => n,
                Err(e) => return bad(e.to_string()),
            };
            if let Some(f) = &file {
                if f.exists() {
                    return bad(format!("--file {}: exists already; the recorder never overwrites", f.display()));
                }
            }
            let cfg = RecordConfig { world, net, file, dir, id, flush_every, wait };
            let rt = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
                Ok(rt) => rt,
                Err(e) => {
                    eprintln!("recorder: cannot start the runtime: {e}");
                    return ExitCode::from(1);
                }
            };
            match rt.block_on(record::run(cfg, shutdown_signal())) {
                Ok(r) => match r.end {
                    RecordEnd::SessionEnded => ExitCode::SUCCESS,
                    RecordEnd::ServerLost => ExitCode::from(3),
                    RecordEnd::NoSession => ExitCode::from(3),
                    RecordEnd::Interrupted => ExitCode::from(130),
                },
                Err(e) => {
                    eprintln!("recorder: {e:#}");
                    ExitCode::from(1)
                }
            }
        }
        Cmd::Summary { file, json, rows } => match summary(&file, json, rows) {
            Ok(complete) => {
                if complete {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(5)
                }
            }
            Err(e) => {
                eprintln!("recorder: {e:#}");
                ExitCode::from(1)
            }
        },
        Cmd::Report { what } => match report(what) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("recorder: {e:#}");
                ExitCode::from(1)
            }
        },
        Cmd::Diff { left, right } => match diff(&left, &right) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::from(DIFFERENT),
            Err(e) => {
                eprintln!("recorder: {e:#}");
                ExitCode::from(1)
            }
        },
        Cmd::Dump { file, topic } => match dump(&file, topic.as_deref()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("recorder: {e:#}");
                ExitCode::from(1)
            }
        },
    }
}

/// Prints the summary; `Ok(false)` when the recording is incomplete or
/// disagrees with the env-server (exit 5, after printing what it could).
fn summary(file: &std::path::Path, json: bool, rows: usize) -> Result<bool> {
    let rec = Recording::read(file)?;
    let s = summarize(&rec)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&s.results())?);
        for g in &s.gaps {
            eprintln!("incomplete: {g}");
        }
        for m in &s.mismatches {
            eprintln!("mismatch: {m}");
        }
    } else {
        println!("recording: {}", file.display());
        print!("{}", s.render(rows));
    }
    Ok(s.is_complete())
}

/// `recorder diff`'s exit code when the recordings differ.
const DIFFERENT: u8 = 7;

/// Prints how `left` and `right` compare; `Ok(true)` when they hold the
/// same session.
fn diff(left: &std::path::Path, right: &std::path::Path) -> Result<bool> {
    let (a, b) = (Recording::read(left)?, Recording::read(right)?);
    for (rec, path) in [(&a, left), (&b, right)] {
        if rec.meta("session").is_none() {
            anyhow::bail!("{} holds no session metadata: not a recording of a session", path.display());
        }
    }
    let d = recording::diff::diff(&a, &b);
    print!("{}", d.render(&left.display().to_string(), &right.display().to_string()));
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
    for (name, fields) in &rec.metadata {
        line!(serde_json::json!({ "metadata": name, "fields": fields }));
    }
    for m in &rec.messages {
        if topic.is_some_and(|t| !m.topic.starts_with(t)) {
            continue;
        }
        let stream = world.as_ref().and_then(|w| protocol::keys::parse(w, &m.topic));
        let msg = recording::json::message_json(stream.as_ref(), &m.data);
        line!(serde_json::json!({ "topic": &*m.topic, "log_time_ns": m.log_time_ns, "msg": msg }));
    }
    if let Some(t) = &rec.truncated {
        eprintln!("recorder: the file is cut short: {t}");
    }
    Ok(())
}
