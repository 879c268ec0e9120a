//! One session in one process: the engine and one brain per slot, driven
//! exactly as the agent processes drive them over zenoh — each brain is
//! built from its Welcome (or restored from the slot's `load_brain`), says
//! `Ready` with its telemetry names, sees its observations in order and
//! answers with an action carrying its telemetry; at the end every slot's
//! `save_brain` is written. Only signing is left out: with no transport
//! there is nobody to forge a message, and the HMACs were a fifth of the
//! cost of a tick. What the engine publishes from the
//! session's start on goes to the recording through the same
//! [`SessionFile`] policy `recorder record` uses, so the file is the one the
//! recorder would have written (`recorder diff` proves it for any pair).

/// Why an in-process session could not run.
#[derive(Debug, thiserror::Error)]
pub enum LocalError {
    #[error("slot {slot}: {source}")]
    Id { slot: String, source: protocol::IdError },
    #[error("slot {slot} refused its agent: {reason:?}: {detail}")]
    Refused { slot: String, reason: protocol::RefusalReason, detail: String },
    #[error("load_brain {}: {source}", path.display())]
    ReadBrain { path: std::path::PathBuf, source: std::io::Error },
    #[error("load_brain {}: {source}", path.display())]
    Restore { path: std::path::PathBuf, source: brain::RestoreError },
    #[error("slot {slot}: {source}")]
    Build { slot: String, source: brain::BuildError },
    #[error("slots not ready: {0}")]
    NotReady(String),
    #[error("the engine published an observation that does not decode: {0}")]
    Decode(#[from] protocol::DecodeError),
    #[error("an in-process agent did not act at tick {0}")]
    NoAction(u64),
    #[error("{} exists already: a recording is never overwritten", .0.display())]
    Exists(std::path::PathBuf),
    #[error(transparent)]
    Recording(#[from] recording::error::Error),
    #[error("cannot write {}: {source}", path.display())]
    Write { path: std::path::PathBuf, source: std::io::Error },
}

type Result<T, E = LocalError> = std::result::Result<T, E>;
use brain::Brain;
use engine::{Engine, Out, State};
use protocol::auth::Secret;
use protocol::keys::Stream;
use protocol::{
    decode, AgentBody, AgentId, EndReason, Join, JoinReply, Observation, SlotName, Stats, WorldPart, SOFTWARE_VERSION,
};
use rand::RngCore;
use recording::session_file::{EngineKind, SessionFile};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use worlds::Manifest;

/// A slot and the brain that played it.
pub type SlotBrain = (SlotName, Box<dyn Brain>);

/// What one in-process session needs.
#[derive(Debug, Clone)]
pub struct LocalConfig {
    pub manifest: Manifest,
    /// Write the session's recording here (never overwriting a file).
    pub recording: Option<PathBuf>,
    /// Also write every episode's measures here as JSON, as `serve
    /// --results-json` does.
    pub results_json: Option<PathBuf>,
}

/// A checkpoint written for a slot's `save_brain`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SavedBrain {
    pub slot: SlotName,
    pub path: PathBuf,
    /// `false`: the kind has nothing to save, so no file was written.
    pub written: bool,
}

/// How an in-process session went.
#[derive(Debug)]
pub struct LocalReport {
    pub end: EndReason,
    /// Every task episode's measures, in its world's own types.
    pub results: Vec<WorldPart>,
    pub stats: Stats,
    /// Lockstep ticks at which the agents acted (the env-server's tick
    /// count; the session end also counts each episode's terminal tick).
    pub ticks: u64,
    /// Wall time from the start to the end of the session.
    pub wall: Duration,
    /// Of `wall`, the time spent inside the brains (act and end_episode).
    pub brain: Duration,
    /// Brain calls made (acts and episode ends).
    pub decisions: u64,
    /// The recording written and its message count.
    pub recording: Option<(PathBuf, u64)>,
    pub saved: Vec<SavedBrain>,
}

struct Member {
    agent: AgentId,
    brain: Box<dyn Brain>,
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// The engine and the brains of one session, joined and ready.
struct Population {
    engine: Engine,
    members: Vec<Member>,
    telemetry: Vec<f32>,
    brain_time: Duration,
    decisions: u64,
}

impl Population {
    /// Every slot joined by an agent named after it, as the launcher names
    /// its agents, each with the brain its Welcome describes.
    fn join(m: &Manifest) -> Result<Self> {
        let mut engine = Engine::new(m.clone(), rand::rngs::OsRng.next_u64());
        let mut members = Vec::new();
        for slot in &m.slots {
            let agent = AgentId::new(slot.name.as_str())
                .map_err(|source| LocalError::Id { slot: slot.name.to_string(), source })?;
            let join = Join {
                agent: agent.clone(),
                slot: Some(slot.name.clone()),
                spec: None,
                replace: false,
                authority: None,
                software: SOFTWARE_VERSION.to_string(),
                nonce: [0; 16],
            };
            // The engine hands every joiner a secret to sign with; in-process
            // nothing is signed (see `answer`), so any will do.
            let (reply, _) = engine.join(join, Secret([0; 32]), 0);
            let w = match reply {
                JoinReply::Welcome(w) => w,
                JoinReply::Refused(r) => {
                    return Err(LocalError::Refused { slot: slot.name.to_string(), reason: r.reason, detail: r.detail })
                }
            };
            // A slot's load_brain is honoured as the agent process does it.
            let checkpoint = match &slot.load_brain {
                Some(path) => {
                    Some(std::fs::read(path).map_err(|source| LocalError::ReadBrain { path: path.clone(), source })?)
                }
                None => None,
            };
            let brain = brain::for_welcome_or_restored(&w, checkpoint.as_deref()).map_err(|e| match e {
                brain::WelcomeBrainError::Restore(source) => {
                    LocalError::Restore { path: slot.load_brain.clone().unwrap_or_default(), source }
                }
                brain::WelcomeBrainError::Build(source) => LocalError::Build { slot: slot.name.to_string(), source },
            })?;
            engine.agent_body_in_process(&agent, AgentBody::Ready { telemetry: brain.telemetry_names() });
            members.push(Member { agent, brain });
        }
        if !engine.waiting_for().is_empty() {
            return Err(LocalError::NotReady(engine.waiting_for().join(", ")));
        }
        Ok(Self { engine, members, telemetry: Vec::new(), brain_time: Duration::ZERO, decisions: 0 })
    }

    /// Hands every observation among `outs` to its brain and the answers to
    /// the engine.
    fn answer(&mut self, outs: &[Out]) -> Result<()> {
        for o in outs {
            let Stream::Obs(agent) = &o.stream else { continue };
            let obs: Observation = decode(&o.bytes)?;
            let Some(member) = self.members.iter_mut().find(|x| x.agent == *agent) else { continue };
            let t = Instant::now();
            self.decisions += 1;
            if obs.done {
                member.brain.end_episode(&obs);
                self.brain_time += t.elapsed();
                continue;
            }
            let d = member.brain.act(&obs);
            self.telemetry.clear();
            member.brain.telemetry(&mut self.telemetry);
            self.brain_time += t.elapsed();
            let body = AgentBody::Action(protocol::ActionBody {
                tick: obs.tick,
                act: d.act,
                shown: d.shown,
                telemetry: self.telemetry.clone(),
            });
            // No transport, so nothing to sign against: the body goes to the
            // engine as the agent process's signed message would after its
            // check (the recording is the same; the twins prove it).
            self.engine.agent_body_in_process(&member.agent, body);
        }
        Ok(())
    }
}

/// Where the engine's messages go: the caller's sink and, once the session
/// has started, the recording.
struct Sink<'a, F: FnMut(&Out)> {
    user: F,
    file: Option<SessionFile>,
    keys: HashMap<Stream, String>,
    world: &'a protocol::WorldId,
}

impl<F: FnMut(&Out)> Sink<'_, F> {
    /// One batch of the engine's output, stamped with one wall-clock time
    /// (the time it was produced; over zenoh each is stamped on receipt).
    fn take(&mut self, outs: &[Out]) -> Result<()> {
        let t = now_ns();
        for o in outs {
            (self.user)(o);
            if let Some(file) = self.file.as_mut() {
                if !self.keys.contains_key(&o.stream) {
                    self.keys.insert(o.stream.clone(), o.stream.key(self.world));
                }
                let key = self.keys.get(&o.stream).map_or("", String::as_str);
                file.write(key, Some(&o.stream), &o.bytes, t)?;
            }
        }
        Ok(())
    }
}

/// The core loop: runs the session of `m` to its end (or until `stop` is
/// set), handing every message the engine publishes to `sink` and, with
/// `recording`, to that file; `progress` hears of every finished task
/// episode. Returns the report and every slot's brain as it ended.
fn drive(
    m: &Manifest,
    recording: Option<&std::path::Path>,
    sink: impl FnMut(&Out),
    stop: Option<&AtomicBool>,
    mut progress: impl FnMut(u32),
) -> Result<(LocalReport, Vec<SlotBrain>)> {
    let mut pop = Population::join(m)?;
    let started = Instant::now();
    let started_ms = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
    let mut outs = pop.engine.start(started_ms);
    let file = match recording {
        Some(path) => Some(SessionFile::open(path, &pop.engine.session_start(), false, EngineKind::Local)?),
        None => None,
    };
    let mut sink = Sink { user: sink, file, keys: HashMap::new(), world: &m.world.id };
    let mut end = EndReason::Completed;
    let mut ticks = 0u64;
    while pop.engine.state() == State::Running {
        sink.take(&outs)?;
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            outs = pop.engine.interrupt();
            end = EndReason::Interrupted;
            break;
        }
        pop.answer(&outs)?;
        if !pop.engine.tick_complete() {
            return Err(LocalError::NoAction(pop.engine.tick()));
        }
        outs = pop.engine.advance();
        ticks += 1;
        if pop.engine.episode_just_ended() {
            progress(pop.engine.results().len() as u32);
        }
    }
    sink.take(&outs)?;
    if end == EndReason::Completed {
        // The last episode's terminal observations go out with the session's
        // end; an agent process learns from them before it hears the end.
        pop.answer(&outs)?;
    }
    let wall = started.elapsed();
    let recording = match sink.file.take() {
        Some(f) => Some(f.finish(if end == EndReason::Completed { "session-ended" } else { "interrupted" })?),
        None => None,
    };
    let report = LocalReport {
        end,
        results: pop.engine.results().to_vec(),
        stats: pop.engine.stats().clone(),
        ticks,
        wall,
        brain: pop.brain_time,
        decisions: pop.decisions,
        recording,
        saved: Vec::new(),
    };
    let brains = m.slots.iter().zip(pop.members).map(|(s, member)| (s.name.clone(), member.brain)).collect();
    Ok((report, brains))
}

/// Runs the session `cfg` describes: writes its recording and results, and
/// every slot's `save_brain`, as the runtime over zenoh would. `stop` ends
/// it early (the recording is then closed as `interrupted`, as the
/// recorder closes it on Ctrl-C); `progress` hears of every finished task
/// episode.
pub fn run(cfg: &LocalConfig, stop: Option<&AtomicBool>, progress: impl FnMut(u32)) -> Result<LocalReport> {
    let m = &cfg.manifest;
    if let Some(rec) = &cfg.recording {
        if rec.exists() {
            return Err(LocalError::Exists(rec.clone()));
        }
    }
    let (mut report, brains) = drive(m, cfg.recording.as_deref(), |_| {}, stop, progress)?;
    if let Some(path) = &cfg.results_json {
        // Plain numbers and strings: serialising them cannot fail.
        let json = serde_json::to_string_pretty(&m.def().measures_json(&report.results)).unwrap_or_default();
        std::fs::write(path, json).map_err(|source| LocalError::Write { path: path.clone(), source })?;
    }
    for (slot, (name, mind)) in m.slots.iter().zip(&brains) {
        let Some(path) = &slot.save_brain else { continue };
        let written = match mind.checkpoint() {
            Some(bytes) => {
                protocol::durable::write_atomic(path, &bytes)
                    .map_err(|source| LocalError::Write { path: path.clone(), source })?;
                true
            }
            None => false,
        };
        report.saved.push(SavedBrain { slot: name.clone(), path: path.clone(), written });
    }
    Ok(report)
}

/// Runs the manifest's whole session in-process, writing nothing; `sink`
/// sees every message the engine publishes from the start on, in order.
/// Returns the task episodes' measures.
pub fn simulate(m: &Manifest, sink: impl FnMut(&Out)) -> Result<Vec<WorldPart>> {
    simulate_with_brains(m, sink).map(|(results, _)| results)
}

/// [`simulate`], also handing back every slot's brain as it ended (to
/// checkpoint, or to probe what it learned).
pub fn simulate_with_brains(m: &Manifest, sink: impl FnMut(&Out)) -> Result<(Vec<WorldPart>, Vec<SlotBrain>)> {
    let (report, brains) = drive(m, None, sink, None, |_| {})?;
    Ok((report.results, brains))
}
