//! One agent process: it joins a world over zenoh and runs one brain.
//!
//! The transport is all here; the brain (crate `brain`) never sees zenoh.
//! Life of an agent:
//! 1. subscribe to its observation key and the session key, declare its
//!    liveliness token, then ask to join (a query, retried until an
//!    env-server answers or `wait` runs out);
//! 2. build the brain the Welcome names and say `Ready`;
//! 3. answer every observation with a signed action, until the session
//!    ends (exit 0), Ctrl-C (say `Leave`, exit 130), or the env-server
//!    vanishes: then wait up to `wait` for it to come back and join again
//!    with the same brain, or exit with [`Exit::ServerLost`].

pub mod cli;
pub mod human;
mod join;
pub mod kind_args;

use brain::Brain;
use protocol::auth::sign;
use protocol::join_chain::JoinChain;
use protocol::keys;
use protocol::net::NetConfig;
use protocol::{
    decode, encode, AgentBody, AgentId, AgentSpec, LeaveReason, Notice, NoticeBody, Observation, SlotName, Welcome,
    WorldId,
};
use std::future::Future;
use std::path::PathBuf;
use std::time::Duration;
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
    let mut brain: Option<(AgentSpec, Box<dyn Brain>)> = None;
    let exit = run_session(&cfg, make, &mut brain, shutdown).await;
    if let (Some(path), Some((spec, mind))) = (&cfg.save_brain, &brain) {
        match mind.checkpoint() {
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
    run_session(&cfg, make, &mut None, shutdown).await
}

async fn run_session(
    cfg: &AgentConfig,
    mut make: impl FnMut(&Welcome) -> Result<Box<dyn Brain>>,
    brain: &mut Option<(AgentSpec, Box<dyn Brain>)>,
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
            *brain = Some((welcome.spec.clone(), make(&welcome)?));
        }
        let Some((_, mind)) = brain.as_mut() else { unreachable!("built above") };
        match link.play(cfg, &welcome, mind.as_mut(), &mut shutdown).await? {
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

/// An agent's zenoh declarations and the state of its session loop: what
/// it reads (its observations, its notices, the env-server's liveliness),
/// what it publishes (its actions), and what it counted.
struct Link {
    session: zenoh::Session,
    obs: zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    /// What makes an agent stop comes on its own notice key, signed with
    /// its secret: the broadcast roster and session keys can be forged by
    /// any peer that reaches it (through a router, every peer does).
    notices: zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    server: zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    publisher: zenoh::pubsub::Publisher<'static>,
    _token: zenoh::liveliness::LivelinessToken,
    buf: Vec<u8>,
    telemetry: Vec<f32>,
    forged_notices: u64,
    forged_observations: u64,
    replayed_observations: u64,
    /// The sequence number of the last genuine observation of this join.
    last_obs_seq: Option<u64>,
}

fn zerr(what: &'static str) -> impl FnOnce(zenoh::Error) -> AgentError {
    move |source| AgentError::Zenoh { what, source }
}

impl Link {
    async fn open(cfg: &AgentConfig) -> Result<Link> {
        let session = cfg.net.open().await.map_err(AgentError::Open)?;
        let w = &cfg.world;
        let obs =
            session.declare_subscriber(keys::obs(w, &cfg.agent)).await.map_err(zerr("subscribe to observations"))?;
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
        // Declared after the subscriptions: on the single link to the server
        // they arrive first, so the server never publishes into the void.
        let token = session
            .liveliness()
            .declare_token(keys::alive_agent(w, &cfg.agent))
            .await
            .map_err(zerr("declare the liveliness token"))?;
        Ok(Link {
            session,
            obs,
            notices,
            server,
            publisher,
            _token: token,
            buf: Vec::with_capacity(256),
            telemetry: Vec::new(),
            forged_notices: 0,
            forged_observations: 0,
            replayed_observations: 0,
            last_obs_seq: None,
        })
    }

    /// Signs `body` with the join's secret and publishes it.
    async fn send(&mut self, cfg: &AgentConfig, welcome: &Welcome, body: AgentBody, what: &'static str) -> Result<()> {
        let msg = sign(&welcome.secret, &cfg.world, &cfg.agent, body, &mut self.buf);
        self.publisher.put(encode(&msg)).await.map_err(zerr(what))
    }

    /// Says `Ready`, then answers every observation until the session
    /// ends, the slot is lost, `shutdown` resolves (`Leave` said) or the
    /// env-server vanishes.
    async fn play<F: Future<Output = ()>>(
        &mut self,
        cfg: &AgentConfig,
        welcome: &Welcome,
        mind: &mut dyn Brain,
        shutdown: &mut std::pin::Pin<&mut F>,
    ) -> Result<Played> {
        // A new join, maybe of a new env-server: its numbers start again.
        self.last_obs_seq = None;
        let ready = AgentBody::Ready { telemetry: mind.telemetry_names() };
        self.send(cfg, welcome, ready.clone(), "publish ready").await?;
        // Its signed messages are what proves it alive (a token anyone can
        // declare): with nothing to answer for a beat, it says Ready again.
        let beat = Duration::from_millis(protocol::limits::AGENT_HEARTBEAT_MS);
        let mut next_beat = tokio::time::Instant::now() + beat;
        loop {
            tokio::select! {
                biased;
                _ = shutdown.as_mut() => {
                    let _ = self.send(cfg, welcome, AgentBody::Leave, "publish leave").await;
                    // A put is queued, not sent: a process that exits at once
                    // can take its Leave with it (seen under load, a closed
                    // terminal recorded as a lost slot). So wait, a bounded
                    // time, for the env-server's notice that the slot is
                    // given up; without it the env-server still sees the
                    // token go, as a loss rather than a Leave.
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
                s = self.obs.recv_async() => {
                    let s = s.map_err(|_| AgentError::Closed("observation"))?;
                    if self.on_observation(cfg, welcome, mind, &s).await? {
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
                    self.send(cfg, welcome, ready.clone(), "publish ready").await?;
                    next_beat = tokio::time::Instant::now() + beat;
                }
            }
        }
    }

    /// An observation: checked as the env-server's for this agent, then
    /// answered with the brain's signed action (or the episode ended).
    /// Whether it sent one.
    async fn on_observation(
        &mut self,
        cfg: &AgentConfig,
        welcome: &Welcome,
        mind: &mut dyn Brain,
        s: &zenoh::sample::Sample,
    ) -> Result<bool> {
        let payload = s.payload().to_bytes();
        // The env-server tags what it tells this agent with the agent's
        // secret (the attachment's last tag), over a sequence number that
        // only grows: anything else on this key is a forgery from another
        // peer, or a replay of what it said before.
        let att = s.attachment().map(|a| a.to_bytes().into_owned()).unwrap_or_default();
        let seq = protocol::auth::read_attachment(&att).and_then(|t| {
            let tag = t.agent?;
            protocol::auth::verify_publication(&welcome.secret.0, s.key_expr().as_str(), t.seq, &payload, tag)
                .then_some(t.seq)
        });
        if let Some(seq) = seq {
            if self.last_obs_seq.is_some_and(|last| seq <= last) {
                self.replayed_observations += 1;
                let total = self.replayed_observations;
                if total <= 5 || total.is_multiple_of(100) {
                    tracing::warn!(event = "replayed_observation", total, "dropped a replayed observation");
                }
                return Ok(false);
            }
            self.last_obs_seq = Some(seq);
        }
        if seq.is_none() {
            self.forged_observations += 1;
            let total = self.forged_observations;
            if total <= 5 || total.is_multiple_of(100) {
                tracing::warn!(event = "forged_observation", total, "dropped an observation not tagged for this agent");
            }
            return Ok(false);
        }
        let obs: Observation = match decode(&payload) {
            Ok(o) => o,
            Err(e) => {
                tracing::warn!(event = "malformed_observation", "dropped a malformed observation: {e}");
                return Ok(false);
            }
        };
        if obs.done {
            mind.end_episode(&obs);
            return Ok(false);
        }
        let d = mind.act(&obs);
        self.telemetry.clear();
        mind.telemetry(&mut self.telemetry);
        let body = AgentBody::Action(protocol::ActionBody {
            tick: obs.tick,
            act: d.act,
            shown: d.shown,
            telemetry: self.telemetry.clone(),
        });
        self.send(cfg, welcome, body, "publish an action").await?;
        Ok(true)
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
