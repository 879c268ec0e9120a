//! `recorder report`, `recorder export` and `recorder watch`: the analysis
//! commands, in their own binary (`recorder-analysis`) so that the process
//! that records links none of what they need. `recorder` hands these
//! commands over unchanged (its own `cli`), so users type them as before.

use crate::report::{
    self,
    page::{Page, PageArgs},
};
use clap::{Parser, Subcommand};
use protocol::exit::Code;
use protocol::log::LogArgs;
use protocol::net::NetArgs;
use protocol::WorldId;
use recorder::error::{Error, Result};
use std::path::PathBuf;

/// The recorder's analysis commands: results pages, tidy tables and the
/// live view, from recordings (run as `recorder report|export|watch`).
#[derive(Debug, Parser)]
#[command(name = "recorder", bin_name = "recorder", version)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    #[command(flatten)]
    log: LogArgs,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// The paper's tables and figures from recordings: writes
    /// <OUT>/<NAME>.md and its SVG figures in <OUT>/<NAME>/
    Report {
        #[command(subcommand)]
        what: ReportKind,
    },
    /// Recordings as tidy tables for pandas, polars or R: <OUT>/steps (a row
    /// per slot per tick: truth, what it perceived, what it did and how it
    /// was applied, the reward, every telemetry value as a column),
    /// <OUT>/episodes (each world's per-episode measures, recomputed from
    /// the truth) and <OUT>/sessions (manifest, seeds, versions, whether the
    /// file is complete). Every input's rows go in the same three files; a
    /// file cut short is read up to the cut
    Export {
        /// Recordings (.mcap)
        recordings: Vec<PathBuf>,
        /// Sweep directories: every recording their sweep.json lists (repeatable)
        #[arg(long, value_name = "DIR")]
        sweep: Vec<PathBuf>,
        /// The files' format: the three tables as Parquet or CSV, or
        /// `mcap-json`, a copy of each recording with JSON messages and
        /// their JSON Schemas that Foxglove and other MCAP viewers decode
        #[arg(long, value_enum, default_value = "parquet")]
        format: crate::export::Format,
        /// The directory the three files go to (created if missing)
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// A live terminal view of a running world, from any terminal: the
    /// grid (agents, dangers, T and H, drifts; resonance: the arms), each
    /// slot's holder and kind, what it feels against what it shows (a liar
    /// is marked), F_e and a DA sparkline, the tick rate, and roster and
    /// episode events as they happen. Read-only and invisible to the world
    /// (no secret, no token; it drops what it cannot draw in time rather
    /// than slow the world). With a FILE it replays a recording. Keys: q
    /// quits; in a replay space pauses and + / - double or halve the speed
    Watch {
        /// A recording to replay instead of a live world
        file: Option<PathBuf>,
        /// The world to watch live
        #[arg(long, default_value = protocol::ids::DEFAULT_WORLD)]
        world: WorldId,
        /// Replay speed, × the recorded time
        #[arg(long, default_value_t = 1.0, value_name = "X")]
        speed: f64,
        #[command(flatten)]
        net: NetArgs,
    },
}

/// The recordings a report reads: sweep directories and files.
#[derive(Debug, Clone, clap::Args)]
struct Recordings {
    /// Sweep directories (with sweep.json), as `env-server sweep` writes
    /// (repeatable)
    #[arg(long, value_name = "DIR")]
    sweep: Vec<PathBuf>,
    /// Recordings, instead of (or beside) sweeps
    recordings: Vec<PathBuf>,
}

impl Recordings {
    /// Every recording of the sweep directories, after the files given.
    fn gather(&self) -> Result<Vec<PathBuf>> {
        let mut all = self.recordings.clone();
        for dir in &self.sweep {
            all.extend(report::sweep_recordings(dir)?);
        }
        if all.is_empty() {
            return Err(Error::Input("no recordings: give --sweep DIR or recording files".to_string()));
        }
        Ok(all)
    }

    /// The recordings, and the page that names these sweeps.
    fn with_page(&self, page: PageArgs) -> Result<(Vec<PathBuf>, Page)> {
        Ok((self.gather()?, Page::new(page, &self.sweep)))
    }
}

#[derive(Debug, Subcommand)]
enum ReportKind {
    /// Any world's results from its own headline measures (`agent worlds`
    /// names them): per cell of each sweep (the values it varied), the
    /// mean ± sd over root seeds of each session's late episodes; a table
    /// per sweep and a figure per measure
    #[command(
        mut_arg("name", |a| a.required(false).default_value("measures")),
        mut_arg("title", |a| a.required(false).default_value("Measures by sweep")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-all.sh"))
    )]
    Measures {
        /// Sweep directories (repeatable; at least one)
        #[arg(long, value_name = "DIR", required = true)]
        sweep: Vec<PathBuf>,
        /// Episodes at the end of each session the measures are taken over
        #[arg(long, default_value_t = 100, value_name = "N")]
        late: usize,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The resonance results (the paper's robot experiment, simulated):
    /// bends answered, latency, injuries, false alarms and deceived cries
    /// by observer, empathy level, defence and patient; the figures against
    /// F_e and a spike raster around one bend (from a saved brain beside
    /// its recording)
    #[command(
        mut_arg("name", |a| a.required(false).default_value("resonance")),
        mut_arg("title", |a| a.required(false).default_value("Resonance: the robot experiment, simulated (model-spec §5.4)")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-all.sh"))
    )]
    Resonance {
        #[command(flatten)]
        inputs: Recordings,
        /// Episodes at the end of each session the measures are taken over
        #[arg(long, default_value_t = 100, value_name = "N")]
        late: usize,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The deception results (the paper's adversarial table and the
    /// deception probability swept) from test sessions
    #[command(
        mut_arg("name", |a| a.required(false).default_value("deception")),
        mut_arg("title", |a| a.required(false).default_value("Deception: deceptive agents and the emotional + cognitive defence (model-spec §5.2)")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-deception.sh"))
    )]
    Deception {
        #[command(flatten)]
        inputs: Recordings,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The arms race: a learning liar (deceptive-learner) against empathic
    /// agents undefended, with the situation defence, learning trust, or
    /// both, in any world, beside honest controls
    #[command(
        mut_arg("name", |a| a.required(false).default_value("deception-learning")),
        mut_arg("title", |a| a.required(false).default_value("Deceivers that learn, and helpers that learn whom to trust")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-deception-learning.sh"))
    )]
    DeceptionLearning {
        #[command(flatten)]
        inputs: Recordings,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The snowdrift results (paper Fig. 12a, 14, the observability
    /// table): drifts cleared against empathy and view, the mixed-empathy
    /// matrix, any other mix
    #[command(
        mut_arg("name", |a| a.required(false).default_value("snowdrift")),
        mut_arg("title", |a| a.required(false).default_value("Snowdrift: the Markov Snowdrift Game with emotional contagion (model-spec §5.3)")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-snowdrift.sh"))
    )]
    Snowdrift {
        #[command(flatten)]
        inputs: Recordings,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 100, value_name = "N")]
        late: usize,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The snowdrift mechanisms page: one row per model variant (a sweep
    /// of homogeneous empathic groups), drifts cleared per level beside
    /// the paper, the error, the order, and what a clear earned inside
    #[command(
        mut_arg("name", |a| a.required(false).default_value("snowdrift-mechanisms")),
        mut_arg("title", |a| a.required(false).default_value("Snowdrift: the mechanisms tried, each beside the paper")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-mechanisms.sh"))
    )]
    Mechanisms {
        /// A variant: its label and its sweep directory, LABEL=DIR (the
        /// last `=` splits them, so a label may hold one; repeatable; rows
        /// keep this order)
        #[arg(long, value_name = "LABEL=DIR", required = true)]
        variant: Vec<String>,
        /// A variant's rescue sweep over empathy levels, LABEL=DIR
        /// (repeatable): one row each in a section of its own, so a
        /// mechanism is judged in both worlds
        #[arg(long, value_name = "LABEL=DIR")]
        rescue: Vec<String>,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 100, value_name = "N")]
        late: usize,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The RL baselines beside the empathic spiking brain in snowdrift
    /// (paper Fig. 12b): drifts cleared by method, learning curves, mixes
    #[command(
        mut_arg("name", |a| a.required(false).default_value("baselines")),
        mut_arg("title", |a| a.required(false).default_value("Snowdrift: the RL baselines beside the empathic spiking brain (model-spec §5.3, Fig. 12b)")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-baselines.sh"))
    )]
    Baselines {
        #[command(flatten)]
        inputs: Recordings,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 100, value_name = "N")]
        late: usize,
        #[command(flatten)]
        page: PageArgs,
    },
    /// The rescue results (paper Fig. 5, 9, 10, 11) from a sweep over
    /// empathy levels
    #[command(
        mut_arg("name", |a| a.required(false).default_value("rescue")),
        mut_arg("title", |a| a.required(false).default_value("Rescue: empathy-driven altruism (model-spec §6; paper Fig. 5, 9, 10, 11)")),
        mut_arg("command", |a| a.required(false).default_value("bash scripts/reproduce-rescue.sh"))
    )]
    Rescue {
        #[command(flatten)]
        inputs: Recordings,
        /// Episodes at the end of each run counted as "after convergence"
        #[arg(long, default_value_t = 500, value_name = "N")]
        late: usize,
        /// Empathy levels drawn as training curves
        #[arg(long, value_delimiter = ',', default_value = "0.95,0.7,0.45,0.1")]
        curves: Vec<f32>,
        #[command(flatten)]
        page: PageArgs,
    },
}

fn wrote(path: &std::path::Path, n: usize, of: &str) {
    tracing::info!(event = "report_written", path = %path.display(), inputs = n, "wrote {} from {n} {of}", path.display());
}

/// The `--variant LABEL=DIR`s of the mechanisms page, each with its
/// recordings, and their directories.
fn variants(given: &[String], flag: &str) -> Result<(Vec<report::mechanisms::Variant>, Vec<PathBuf>)> {
    let mut variants = Vec::new();
    let mut dirs = Vec::new();
    for v in given {
        let Some((label, dir)) = v.rsplit_once('=') else {
            return Err(Error::Input(format!("--{flag} {v:?}: expected LABEL=DIR")));
        };
        let dir = PathBuf::from(dir);
        let recordings = report::sweep_recordings(&dir).map_err(|e| Error::Input(format!("--{flag} {label}: {e}")))?;
        variants.push(report::mechanisms::Variant { label: label.to_string(), recordings });
        dirs.push(dir);
    }
    Ok((variants, dirs))
}

fn run_report(what: ReportKind) -> Result<()> {
    let (path, n, of) = match what {
        ReportKind::Measures { sweep, late, page } => {
            let page = Page::new(page, &sweep);
            (report::measures::report(&sweep, late.max(1), &page)?, sweep.len(), "sweeps")
        }
        ReportKind::Deception { inputs, page } => {
            let (recordings, page) = inputs.with_page(page)?;
            (report::deception::report(&recordings, &page)?, recordings.len(), "recordings")
        }
        ReportKind::DeceptionLearning { inputs, page } => {
            let (recordings, page) = inputs.with_page(page)?;
            (report::deception_learning::report(&recordings, &page)?, recordings.len(), "recordings")
        }
        ReportKind::Snowdrift { inputs, late, page } => {
            let (recordings, page) = inputs.with_page(page)?;
            (report::snowdrift::report(&recordings, late.max(1), &page)?, recordings.len(), "recordings")
        }
        ReportKind::Baselines { inputs, late, page } => {
            let (recordings, page) = inputs.with_page(page)?;
            (report::baselines::report(&recordings, late.max(1), &page)?, recordings.len(), "recordings")
        }
        ReportKind::Mechanisms { variant, rescue, late, page } => {
            let (variants, mut dirs) = variants(&variant, "variant")?;
            let (rescue, rescue_dirs) = self::variants(&rescue, "rescue")?;
            dirs.extend(rescue_dirs);
            let page = Page::new(page, &dirs);
            (
                report::mechanisms::report(&variants, &rescue, late.max(1), &page)?,
                variants.len() + rescue.len(),
                "variants",
            )
        }
        ReportKind::Resonance { inputs, late, page } => {
            let (recordings, page) = inputs.with_page(page)?;
            (report::resonance::report(&recordings, late.max(1), &page)?, recordings.len(), "recordings")
        }
        ReportKind::Rescue { inputs, late, curves, page } => {
            let (recordings, page) = inputs.with_page(page)?;
            (report::rescue::report(&recordings, late.max(10), &curves, &page)?, recordings.len(), "recordings")
        }
    };
    wrote(&path, n, of);
    Ok(())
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
        Cmd::Report { what } => match run_report(what) {
            Ok(()) => Code::Done,
            Err(e) => failed(e),
        },
        Cmd::Export { recordings, sweep, format, out } => {
            match (Recordings { sweep, recordings }).gather().and_then(|r| crate::export::export(&r, format, &out)) {
                Ok(w) => {
                    for (path, n) in &w.files {
                        tracing::info!(event = "export_written", path = %path.display(), count = n, unit = w.unit, "wrote {} ({n} {})", path.display(), w.unit);
                    }
                    Code::Done
                }
                Err(e) => failed(e),
            }
        }
        Cmd::Watch { file, world, speed, net } => {
            if !(speed.is_finite() && speed > 0.0) {
                tracing::error!(event = "usage", "--speed {speed}: must be a number above 0");
                return Code::Usage;
            }
            let source = match file {
                Some(file) => crate::watch::Source::Replay { file, speed },
                None => match net.resolve_client_side() {
                    Ok(net) => crate::watch::Source::Live { world, net },
                    Err(e) => {
                        tracing::error!(event = "usage", "{e}");
                        return Code::Usage;
                    }
                },
            };
            match crate::watch::run(source) {
                Ok(()) => Code::Done,
                Err(e) => failed(e),
            }
        }
    }
}
