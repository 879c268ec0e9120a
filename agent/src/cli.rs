//! The agent's command line: the common flags, one subcommand per kind
//! (built from the table of kinds by [`crate::kind_args`]), and the map
//! from how a run ended to its exit code.

use crate::kind_args::{kind_commands, spec_from_args, KindArgError};
use crate::{AgentConfig, AgentError, Exit};
use clap::{Args, Command, FromArgMatches};
use protocol::exit::Code;
use protocol::ids::DEFAULT_WORLD;
use protocol::log::LogArgs;
use protocol::net::{NetArgs, NetError};
use protocol::{AgentId, AgentSpec, IdError, SlotName, WorldId};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

/// Join a world as one agent with its own brain.
///
/// Without a KIND the agent becomes whatever the world's manifest puts in
/// its slot. Start it before or after the env-server: it waits.
#[derive(Debug, Args)]
pub struct Cli {
    /// The world to join (its key space is empathy/<WORLD>/**)
    #[arg(long, default_value = DEFAULT_WORLD)]
    pub world: WorldId,
    /// The slot to take (e.g. helper); without it, the first free slot the
    /// kind can play
    #[arg(long)]
    pub slot: Option<SlotName>,
    /// This agent's id, from which its RNG seed is derived [default: the
    /// slot name]
    #[arg(long)]
    pub id: Option<AgentId>,
    /// Take the slot even if another live agent holds it
    #[arg(long)]
    pub replace: bool,
    /// Seconds to wait for an env-server, at the start and after losing it
    #[arg(long, default_value_t = 60.0, value_name = "SECS")]
    pub wait: f64,
    /// Start from a trained brain saved by --save-brain (spiking kinds; the
    /// kind and its parameters must match what it was trained as)
    #[arg(long, value_name = "FILE")]
    pub load_brain: Option<PathBuf>,
    /// Save what the brain learned to this file when the run ends
    #[arg(long, value_name = "FILE")]
    pub save_brain: Option<PathBuf>,
    /// The world key: read again at every join to check that a Welcome or
    /// a refusal is the env-server's, and needed by --replace (the
    /// env-server writes it at start, readable by its user only; copy it to
    /// act from another host) [default: the env-server's default path for
    /// the world]
    #[arg(long, value_name = "FILE")]
    pub world_key: Option<PathBuf>,
    #[command(flatten)]
    pub net: NetArgs,
    #[command(flatten)]
    pub log: LogArgs,
}

const EXAMPLES: &str = "Examples:
  agent --slot helper                      # the manifest's kind for slot helper
  agent --slot helper scripted-helper      # override the kind
  agent --world demo --id rnd-1 random     # first free slot random can play

Environment:
  ZENOH_RUNTIME  zenoh's threads; unset, the agent runs zenoh on one thread
                 (less than half the CPU per round trip, docs/benchmarks.md);
                 `()` gives zenoh's own layout";

/// The whole command: the flags, every kind, and the two parameter lists.
pub fn command() -> Command {
    let cmd = Command::new("agent").version(protocol::SOFTWARE_VERSION).after_help(EXAMPLES);
    Cli::augment_args(cmd)
        .subcommands(kind_commands())
        .subcommand(Command::new("kinds").about("Print every kind with where it plays and its parameters, then exit"))
        .subcommand(Command::new("worlds").about(
            "Print every world with its roles, how many slots each has, and who may play it and how, then exit",
        ))
        .subcommand(Command::new("params").about(
            "Print every spiking-brain parameter with its default, its tag ([paper], [lab], [ours]) and the reason, then exit",
        ))
        .subcommand(
            Command::new("rl-params")
                .about("Print every parameter of the RL kinds with its default, its source and the reason, then exit"),
        )
}

/// A command line refused before anything starts (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum UsageError {
    #[error("give --slot or --id: an agent needs an id")]
    NoId,
    #[error("--slot {0}: {1}")]
    SlotAsId(String, IdError),
    #[error("--wait {0}: must be a number of seconds in (0, 86400]")]
    Wait(f64),
    #[error("--load-brain {0}: no such file")]
    NoBrainFile(PathBuf),
    #[error("--load-brain {0}: {1}")]
    ReadBrain(PathBuf, std::io::Error),
    #[error("--load-brain {0}: {1} (checked before joining, so no slot is taken for a brain that cannot be read)")]
    BadBrainFile(PathBuf, brain::RestoreError),
    #[error("--save-brain {0}: cannot be written ({1}); checked before the session, so what it learns is not lost at its end")]
    SaveBrain(PathBuf, std::io::Error),
    #[error(transparent)]
    Kind(#[from] KindArgError),
    #[error("--save-brain / --load-brain: kind {0} cannot save or load a brain (only empathic, baseline and deceptive-learner can)")]
    CannotSave(&'static str),
    #[error(transparent)]
    Net(#[from] NetError),
    #[error("--replace needs the operator's authority: {0} (the env-server writes the key when it starts; give --world-key FILE for a copy)")]
    WorldKey(protocol::world_key::KeyError),
    #[error("agent human plays at a terminal: run it in one (its standard input and output are not a terminal)")]
    NotATerminal,
}

/// Checks the flags and makes the agent's configuration.
pub fn config(cli: Cli, spec: Option<AgentSpec>) -> Result<AgentConfig, UsageError> {
    let agent = match (cli.id, &cli.slot) {
        (Some(id), _) => id,
        (None, Some(slot)) => AgentId::new(slot.as_str()).map_err(|e| UsageError::SlotAsId(slot.to_string(), e))?,
        (None, None) => return Err(UsageError::NoId),
    };
    if !(cli.wait.is_finite() && cli.wait > 0.0 && cli.wait <= 86_400.0) {
        return Err(UsageError::Wait(cli.wait));
    }
    if let Some(p) = cli.load_brain.as_ref().filter(|p| !p.is_file()) {
        return Err(UsageError::NoBrainFile(p.clone()));
    }
    if let Some(p) = &cli.load_brain {
        // The framing and checksum (the kind it fits is known only from
        // the Welcome): a damaged file is refused before any join.
        let bytes = std::fs::read(p).map_err(|e| UsageError::ReadBrain(p.clone(), e))?;
        brain::check_checkpoint(&bytes).map_err(|e| UsageError::BadBrainFile(p.clone(), e))?;
    }
    if let Some(p) = &cli.save_brain {
        protocol::durable::check_writable_file(p).map_err(|e| UsageError::SaveBrain(p.clone(), e))?;
    }
    if let Some(s) = &spec {
        if (cli.save_brain.is_some() || cli.load_brain.is_some()) && !s.saves_brain() {
            return Err(UsageError::CannotSave(s.kind()));
        }
        if matches!(s, AgentSpec::Human { .. }) && !(std::io::stdin().is_terminal() && std::io::stdout().is_terminal())
        {
            return Err(UsageError::NotATerminal);
        }
    }
    let net = cli.net.resolve_client_side()?;
    let world_key = if cli.replace {
        let path = cli.world_key.clone().unwrap_or_else(|| protocol::world_key::default_path(&cli.world));
        Some(protocol::world_key::read(&path).map_err(UsageError::WorldKey)?)
    } else {
        None
    };
    Ok(AgentConfig {
        world_key,
        world_key_file: cli.world_key,
        world: cli.world,
        agent,
        slot: cli.slot,
        spec,
        replace: cli.replace,
        net,
        wait: Duration::from_secs_f64(cli.wait),
        load_brain: cli.load_brain,
        save_brain: cli.save_brain,
    })
}

/// How a run's end maps to the exit code (the codes: [`Code`]).
pub fn exit_code(end: &Result<Exit, AgentError>) -> Code {
    match end {
        Ok(Exit::SessionOver) => Code::Done,
        Ok(Exit::Interrupted) => Code::Interrupted,
        Ok(Exit::ServerLost) => Code::ServerLost,
        Ok(Exit::Refused(_)) => Code::Refused,
        Ok(Exit::SlotLost(_)) => Code::Replaced,
        Err(_) => Code::Failure,
    }
}

/// Parses the process's arguments, runs the agent, and gives its exit code.
pub fn main() -> Code {
    protocol::zenoh_threads::set(protocol::zenoh_threads::Layout::Agent);
    let matches = command().get_matches();
    match matches.subcommand() {
        Some(("kinds", _)) => {
            protocol::out!("{}", worlds::tables::kinds_markdown());
            return Code::Done;
        }
        Some(("worlds", _)) => {
            protocol::out!("{}", worlds::tables::worlds_markdown());
            return Code::Done;
        }
        Some(("params", _)) => {
            protocol::out!("{}", params::brain_config::params_markdown());
            return Code::Done;
        }
        Some(("rl-params", _)) => {
            protocol::out!("{}", params::rl_config::rl_params_markdown());
            return Code::Done;
        }
        _ => {}
    }
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let name = match (&cli.id, &cli.slot) {
        (Some(id), _) => format!("agent {id}"),
        (None, Some(slot)) => format!("agent {slot}"),
        (None, None) => "agent".to_string(),
    };
    let spec = match matches.subcommand() {
        Some((kind, m)) => match spec_from_args(kind, m) {
            Ok(s) => Some(s),
            Err(e) => {
                protocol::log::init(&name, cli.log.log_format, "info");
                return usage(e.into());
            }
        },
        None => None,
    };
    // A person's screen owns the terminal: the log goes to a file, named
    // before the screen starts and again when it is gone.
    let human = matches!(spec, Some(AgentSpec::Human { .. }));
    let format = cli.log.log_format;
    // A bad command line is said where the person is, before any screen.
    let log = human.then(|| human_log(&cli)).flatten();
    let cfg = match config(cli, spec) {
        Ok(c) => c,
        Err(e) => {
            protocol::log::init(&name, format, "info");
            if let Some((path, _)) = &log {
                let _ = std::fs::remove_file(path);
            }
            return usage(e);
        }
    };
    let log_file = match log {
        Some((path, file)) => {
            say(format_args!("{name}: the log goes to {}", path.display()));
            protocol::log::init_to_file(&name, format, "info", file);
            Some(path)
        }
        None => {
            protocol::log::init(&name, format, "info");
            None
        }
    };
    let rt = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            tracing::error!(event = "runtime", "cannot start the runtime: {e}");
            return Code::Failure;
        }
    };
    let end = rt.block_on(crate::run(cfg, shutdown(human)));
    if let Err(e) = &end {
        tracing::error!(event = "failed", "{e}");
    }
    if let Some(path) = &log_file {
        let how = match &end {
            Ok(exit) => format!("{exit:?}"),
            Err(e) => format!("failed: {e}"),
        };
        // In the log too: its last line says how the run ended.
        tracing::info!(event = "ended", "{how}");
        say(format_args!("{name}: {how}; the log is in {}", path.display()));
    }
    exit_code(&end)
}

/// What stops the run: Ctrl-C or SIGTERM; for a person also SIGHUP (the
/// terminal closed), which would otherwise end the process without a
/// `Leave`.
async fn shutdown(human: bool) {
    #[cfg(unix)]
    if human {
        if let Ok(mut hup) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::hangup()) {
            tokio::select! {
                () = protocol::net::shutdown_signal() => {}
                _ = hup.recv() => {}
            }
            return;
        }
    }
    let _ = human;
    protocol::net::shutdown_signal().await;
}

/// A new log file for a person's agent in the system's temporary
/// directory (`None`, and the log to stderr, if it cannot be made).
fn human_log(cli: &Cli) -> Option<(PathBuf, std::fs::File)> {
    let slot = cli.slot.as_ref().map_or("any", |s| s.as_str());
    let path = std::env::temp_dir().join(format!("agent-human-{}-{slot}-{}.log", cli.world, std::process::id()));
    std::fs::OpenOptions::new().create_new(true).write(true).open(&path).ok().map(|f| (path, f))
}

/// A line for the person at the terminal. Not `eprintln!`, which panics
/// when stderr is gone: a closed terminal's agent exited with a panic
/// (101) instead of its own code.
fn say(line: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

fn usage(e: UsageError) -> Code {
    tracing::error!(event = "usage", "{e}");
    Code::Usage
}
