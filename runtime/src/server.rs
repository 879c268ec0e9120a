//! The zenoh shell around the [`Engine`]: it moves bytes, keeps time and
//! prints; every decision is the engine's.
//!
//! One task owns the engine. zenoh callbacks (joins, actions, liveliness)
//! only forward what they received into one bounded inbox, so the engine
//! sees events in one order and never needs a lock.

use crate::admission::{Admission, Admitted};
use crate::error::{Error, Result};
use crate::timing::TickTiming;
use progress::Progress;
use protocol::auth::Secret;
use protocol::keys::{self, Stream};
use protocol::limits::{ACTIONS_PER_AGENT, CONTROL_QUEUE, MAX_JOIN_BYTES};
use protocol::net::NetConfig;
use protocol::{
    decode, encode, AgentId, EndReason, Join, JoinReply, RecorderHello, RecorderWelcome, Refusal, RefusalReason, Stats,
};
use rand::RngCore;
use std::collections::{BTreeSet, HashMap, HashSet};
use std::future::Future;
use std::path::PathBuf;
use worlds::Manifest;

use engine::{Engine, Out, State};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use tokio::sync::mpsc;
use tokio::time::sleep_until;
use zenoh::qos::CongestionControl;
use zenoh::query::Query;
use zenoh::sample::SampleKind;

/// What `serve` needs, validated.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    pub manifest: Manifest,
    pub net: NetConfig,
    /// Give up when the slots are not filled in this time (`None`: wait).
    pub start_timeout: Option<Duration>,
    /// Also write every episode's measures here as JSON.
    pub results_json: Option<PathBuf>,
    /// How long to wait at the end for the recorder and agents to leave.
    pub linger: Duration,
    /// Print progress and the results table.
    pub verbose: bool,
    /// Where to write this world's key, the operator's authority to replace
    /// live agents (`None`: `protocol::world_key::default_path`).
    pub world_key: Option<PathBuf>,
}

/// How a served session went.
#[derive(Debug)]
pub struct ServeReport {
    /// The world it ran.
    pub world: &'static dyn worlds::WorldDef,
    pub end: EndReason,
    /// Every task episode's measures, in the world's own types.
    pub results: Vec<protocol::WorldPart>,
    pub stats: Stats,
    pub timing: TickTiming,
}

enum Event {
    Join(Query),
    SessionQuery(Query),
    /// An action that passed the admission check.
    Agent(Admitted),
    BadKey,
    /// An agent's liveliness token appeared (`true`) or went.
    AgentToken(AgentId, bool),
    /// A recorder proving itself with the world key.
    RecorderHello(Query),
    /// A recorder's liveliness token (its key) appeared or went.
    Recorder(String, bool),
}

/// Two bounded lanes fed from zenoh's callback threads, never blocking
/// them: admitted actions (each agent bounded by its own queue, see
/// `admission`), and everything else (joins, queries, liveliness), so a
/// flood of one never takes the other's place. A full lane drops and
/// counts.
#[derive(Clone)]
struct Inbox {
    actions: mpsc::Sender<Event>,
    control: mpsc::Sender<Event>,
    admission: Arc<Admission>,
}

impl Inbox {
    fn send(&self, ev: Event) {
        let action = matches!(ev, Event::Agent(_));
        let lane = if action { &self.actions } else { &self.control };
        if lane.try_send(ev).is_err() {
            if action {
                self.admission.note_overflow();
            } else {
                self.admission.note_control_overflow();
            }
        }
    }
}

/// The two lanes' receiving ends: actions first, so the world's own
/// traffic is never behind a burst of joins.
struct Lanes {
    actions: mpsc::Receiver<Event>,
    control: mpsc::Receiver<Event>,
}

impl Lanes {
    async fn next(&mut self) -> Option<Event> {
        tokio::select! {
            biased;
            Some(ev) = self.actions.recv() => Some(ev),
            ev = self.control.recv() => ev,
        }
    }
}

/// How often the holders are checked for a token and a `Ready`.
const EXPIRY_EVERY: Duration = Duration::from_secs(1);

fn now_unix_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64)
}

/// Removes the world key's file when the server is done with it.
struct KeyFile(PathBuf);

impl Drop for KeyFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// The recorders: their liveliness tokens, and when each id last proved
/// it holds the world key. Only a recorder with a live token and a proof
/// within `RECORDER_PROOF_FRESH_MS` counts as the one a world may require:
/// a bare token anyone can declare does not, nor the token of a proven
/// recorder's id once that recorder stops proving (it was killed, and
/// someone else declared its key).
struct Recorders {
    alive: BTreeSet<String>,
    proven: HashMap<String, Instant>,
    /// Each proof is good once: a replayed hello proves nothing.
    guard: engine::ReplayGuard,
    key: [u8; 32],
}

impl Recorders {
    fn present(&self) -> bool {
        let fresh = Duration::from_millis(protocol::limits::RECORDER_PROOF_FRESH_MS);
        self.alive
            .iter()
            .any(|k| k.rsplit('/').next().and_then(|id| self.proven.get(id)).is_some_and(|t| t.elapsed() <= fresh))
    }

    fn prove(&mut self, world: protocol::WorldId, hello: RecorderHello) -> RecorderWelcome {
        let key = protocol::auth::WorldKey(self.key);
        if !protocol::auth::verify_authority(&key, &world, &hello.id, "recorder", &hello.authority) {
            return RecorderWelcome::Refused("its authority is not the world key's".to_string());
        }
        if !self.guard.admit(&hello.authority, now_unix_ms()) {
            return RecorderWelcome::Refused("its authority is stale, or was used before".to_string());
        }
        self.proven.insert(hello.id.to_string(), Instant::now());
        RecorderWelcome::Counted
    }

    /// A token appeared or went; a gone one's proof goes with it.
    fn token(&mut self, key: String, alive: bool) {
        if alive {
            self.alive.insert(key);
        } else {
            if let Some(id) = key.rsplit('/').next() {
                self.proven.remove(id);
            }
            self.alive.remove(&key);
        }
    }
}

fn fresh_secret() -> Secret {
    let mut s = [0u8; 32];
    rand::rngs::OsRng.fill_bytes(&mut s);
    Secret(s)
}

/// Publishers, declared on first use, all with blocking congestion
/// control: a slow recorder slows the world down rather than losing data.
struct Publishers {
    session: zenoh::Session,
    world: protocol::WorldId,
    map: HashMap<String, zenoh::pubsub::Publisher<'static>>,
    /// Tags every publication (its attachment): a sequence number, the
    /// world key's tag, then, on an agent's own keys, its secret's.
    world_key: [u8; 32],
    /// The last sequence number given (see `protocol::auth::attachment`).
    seq: u64,
    secrets: (u64, HashMap<AgentId, Secret>),
    /// Copies of what a live view shows, batched for viewers.
    view: crate::view_feed::ViewFeed,
}

impl Publishers {
    /// Takes the holders' secrets when they changed. Called after a batch
    /// is published, so a leaver's last notice is still tagged for it.
    fn sync(&mut self, engine: &Engine) {
        if self.secrets.0 != engine.holders_version() {
            self.secrets = (engine.holders_version(), engine.holders().into_iter().collect());
        }
    }

    /// The publication's attachment, under the next sequence number.
    fn tag(&mut self, stream: &Stream, key: &str, payload: &[u8]) -> Vec<u8> {
        self.seq += 1;
        let secret = match stream {
            Stream::Obs(a) | Stream::Notice(a) => self.secrets.1.get(a).map(|s| &s.0),
            _ => None,
        };
        protocol::auth::attachment(&self.world_key, secret, key, self.seq, payload)
    }

    async fn publish(&mut self, outs: Vec<Out>) -> Result<()> {
        let now = std::time::Instant::now();
        for o in outs {
            let key = o.stream.key(&self.world);
            if !self.map.contains_key(&key) {
                let p = self
                    .session
                    .declare_publisher(key.clone())
                    .congestion_control(CongestionControl::Block)
                    .express(matches!(o.stream, Stream::Obs(_)))
                    .await
                    .map_err(Error::zenoh(format!("declare the publisher {key}")))?;
                self.map.insert(key.clone(), p);
            }
            let tag = self.tag(&o.stream, &key, &o.bytes);
            if self.view.listening() {
                self.view.push(&o.stream, &key, &o.bytes, now);
            }
            if let Some(p) = self.map.get(&key) {
                p.put(o.bytes).attachment(tag).await.map_err(Error::zenoh(format!("publish on {key}")))?;
            }
        }
        self.view.flush(now, &self.world_key, &mut self.seq).await
    }
}

/// Logs dropped messages, the first few of each kind and then every 100th,
/// so a flood cannot flood the log too.
#[derive(Default)]
struct DropLog {
    last: Stats,
}

impl DropLog {
    fn check(&mut self, now: &Stats, from: &str) {
        // (the `Stats` field, what it means)
        let kinds = [
            ("malformed", "malformed", now.malformed, self.last.malformed),
            ("unauthorized", "unauthorized", now.unauthorized, self.last.unauthorized),
            ("unknown_agent", "from an agent holding no slot", now.unknown_agent, self.last.unknown_agent),
            ("stale", "stale", now.stale, self.last.stale),
            ("duplicate", "duplicate", now.duplicate, self.last.duplicate),
            ("invalid_act", "an act the world does not allow", now.invalid_act, self.last.invalid_act),
            ("oversized", "over its key's size limit", now.oversized, self.last.oversized),
            ("overflow", "past its sender's queue", now.overflow, self.last.overflow),
        ];
        for (kind, what, n, before) in kinds {
            if n > before && (n <= 5 || n.is_multiple_of(100)) {
                tracing::warn!(event = "dropped", kind, from, total = n, "dropped a message: {what}");
            }
        }
        self.last = now.clone();
    }
}

/// The phases of a served session, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Until every slot is held (and a proven recorder is present, if the
    /// manifest asks).
    Waiting,
    /// The episodes, tick by tick.
    Ticking,
    /// After the end: the recorder and the agents are given `linger` to
    /// take the last messages and leave.
    Lingering,
}

/// What keeps the world's zenoh declarations alive: dropping it undeclares
/// them.
struct Declarations {
    _join: zenoh::query::Queryable<()>,
    _recorder_hello: zenoh::query::Queryable<()>,
    _session: zenoh::query::Queryable<()>,
    _acts: zenoh::pubsub::Subscriber<()>,
    _agents: zenoh::pubsub::Subscriber<()>,
    _recorders: zenoh::pubsub::Subscriber<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

impl Declarations {
    /// Declares the world's queryables, subscribers and liveliness token,
    /// each callback forwarding into `inbox`.
    async fn declare(session: &zenoh::Session, world: &protocol::WorldId, inbox: &Inbox) -> Result<Declarations> {
        let zerr = |what: &str| Error::zenoh(what.to_string());
        let i = inbox.clone();
        let join = session
            .declare_queryable(keys::join(world))
            .callback(move |q| i.send(Event::Join(q)))
            .await
            .map_err(zerr("declare the join queryable"))?;
        let i = inbox.clone();
        let recorder_hello = session
            .declare_queryable(keys::recorder_hello(world))
            .callback(move |q| i.send(Event::RecorderHello(q)))
            .await
            .map_err(zerr("declare the recorder queryable"))?;
        let i = inbox.clone();
        let session_q = session
            .declare_queryable(keys::session(world))
            .callback(move |q| i.send(Event::SessionQuery(q)))
            .await
            .map_err(zerr("declare the session queryable"))?;
        let i = inbox.clone();
        let w = world.clone();
        let acts = session
            .declare_subscriber(keys::act_all(world))
            .callback(move |s| match keys::parse(&w, s.key_expr().as_str()) {
                Some(Stream::Act(agent)) => {
                    // Checked where it arrives: nothing that cannot be this
                    // agent's takes memory or a place in line.
                    if let Some(a) = i.admission.action(agent, &s.payload().to_bytes()) {
                        i.send(Event::Agent(a));
                    }
                }
                _ => i.send(Event::BadKey),
            })
            .await
            .map_err(zerr("subscribe to actions"))?;
        let i = inbox.clone();
        let prefix = keys::alive_agents(world).trim_end_matches('*').to_string();
        let agents = session
            .liveliness()
            .declare_subscriber(keys::alive_agents(world))
            .history(true)
            .callback(move |s| {
                if let Some(Ok(a)) = s.key_expr().as_str().strip_prefix(&prefix).map(AgentId::new) {
                    i.send(Event::AgentToken(a, s.kind() == SampleKind::Put));
                }
            })
            .await
            .map_err(zerr("watch agents' liveliness"))?;
        let i = inbox.clone();
        let recorders = session
            .liveliness()
            .declare_subscriber(keys::alive_recorders(world))
            .history(true)
            .callback(move |s| i.send(Event::Recorder(s.key_expr().to_string(), s.kind() == SampleKind::Put)))
            .await
            .map_err(zerr("watch recorders' liveliness"))?;
        let token = session
            .liveliness()
            .declare_token(keys::alive_server(world))
            .await
            .map_err(zerr("declare the server's liveliness token"))?;
        Ok(Declarations {
            _join: join,
            _recorder_hello: recorder_hello,
            _session: session_q,
            _acts: acts,
            _agents: agents,
            _recorders: recorders,
            _token: token,
        })
    }
}

/// One served session: the engine, everything around it, and the phase it
/// is in. One task owns it; zenoh's callbacks reach it through its inbox.
struct Server {
    cfg: ServeConfig,
    world: protocol::WorldId,
    session: zenoh::Session,
    engine: Engine,
    pubs: Publishers,
    recorders: Recorders,
    drops: DropLog,
    /// The agents whose liveliness token is up: a holder without one loses
    /// its slot (`Engine::expire_unproven`), and lingering waits for them.
    live_agents: HashSet<AgentId>,
    /// When the holders are next checked for a token and a `Ready`.
    next_expiry: Instant,
    /// The control queue's drops already logged.
    control_drops_said: u64,
    admission: Arc<Admission>,
    rx: Lanes,
    phase: Phase,
    interrupted: bool,
    timing: TickTiming,
    _declarations: Declarations,
    _key_file: KeyFile,
}

/// Runs one session of the manifest's world until it completes, fails, or
/// `shutdown` resolves.
pub async fn run(cfg: ServeConfig, shutdown: impl Future<Output = ()>) -> Result<ServeReport> {
    let mut server = Server::open(cfg).await?;
    tokio::pin!(shutdown);
    // Each phase moves the server to the next (an interruption too: the
    // ticking phase publishes the session's end).
    loop {
        match server.phase {
            Phase::Waiting => server.wait_for_population(&mut shutdown).await?,
            Phase::Ticking => server.tick(&mut shutdown).await?,
            Phase::Lingering => {
                server.linger().await?;
                return server.finish().await;
            }
        }
    }
}

impl Server {
    /// Opens the session, writes a fresh world key and declares the world.
    async fn open(cfg: ServeConfig) -> Result<Server> {
        let m = cfg.manifest.clone();
        let world = m.world.id.clone();
        let session = cfg.net.open().await?;
        let mut engine = Engine::new(m.clone(), rand::rngs::OsRng.next_u64());
        // A fresh world key per run: only who can read its file (this user,
        // or whoever the operator copies it to) may take a live agent's slot.
        let mut key = [0u8; 32];
        rand::rngs::OsRng.fill_bytes(&mut key);
        let key = protocol::auth::WorldKey(key);
        let key_path = cfg.world_key.clone().unwrap_or_else(|| protocol::world_key::default_path(&world));
        protocol::world_key::write(&key_path, &key).map_err(Error::WorldKey)?;
        let key_file = KeyFile(key_path);
        let key_bytes = key.0;
        engine.set_world_key(key);

        let admission = Admission::new(world.clone());
        admission.update(engine.holders_version(), || engine.holders());
        // Each holder has at most ACTIONS_PER_AGENT in the actions lane.
        let (actions_tx, actions_rx) = mpsc::channel(m.slots.len().max(1) * ACTIONS_PER_AGENT + 1);
        let (control_tx, control_rx) = mpsc::channel(CONTROL_QUEUE);
        let rx = Lanes { actions: actions_rx, control: control_rx };
        let inbox = Inbox { actions: actions_tx, control: control_tx, admission: admission.clone() };
        let declarations = Declarations::declare(&session, &world, &inbox).await?;
        let pubs = Publishers {
            session: session.clone(),
            world: world.clone(),
            map: HashMap::new(),
            world_key: key_bytes,
            seq: 0,
            secrets: (u64::MAX, HashMap::new()),
            view: crate::view_feed::ViewFeed::declare(&session, &world).await?,
        };
        if cfg.verbose {
            tracing::info!(
                event = "serving",
                world = %world,
                "world {world} ({}, {} episodes, seed {}) on {}",
                m.world.scenario,
                m.world.episodes,
                m.world.seed,
                cfg.net.describe()
            );
        }
        Ok(Server {
            cfg,
            world,
            session,
            engine,
            pubs,
            // The recorders present, by token (a repeated put or a stray
            // delete cannot make the count wrong), and those that proved
            // themselves.
            recorders: Recorders {
                alive: BTreeSet::new(),
                proven: HashMap::new(),
                guard: engine::ReplayGuard::default(),
                key: key_bytes,
            },
            drops: DropLog::default(),
            live_agents: HashSet::new(),
            next_expiry: Instant::now() + EXPIRY_EVERY,
            control_drops_said: 0,
            admission,
            rx,
            phase: Phase::Waiting,
            interrupted: false,
            timing: TickTiming::default(),
            _declarations: declarations,
            _key_file: key_file,
        })
    }

    /// Who the world still waits for (the slots' names, and "a recorder").
    fn missing(&self) -> Vec<String> {
        let mut what = self.engine.waiting_for();
        if self.cfg.manifest.recorder.required && !self.recorders.present() {
            what.push("a recorder".to_string());
        }
        what
    }

    /// The next event of the inbox, handled, with the admission check and
    /// the publishers' secrets brought up to date.
    async fn handle_next(&mut self, ev: Option<Event>) -> Result<()> {
        let Some(ev) = ev else { return Err(Error::Worker("the server's inbox", "closed".to_string())) };
        self.handle(ev).await?;
        self.admission.update(self.engine.holders_version(), || self.engine.holders());
        self.pubs.sync(&self.engine);
        Ok(())
    }

    /// Says when joins or queries were dropped by the full control queue
    /// (a join flood): the first few times, then every 100th.
    fn note_control_drops(&mut self) {
        let total = self.admission.control_overflow();
        if total > self.control_drops_said && (total <= 5 || total / 100 > self.control_drops_said / 100) {
            tracing::warn!(
                event = "dropped_joins",
                total,
                "dropped joins or queries: the control queue was full (a flood of joins?)"
            );
        }
        self.control_drops_said = total;
    }

    /// Vacates the holders that have not proven themselves agents (no
    /// token, or no `Ready`, within the engine's graces), and says so.
    async fn expire_unproven(&mut self) -> Result<()> {
        self.next_expiry = Instant::now() + EXPIRY_EVERY;
        self.note_control_drops();
        let live = &self.live_agents;
        let outs = self.engine.expire_unproven(now_unix_ms(), |a| live.contains(a));
        for o in &outs {
            if let Stream::Roster = o.stream {
                if let Ok(ev) = decode::<protocol::RosterEvent>(&o.bytes) {
                    tracing::warn!(
                        event = "holder_expired",
                        agent = %ev.agent,
                        slot = %ev.slot_name,
                        reason = ?ev.change,
                        "slot {} taken from {}: it joined but never proved itself an agent ({:?})",
                        ev.slot_name,
                        ev.agent,
                        ev.change
                    );
                }
            }
        }
        self.admission.update(self.engine.holders_version(), || self.engine.holders());
        self.pubs.publish(outs).await?;
        self.pubs.sync(&self.engine);
        Ok(())
    }

    /// [`Phase::Waiting`]: until the population is complete, `shutdown`
    /// resolves, or the start timeout passes (an error).
    async fn wait_for_population<F: Future<Output = ()>>(
        &mut self,
        shutdown: &mut std::pin::Pin<&mut F>,
    ) -> Result<()> {
        let waiting_since = Instant::now();
        let mut next_note = waiting_since + Duration::from_secs(2);
        let give_up = self.cfg.start_timeout.map(|t| waiting_since + t);
        loop {
            let missing = self.missing();
            if missing.is_empty() {
                let world = &self.world;
                tracing::info!(event = "started", world = %world, "world {world}: every slot is held; the session starts");
                self.phase = Phase::Ticking;
                return Ok(());
            }
            tokio::select! {
                _ = shutdown.as_mut() => {
                    self.interrupted = true;
                    self.phase = Phase::Ticking;
                    return Ok(());
                }
                ev = self.rx.next() => self.handle_next(ev).await?,
                _ = sleep_until(self.next_expiry.into()) => self.expire_unproven().await?,
                _ = sleep_until(next_note.into()) => {
                    let world = &self.world;
                    tracing::info!(event = "waiting", missing = %missing.join(", "), "world {world} waiting for {}", missing.join(", "));
                    next_note = Instant::now() + Duration::from_secs(5);
                }
                _ = async { match give_up { Some(t) => sleep_until(t.into()).await, None => std::future::pending().await } } => {
                    let outs = self.engine.interrupt();
                    self.pubs.publish(outs).await?;
                    return Err(Error::StartTimeout {
                        world: self.world.to_string(),
                        waited: self.cfg.start_timeout.unwrap_or_default(),
                        missing: missing.join(", "),
                    });
                }
            }
        }
    }

    /// [`Phase::Ticking`]: every episode, each tick until its last action
    /// or its deadline, paced as the manifest says; then the end of the
    /// session is published.
    async fn tick<F: Future<Output = ()>>(&mut self, shutdown: &mut std::pin::Pin<&mut F>) -> Result<()> {
        let m = &self.cfg.manifest;
        let def = m.def();
        let progress = Progress::new(format!("world {}", self.world), u64::from(m.world.episodes), "episodes");
        // A tick waits for its slowest slot (a person's, say).
        let deadline_ms = m.slots.iter().map(|s| s.deadline_ms(&m.timing)).max().unwrap_or(m.timing.action_deadline_ms);
        let deadline_for = Duration::from_millis(deadline_ms);
        let pace = Duration::from_millis(m.timing.pace_ms);
        let started = Instant::now();
        // A tick is timed from the moment its observations start going out,
        // so the figure includes publishing them (with many players or a
        // slow subscriber that is most of the cost), to the moment its last
        // action arrives or its deadline passes.
        let mut tick_start = Instant::now();
        if !self.interrupted {
            let outs = self.engine.start(now_unix_ms());
            self.pubs.publish(outs).await?;
        }
        'ticks: while self.engine.state() == State::Running && !self.interrupted {
            let deadline = Instant::now() + deadline_for;
            while !self.engine.tick_complete() {
                // The deadline before the inbox: a flood cannot hold a tick
                // past it.
                tokio::select! {
                    biased;
                    _ = shutdown.as_mut() => { self.interrupted = true; break 'ticks; }
                    _ = sleep_until(deadline.into()) => {
                        tracing::debug!(event = "deadline", tick = self.engine.tick(), "deadline passed");
                        break;
                    }
                    ev = self.rx.next() => self.handle_next(ev).await?,
                }
            }
            self.timing.push(tick_start.elapsed());
            let rejects = self.admission.take_rejects();
            if rejects != protocol::Stats::default() {
                self.engine.note_rejects(&rejects);
                self.drops.check(self.engine.stats(), "the admission check");
            }
            if !pace.is_zero() {
                let until = tick_start + pace;
                tokio::select! {
                    _ = shutdown.as_mut() => { self.interrupted = true; break 'ticks; }
                    _ = sleep_until(until.into()) => {}
                }
            }
            tick_start = Instant::now();
            if tick_start >= self.next_expiry {
                self.expire_unproven().await?;
            }
            let outs = self.engine.advance();
            self.pubs.publish(outs).await?;
            if self.cfg.verbose && self.engine.episode_just_ended() {
                progress.set_message(def.live(self.engine.results()));
                progress.set(self.engine.results().len() as u64);
            }
        }
        self.timing.wall = started.elapsed();
        if self.interrupted {
            let outs = self.engine.interrupt();
            self.pubs.publish(outs).await?;
        }
        if self.cfg.verbose {
            progress.finish();
        }
        self.phase = Phase::Lingering;
        Ok(())
    }

    /// [`Phase::Lingering`]: lets the recorder and the agents finish, for
    /// at most `linger`.
    async fn linger(&mut self) -> Result<()> {
        let linger_until = Instant::now() + self.cfg.linger;
        while (!self.recorders.alive.is_empty() || !self.live_agents.is_empty()) && Instant::now() < linger_until {
            tokio::select! {
                ev = self.rx.next() => {
                    let Some(ev) = ev else { break };
                    self.handle(ev).await?;
                }
                _ = sleep_until(linger_until.into()) => break,
            }
        }
        if !self.recorders.alive.is_empty() {
            tracing::warn!(
                event = "recorder_unfinished",
                "the recorder had not finished when the server stopped waiting"
            );
        }
        Ok(())
    }

    /// Writes the results and closes the session.
    async fn finish(self) -> Result<ServeReport> {
        let Server { cfg, session, engine, pubs, interrupted, timing, _declarations, .. } = self;
        let end = if interrupted { EndReason::Interrupted } else { EndReason::Completed };
        let def = cfg.manifest.def();
        let results = engine.results().to_vec();
        if let Some(path) = &cfg.results_json {
            write_results_json(path, &def.measures_json(&results))?;
        }
        drop(pubs);
        session.close().await.map_err(Error::zenoh("close the zenoh session"))?;
        Ok(ServeReport { world: def, end, results, stats: engine.stats().clone(), timing })
    }

    async fn handle(&mut self, ev: Event) -> Result<()> {
        match ev {
            Event::Join(q) => self.on_join(q).await?,
            Event::RecorderHello(q) => {
                let answer = match q
                    .payload()
                    .filter(|p| p.len() <= MAX_JOIN_BYTES)
                    .map(|p| decode::<RecorderHello>(&p.to_bytes()))
                {
                    Some(Ok(hello)) => self.recorders.prove(self.world.clone(), hello),
                    _ => RecorderWelcome::Refused("not a recorder's hello".to_string()),
                };
                if let RecorderWelcome::Refused(why) = &answer {
                    tracing::warn!(event = "recorder_refused", "a recorder's hello refused: {why}");
                }
                if let Err(e) = q.reply(q.key_expr().clone(), encode(&answer)).await {
                    tracing::warn!(event = "query_unanswered", "cannot answer a recorder: {e}");
                }
            }
            Event::SessionQuery(q) => {
                if self.engine.state() != State::Waiting {
                    let bytes = encode(&protocol::SessionEvent::Start(self.engine.session_start()));
                    // Tagged like everything the env-server sends, so a
                    // recorder joining late can tell its answer from another's.
                    let key = q.key_expr().as_str().to_string();
                    let tag = self.pubs.tag(&Stream::Session, &key, &bytes);
                    if let Err(e) = q.reply(q.key_expr().clone(), bytes).attachment(tag).await {
                        tracing::warn!(event = "query_unanswered", "cannot answer a session query: {e}");
                    }
                }
            }
            Event::Agent(a) => {
                // Verified on arrival; the engine checks again only if the
                // slots changed hands since.
                let outs = self.engine.agent_msg_admitted(&a.agent, &a.bytes, a.holders_version, now_unix_ms());
                self.drops.check(self.engine.stats(), a.agent.as_str());
                drop(a); // frees its place in its sender's queue
                self.pubs.publish(outs).await?;
            }
            Event::BadKey => {
                self.engine.note_malformed_key();
                self.drops.check(self.engine.stats(), "a key that names no agent");
            }
            Event::AgentToken(agent, true) => {
                self.live_agents.insert(agent);
            }
            Event::AgentToken(agent, false) => {
                self.live_agents.remove(&agent);
                let outs = self.engine.vanished(&agent);
                if !outs.is_empty() && self.engine.state() == State::Running {
                    tracing::warn!(event = "agent_vanished", %agent, "agent vanished; its slot is free for it to come back");
                }
                self.pubs.publish(outs).await?;
            }
            Event::Recorder(key, alive) => {
                if !alive && self.phase == Phase::Ticking && self.recorders.alive.contains(&key) {
                    // Its file ends there (a killed recorder, a full disk):
                    // the world goes on, and says so.
                    tracing::warn!(event = "recorder_gone", key = %key, "a recorder went away mid-session ({key}); what follows is not in its file");
                }
                self.recorders.token(key, alive)
            }
        }
        Ok(())
    }

    /// A join request: read (bounded), decided by the engine, answered.
    async fn on_join(&mut self, q: Query) -> Result<()> {
        let too_big = q.payload().is_some_and(|p| p.len() > MAX_JOIN_BYTES);
        // The engine counts the refusals it decides itself.
        let mut engine_counted = too_big;
        // The join's nonce, which the reply's proof covers (none for a join
        // that cannot be read: its refusal goes unproven).
        let mut nonce = None;
        let reply = match q.payload().filter(|_| !too_big).map(|p| decode::<Join>(&p.to_bytes())) {
            None if too_big => {
                self.engine.note_oversized_join();
                JoinReply::Refused(Refusal {
                    reason: RefusalReason::BadRequest,
                    detail: format!("a join request of over {MAX_JOIN_BYTES} bytes"),
                })
            }
            Some(Ok(join)) => {
                let agent = join.agent.clone();
                nonce = Some(join.nonce);
                let (reply, outs) = self.engine.join(join, fresh_secret(), now_unix_ms());
                engine_counted = true;
                // Before the Welcome goes out: the agent's first message
                // (its Ready) may arrive at once, and must find it a holder.
                self.admission.update(self.engine.holders_version(), || self.engine.holders());
                match &reply {
                    JoinReply::Welcome(w) => {
                        tracing::info!(event = "agent_joined", %agent, slot = %w.slot, kind = %w.spec, "agent {agent} joined slot {} as {}", w.slot, w.spec);
                    }
                    JoinReply::Refused(r) => {
                        tracing::warn!(event = "join_refused", %agent, reason = ?r.reason, "join refused: {}", r.detail)
                    }
                }
                self.pubs.publish(outs).await?;
                reply
            }
            Some(Err(e)) => JoinReply::Refused(Refusal {
                reason: RefusalReason::BadRequest,
                detail: format!("cannot read the join request: {e}"),
            }),
            None => JoinReply::Refused(Refusal {
                reason: RefusalReason::BadRequest,
                detail: "the join request has no payload".to_string(),
            }),
        };
        if matches!(reply, JoinReply::Refused(_)) && !engine_counted {
            self.engine.note_unreadable_join();
        }
        let bytes = encode(&reply);
        let key = protocol::auth::WorldKey(self.pubs.world_key);
        let tag = nonce.map(|n| protocol::auth::reply_tag(&key, &n, &bytes).to_vec()).unwrap_or_default();
        if let Err(e) = q.reply(q.key_expr().clone(), bytes).attachment(tag).await {
            tracing::warn!(event = "join_unanswered", "cannot answer a join: {e}");
        }
        Ok(())
    }
}

fn write_results_json(path: &std::path::Path, results: &serde_json::Value) -> Result<()> {
    // Plain numbers and strings: serialising them cannot fail.
    let json = serde_json::to_string_pretty(results).unwrap_or_default();
    std::fs::write(path, json).map_err(Error::io("write", path))
}
