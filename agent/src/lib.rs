//! One agent process: it joins a world over zenoh and runs one brain.
//!
//! The transport is all here; the brain (crate `brain`) never sees zenoh.
//! Life of an agent:
//! 1. subscribe to its notice key and the env-server's liveliness, declare
//!    its liveliness token, then ask to join (a query, retried until an
//!    env-server answers or `wait` runs out);
//! 2. build the brain the Welcome names, subscribe to its observation key
//!    and say `Ready`;
//! 3. answer every observation with a signed action (`answer.rs`; our own
//!    brains inside zenoh's callback, a person's or a Python policy in the
//!    session loop), until the session
//!    ends (exit 0), Ctrl-C (say `Leave`, exit 130), or the env-server
//!    vanishes: then wait up to `wait` for it to come back and join again
//!    with the same brain, or exit with [`Exit::ServerLost`].

mod answer;
pub mod cli;
pub mod human;
mod join;
pub mod kind_args;

use answer::{Answerer, SharedBrain, Turn};
use brain::Brain;
use protocol::auth::sign;
use protocol::join_chain::JoinChain;
use protocol::keys;
use protocol::net::NetConfig;
use protocol::{
    decode, encode, AgentBody, AgentId, AgentSpec, LeaveReason, Notice, NoticeBody, SlotName, Welcome, WorldId,
};
use std::future::Future;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::handlers::FifoChannelHandler;
use zenoh::qos::CongestionControl;
use zenoh::sample::SampleKind;

/// How long an agent that says `Leave` waits for the env-server's notice
/// that its slot is given up before it exits anyway.
const LEAVE_ACK: Duration = Duration::from_secs(1);

/// What an agent process needs, validated.
#[derive(Debug, Clone)]
pub struct AgentConfig {
    pub world: WorldId,
    pub agent: AgentId,
    pub slot: Option<SlotName>,
    /// The kind to be; `None` takes the manifest's kind for the slot.
    pub spec: Option<AgentSpec>,
    pub replace: bool,
    pub net: NetConfig,
    /// How long to wait for an env-server, at the start and after losing it.
    pub wait: Duration,
    /// Start from this checkpoint of a trained brain.
    pub load_brain: Option<PathBuf>,
    /// Save the brain here when the run ends.
    pub save_brain: Option<PathBuf>,
    /// The world key, for `replace` (the operator's authority), as read at
    /// the start.
    pub world_key: Option<protocol::auth::WorldKey>,
    /// Where the world key is read again at every join (`None`: this
    /// user's default for the world), so a restarted env-server's new key
    /// is the one used.
    pub world_key_file: Option<PathBuf>,
}

/// A run that failed (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    #[error("--load-brain {path}: {source}")]
    ReadBrain { path: PathBuf, source: std::io::Error },
    #[error("--load-brain: {0}")]
    Restore(#[from] brain::RestoreError),
    #[error("no brain for this slot: {0}")]
    Build(#[from] brain::BuildError),
    #[error("--save-brain {path}: {source}; {}", match kept {
        Some(k) => format!("what it learned is kept in {}", k.display()),
        None => "and no fallback file could be written either: what it learned is lost".to_string(),
    })]
    SaveBrain { path: PathBuf, source: std::io::Error, kept: Option<PathBuf> },
    #[error("{0}")]
    Open(#[source] protocol::net::NetError),
    #[error("{what}: {source}")]
    Zenoh { what: &'static str, source: zenoh::Error },
    #[error("the {0} stream closed")]
    Closed(&'static str),
    #[error(transparent)]
    Human(#[from] human::HumanError),
    #[error("slot {0} is a person's (kind human): play it with `agent human --slot {0}` at a terminal")]
    HumanElsewhere(SlotName),
}

type Result<T, E = AgentError> = std::result::Result<T, E>;

/// How an agent's run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Exit {
    /// The session completed.
    SessionOver,
    /// Ctrl-C / SIGTERM.
    Interrupted,
    /// No env-server answered within the wait.
    ServerLost,
    /// The env-server refused the join.
    Refused(String),
    /// The env-server took the slot away (another agent replaced it with
    /// the operator's authority, or it was vacated as unresponsive): the
    /// env-server's signed notice says which.
    SlotLost(LeaveReason),
}

/// Runs the agent until its session ends, it is refused, replaced, or
/// `shutdown`; then saves its brain if asked.
pub async fn run(cfg: AgentConfig, shutdown: impl Future<Output = ()>) -> Result<Exit> {
    let checkpoint = match &cfg.load_brain {
        Some(p) => Some(std::fs::read(p).map_err(|source| AgentError::ReadBrain { path: p.clone(), source })?),
        None => None,
    };
    // A person's screen, taken before the join so it shows the wait; the
    // person leaving ends the run as Ctrl-C does.
    let leave = std::sync::Arc::new(tokio::sync::Notify::new());
    let mut terminal = match cfg.spec {
        Some(AgentSpec::Human { .. }) => Some(human::Terminal::start(leave.clone())?),
        _ => None,
    };
    let make = |welcome: &Welcome| -> Result<Box<dyn Brain>> {
        if let AgentSpec::Human { .. } = welcome.spec {
            let player = terminal.as_mut().and_then(|t| t.player(welcome));
            return player
                .map(|p| Box::new(p) as Box<dyn Brain>)
                .ok_or(AgentError::HumanElsewhere(welcome.slot.clone()));
        }
        brain::for_welcome_or_restored(welcome, checkpoint.as_deref()).map_err(|e| match e {
            brain::WelcomeBrainError::Build(e) => AgentError::Build(e),
            brain::WelcomeBrainError::Restore(e) => AgentError::Restore(e),
        })
    };
    let shutdown = async {
        tokio::select! {
            () = shutdown => {}
            () = leave.notified() => {}
        }
    };
    let mut brain: Option<(AgentSpec, SharedBrain)> = None;
    // Our own brains never block (a person's does, for a thought): they
    // answer inside zenoh's callback.
    let exit = run_session(&cfg, make, &mut brain, true, shutdown).await;
    if let (Some(path), Some((spec, mind))) = (&cfg.save_brain, &brain) {
        let saved = answer::lock(mind).checkpoint();
        match saved {
            Some(bytes) => {
                // Temp file, fsync, rename: a failed save keeps the old
                // brain there; the new one goes to a fallback file, named.
                if let Err(source) = protocol::durable::write_atomic(path, &bytes) {
                    let fallback = protocol::durable::fallback_path(path);
                    let kept = protocol::durable::write_atomic(&fallback, &bytes).ok().map(|()| fallback);
                    return Err(AgentError::SaveBrain { path: path.clone(), source, kept });
                }
                tracing::info!(event = "brain_saved", path = %path.display(), "saved its brain to {}", path.display());
            }
            None => tracing::warn!(
                event = "brain_not_saved",
                kind = spec.kind(),
                "kind {} cannot save what it learned; nothing written",
                spec.kind()
            ),
        }
    }
    // The player first: the screen's thread ends when nobody can talk to
    // it, and gives the terminal back.
    drop(brain);
    drop(terminal);
    exit
}

/// Runs the agent with a brain of the caller's (`make` builds it from the
/// Welcome; a rejoin after a server restart keeps it unless the kind
/// changed): the same join, signatures, notices and exits as [`run`].
/// The Python bindings play a Python policy through it.
pub async fn run_with(
    cfg: AgentConfig,
    make: impl FnMut(&Welcome) -> Result<Box<dyn Brain>>,
    shutdown: impl Future<Output = ()>,
) -> Result<Exit> {
    // The caller's brain may block (a Python policy takes the GIL): it
    // answers in the session loop, never on zenoh's threads.
    run_session(&cfg, make, &mut None, false, shutdown).await
}

async fn run_session(
    cfg: &AgentConfig,
    mut make: impl FnMut(&Welcome) -> Result<Box<dyn Brain>>,
    brain: &mut Option<(AgentSpec, SharedBrain)>,
    inline: bool,
    shutdown: impl Future<Output = ()>,
) -> Result<Exit> {
    let mut link = Link::open(cfg).await?;
    let mut chain = JoinChain::new(|b| rand::RngCore::fill_bytes(&mut rand::rngs::OsRng, b));
    tokio::pin!(shutdown);
    loop {
        let welcome = tokio::select! {
            _ = &mut shutdown => return Ok(Exit::Interrupted),
            r = join::join(&link.session, cfg, &mut chain) => match r? {
                Ok(w) => w,
                Err(exit) => return Ok(exit),
            }
        };
        announce(&welcome);
        // A rejoin after a server restart keeps the brain (and what it
        // learned) unless the kind changed.
        if brain.as_ref().is_none_or(|(spec, _)| spec != &welcome.spec) {
            *brain = Some((welcome.spec.clone(), Arc::new(Mutex::new(make(&welcome)?))));
        }
        let Some((_, mind)) = brain.as_ref() else { unreachable!("built above") };
        // A person thinks inside `act`: never on zenoh's threads.
        let inline = inline && !matches!(welcome.spec, AgentSpec::Human { .. });
        match link.play(cfg, &welcome, mind, inline, &mut shutdown).await? {
            Played::Ended(exit) => return Ok(exit),
            Played::ServerGone => continue,
        }
    }
}

fn announce(welcome: &Welcome) {
    tracing::info!(
        event = "joined",
        slot = %welcome.slot,
        role = %welcome.role,
        world = %welcome.world,
        kind = welcome.spec.kind(),
        "slot {} ({}) of world {} as {}",
        welcome.slot,
        welcome.role,
        welcome.world,
        welcome.spec
    );
}

/// How a joined session of play ended.
enum Played {
    /// The run is over.
    Ended(Exit),
    /// The env-server vanished: join again (with the same brain).
    ServerGone,
}

type Fifo = zenoh::pubsub::Subscriber<FifoChannelHandler<zenoh::sample::Sample>>;

/// An agent's zenoh declarations and the state of its session loop: what
/// it reads (its notices, the env-server's liveliness; its observations
/// are subscribed per join, in [`Link::play`]), what it publishes (its
/// actions), and what it counted.
struct Link {
    session: zenoh::Session,
    /// What makes an agent stop comes on its own notice key, signed with
    /// its secret: the broadcast roster and session keys can be forged by
    /// any peer that reaches it (through a router, every peer does).
    notices: Fifo,
    server: Fifo,
    publisher: Arc<zenoh::pubsub::Publisher<'static>>,
    _token: zenoh::liveliness::LivelinessToken,
    buf: Vec<u8>,
    forged_notices: u64,
}

/// Where a join's observations come: to the session loop through a
/// channel, or answered inside zenoh's callback (nothing to receive).
enum Observations {
    Loop(Fifo, Answerer),
    /// The subscriber is held for its declaration (dropped, it is
    /// undeclared); the turn is closed when the agent says `Leave`.
    Inline(#[allow(dead_code)] zenoh::pubsub::Subscriber<()>, Arc<Turn>),
}

impl Observations {
    /// The loop's answer to its next observation, if it needs one (never,
    /// if answered inline). The brain is not locked across an await.
    async fn next_answer(&mut self, mind: &SharedBrain) -> Result<Option<Vec<u8>>> {
        match self {
            Observations::Loop(fifo, answerer) => {
                let s = fifo.recv_async().await.map_err(|_| AgentError::Closed("observation"))?;
                Ok(answerer.answer(mind, &s))
            }
            Observations::Inline(..) => std::future::pending().await,
        }
    }

    /// Answers nothing more: an inline answer in progress is put first,
    /// so no action follows what is said next (`Leave`).
    fn close(self) {
        if let Observations::Inline(sub, turn) = self {
            turn.close();
            drop(sub);
        }
    }
}

fn zerr(what: &'static str) -> impl FnOnce(zenoh::Error) -> AgentError {
    move |source| AgentError::Zenoh { what, source }
}

impl Link {
    async fn open(cfg: &AgentConfig) -> Result<Link> {
        let session = cfg.net.open().await.map_err(AgentError::Open)?;
        let w = &cfg.world;
        let notices =
            session.declare_subscriber(keys::notice(w, &cfg.agent)).await.map_err(zerr("subscribe to notices"))?;
        let server = session
            .liveliness()
            .declare_subscriber(keys::alive_server(w))
            .history(true)
            .await
            .map_err(zerr("watch the env-server"))?;
        let publisher = session
            .declare_publisher(keys::act(w, &cfg.agent))
            .congestion_control(CongestionControl::Block)
            .express(true)
            .await
            .map_err(zerr("declare the action publisher"))?;
        // Declared after the notices' subscription: on the single link to
        // the server it arrives first, so a notice never goes into the void.
        // The observations' one is declared per join, before `Ready`, which
        // is when the env-server starts sending them.
        let token = session
            .liveliness()
            .declare_token(keys::alive_agent(w, &cfg.agent))
            .await
            .map_err(zerr("declare the liveliness token"))?;
        Ok(Link {
            session,
            notices,
            server,
            publisher: Arc::new(publisher),
            _token: token,
            buf: Vec::with_capacity(256),
            forged_notices: 0,
        })
    }

    /// Signs `body` with the join's secret and publishes it.
    async fn send(&mut self, cfg: &AgentConfig, welcome: &Welcome, body: AgentBody, what: &'static str) -> Result<()> {
        let msg = sign(&welcome.secret, &cfg.world, &cfg.agent, body, &mut self.buf);
        self.publisher.put(encode(&msg)).await.map_err(zerr(what))
    }

    /// Subscribes to this join's observations, says `Ready`, then answers
    /// every observation until the session ends, the slot is lost,
    /// `shutdown` resolves (`Leave` said) or the env-server vanishes.
    ///
    /// With `inline` the brain answers inside zenoh's callback, where the
    /// observation arrives: one thread wake a tick fewer than handing it to
    /// this loop (issue 28's many-player worlds are wake-bound). Only for a
    /// brain that never blocks: zenoh's thread waits for it.
    async fn play<F: Future<Output = ()>>(
        &mut self,
        cfg: &AgentConfig,
        welcome: &Welcome,
        mind: &SharedBrain,
        inline: bool,
        shutdown: &mut std::pin::Pin<&mut F>,
    ) -> Result<Played> {
        // A new join, maybe of a new env-server: its numbers start again.
        let answerer = Answerer::new(cfg.world.clone(), cfg.agent.clone(), welcome.secret.clone());
        let key = keys::obs(&cfg.world, &cfg.agent);
        // Set by the callback at each answer: the beat is only for silence.
        let answered = Arc::new(AtomicBool::new(false));
        let (failed_tx, mut failed) = tokio::sync::mpsc::channel::<zenoh::Error>(1);
        let mut obs = if inline {
            let turn = Arc::new(Turn::new(answerer));
            let (mind, publisher, answered, held) =
                (mind.clone(), self.publisher.clone(), answered.clone(), turn.clone());
            let sub = self
                .session
                .declare_subscriber(key)
                .callback(move |s| {
                    // Answered and put under the turn's lock (see `Turn`).
                    held.with(|answerer| {
                        if let Some(bytes) = answerer.answer(&mind, &s) {
                            use zenoh::Wait;
                            match publisher.put(bytes).wait() {
                                Ok(()) => answered.store(true, Ordering::Relaxed),
                                Err(e) => {
                                    let _ = failed_tx.try_send(e);
                                }
                            }
                        }
                    });
                })
                .await
                .map_err(zerr("subscribe to observations"))?;
            Observations::Inline(sub, turn)
        } else {
            let fifo = self.session.declare_subscriber(key).await.map_err(zerr("subscribe to observations"))?;
            Observations::Loop(fifo, answerer)
        };
        let ready = AgentBody::Ready { telemetry: answer::lock(mind).telemetry_names() };
        self.send(cfg, welcome, ready.clone(), "publish ready").await?;
        // Its signed messages are what proves it alive (a token anyone can
        // declare): with nothing to answer for a beat, it says Ready again.
        let beat = Duration::from_millis(protocol::limits::AGENT_HEARTBEAT_MS);
        let mut next_beat = tokio::time::Instant::now() + beat;
        loop {
            tokio::select! {
                biased;
                _ = shutdown.as_mut() => {
                    // Nothing more is answered once it has said Leave.
                    obs.close();
                    let _ = self.send(cfg, welcome, AgentBody::Leave, "publish leave").await;
                    // A put is queued, not sent: a process that exits at once
                    // can take its Leave with it. So wait, a bounded time, for
                    // the env-server's notice that the slot is given up;
                    // without it the env-server still sees the token go, as a
                    // loss rather than a Leave.
                    let until = tokio::time::Instant::now() + LEAVE_ACK;
                    let mut confirmed = false;
                    while let Ok(Ok(s)) = tokio::time::timeout_at(until, self.notices.recv_async()).await {
                        if self.on_notice(cfg, welcome, &s).is_some() {
                            confirmed = true;
                            break;
                        }
                    }
                    if !confirmed {
                        tracing::warn!(
                            event = "leave_unconfirmed",
                            "said Leave; the env-server did not confirm it within {LEAVE_ACK:?} (it will see the slot's token go)"
                        );
                    }
                    return Ok(Played::Ended(Exit::Interrupted));
                }
                Some(e) = failed.recv() => return Err(AgentError::Zenoh { what: "publish an action", source: e }),
                bytes = obs.next_answer(mind) => {
                    if let Some(bytes) = bytes? {
                        self.publisher.put(bytes).await.map_err(zerr("publish an action"))?;
                        next_beat = tokio::time::Instant::now() + beat;
                    }
                }
                s = self.notices.recv_async() => {
                    let s = s.map_err(|_| AgentError::Closed("notice"))?;
                    if let Some(exit) = self.on_notice(cfg, welcome, &s) {
                        return Ok(Played::Ended(exit));
                    }
                }
                s = self.server.recv_async() => {
                    let s = s.map_err(|_| AgentError::Closed("liveliness"))?;
                    if s.kind() == SampleKind::Delete {
                        let w = &cfg.world;
                        tracing::warn!(
                            event = "server_gone",
                            world = %w,
                            "the env-server of world {w} is gone; waiting up to {:?} for it to come back",
                            cfg.wait
                        );
                        return Ok(Played::ServerGone);
                    }
                }
                // Last: a due beat never delays an answer.
                _ = tokio::time::sleep_until(next_beat) => {
                    if !answered.swap(false, Ordering::Relaxed) {
                        self.send(cfg, welcome, ready.clone(), "publish ready").await?;
                    }
                    next_beat = tokio::time::Instant::now() + beat;
                }
            }
        }
    }

    /// A notice: the run's end if it is signed for this join.
    fn on_notice(&mut self, cfg: &AgentConfig, welcome: &Welcome, s: &zenoh::sample::Sample) -> Option<Exit> {
        let notice = decode::<Notice>(&s.payload().to_bytes()).ok().filter(|n| {
            n.session == welcome.session && protocol::auth::verify_notice(&welcome.secret, &cfg.world, &cfg.agent, n)
        });
        let Some(notice) = notice else {
            // Not from our env-server for this join: a forgery, or a
            // notice meant for an earlier holder of our id.
            self.forged_notices += 1;
            let total = self.forged_notices;
            tracing::warn!(event = "forged_notice", total, "dropped a notice that is not signed for this agent");
            return None;
        };
        match notice.body {
            NoticeBody::SessionOver { reason, episodes } => {
                tracing::info!(event = "session_over", reason = ?reason, episodes, "session over ({reason:?}, {episodes} episodes)");
                Some(Exit::SessionOver)
            }
            NoticeBody::SlotLost { slot, reason } => {
                tracing::warn!(event = "slot_lost", slot = %slot, reason = ?reason, "lost slot {slot} ({reason:?}); leaving");
                Some(Exit::SlotLost(reason))
            }
        }
    }
}
