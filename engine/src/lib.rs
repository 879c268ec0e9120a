//! The session core: who holds which slot, which messages are genuine, when
//! a tick is complete, and what to publish — a pure state machine with no
//! I/O and no clock. The zenoh shell (`server.rs`) feeds it events and
//! publishes what it returns; tests and in-process drivers do the same.
//!
//! Policies it implements (documented in ARCHITECTURE.md):
//! - the world starts when every slot's agent is ready;
//! - a tick waits for every *awaited* slot (held, ready, and ready since
//!   before this tick); the shell calls [`Engine::advance`] when the tick is
//!   complete or its deadline passed;
//! - a missing action is applied as `Stay` with the expression unchanged
//!   (`Missed`); after `missed_limit` misses in a row the slot is vacated;
//! - an empty slot is filled with `Stay` (`Vacant`) and the world goes on;
//!   any agent may join it, and its brain takes over from the next tick;
//! - every message on an `act` key must decode, come from the slot's
//!   holder and carry its signature; anything else is counted and dropped.

use protocol::auth::{verify, Authority, Mac, Secret, WorldKey};
use protocol::keys::Stream;
use protocol::seed::{derive_seed, label};
use protocol::{
    encode, Act, ActSource, ActionBody, AgentBody, AgentId, AgentMsg, AgentSpec, Applied, BrainSample, Emotion,
    EndReason, EpisodeEnd, EpisodeEndReason, EpisodeEvent, EpisodeStart, EpisodeSummary, Holding, Join, JoinReply,
    LeaveReason, NoticeBody, Observation, Phase, Refusal, RefusalReason, Role, RosterChange, RosterEvent,
    SelfExperienceMetrics, SessionEnd, SessionEvent, SessionStart, SlotInfo, SlotName, Stats, Truth, Welcome, WorldId,
    WorldPart, PROTOCOL_VERSION, SOFTWARE_VERSION,
};
use std::collections::{BTreeMap, HashMap};
use worlds::def::Measure;
use worlds::{Manifest, World};

/// One episode's measures as they are folded: the self-experience phase's
/// are the same in every world, a task episode's its world's own.
enum Accumulator {
    SelfExperience(SelfExperienceMetrics),
    Task(Box<dyn Measure>),
    /// A task episode whose layout its world could not read (a bug of the
    /// world's module): its measures are left empty, and `recorder
    /// summary` reports the episode.
    Unread,
}

impl Accumulator {
    fn observe(&mut self, t: &Truth) {
        match self {
            Accumulator::SelfExperience(m) => m.observe(t),
            Accumulator::Task(m) => m.observe(t),
            Accumulator::Unread => {}
        }
    }

    fn observe_applied(&mut self, a: &Applied) {
        if let Accumulator::Task(m) = self {
            m.observe_applied(a);
        }
    }

    fn finish(self) -> EpisodeSummary {
        match self {
            Accumulator::SelfExperience(m) => EpisodeSummary::SelfExperience(m),
            Accumulator::Task(m) => EpisodeSummary::Task(m.finish()),
            Accumulator::Unread => EpisodeSummary::Task(WorldPart::default()),
        }
    }
}

/// One message to publish: the stream it goes on and its encoded bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Out {
    pub stream: Stream,
    pub bytes: Vec<u8>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Waiting for the slots to fill.
    Waiting,
    Running,
    Finished,
}

#[derive(Debug)]
struct Holder {
    agent: AgentId,
    spec: AgentSpec,
    secret: Secret,
    /// The nonce of the join that seated it: a later join whose nonce
    /// follows it (`protocol::join_chain`) is this very process's.
    nonce: protocol::join_chain::Nonce,
    /// Names of the values its actions' telemetry carries (from `Ready`).
    telemetry: Vec<String>,
    /// The first tick this holder is waited for; `None` until it is ready.
    ready_at: Option<u64>,
    /// When it was seated (the shell's clock): the graces of
    /// [`Engine::expire_unproven`] run from here.
    seated_unix_ms: u64,
    /// When a signed message of it last arrived ([`Engine::heard`]), or it
    /// was seated: a holder silent for `HOLDER_SILENT_MS` gives its slot
    /// to a new process under its id.
    heard_unix_ms: u64,
    missed: u32,
}

#[derive(Debug)]
struct Slot {
    name: SlotName,
    role: Role,
    spec: AgentSpec,
    holder: Option<Holder>,
    pending: Option<ActionBody>,
    shown: Emotion,
}

pub struct Engine {
    m: Manifest,
    world_id: WorldId,
    session: u64,
    world: Box<dyn World>,
    slots: Vec<Slot>,
    state: State,
    tick: u64,
    episode: u32,
    phase: Phase,
    acc: Option<Accumulator>,
    /// The measures of every completed task episode, in order.
    results: Vec<WorldPart>,
    stats: Stats,
    /// Messages published per stream since the start (keys are spelled out
    /// only in the session end: formatting one per message was a tenth of
    /// an in-process tick).
    published: HashMap<Stream, u64>,
    started_unix_ms: u64,
    scratch: Vec<u8>,
    episode_ended: bool,
    /// Operator authority: the world key and the authorities already used.
    authority: Option<(WorldKey, ReplayGuard)>,
    /// Bumped whenever a slot changes hands (see [`Engine::holders`]).
    holders_version: u64,
}

/// How long an operator's authority is good for, either side of now (ms):
/// long enough for clocks a little apart, short enough that a captured one
/// is soon useless.
pub const AUTHORITY_WINDOW_MS: u64 = 30_000;

/// How long a seated holder may go without a liveliness token (ms): its
/// agent declares one before it asks, so only a join that is no agent's
/// (a raw request, a process gone before its Welcome) goes without one.
pub const TOKEN_GRACE_MS: u64 = 5_000;

/// How long a seated holder may take to say `Ready` (ms): building a brain
/// takes milliseconds here (a large checkpoint is read before the join), so
/// a holder silent this long never will be, and loses the slot.
pub const READY_GRACE_MS: u64 = 30_000;

/// The authorities seen within the window: each is good for one join (or
/// one recorder's proof).
#[derive(Debug, Default)]
pub struct ReplayGuard {
    seen: std::collections::VecDeque<(u64, Mac)>,
}

impl ReplayGuard {
    /// Whether `a` is fresh at `now` and unseen; remembers it if so. Memory
    /// is bounded: entries older than the window go, and at most 4096 stay.
    pub fn admit(&mut self, a: &Authority, now: u64) -> bool {
        while self.seen.front().is_some_and(|(t, _)| t.saturating_add(2 * AUTHORITY_WINDOW_MS) < now) {
            self.seen.pop_front();
        }
        if a.unix_ms.abs_diff(now) > AUTHORITY_WINDOW_MS || self.seen.iter().any(|(_, m)| *m == a.mac) {
            return false;
        }
        if self.seen.len() >= 4096 {
            self.seen.pop_front();
        }
        self.seen.push_back((now, a.mac));
        true
    }
}

impl std::fmt::Debug for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Engine")
            .field("world", &self.world_id)
            .field("state", &self.state)
            .field("tick", &self.tick)
            .field("episode", &self.episode)
            .finish_non_exhaustive()
    }
}

impl Engine {
    /// A session of the world `m` describes. `session` tells this run from
    /// any other (random in the shell; it is not part of the deterministic
    /// record).
    pub fn new(m: Manifest, session: u64) -> Self {
        let world = m.rules.build(&m, derive_seed(m.world.seed, label::WORLD));
        let slots = m
            .slots
            .iter()
            .map(|s| Slot {
                name: s.name.clone(),
                role: s.role.clone(),
                spec: s.agent.clone(),
                holder: None,
                pending: None,
                shown: Emotion::Neutral,
            })
            .collect();
        Self {
            world_id: m.world.id.clone(),
            m,
            session,
            world,
            slots,
            state: State::Waiting,
            tick: 0,
            episode: 0,
            phase: Phase::Task,
            acc: None,
            results: Vec::new(),
            stats: Stats::default(),
            published: HashMap::new(),
            started_unix_ms: 0,
            scratch: Vec::with_capacity(256),
            episode_ended: false,
            authority: None,
            holders_version: 0,
        }
    }

    /// Accepts operator authority made with `key` (without one, no join may
    /// take a live agent's slot).
    pub fn set_world_key(&mut self, key: WorldKey) {
        self.authority = Some((key, ReplayGuard::default()));
    }

    pub fn manifest(&self) -> &Manifest {
        &self.m
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    pub fn session(&self) -> u64 {
        self.session
    }

    /// Measures of every completed task episode, in order, in the world's
    /// own types.
    pub fn results(&self) -> &[WorldPart] {
        &self.results
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Every agent holding a slot, with the secret its messages are signed
    /// with: what the shell's admission check lets through before the
    /// engine sees a message (see `env_server::admission`).
    pub fn holders(&self) -> Vec<(AgentId, Secret)> {
        self.slots.iter().filter_map(|s| s.holder.as_ref().map(|h| (h.agent.clone(), h.secret.clone()))).collect()
    }

    /// Changes whenever a slot changes hands, so the shell knows when to
    /// ask [`Engine::holders`] again.
    pub fn holders_version(&self) -> u64 {
        self.holders_version
    }

    /// Messages the shell refused before they reached the engine: too big,
    /// undecodable, for no holder, badly signed, or past a sender's queue.
    pub fn note_rejects(&mut self, r: &protocol::Stats) {
        self.stats.oversized += r.oversized;
        self.stats.malformed += r.malformed;
        self.stats.unknown_agent += r.unknown_agent;
        self.stats.unauthorized += r.unauthorized;
        self.stats.overflow += r.overflow;
    }

    /// A join the shell refused unread (no payload, or bytes that are not
    /// a join).
    pub fn note_unreadable_join(&mut self) {
        self.stats.refused_joins += 1;
    }

    /// A join too big to read (refused before decoding).
    pub fn note_oversized_join(&mut self) {
        self.stats.oversized += 1;
        self.stats.refused_joins += 1;
    }

    /// A message on an `act` key that names no valid agent id.
    pub fn note_malformed_key(&mut self) {
        self.stats.malformed += 1;
    }

    /// Whether the last `advance` finished an episode (for progress output).
    pub fn episode_just_ended(&self) -> bool {
        self.episode_ended
    }

    /// Slots whose agent is not yet ready, by name (empty: the world can
    /// start).
    pub fn waiting_for(&self) -> Vec<String> {
        self.slots
            .iter()
            .filter(|s| s.holder.as_ref().is_none_or(|h| h.ready_at.is_none()))
            .map(|s| match &s.holder {
                None => format!("{} ({}, nobody yet)", s.name, s.spec),
                Some(h) => format!("{} ({} joined, not ready)", s.name, h.agent),
            })
            .collect()
    }

    /// The session as it stands (the reply to a late recorder's query).
    pub fn session_start(&self) -> SessionStart {
        SessionStart {
            session: self.session,
            world: self.world_id.clone(),
            scenario: self.m.world.scenario.clone(),
            manifest: self.m.text.clone(),
            manifest_path: self.m.path.display().to_string(),
            root_seed: self.m.world.seed,
            protocol: PROTOCOL_VERSION,
            software: SOFTWARE_VERSION.to_string(),
            slots: self
                .slots
                .iter()
                .enumerate()
                .map(|(i, s)| SlotInfo {
                    index: i as u8,
                    name: s.name.clone(),
                    role: s.role.clone(),
                    spec: s.spec.clone(),
                    holder: s.holder.as_ref().map(|h| Holding {
                        agent: h.agent.clone(),
                        spec: h.spec.clone(),
                        telemetry: h.telemetry.clone(),
                    }),
                })
                .collect(),
            started_unix_ms: self.started_unix_ms,
        }
    }

    // ---- joins and agent messages --------------------------------------

    /// Handles a join request; `secret` is a fresh random secret for it.
    /// Handles a join; `now_unix_ms` (the shell's clock) judges the
    /// freshness of an operator's authority.
    pub fn join(&mut self, join: Join, secret: Secret, now_unix_ms: u64) -> (JoinReply, Vec<Out>) {
        let (reply, out) = self.join_inner(join, secret, now_unix_ms);
        if matches!(reply, JoinReply::Refused(_)) {
            self.stats.refused_joins += 1;
        }
        (reply, out)
    }

    fn join_inner(&mut self, join: Join, secret: Secret, now_unix_ms: u64) -> (JoinReply, Vec<Out>) {
        let checked = self.slot_for(&join).and_then(|index| {
            let spec = self.spec_for(&join, index)?;
            self.check_takeover(&join, index, now_unix_ms)?;
            Ok((index, spec))
        });
        match checked {
            Ok((index, spec)) => self.seat(join, index, spec, secret, now_unix_ms),
            Err(refusal) => (JoinReply::Refused(refusal), Vec::new()),
        }
    }

    /// The slot a join asks for: the one it names, the one its agent
    /// already holds, or the first free one its kind may play.
    fn slot_for(&self, join: &Join) -> Result<usize, Refusal> {
        let refuse = |reason, detail: String| Refusal { reason, detail };
        if self.state == State::Finished {
            return Err(refuse(RefusalReason::SessionOver, "the session is over".into()));
        }
        let held = self.slot_of(&join.agent);
        let index = match (&join.slot, held) {
            (Some(name), _) => self.slots.iter().position(|s| &s.name == name).ok_or_else(|| {
                let names: Vec<&str> = self.slots.iter().map(|s| s.name.as_str()).collect();
                refuse(
                    RefusalReason::UnknownSlot,
                    format!("world {} has no slot `{name}`; its slots are {}", self.world_id, names.join(", ")),
                )
            })?,
            // An agent that already holds a slot and names none means that one.
            (None, Some(i)) => i,
            (None, None) => {
                let def = self.m.def();
                self.slots
                    .iter()
                    .position(|s| {
                        let spec = join.spec.as_ref().unwrap_or(&s.spec);
                        s.holder.is_none() && def.role(s.role.as_str()).is_some_and(|r| r.takes(spec))
                    })
                    .ok_or_else(|| {
                        refuse(
                            RefusalReason::NoFreeSlot,
                            format!("world {} has no free slot for this agent", self.world_id),
                        )
                    })?
            }
        };
        if let Some(h) = held.filter(|h| *h != index) {
            return Err(refuse(
                RefusalReason::AgentAlreadyJoined,
                format!("agent {} already holds slot `{}`", join.agent, self.slots[h].name),
            ));
        }
        Ok(index)
    }

    /// The kind the join plays slot `index` as (its own, else the
    /// manifest's), if it may.
    fn spec_for(&self, join: &Join, index: usize) -> Result<AgentSpec, Refusal> {
        let slot = &self.slots[index];
        let spec = join.spec.clone().unwrap_or_else(|| slot.spec.clone());
        if let Some(problem) = self.m.slot_problem(&spec, &slot.role) {
            return Err(Refusal {
                reason: RefusalReason::KindCannotPlayRole,
                detail: format!("`{spec}` cannot play role `{}` of slot `{}`: {problem}", slot.role, slot.name),
            });
        }
        spec.validate().map_err(|e| Refusal { reason: RefusalReason::BadRequest, detail: e.to_string() })?;
        let deadline = self.m.slots[index].deadline_ms(&self.m.timing);
        if let Some(problem) = worlds::manifest_core::human_deadline_problem(&spec, deadline) {
            return Err(Refusal {
                reason: RefusalReason::KindCannotPlayRole,
                detail: format!("slot `{}`: {problem}", slot.name),
            });
        }
        Ok(spec)
    }

    /// Whether the join may take slot `index` from its holder, if it has
    /// one: a live holder gives it up only to the operator's authority.
    fn check_takeover(&mut self, join: &Join, index: usize, now_unix_ms: u64) -> Result<(), Refusal> {
        let slot = &self.slots[index];
        let Some(h) = &slot.holder else { return Ok(()) };
        if h.agent != join.agent && !join.replace {
            return Err(Refusal {
                reason: RefusalReason::SlotTaken,
                detail: format!("slot `{}` is held by agent {}; join with replace to take it", slot.name, h.agent),
            });
        }
        // The process that holds the slot asking again (its Welcome was
        // lost, or came after its wait): its nonce proves it, no authority
        // is needed.
        if h.agent == join.agent && protocol::join_chain::follows(&h.nonce, &join.nonce) {
            return Ok(());
        }
        // A holder that has said nothing signed for a while is gone, however
        // its liveliness token looks: a restart under its id takes the slot.
        let silent = now_unix_ms.saturating_sub(h.heard_unix_ms) >= protocol::limits::HOLDER_SILENT_MS;
        if h.agent == join.agent && silent {
            return Ok(());
        }
        // A live holder (its liveliness token is there: a vanished one has
        // no slot) gives it up only to the operator.
        let slot_name = join.slot.as_ref().map_or("", |s| s.as_str()).to_string();
        let authorized = match (&mut self.authority, &join.authority) {
            (Some((key, guard)), Some(a)) => {
                protocol::auth::verify_authority(key, &self.world_id, &join.agent, &slot_name, a)
                    && guard.admit(a, now_unix_ms)
            }
            _ => false,
        };
        if authorized {
            return Ok(());
        }
        let slot = &self.slots[index];
        let Some(h) = &slot.holder else { return Ok(()) };
        Err(if h.agent == join.agent && !join.replace {
            Refusal {
                reason: RefusalReason::HolderAlive,
                detail: format!(
                    "agent {} holds slot `{}` and is alive; a restart takes the slot back once the old process is gone (or replace it with the world key)",
                    h.agent, slot.name
                ),
            }
        } else {
            Refusal {
                reason: RefusalReason::NoAuthority,
                detail: format!(
                    "taking slot `{}` from live agent {} needs the operator's authority (the world key){}",
                    slot.name,
                    h.agent,
                    if join.authority.is_some() { ": the one given is wrong, stale or used" } else { "" }
                ),
            }
        })
    }

    /// Seats the join's agent in slot `index` (vacating its holder) and
    /// writes its Welcome, proven with the world key when there is one.
    fn seat(
        &mut self,
        join: Join,
        index: usize,
        spec: AgentSpec,
        secret: Secret,
        now_unix_ms: u64,
    ) -> (JoinReply, Vec<Out>) {
        let mut out = Vec::new();
        if let Some(h) = &self.slots[index].holder {
            // Replaced by another agent, or a restart of the same one.
            let reason = if h.agent == join.agent { LeaveReason::Restarted } else { LeaveReason::Replaced };
            // The same process asking again has no secret of the old join
            // to check a notice with: only the roster says it.
            let same_process = h.agent == join.agent && protocol::join_chain::follows(&h.nonce, &join.nonce);
            let mut lost = self.vacate(index, reason);
            if same_process {
                lost.retain(|o| !matches!(o.stream, Stream::Notice(_)));
            }
            out.extend(lost);
        }
        self.holders_version += 1;
        let slot = &mut self.slots[index];
        slot.holder = Some(Holder {
            agent: join.agent.clone(),
            spec: spec.clone(),
            secret: secret.clone(),
            nonce: join.nonce,
            telemetry: Vec::new(),
            ready_at: None,
            seated_unix_ms: now_unix_ms,
            heard_unix_ms: now_unix_ms,
            missed: 0,
        });
        let welcome = Welcome {
            session: self.session,
            world: self.world_id.clone(),
            scenario: self.m.world.scenario.clone(),
            slot: slot.name.clone(),
            slot_index: index as u8,
            role: slot.role.clone(),
            spec,
            seed: derive_seed(self.m.world.seed, &label::agent(&join.agent)),
            secret,
            proof: [0; 16],
        };
        let welcome = match &self.authority {
            Some((key, _)) => Welcome { proof: protocol::auth::welcome_proof(key, &join.nonce, &welcome), ..welcome },
            None => welcome,
        };
        (JoinReply::Welcome(Box::new(welcome)), out)
    }

    /// Handles the bytes an agent published on its `act` key.
    pub fn agent_msg(&mut self, agent: &AgentId, bytes: &[u8]) -> Vec<Out> {
        match self.genuine(agent, bytes, None) {
            Some((index, body)) => self.accept(index, body),
            None => Vec::new(),
        }
    }

    /// [`Engine::agent_msg`] for a message the shell's admission check has
    /// verified against the holders of `holders_version` (its signature is
    /// not checked again while the slots have not changed hands since; it
    /// is otherwise, so a message admitted for an earlier holder of the id
    /// is judged against the new one).
    /// `now_unix_ms` (the shell's clock) is when it arrived: a genuine
    /// message proves its holder alive then ([`Engine::heard`]).
    pub fn agent_msg_admitted(
        &mut self,
        agent: &AgentId,
        bytes: &[u8],
        holders_version: u64,
        now_unix_ms: u64,
    ) -> Vec<Out> {
        let Some((index, body)) = self.genuine(agent, bytes, Some(holders_version)) else { return Vec::new() };
        self.heard(agent, now_unix_ms);
        self.accept(index, body)
    }

    /// The slot and body of a message its holder signed; `None` (counted)
    /// for anything else.
    fn genuine(&mut self, agent: &AgentId, bytes: &[u8], admitted_at: Option<u64>) -> Option<(usize, AgentBody)> {
        let msg: AgentMsg = match protocol::decode(bytes) {
            Ok(m) => m,
            Err(_) => {
                self.stats.malformed += 1;
                return None;
            }
        };
        let Some(index) = self.slot_of(agent) else {
            self.stats.unknown_agent += 1;
            return None;
        };
        let genuine = admitted_at == Some(self.holders_version) || {
            let holder = self.slots[index].holder.as_ref();
            holder.is_some_and(|h| verify(&h.secret, &self.world_id, agent, &msg, &mut self.scratch))
        };
        if !genuine {
            self.stats.unauthorized += 1;
            return None;
        }
        Some((index, msg.body))
    }

    /// Handles a message body from the agent holding a slot, with no
    /// signature to check: for an in-process driver, where the brains are
    /// the engine's own callers and no transport exists to forge a message
    /// on. Past the signature this is exactly [`Engine::agent_msg`] (the
    /// zenoh shell never calls it), so both paths publish the same.
    pub fn agent_body_in_process(&mut self, agent: &AgentId, body: AgentBody) -> Vec<Out> {
        let Some(index) = self.slot_of(agent) else {
            self.stats.unknown_agent += 1;
            return Vec::new();
        };
        self.accept(index, body)
    }

    /// A genuine message from slot `index`'s holder.
    fn accept(&mut self, index: usize, body: AgentBody) -> Vec<Out> {
        match body {
            AgentBody::Ready { telemetry } => self.ready(index, telemetry),
            AgentBody::Action(body) => {
                let awaited = self.awaited(index);
                let slot = &mut self.slots[index];
                if !awaited || body.tick != self.tick {
                    self.stats.stale += 1;
                } else if slot.pending.is_some() {
                    self.stats.duplicate += 1;
                } else {
                    slot.pending = Some(body);
                    self.stats.accepted += 1;
                }
                Vec::new()
            }
            AgentBody::Leave => self.vacate(index, LeaveReason::Left),
        }
    }

    /// A signed message of `agent` arrived at `now_unix_ms` (the shell calls
    /// it for every admitted one): its holder is alive.
    pub fn heard(&mut self, agent: &AgentId, now_unix_ms: u64) {
        if let Some(h) = self.slots.iter_mut().filter_map(|s| s.holder.as_mut()).find(|h| &h.agent == agent) {
            h.heard_unix_ms = h.heard_unix_ms.max(now_unix_ms);
        }
    }

    /// Vacates every holder that has not proven itself an agent within its
    /// grace: no liveliness token ([`TOKEN_GRACE_MS`], as `Vanished`), or no
    /// `Ready` ([`READY_GRACE_MS`], as `Unresponsive`). Without this a join
    /// that never becomes an agent would hold its slot for good. The shell
    /// calls it now and then with its clock and the tokens it sees.
    pub fn expire_unproven(&mut self, now_unix_ms: u64, has_token: impl Fn(&AgentId) -> bool) -> Vec<Out> {
        let mut out = Vec::new();
        for i in 0..self.slots.len() {
            let Some(h) = &self.slots[i].holder else { continue };
            let held = now_unix_ms.saturating_sub(h.seated_unix_ms);
            let reason = if !has_token(&h.agent) && held >= TOKEN_GRACE_MS {
                LeaveReason::Vanished
            } else if h.ready_at.is_none() && held >= READY_GRACE_MS {
                LeaveReason::Unresponsive
            } else {
                continue;
            };
            out.extend(self.vacate(i, reason));
        }
        out
    }

    /// The agent's liveliness token vanished.
    pub fn vanished(&mut self, agent: &AgentId) -> Vec<Out> {
        match self.slot_of(agent) {
            Some(i) => self.vacate(i, LeaveReason::Vanished),
            None => Vec::new(),
        }
    }

    fn ready(&mut self, index: usize, telemetry: Vec<String>) -> Vec<Out> {
        let from = match self.state {
            State::Running => self.tick + 1,
            _ => 0,
        };
        let slot = &mut self.slots[index];
        let Some(h) = slot.holder.as_mut() else {
            return Vec::new();
        };
        if h.ready_at.is_some() {
            return Vec::new();
        }
        h.ready_at = Some(from);
        h.telemetry = telemetry.clone();
        let ev = RosterEvent {
            tick: from.max(self.tick),
            slot: index as u8,
            slot_name: slot.name.clone(),
            agent: h.agent.clone(),
            spec: h.spec.clone(),
            change: RosterChange::Joined { telemetry },
        };
        vec![self.out(Stream::Roster, &ev)]
    }

    fn vacate(&mut self, index: usize, reason: LeaveReason) -> Vec<Out> {
        let slot = &mut self.slots[index];
        slot.pending = None;
        let Some(h) = slot.holder.take() else {
            return Vec::new();
        };
        self.holders_version += 1;
        let slot = &self.slots[index];
        if self.state == State::Finished {
            // Everyone leaves when a session is over: nothing to report.
            return Vec::new();
        }
        // The agent that lost the slot hears it at once, privately.
        let body = NoticeBody::SlotLost { slot: slot.name.clone(), reason };
        let notice = protocol::auth::sign_notice(&h.secret, &self.world_id, &h.agent, self.session, body);
        let ev = RosterEvent {
            tick: self.tick,
            slot: index as u8,
            slot_name: slot.name.clone(),
            agent: h.agent.clone(),
            spec: h.spec,
            change: RosterChange::Left(reason),
        };
        let notice = self.out(Stream::Notice(h.agent), &notice);
        vec![notice, self.out(Stream::Roster, &ev)]
    }

    fn slot_of(&self, agent: &AgentId) -> Option<usize> {
        self.slots.iter().position(|s| s.holder.as_ref().is_some_and(|h| &h.agent == agent))
    }

    fn awaited(&self, index: usize) -> bool {
        self.state == State::Running
            && self.world.done().is_none()
            && self.slots[index].holder.as_ref().is_some_and(|h| h.ready_at.is_some_and(|t| t <= self.tick))
    }

    // ---- ticks -----------------------------------------------------------

    /// Starts the world; call when [`Engine::waiting_for`] is empty.
    pub fn start(&mut self, started_unix_ms: u64) -> Vec<Out> {
        debug_assert_eq!(self.state, State::Waiting);
        self.started_unix_ms = started_unix_ms;
        self.state = State::Running;
        self.phase = if self.world.has_self_experience() { Phase::SelfExperience } else { Phase::Task };
        let mut out = vec![self.out(Stream::Session, &SessionEvent::Start(self.session_start()))];
        self.start_episode(&mut out);
        out
    }

    /// Every awaited slot has sent its action for this tick.
    pub fn tick_complete(&self) -> bool {
        (0..self.slots.len()).all(|i| !self.awaited(i) || self.slots[i].pending.is_some())
    }

    /// Ends the current tick with the actions received (missing ones are
    /// filled in), steps the world and emits the next tick.
    pub fn advance(&mut self) -> Vec<Out> {
        self.episode_ended = false;
        if self.state != State::Running {
            return Vec::new();
        }
        let mut brain: Vec<(Stream, Vec<u8>)> = Vec::new();
        let limit = self.m.timing.missed_limit;
        let mut acts = Vec::with_capacity(self.slots.len());
        let mut applied = Vec::with_capacity(self.slots.len());
        let mut unresponsive = Vec::new();
        for i in 0..self.slots.len() {
            let awaited = self.awaited(i);
            let slot = &mut self.slots[i];
            let agent = slot.holder.as_ref().map(|h| h.agent.clone());
            let (source, act, shown) = match (awaited, slot.pending.take()) {
                (true, Some(body)) => {
                    if let Some(h) = slot.holder.as_mut() {
                        h.missed = 0;
                    }
                    if !body.telemetry.is_empty() {
                        if let Some(a) = &agent {
                            let sample = BrainSample { tick: self.tick, values: body.telemetry };
                            brain.push((Stream::Brain(a.clone()), encode(&sample)));
                        }
                    }
                    if self.world.allows(body.act) {
                        (ActSource::Agent, body.act, body.shown)
                    } else {
                        self.stats.invalid_act += 1;
                        (ActSource::Invalid, Act::STAY, body.shown)
                    }
                }
                (true, None) => {
                    self.stats.missed += 1;
                    if let Some(h) = slot.holder.as_mut() {
                        h.missed += 1;
                        if h.missed >= limit {
                            unresponsive.push(i);
                        }
                    }
                    (ActSource::Missed, Act::STAY, slot.shown)
                }
                (false, _) => {
                    self.stats.vacant += 1;
                    (ActSource::Vacant, Act::STAY, slot.shown)
                }
            };
            slot.shown = shown;
            acts.push((act, shown));
            applied.push(Applied { tick: self.tick, slot: i as u8, agent, source, act, shown });
        }
        let mut outs: Vec<Out> = Vec::new();
        for (stream, bytes) in brain {
            outs.push(self.counted(stream, bytes));
        }
        for (i, a) in applied.iter().enumerate() {
            if let Some(acc) = self.acc.as_mut() {
                acc.observe_applied(a);
            }
            let stream = Stream::Shown(self.slots[i].name.clone());
            outs.push(self.out(stream, a));
        }
        for i in unresponsive {
            outs.extend(self.vacate(i, LeaveReason::Unresponsive));
        }
        self.world.step(&acts);
        self.tick += 1;
        self.emit_tick(&mut outs);
        if let Some(end) = self.world.done() {
            self.end_episode(end, &mut outs);
        }
        outs
    }

    /// Stops the session early (Ctrl-C, a fatal error).
    pub fn interrupt(&mut self) -> Vec<Out> {
        let mut out = Vec::new();
        if self.state == State::Running && self.world.done().is_none() {
            self.end_episode(EpisodeEndReason::INTERRUPTED, &mut out);
        }
        if self.state != State::Finished {
            self.end_session(EndReason::Interrupted, &mut out);
        }
        out
    }

    fn start_episode(&mut self, out: &mut Vec<Out>) {
        let layout = self.world.reset(self.phase);
        for s in &mut self.slots {
            s.shown = Emotion::Neutral;
            s.pending = None;
        }
        self.acc = Some(match self.phase {
            Phase::SelfExperience => Accumulator::SelfExperience(SelfExperienceMetrics::new(self.slots.len())),
            Phase::Task => match self.m.def().measure(self.episode, &layout) {
                Ok(m) => Accumulator::Task(m),
                Err(_) => Accumulator::Unread,
            },
        });
        let ev = EpisodeEvent::Start(EpisodeStart {
            episode: self.episode,
            phase: self.phase,
            first_tick: self.tick,
            layout,
        });
        out.push(self.out(Stream::Episode, &ev));
        self.emit_tick(out);
    }

    /// Observations first (they are on the critical path), then the truth.
    fn emit_tick(&mut self, out: &mut Vec<Out>) {
        let done = self.world.done().is_some();
        for i in 0..self.slots.len() {
            let ready = self.slots[i]
                .holder
                .as_ref()
                .and_then(|h| h.ready_at.filter(|t| *t <= self.tick).map(|_| h.agent.clone()));
            if let Some(agent) = ready {
                let obs = Observation {
                    tick: self.tick,
                    episode: self.episode,
                    step: self.world.steps(),
                    phase: self.phase,
                    reward: self.world.reward(i),
                    done,
                    view: self.world.view(i),
                };
                out.push(self.out(Stream::Obs(agent), &obs));
            }
        }
        let (agents, world) = self.world.truth();
        let truth = Truth {
            tick: self.tick,
            episode: self.episode,
            step: self.world.steps(),
            phase: self.phase,
            agents,
            world,
        };
        if let Some(acc) = self.acc.as_mut() {
            acc.observe(&truth);
        }
        out.push(self.out(Stream::Truth, &truth));
    }

    fn end_episode(&mut self, end: EpisodeEndReason, out: &mut Vec<Out>) {
        let Some(acc) = self.acc.take() else {
            return;
        };
        let summary = acc.finish();
        let ev = EpisodeEvent::End(EpisodeEnd {
            episode: self.episode,
            phase: self.phase,
            last_tick: self.tick,
            steps: self.world.steps(),
            end: end.clone(),
            summary: summary.clone(),
        });
        out.push(self.out(Stream::Episode, &ev));
        if end == EpisodeEndReason::INTERRUPTED {
            return;
        }
        if self.phase == Phase::SelfExperience {
            // The task episodes follow, numbered from 0.
            self.phase = Phase::Task;
            self.tick += 1;
            self.start_episode(out);
            return;
        }
        if let EpisodeSummary::Task(m) = summary {
            self.results.push(m);
        }
        self.episode_ended = true;
        self.episode += 1;
        if self.episode >= self.m.world.episodes {
            self.end_session(EndReason::Completed, out);
        } else {
            self.tick += 1;
            self.start_episode(out);
        }
    }

    fn end_session(&mut self, reason: EndReason, out: &mut Vec<Out>) {
        let was_running = self.state == State::Running;
        self.state = State::Finished;
        // Each agent hears it privately too, signed with its secret: the
        // broadcast below can be forged by any peer, this cannot.
        let episodes = self.results.len() as u32;
        let holders: Vec<(AgentId, Secret)> =
            self.slots.iter().filter_map(|s| s.holder.as_ref().map(|h| (h.agent.clone(), h.secret.clone()))).collect();
        for (agent, secret) in holders {
            let body = NoticeBody::SessionOver { reason: reason.clone(), episodes };
            let notice = protocol::auth::sign_notice(&secret, &self.world_id, &agent, self.session, body);
            out.push(self.out(Stream::Notice(agent), &notice));
        }
        let end = SessionEnd {
            session: self.session,
            reason,
            ticks: if was_running { self.tick + 1 } else { 0 },
            episodes: self.results.len() as u32,
            stats: self.stats.clone(),
            published: self
                .published
                .iter()
                .map(|(s, n)| (s.key(&self.world_id), *n))
                .collect::<BTreeMap<String, u64>>()
                .into_iter()
                .collect(),
        };
        // Not counted: it carries the counts.
        out.push(Out { stream: Stream::Session, bytes: encode(&SessionEvent::End(end)) });
    }

    fn out<T: serde::Serialize>(&mut self, stream: Stream, msg: &T) -> Out {
        self.counted(stream, encode(msg))
    }

    /// Counts messages from the session's start on, so a recorder can prove
    /// its file complete.
    fn counted(&mut self, stream: Stream, bytes: Vec<u8>) -> Out {
        if self.state != State::Waiting {
            match self.published.get_mut(&stream) {
                Some(n) => *n += 1,
                None => {
                    self.published.insert(stream.clone(), 1);
                }
            }
        }
        Out { stream, bytes }
    }
}

#[cfg(test)]
mod tests;
