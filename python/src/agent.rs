//! `_native.AgentLink`: one agent process's link to a world over zenoh,
//! played from Python. The join, the proofs, the signed actions and
//! notices, the reconnects and the exits are the `agent` crate's own
//! ([`agent::run_with`]), run on a thread of their own. Its brain is
//! either a channel to Python (the blocking `reset`/`step` style: each
//! observation goes out, the decision comes back) or, with a policy given
//! (`run(policy)`), the policy itself, called on the agent's own thread
//! under the GIL: no thread hop per tick.

use crate::encode::{info_dict, obs_dict, Encoder};
use crate::errors::{Failure, Interrupted, Refused, Replaced, ServerLost, Timeout, Usage};
use agent::cli::Cli;
use agent::Exit;
use clap::{Args, FromArgMatches};
use protocol::{AgentSpec, Observation};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;
use worlds::mind::{Brain, Decision};

/// What the agent's thread tells Python.
enum Event {
    Joined { scenario: String, role: String, slot: String, world: String },
    Obs(Observation),
    Done(Observation),
    Exit(Result<Exit, String>),
}

/// The brain of a Python-played agent: a channel each way. If Python has
/// gone (the link dropped), it stays put and shows nothing new.
struct ChannelBrain {
    events: Sender<Event>,
    decisions: Arc<Mutex<Receiver<Decision>>>,
}

impl Brain for ChannelBrain {
    fn act(&mut self, obs: &Observation) -> Decision {
        let idle = Decision { act: protocol::Act::STAY, shown: protocol::Emotion::Neutral };
        if self.events.send(Event::Obs(obs.clone())).is_err() {
            return idle;
        }
        let Ok(rx) = self.decisions.lock() else { return idle };
        rx.recv().unwrap_or(idle)
    }

    fn end_episode(&mut self, obs: &Observation) {
        let _ = self.events.send(Event::Done(obs.clone()));
    }
}

/// The brain of `run(policy)`: the Python callable `call(obs, info,
/// n_acts, map_len) -> (act, shown) | None`, called under the GIL on the
/// agent's thread. A policy that raises ends the run: the error is kept
/// for Python and the agent leaves.
struct PolicyBrain {
    call: Py<PyAny>,
    encoder: Encoder,
    check_mask: bool,
    failed: Arc<Mutex<Option<PyErr>>>,
    stop: Arc<tokio::sync::Notify>,
}

impl PolicyBrain {
    fn call(&mut self, obs: &Observation) -> Option<Decision> {
        if self.failed.lock().is_ok_and(|f| f.is_some()) {
            return None;
        }
        let r = Python::attach(|py| -> PyResult<Option<Decision>> {
            let shown = self.encoder.read(obs).map_err(Failure::new_err)?;
            let o = obs_dict(py, &shown)?;
            let i = info_dict(py, obs, &shown)?;
            let n = self.encoder.acts.len();
            let got = self.call.call1(py, (o, i, n, self.encoder.map_len()))?;
            if obs.done {
                return Ok(None);
            }
            let (act, shown_index): (i64, i64) = got.extract(py)?;
            Ok(Some(self.encoder.decision(act, shown_index, self.check_mask.then_some(&shown.mask[..]))?))
        });
        match r {
            Ok(d) => d,
            Err(e) => {
                if let Ok(mut f) = self.failed.lock() {
                    f.get_or_insert(e);
                }
                self.stop.notify_one();
                None
            }
        }
    }
}

impl Brain for PolicyBrain {
    fn act(&mut self, obs: &Observation) -> Decision {
        self.call(obs).unwrap_or(Decision { act: protocol::Act::STAY, shown: protocol::Emotion::Neutral })
    }

    fn end_episode(&mut self, obs: &Observation) {
        let _ = self.call(obs);
    }
}

/// The command line's usage: the Rust agent's flags, kind fixed to
/// `external`.
fn command() -> clap::Command {
    Cli::augment_args(clap::Command::new("agent"))
        .bin_name("python -m empathy_runtime agent --policy MODULE:FUNCTION")
        .about("Join a world as one agent played by a Python policy (kind `external`)")
        .long_about(
            "Join a world as one agent played by a Python policy (kind `external`): the same join, signed \
             actions, notices, reconnects and exit codes as the Rust `agent`. Start it before or after the \
             env-server: it waits.",
        )
}

/// The agent's configuration from `args` (the `agent` command's flags),
/// with its log installed once per process; a bad flag is `Usage`.
fn parse(args: Vec<String>) -> PyResult<agent::AgentConfig> {
    let argv = std::iter::once("agent".to_string()).chain(args);
    let matches = command().try_get_matches_from(argv).map_err(|e| Usage::new_err(e.render().to_string()))?;
    let cli = Cli::from_arg_matches(&matches).map_err(|e| Usage::new_err(e.render().to_string()))?;
    let name = match (&cli.id, &cli.slot) {
        (Some(id), _) => format!("agent {id}"),
        (None, Some(slot)) => format!("agent {slot}"),
        (None, None) => "agent".to_string(),
    };
    static LOG: OnceLock<()> = OnceLock::new();
    let format = cli.log.log_format;
    LOG.get_or_init(|| protocol::log::init(&name, format, "info"));
    agent::cli::config(cli, Some(AgentSpec::External {})).map_err(|e| Usage::new_err(e.to_string()))
}

/// Checks `args` as [`AgentLink`] would, without joining anything.
#[pyfunction]
pub fn check_agent_args(args: Vec<String>) -> PyResult<()> {
    parse(args).map(|_| ())
}

/// A Python agent's link to its world.
#[pyclass(unsendable, module = "empathy_runtime._native")]
pub struct AgentLink {
    /// Behind a mutex so the wait can release the GIL (a `Receiver` is
    /// not `Sync`); only this object takes it.
    events: Mutex<Receiver<Event>>,
    decisions: Sender<Decision>,
    stop: Arc<tokio::sync::Notify>,
    /// What a `run(policy)` policy raised, if it did.
    failed: Arc<Mutex<Option<PyErr>>>,
    thread: Option<std::thread::JoinHandle<()>>,
    encoder: Option<Encoder>,
    mask: Vec<u8>,
    /// Set once the run ended: (the exit's name, its detail).
    ended: Option<(&'static str, String)>,
    awaiting: bool,
}

fn exit_name(e: &Result<Exit, String>) -> (&'static str, String) {
    match e {
        Ok(Exit::SessionOver) => ("Done", "the session is over".into()),
        Ok(Exit::Interrupted) => ("Interrupted", "closed before the session ended".into()),
        Ok(Exit::ServerLost) => ("ServerLost", "no env-server answered within the wait".into()),
        Ok(Exit::Refused(why)) => ("Refused", why.clone()),
        Ok(Exit::SlotLost(reason)) => ("Replaced", format!("the slot was taken away ({reason:?})")),
        Err(e) => ("Failure", e.clone()),
    }
}

fn raise(name: &str, detail: &str) -> PyErr {
    match name {
        "Interrupted" => Interrupted::new_err(detail.to_string()),
        "ServerLost" => ServerLost::new_err(detail.to_string()),
        "Refused" => Refused::new_err(detail.to_string()),
        "Replaced" => Replaced::new_err(detail.to_string()),
        _ => Failure::new_err(detail.to_string()),
    }
}

#[pymethods]
impl AgentLink {
    /// Parses `args` as the `agent` command's flags (`--world`, `--slot`,
    /// `--id`, `--connect`, `--mode`, `--replace`, `--world-key`, `--wait`,
    /// ...) and starts joining. A bad flag raises `Usage` with clap's text;
    /// `--help` raises `Usage` with the help. With `policy`
    /// (`call(obs, info, n_acts, map_len) -> (act, shown) | None`) the
    /// agent's thread calls it for every view; without, `recv`/`act` play.
    #[new]
    #[pyo3(signature = (args, policy=None, check_mask=true))]
    fn new(args: Vec<String>, policy: Option<Py<PyAny>>, check_mask: bool) -> PyResult<Self> {
        let cfg = parse(args)?;
        let (events_tx, events) = mpsc::channel();
        let (decisions, decisions_rx) = mpsc::channel();
        let stop = Arc::new(tokio::sync::Notify::new());
        let failed: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
        let (stop_rx, failed_in) = (stop.clone(), failed.clone());
        let rx = Arc::new(Mutex::new(decisions_rx));
        let tx = events_tx.clone();
        let thread = std::thread::Builder::new()
            .name("empathy-agent".into())
            .spawn(move || {
                let end = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
                    Ok(rt) => {
                        let make = |w: &protocol::Welcome| -> Result<Box<dyn Brain>, agent::AgentError> {
                            let _ = tx.send(Event::Joined {
                                scenario: w.scenario.to_string(),
                                role: w.role.to_string(),
                                slot: w.slot.to_string(),
                                world: w.world.to_string(),
                            });
                            let Some(call) = &policy else {
                                return Ok(Box::new(ChannelBrain { events: tx.clone(), decisions: rx.clone() }));
                            };
                            let def = worlds::lookup(&w.scenario).map_err(brain::BuildError::from)?;
                            Ok(Box::new(PolicyBrain {
                                call: Python::attach(|py| call.clone_ref(py)),
                                encoder: Encoder::new(def, w.role.as_str()),
                                check_mask,
                                failed: failed_in.clone(),
                                stop: stop_rx.clone(),
                            }))
                        };
                        let stopped = stop_rx.clone();
                        let shutdown = async move { stopped.notified().await };
                        rt.block_on(agent::run_with(cfg, make, shutdown)).map_err(|e| e.to_string())
                    }
                    Err(e) => Err(format!("cannot start the runtime: {e}")),
                };
                let _ = events_tx.send(Event::Exit(end));
            })
            .map_err(|e| Failure::new_err(format!("cannot start the agent's thread: {e}")))?;
        Ok(AgentLink {
            events: Mutex::new(events),
            decisions,
            stop,
            failed,
            thread: Some(thread),
            encoder: None,
            mask: Vec::new(),
            ended: None,
            awaiting: false,
        })
    }

    /// The next thing that happens, waiting up to `timeout` seconds (None:
    /// for ever): `("joined", info)`, `("obs", reward, obs, info)` (answer
    /// with `act`), `("done", reward, obs, info)` (an episode's end) or
    /// `("over", None, None, info)` (the session completed). Any other end
    /// raises its exception (ServerLost, Refused, Replaced, Interrupted,
    /// Failure); nothing within the timeout raises Timeout.
    #[pyo3(signature = (timeout=None))]
    fn recv<'py>(&mut self, py: Python<'py>, timeout: Option<f64>) -> PyResult<Bound<'py, PyAny>> {
        if let Some((name, detail)) = &self.ended {
            return if *name == "Done" { over(py) } else { Err(raise(name, detail)) };
        }
        let wait = match timeout {
            Some(t) if !(t.is_finite() && t >= 0.0) => {
                return Err(Usage::new_err(format!("timeout {t}: not a number of seconds")))
            }
            Some(t) => Some(Duration::from_secs_f64(t)),
            None => None,
        };
        loop {
            // Waiting releases the GIL (the policy's other threads run).
            let events = &self.events;
            let got = py.detach(|| {
                let Ok(rx) = events.lock() else { return Err(RecvTimeoutError::Disconnected) };
                match wait {
                    Some(d) => rx.recv_timeout(d),
                    None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
                }
            });
            if let Some(e) = self.failed.lock().ok().and_then(|mut f| f.take()) {
                self.ended = Some(("Failure", format!("the policy raised: {e}")));
                return Err(e);
            }
            let event = match got {
                Ok(e) => e,
                Err(RecvTimeoutError::Timeout) => {
                    return Err(Timeout::new_err(format!(
                        "nothing from the world within {:?}",
                        wait.unwrap_or_default()
                    )))
                }
                Err(RecvTimeoutError::Disconnected) => {
                    self.ended = Some(("Failure", "the agent's thread ended".into()));
                    return Err(Failure::new_err("the agent's thread ended"));
                }
            };
            match event {
                Event::Joined { scenario, role, slot, world } => {
                    let def = worlds::find(&scenario).ok_or_else(|| {
                        Failure::new_err(format!("joined a world this build does not know: `{scenario}`"))
                    })?;
                    self.encoder = Some(Encoder::new(def, &role));
                    let info = PyDict::new(py);
                    info.set_item("world", world)?;
                    info.set_item("scenario", scenario)?;
                    info.set_item("slot", slot)?;
                    info.set_item("role", role)?;
                    info.set_item("acts", self.encoder.as_ref().map(Encoder::act_names).unwrap_or_default())?;
                    return Ok(("joined", info).into_pyobject(py)?.into_any());
                }
                Event::Obs(obs) | Event::Done(obs) => {
                    let Some(enc) = self.encoder.as_mut() else { continue };
                    let shown = enc.read(&obs).map_err(Failure::new_err)?;
                    let kind = if obs.done { "done" } else { "obs" };
                    if !obs.done {
                        self.mask.clone_from(&shown.mask);
                        self.awaiting = true;
                    }
                    let o = obs_dict(py, &shown)?;
                    let i = info_dict(py, &obs, &shown)?;
                    return Ok((kind, obs.reward, o, i).into_pyobject(py)?.into_any());
                }
                Event::Exit(end) => {
                    if let Some(e) = self.failed.lock().ok().and_then(|mut f| f.take()) {
                        self.ended = Some(("Failure", format!("the policy raised: {e}")));
                        return Err(e);
                    }
                    let (name, detail) = exit_name(&end);
                    self.ended = Some((name, detail.clone()));
                    return if name == "Done" { over(py) } else { Err(raise(name, &detail)) };
                }
            }
        }
    }

    /// Answers the last `obs` with an act index and an expression (0
    /// neutral, 1 negative, 2 positive), checked against the space and the
    /// mask.
    #[pyo3(signature = (act, shown, check_mask=true))]
    fn act(&mut self, act: i64, shown: i64, check_mask: bool) -> PyResult<()> {
        if !self.awaiting {
            return Err(crate::errors::ActionError::new_err("no observation is waiting for an action"));
        }
        let enc = self.encoder.as_ref().ok_or_else(|| Failure::new_err("not joined"))?;
        let d = enc.decision(act, shown, check_mask.then_some(&self.mask[..]))?;
        self.awaiting = false;
        self.decisions.send(d).map_err(|_| Failure::new_err("the agent's thread ended"))
    }

    /// The world's act names (after joining).
    fn act_names(&self) -> Vec<&'static str> {
        self.encoder.as_ref().map(Encoder::act_names).unwrap_or_default()
    }

    /// The map's length (after the first view; `None` in a world without).
    fn map_len(&self) -> Option<usize> {
        self.encoder.as_ref().and_then(Encoder::map_len)
    }

    /// Leaves the world (a signed Leave) and waits for the link to close.
    fn close(&mut self, py: Python<'_>) {
        self.stop.notify_one();
        if let Some(t) = self.thread.take() {
            py.detach(|| {
                let _ = t.join();
            });
        }
    }

    /// How the run ended, once it did: the exit-code table's name
    /// (`Done`, `ServerLost`, `Refused`, `Replaced`, `Interrupted`,
    /// `Failure`) and its detail.
    fn exit(&self) -> Option<(&'static str, String)> {
        self.ended.clone()
    }
}

impl std::fmt::Debug for AgentLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AgentLink").field("ended", &self.ended).finish_non_exhaustive()
    }
}

fn over(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let info = PyDict::new(py);
    Ok(("over", py.None(), py.None(), info).into_pyobject(py)?.into_any())
}

impl Drop for AgentLink {
    fn drop(&mut self) {
        self.stop.notify_one();
    }
}
