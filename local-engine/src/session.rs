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

use crate::error::LocalError;

type Result<T, E = LocalError> = std::result::Result<T, E>;
use crate::file_thread::FileThread;
use brain::{Brain, Decision};
use engine::{Engine, Out, State};
use protocol::auth::Secret;
use protocol::keys::Stream;
use protocol::{
    decode, AgentBody, AgentId, EndReason, Join, JoinReply, Observation, SlotName, Stats, WorldPart, SOFTWARE_VERSION,
};
use rand::RngCore;
use recording::session_file::{EngineKind, SessionFile};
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

/// One slot's player: a brain of this repo, or (`None`) a policy outside
/// the process's control that answers through [`Stepper::act`].
struct Member {
    slot: SlotName,
    agent: AgentId,
    brain: Option<Box<dyn Brain>>,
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
    /// its agents, each with the brain its Welcome describes; the slots in
    /// `outside` join as kind `external` (as a Python agent joins over
    /// zenoh) and get no brain.
    fn join(m: &Manifest, outside: &[SlotName]) -> Result<Self> {
        let mut engine = Engine::new(m.clone(), rand::rngs::OsRng.next_u64());
        let mut members = Vec::new();
        for slot in &m.slots {
            let agent = AgentId::new(slot.name.as_str())
                .map_err(|source| LocalError::Id { slot: slot.name.to_string(), source })?;
            let external = outside.contains(&slot.name);
            let join = Join {
                agent: agent.clone(),
                slot: Some(slot.name.clone()),
                spec: external.then_some(protocol::AgentSpec::External {}),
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
            if external {
                engine.agent_body_in_process(&agent, AgentBody::Ready { telemetry: Vec::new() });
                members.push(Member { slot: slot.name.clone(), agent, brain: None });
                continue;
            }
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
            members.push(Member { slot: slot.name.clone(), agent, brain: Some(brain) });
        }
        if !engine.waiting_for().is_empty() {
            return Err(LocalError::NotReady(engine.waiting_for().join(", ")));
        }
        Ok(Self { engine, members, telemetry: Vec::new(), brain_time: Duration::ZERO, decisions: 0 })
    }

    /// Hands every observation among `outs` to its brain and the answers to
    /// the engine; those of outside players go to `outside`, in order.
    fn answer(&mut self, outs: &[Out], outside: &mut Vec<(SlotName, Observation)>) -> Result<()> {
        for o in outs {
            let Stream::Obs(agent) = &o.stream else { continue };
            let obs: Observation = decode(&o.bytes)?;
            let Some(member) = self.members.iter_mut().find(|x| x.agent == *agent) else { continue };
            let Some(brain) = member.brain.as_mut() else {
                outside.push((member.slot.clone(), obs));
                continue;
            };
            let t = Instant::now();
            self.decisions += 1;
            if obs.done {
                brain.end_episode(&obs);
                self.brain_time += t.elapsed();
                continue;
            }
            let d = brain.act(&obs);
            self.telemetry.clear();
            brain.telemetry(&mut self.telemetry);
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
/// has started, the recording (on its own thread).
struct Sink<F: FnMut(&Out)> {
    user: F,
    file: Option<FileThread>,
}

impl<F: FnMut(&Out)> Sink<F> {
    /// One batch of the engine's output to the caller's sink; returns the
    /// wall-clock time it is recorded with (the time it was produced; over
    /// zenoh each is stamped on receipt).
    fn show(&mut self, outs: &[Out]) -> u64 {
        for o in outs {
            (self.user)(o);
        }
        now_ns()
    }

    /// The batch to the recording, once the brains have read it.
    fn record(&mut self, outs: Vec<Out>, log_time_ns: u64) -> Result<()> {
        match self.file.as_mut() {
            Some(file) => file.send(outs, log_time_ns),
            None => Ok(()),
        }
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
    let mut st = Stepper::start_with(m, &[], recording, sink)?;
    while st.running() {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            st.interrupt()?;
            break;
        }
        st.advance()?;
        if st.episode_just_ended() {
            progress(st.results().len() as u32);
        }
    }
    st.finish()
}

/// A session stepped by its caller, one tick at a time: the slots named
/// `outside` are played by the caller ([`Stepper::pending`] holds what
/// they are shown, [`Stepper::act`] takes their decisions), every other
/// slot by its brain, exactly as [`run`] plays them (it is [`run`] with no
/// outside slot). The Python bindings drive their learners through it.
pub struct Stepper<F: FnMut(&Out) = fn(&Out)> {
    pop: Population,
    sink: Sink<F>,
    world: protocol::WorldId,
    outs: Vec<Out>,
    pending: Vec<(SlotName, Observation)>,
    end: EndReason,
    ticks: u64,
    started: Instant,
}

impl<F: FnMut(&Out)> std::fmt::Debug for Stepper<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stepper").field("world", &self.world).field("tick", &self.pop.engine.tick()).finish()
    }
}

impl Stepper {
    /// Joins every slot (those in `outside` as kind `external`), starts the
    /// session and plays the brains' first tick; writes `recording` (never
    /// overwriting a file).
    pub fn start(m: &Manifest, outside: &[SlotName], recording: Option<&std::path::Path>) -> Result<Self> {
        Stepper::start_with(m, outside, recording, |_: &Out| {})
    }
}

impl<F: FnMut(&Out)> Stepper<F> {
    /// [`Stepper::start`], also handing every message to `sink`.
    pub fn start_with(
        m: &Manifest,
        outside: &[SlotName],
        recording: Option<&std::path::Path>,
        sink: F,
    ) -> Result<Self> {
        if let Some(rec) = recording.filter(|r| r.exists()) {
            return Err(LocalError::Exists(rec.to_path_buf()));
        }
        for slot in outside {
            if !m.slots.iter().any(|s| &s.name == slot) {
                let slots: Vec<&str> = m.slots.iter().map(|s| s.name.as_str()).collect();
                return Err(LocalError::NoSuchSlot { slot: slot.to_string(), slots: slots.join(", ") });
            }
        }
        let mut pop = Population::join(m, outside)?;
        let started = Instant::now();
        let started_ms = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
        let outs = pop.engine.start(started_ms);
        let file = match recording {
            Some(path) => {
                let file = SessionFile::open(path, &pop.engine.session_start(), false, EngineKind::Local)?;
                Some(FileThread::spawn(file, m.world.id.clone())?)
            }
            None => None,
        };
        let sink = Sink { user: sink, file };
        let mut st = Stepper {
            pop,
            sink,
            world: m.world.id.clone(),
            outs,
            pending: Vec::new(),
            end: EndReason::Completed,
            ticks: 0,
            started,
        };
        st.take()?;
        Ok(st)
    }

    /// The current batch of the engine's output to the sink and the
    /// recording, then to the brains (the outside players' share kept).
    fn take(&mut self) -> Result<()> {
        let t = self.sink.show(&self.outs);
        self.pending.clear();
        // After the session's end only a completed one's last terminal
        // observations are answered: an agent process learns from them
        // before it hears the end.
        let answered = match self.running() || self.end == EndReason::Completed {
            true => self.pop.answer(&self.outs, &mut self.pending),
            false => Ok(()),
        };
        // Recorded even when a brain's answer failed, as before it was read.
        self.sink.record(std::mem::take(&mut self.outs), t)?;
        answered
    }

    /// Whether the session goes on.
    pub fn running(&self) -> bool {
        self.pop.engine.state() == State::Running
    }

    /// What the outside slots were shown at this tick, in the order the
    /// engine sent it: an episode's terminal observation (`done`) comes
    /// before the next episode's first.
    pub fn pending(&self) -> &[(SlotName, Observation)] {
        &self.pending
    }

    /// An outside slot's decision for this tick. Its act is checked by the
    /// world as anyone's (an act it does not allow is recorded as
    /// `Invalid` and applied as Stay).
    pub fn act(&mut self, slot: &SlotName, d: Decision) -> Result<()> {
        let Some((_, obs)) = self.pending.iter().rev().find(|(s, o)| s == slot && !o.done) else {
            return Err(LocalError::NotAwaited { slot: slot.to_string(), tick: self.pop.engine.tick() });
        };
        let tick = obs.tick;
        let Some(member) = self.pop.members.iter().find(|m| &m.slot == slot && m.brain.is_none()) else {
            return Err(LocalError::NotAwaited { slot: slot.to_string(), tick });
        };
        let body = AgentBody::Action(protocol::ActionBody { tick, act: d.act, shown: d.shown, telemetry: Vec::new() });
        let agent = member.agent.clone();
        self.pop.engine.agent_body_in_process(&agent, body);
        Ok(())
    }

    /// Ends the tick (every slot awaited must have acted) and plays the
    /// brains' share of the next one.
    pub fn advance(&mut self) -> Result<()> {
        if !self.pop.engine.tick_complete() {
            return Err(LocalError::NoAction(self.pop.engine.tick()));
        }
        self.outs = self.pop.engine.advance();
        self.ticks += 1;
        self.take()
    }

    /// Stops the session early: the recording is closed as `interrupted`.
    pub fn interrupt(&mut self) -> Result<()> {
        self.outs = self.pop.engine.interrupt();
        self.end = EndReason::Interrupted;
        self.take()
    }

    /// Whether the tick just played ended an episode.
    pub fn episode_just_ended(&self) -> bool {
        self.pop.engine.episode_just_ended()
    }

    /// Every task episode's measures so far.
    pub fn results(&self) -> &[WorldPart] {
        self.pop.engine.results()
    }

    /// The session's tick counter.
    pub fn tick(&self) -> u64 {
        self.pop.engine.tick()
    }

    /// Closes the recording: the report and every brain slot's brain.
    pub fn finish(mut self) -> Result<(LocalReport, Vec<SlotBrain>)> {
        let wall = self.started.elapsed();
        let end = if self.running() { EndReason::Interrupted } else { self.end.clone() };
        let recording = match self.sink.file.take() {
            Some(f) => Some(f.finish(if end == EndReason::Completed { "session-ended" } else { "interrupted" })?),
            None => None,
        };
        let pop = self.pop;
        let report = LocalReport {
            end,
            results: pop.engine.results().to_vec(),
            stats: pop.engine.stats().clone(),
            ticks: self.ticks,
            wall,
            brain: pop.brain_time,
            decisions: pop.decisions,
            recording,
            saved: Vec::new(),
        };
        let brains = pop.members.into_iter().filter_map(|m| Some((m.slot, m.brain?))).collect();
        Ok((report, brains))
    }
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
    for (name, mind) in &brains {
        let Some(path) = m.slots.iter().find(|s| &s.name == name).and_then(|s| s.save_brain.as_ref()) else {
            continue;
        };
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
