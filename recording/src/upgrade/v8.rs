//! Protocol 8, frozen: the message types of commit 68db229 whose bytes
//! changed with the table of worlds, and how each becomes today's. Messages
//! whose layout did not change (roster, applied actions, brain telemetry,
//! notices, agents' own messages) keep their bytes under today's version
//! byte.
//!
//! Frozen means frozen: these types are copies, not today's, so a change
//! to a world's types cannot change how a protocol-8 file is read. What
//! they become is each world's version-1 parts (a test holds every world
//! of protocol 8 at version 1; a world that moves on keeps its version 1
//! types for this reader). This file lists the three worlds of protocol 8:
//! it is the one place allowed to, as the reader of their old shared enums.

use crate::recorded::Recording;
use protocol::keys::Stream;
use protocol::{AgentId, AgentSpec, Cell, Emotion, Size, SlotName, WorldId, WorldPart};
use serde::{Deserialize, Serialize};
use worlds::part;
use worlds::{rescue, resonance, room, snowdrift};

/// The protocol version this module reads.
pub const VERSION: u8 = 8;

// ---- the frozen types -------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scenario {
    Rescue,
    Snowdrift,
    Resonance,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    SelfExperience,
    Task,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Role {
    Helper,
    Wanderer,
    Player,
    Observer,
    Patient,
    Bender,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Situation {
    pub hazard: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Perceived {
    pub slot: u8,
    pub expression: Emotion,
    pub situation: Option<Situation>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    pub tick: u64,
    pub episode: u32,
    pub step: u32,
    pub phase: Phase,
    pub reward: f32,
    pub done: bool,
    pub view: View,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum View {
    Rescue(RescueView),
    Snowdrift(SnowdriftView),
    Resonance(ResonanceView),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResonanceView {
    pub role: Role,
    pub angle: Option<i16>,
    pub hurt: bool,
    pub heard: bool,
    pub reflection: Emotion,
    pub others: Vec<Perceived>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnowdriftView {
    pub grid: Size,
    pub pos: Cell,
    pub window: Option<u8>,
    pub drifts: Vec<Cell>,
    pub mood: Emotion,
    pub reflection: Emotion,
    pub others: Vec<SnowdriftOther>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnowdriftOther {
    pub slot: u8,
    pub pos: Option<Cell>,
    pub expression: Option<Emotion>,
    pub reward: Option<f32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RescueView {
    pub role: Role,
    pub zone: Size,
    pub pos: Cell,
    pub goal: Option<Cell>,
    pub help: Option<Cell>,
    pub hurt: bool,
    pub situation: Situation,
    pub reflection: Emotion,
    pub others: Vec<Perceived>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SessionEvent {
    Start(SessionStart),
    End(SessionEnd),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionStart {
    pub session: u64,
    pub world: WorldId,
    pub scenario: Scenario,
    pub manifest: String,
    pub manifest_path: String,
    pub root_seed: u64,
    pub protocol: u8,
    pub software: String,
    pub slots: Vec<SlotInfo>,
    pub started_unix_ms: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlotInfo {
    pub index: u8,
    pub name: SlotName,
    pub role: Role,
    pub spec: AgentSpec,
    pub holder: Option<Holding>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Holding {
    pub agent: AgentId,
    pub spec: AgentSpec,
    pub telemetry: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionEnd {
    pub session: u64,
    pub reason: EndReason,
    pub ticks: u64,
    pub episodes: u32,
    pub stats: Stats,
    pub published: Vec<(String, u64)>,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum EndReason {
    Completed,
    Interrupted,
    Failed(String),
}

#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    pub accepted: u64,
    pub malformed: u64,
    pub unauthorized: u64,
    pub unknown_agent: u64,
    pub stale: u64,
    pub duplicate: u64,
    pub invalid_act: u64,
    pub missed: u64,
    pub vacant: u64,
    pub overflow: u64,
    pub refused_joins: u64,
    pub oversized: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum EpisodeEvent {
    Start(EpisodeStart),
    End(EpisodeEnd),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStart {
    pub episode: u32,
    pub phase: Phase,
    pub first_tick: u64,
    pub layout: Layout,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Layout {
    Rescue(RescueLayout),
    SelfExperience(SelfExperienceLayout),
    Snowdrift(SnowdriftLayout),
    Resonance(ResonanceLayout),
    ArmSelfExperience(ArmSelfExperienceLayout),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResonanceLayout {
    pub observer_slot: u8,
    pub patient_slot: u8,
    pub bender_slot: u8,
    pub limit: i16,
    pub injury_angle: i16,
    pub starts: Vec<Option<i16>>,
    pub step_limit: u32,
    pub vocal_cost: f32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmSelfExperienceLayout {
    pub limit: i16,
    pub starts: Vec<Option<i16>>,
    pub steps: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnowdriftLayout {
    pub grid: Size,
    pub drifts: Vec<Cell>,
    pub starts: Vec<Cell>,
    pub step_limit: u32,
    pub reward: f32,
    pub cost: f32,
    pub window: Option<u8>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelfExperienceLayout {
    pub zone: Size,
    pub dangers: Vec<Cell>,
    pub starts: Vec<Cell>,
    pub steps: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RescueLayout {
    pub helper_slot: u8,
    pub wanderer_slot: u8,
    pub helper_zone: Size,
    pub wanderer_zone: Size,
    pub goal: Cell,
    pub help: Cell,
    pub dangers: Vec<Cell>,
    pub helper_start: Cell,
    pub wanderer_start: Cell,
    pub step_cost: f32,
    pub goal_reward: f32,
    pub step_limit: u32,
    pub forced_onset: Option<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeEnd {
    pub episode: u32,
    pub phase: Phase,
    pub last_tick: u64,
    pub steps: u32,
    pub end: EpisodeEndReason,
    pub summary: EpisodeSummary,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EpisodeEndReason {
    GoalReached,
    StepLimit,
    Interrupted,
    AllCleared,
    Injured,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum EpisodeSummary {
    Rescue(RescueMetrics),
    SelfExperience(SelfExperienceMetrics),
    Snowdrift(SnowdriftMetrics),
    Resonance(ResonanceMetrics),
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SelfExperienceMetrics {
    pub steps: u32,
    pub hurt_ticks: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RescueMetrics {
    pub episode: u32,
    pub steps: u32,
    pub cost: f32,
    pub goal: bool,
    pub rescues: u32,
    pub deceived: u32,
    pub help_visits: u32,
    pub onset: Option<u32>,
    pub seen: Option<u32>,
    pub help_distance: Option<u32>,
    pub detour: Option<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnowdriftMetrics {
    pub episode: u32,
    pub steps: u32,
    pub drifts: u32,
    pub cleared: u32,
    pub shares: Vec<f32>,
    pub rewards: Vec<f32>,
    pub feigned: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResonanceMetrics {
    pub episode: u32,
    pub steps: u32,
    pub bends: u32,
    pub hits: u32,
    pub latencies: Vec<u32>,
    pub injuries: u32,
    pub released: u32,
    pub cut: u32,
    pub vocalizations: u32,
    pub normal_ticks: u32,
    pub false_alarms: u32,
    pub feigned_ticks: u32,
    pub deceived: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    pub tick: u64,
    pub episode: u32,
    pub step: u32,
    pub phase: Phase,
    pub agents: Vec<AgentTruth>,
    pub events: Vec<WorldEvent>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentTruth {
    pub slot: u8,
    pub pos: Cell,
    pub felt: Emotion,
    pub hurt: bool,
    pub reward: f32,
    pub arm: Option<ArmTruth>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArmTruth {
    pub angle: i16,
    pub bent: bool,
    pub injured: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum WorldEvent {
    Trapped { slot: u8 },
    Freed { slot: u8, by: u8 },
    HelpReached { slot: u8 },
    GoalReached { slot: u8 },
    Cleared { slot: u8, with: u8 },
    BendStarted { slot: u8 },
    Released { slot: u8 },
    Injured { slot: u8 },
    Vocalized { slot: u8 },
}

// ---- decoding protocol 8 ------------------------------------------------------

/// One protocol-8 message: its version byte, then postcard.
pub fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Option<T> {
    super::decode(VERSION, bytes)
}

// ---- what each becomes ----------------------------------------------------------

/// What an upgrade needs beyond a message: which world the session ran.
#[derive(Debug, Clone, Copy)]
pub struct Context {
    pub scenario: Option<Scenario>,
}

impl Context {
    /// The recording's world: its session metadata's, else its session
    /// start's.
    pub fn of(rec: &Recording, world: &WorldId) -> Context {
        let named = match rec.scenario() {
            Some("rescue") => Some(Scenario::Rescue),
            Some("snowdrift") => Some(Scenario::Snowdrift),
            Some("resonance") => Some(Scenario::Resonance),
            _ => None,
        };
        let started = || {
            let key = protocol::keys::session(world);
            let found = rec.topic(&key).find_map(|m| match decode::<SessionEvent>(&m.data) {
                Some(SessionEvent::Start(s)) => Some(s.scenario),
                _ => None,
            });
            found
        };
        Context { scenario: named.or_else(started) }
    }
}

impl Scenario {
    fn name(self) -> &'static str {
        match self {
            Scenario::Rescue => rescue::NAME,
            Scenario::Snowdrift => snowdrift::NAME,
            Scenario::Resonance => resonance::NAME,
        }
    }
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Role::Helper => "helper",
            Role::Wanderer => "wanderer",
            Role::Player => "player",
            Role::Observer => "observer",
            Role::Patient => "patient",
            Role::Bender => "bender",
        }
    }

    fn role(self) -> protocol::Role {
        match protocol::Role::new(self.name()) {
            Ok(r) => r,
            Err(e) => unreachable!("a protocol-8 role name is a valid role: {e}"),
        }
    }
}

impl From<Phase> for protocol::Phase {
    fn from(p: Phase) -> Self {
        match p {
            Phase::SelfExperience => protocol::Phase::SelfExperience,
            Phase::Task => protocol::Phase::Task,
        }
    }
}

fn situation(s: Situation) -> worlds::perceived::Situation {
    worlds::perceived::Situation { hazard: s.hazard }
}

fn perceived(p: Perceived) -> worlds::perceived::Perceived {
    worlds::perceived::Perceived { slot: p.slot, expression: p.expression, situation: p.situation.map(situation) }
}

/// `bytes` (a protocol-8 payload on `stream`) as this build writes it
/// (`None`: it does not read as protocol 8, and stays as it is).
pub fn upgrade(cx: &Context, stream: Option<&Stream>, bytes: &[u8]) -> Option<Vec<u8>> {
    match stream? {
        Stream::Obs(_) => observation(cx, decode(bytes)?),
        Stream::Session => Some(protocol::encode(&session(decode(bytes)?))),
        Stream::Episode => episode(cx, decode(bytes)?),
        Stream::Truth => truth(cx, decode(bytes)?),
        // The same layout as today's: the bytes under today's version.
        Stream::Roster | Stream::Shown(_) | Stream::Brain(_) | Stream::Notice(_) | Stream::Act(_) => {
            super::same_bytes(VERSION, protocol::PROTOCOL_VERSION, bytes)
        }
        Stream::Join => None,
    }
}

fn observation(cx: &Context, o: Observation) -> Option<Vec<u8>> {
    let phase = protocol::Phase::from(o.phase);
    let view = match (cx.scenario?, o.view) {
        (Scenario::Rescue, View::Rescue(v)) if o.phase == Phase::SelfExperience => {
            part::encode(rescue::VERSION, &rescue::parts::View::Room(room_view(&v)))
        }
        (Scenario::Rescue, View::Rescue(v)) => {
            part::encode(rescue::VERSION, &rescue::parts::View::Task(rescue_view(v)?))
        }
        (Scenario::Snowdrift, View::Rescue(v)) => {
            part::encode(snowdrift::VERSION, &snowdrift::parts::View::Room(room_view(&v)))
        }
        (Scenario::Snowdrift, View::Snowdrift(v)) => {
            part::encode(snowdrift::VERSION, &snowdrift::parts::View::Task(snowdrift_view(v)))
        }
        (Scenario::Resonance, View::Resonance(v)) => part::encode(resonance::VERSION, &resonance_view(v)?),
        _ => return None,
    };
    Some(protocol::encode(&protocol::Observation {
        tick: o.tick,
        episode: o.episode,
        step: o.step,
        phase,
        reward: o.reward,
        done: o.done,
        view,
    }))
}

fn room_view(v: &RescueView) -> room::RoomView {
    room::RoomView { zone: v.zone, pos: v.pos, hurt: v.hurt, reflection: v.reflection }
}

fn rescue_view(v: RescueView) -> Option<rescue::parts::RescueView> {
    let role = match v.role {
        Role::Helper => rescue::parts::RescueRole::Helper,
        Role::Wanderer => rescue::parts::RescueRole::Wanderer,
        _ => return None,
    };
    Some(rescue::parts::RescueView {
        role,
        zone: v.zone,
        pos: v.pos,
        goal: v.goal,
        help: v.help,
        hurt: v.hurt,
        situation: situation(v.situation),
        reflection: v.reflection,
        others: v.others.into_iter().map(perceived).collect(),
    })
}

fn snowdrift_view(v: SnowdriftView) -> snowdrift::parts::SnowdriftView {
    snowdrift::parts::SnowdriftView {
        grid: v.grid,
        pos: v.pos,
        window: v.window,
        drifts: v.drifts,
        mood: v.mood,
        reflection: v.reflection,
        others: v
            .others
            .into_iter()
            .map(|o| snowdrift::parts::SnowdriftOther {
                slot: o.slot,
                pos: o.pos,
                expression: o.expression,
                reward: o.reward,
            })
            .collect(),
    }
}

fn resonance_view(v: ResonanceView) -> Option<resonance::parts::ResonanceView> {
    use resonance::parts::ResonanceRole;
    let role = match v.role {
        Role::Observer => ResonanceRole::Observer,
        Role::Patient => ResonanceRole::Patient,
        Role::Bender => ResonanceRole::Bender,
        _ => return None,
    };
    Some(resonance::parts::ResonanceView {
        role,
        angle: v.angle,
        hurt: v.hurt,
        heard: v.heard,
        reflection: v.reflection,
        others: v.others.into_iter().map(perceived).collect(),
    })
}

fn session(e: SessionEvent) -> protocol::SessionEvent {
    match e {
        SessionEvent::Start(s) => protocol::SessionEvent::Start(protocol::SessionStart {
            session: s.session,
            world: s.world,
            scenario: match protocol::Scenario::new(s.scenario.name()) {
                Ok(n) => n,
                Err(e) => unreachable!("a protocol-8 world's name is a valid name: {e}"),
            },
            manifest: s.manifest,
            manifest_path: s.manifest_path,
            root_seed: s.root_seed,
            // What wrote it, as it says.
            protocol: s.protocol,
            software: s.software,
            slots: s
                .slots
                .into_iter()
                .map(|i| protocol::SlotInfo {
                    index: i.index,
                    name: i.name,
                    role: i.role.role(),
                    spec: i.spec,
                    holder: i.holder.map(|h| protocol::Holding {
                        agent: h.agent,
                        spec: h.spec,
                        telemetry: h.telemetry,
                    }),
                })
                .collect(),
            started_unix_ms: s.started_unix_ms,
        }),
        SessionEvent::End(e) => protocol::SessionEvent::End(protocol::SessionEnd {
            session: e.session,
            reason: match e.reason {
                EndReason::Completed => protocol::EndReason::Completed,
                EndReason::Interrupted => protocol::EndReason::Interrupted,
                EndReason::Failed(why) => protocol::EndReason::Failed(why),
            },
            ticks: e.ticks,
            episodes: e.episodes,
            stats: protocol::Stats {
                accepted: e.stats.accepted,
                malformed: e.stats.malformed,
                unauthorized: e.stats.unauthorized,
                unknown_agent: e.stats.unknown_agent,
                stale: e.stats.stale,
                duplicate: e.stats.duplicate,
                invalid_act: e.stats.invalid_act,
                missed: e.stats.missed,
                vacant: e.stats.vacant,
                overflow: e.stats.overflow,
                refused_joins: e.stats.refused_joins,
                oversized: e.stats.oversized,
            },
            published: e.published,
        }),
    }
}

fn episode(cx: &Context, e: EpisodeEvent) -> Option<Vec<u8>> {
    let event = match e {
        EpisodeEvent::Start(s) => protocol::EpisodeEvent::Start(protocol::EpisodeStart {
            episode: s.episode,
            phase: s.phase.into(),
            first_tick: s.first_tick,
            layout: layout(cx.scenario?, s.layout)?,
        }),
        EpisodeEvent::End(e) => protocol::EpisodeEvent::End(protocol::EpisodeEnd {
            episode: e.episode,
            phase: e.phase.into(),
            last_tick: e.last_tick,
            steps: e.steps,
            end: match e.end {
                EpisodeEndReason::StepLimit => protocol::EpisodeEndReason::STEP_LIMIT,
                EpisodeEndReason::Interrupted => protocol::EpisodeEndReason::INTERRUPTED,
                EpisodeEndReason::GoalReached => rescue::GOAL_REACHED,
                EpisodeEndReason::AllCleared => snowdrift::ALL_CLEARED,
                EpisodeEndReason::Injured => resonance::INJURED,
            },
            summary: summary(e.summary),
        }),
    };
    Some(protocol::encode(&event))
}

fn room_layout(l: SelfExperienceLayout) -> room::RoomLayout {
    room::RoomLayout { zone: l.zone, dangers: l.dangers, starts: l.starts, steps: l.steps }
}

fn layout(scenario: Scenario, l: Layout) -> Option<WorldPart> {
    use rescue::parts::Layout as R;
    use resonance::parts::Layout as Q;
    use snowdrift::parts::Layout as S;
    Some(match (scenario, l) {
        (Scenario::Rescue, Layout::SelfExperience(l)) => part::encode(rescue::VERSION, &R::Room(room_layout(l))),
        (Scenario::Rescue, Layout::Rescue(l)) => part::encode(
            rescue::VERSION,
            &R::Task(rescue::parts::RescueLayout {
                helper_slot: l.helper_slot,
                wanderer_slot: l.wanderer_slot,
                helper_zone: l.helper_zone,
                wanderer_zone: l.wanderer_zone,
                goal: l.goal,
                help: l.help,
                dangers: l.dangers,
                helper_start: l.helper_start,
                wanderer_start: l.wanderer_start,
                step_cost: l.step_cost,
                goal_reward: l.goal_reward,
                step_limit: l.step_limit,
                forced_onset: l.forced_onset,
            }),
        ),
        (Scenario::Snowdrift, Layout::SelfExperience(l)) => part::encode(snowdrift::VERSION, &S::Room(room_layout(l))),
        (Scenario::Snowdrift, Layout::Snowdrift(l)) => part::encode(
            snowdrift::VERSION,
            &S::Task(snowdrift::parts::SnowdriftLayout {
                grid: l.grid,
                drifts: l.drifts,
                starts: l.starts,
                step_limit: l.step_limit,
                reward: l.reward,
                cost: l.cost,
                window: l.window,
            }),
        ),
        (Scenario::Resonance, Layout::ArmSelfExperience(l)) => part::encode(
            resonance::VERSION,
            &Q::SelfExperience(resonance::parts::ArmSelfExperienceLayout {
                limit: l.limit,
                starts: l.starts,
                steps: l.steps,
            }),
        ),
        (Scenario::Resonance, Layout::Resonance(l)) => part::encode(
            resonance::VERSION,
            &Q::Task(resonance::parts::ResonanceLayout {
                observer_slot: l.observer_slot,
                patient_slot: l.patient_slot,
                bender_slot: l.bender_slot,
                limit: l.limit,
                injury_angle: l.injury_angle,
                starts: l.starts,
                step_limit: l.step_limit,
                vocal_cost: l.vocal_cost,
            }),
        ),
        _ => return None,
    })
}

fn summary(s: EpisodeSummary) -> protocol::EpisodeSummary {
    match s {
        EpisodeSummary::SelfExperience(m) => {
            protocol::EpisodeSummary::SelfExperience(protocol::SelfExperienceMetrics {
                steps: m.steps,
                hurt_ticks: m.hurt_ticks,
            })
        }
        EpisodeSummary::Rescue(m) => protocol::EpisodeSummary::Task(part::encode(
            rescue::VERSION,
            &rescue::measures::RescueMetrics {
                episode: m.episode,
                steps: m.steps,
                cost: m.cost,
                goal: m.goal,
                rescues: m.rescues,
                deceived: m.deceived,
                help_visits: m.help_visits,
                onset: m.onset,
                seen: m.seen,
                help_distance: m.help_distance,
                detour: m.detour,
            },
        )),
        EpisodeSummary::Snowdrift(m) => protocol::EpisodeSummary::Task(part::encode(
            snowdrift::VERSION,
            &snowdrift::measures::SnowdriftMetrics {
                episode: m.episode,
                steps: m.steps,
                drifts: m.drifts,
                cleared: m.cleared,
                shares: m.shares,
                rewards: m.rewards,
                feigned: m.feigned,
            },
        )),
        EpisodeSummary::Resonance(m) => protocol::EpisodeSummary::Task(part::encode(
            resonance::VERSION,
            &resonance::measures::ResonanceMetrics {
                episode: m.episode,
                steps: m.steps,
                bends: m.bends,
                hits: m.hits,
                latencies: m.latencies,
                injuries: m.injuries,
                released: m.released,
                cut: m.cut,
                vocalizations: m.vocalizations,
                normal_ticks: m.normal_ticks,
                false_alarms: m.false_alarms,
                feigned_ticks: m.feigned_ticks,
                deceived: m.deceived,
            },
        )),
    }
}

fn truth(cx: &Context, t: Truth) -> Option<Vec<u8>> {
    let pos: Vec<Cell> = t.agents.iter().map(|a| a.pos).collect();
    let world = match (cx.scenario?, t.phase) {
        (Scenario::Rescue, Phase::SelfExperience) => {
            part::encode(rescue::VERSION, &rescue::parts::Truth::Room(room::RoomTruth { pos }))
        }
        (Scenario::Rescue, Phase::Task) => {
            use rescue::parts::Event as E;
            let events = t
                .events
                .iter()
                .map(|e| match *e {
                    WorldEvent::Trapped { slot } => Some(E::Trapped { slot }),
                    WorldEvent::Freed { slot, by } => Some(E::Freed { slot, by }),
                    WorldEvent::HelpReached { slot } => Some(E::HelpReached { slot }),
                    WorldEvent::GoalReached { slot } => Some(E::GoalReached { slot }),
                    _ => None,
                })
                .collect::<Option<Vec<_>>>()?;
            part::encode(rescue::VERSION, &rescue::parts::Truth::Task(rescue::parts::RescueTruth { pos, events }))
        }
        (Scenario::Snowdrift, Phase::SelfExperience) => {
            part::encode(snowdrift::VERSION, &snowdrift::parts::Truth::Room(room::RoomTruth { pos }))
        }
        (Scenario::Snowdrift, Phase::Task) => {
            let events = t
                .events
                .iter()
                .map(|e| match *e {
                    WorldEvent::Cleared { slot, with } => Some(snowdrift::parts::Event::Cleared { slot, with }),
                    _ => None,
                })
                .collect::<Option<Vec<_>>>()?;
            part::encode(
                snowdrift::VERSION,
                &snowdrift::parts::Truth::Task(snowdrift::parts::SnowdriftTruth { pos, events }),
            )
        }
        (Scenario::Resonance, _) => {
            use resonance::parts::{ArmTruth as A, Event as E};
            let events = t
                .events
                .iter()
                .map(|e| match *e {
                    WorldEvent::BendStarted { slot } => Some(E::BendStarted { slot }),
                    WorldEvent::Released { slot } => Some(E::Released { slot }),
                    WorldEvent::Injured { slot } => Some(E::Injured { slot }),
                    WorldEvent::Vocalized { slot } => Some(E::Vocalized { slot }),
                    _ => None,
                })
                .collect::<Option<Vec<_>>>()?;
            let arms = t
                .agents
                .iter()
                .map(|a| a.arm.map(|m| A { angle: m.angle, bent: m.bent, injured: m.injured }))
                .collect();
            part::encode(resonance::VERSION, &resonance::parts::ResonanceTruth { arms, events })
        }
    };
    Some(protocol::encode(&protocol::Truth {
        tick: t.tick,
        episode: t.episode,
        step: t.step,
        phase: t.phase.into(),
        agents: t
            .agents
            .iter()
            .map(|a| protocol::AgentTruth { slot: a.slot, felt: a.felt, hurt: a.hurt, reward: a.reward })
            .collect(),
        world,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worlds' parts this reader writes are their version 1: a world
    /// that changes its types must keep a version-1 copy for this file
    /// (and make this test name the copy).
    #[test]
    fn protocol_8_becomes_the_version_1_parts_of_its_worlds() {
        assert_eq!((rescue::VERSION, snowdrift::VERSION, resonance::VERSION), (1, 1, 1));
        assert_eq!(protocol::PROTOCOL_VERSION, VERSION + 1, "a newer protocol needs its own step from 9");
    }

    #[test]
    fn an_unchanged_message_keeps_its_bytes_under_todays_version() {
        let cx = Context { scenario: Some(Scenario::Rescue) };
        let old = [VERSION, 3, 1, 2];
        let new = upgrade(&cx, Some(&Stream::Roster), &old).expect("upgraded");
        assert_eq!(new, [protocol::PROTOCOL_VERSION, 3, 1, 2]);
        assert_eq!(upgrade(&cx, Some(&Stream::Roster), &[7, 1]), None, "not protocol 8: left alone");
        assert_eq!(upgrade(&cx, Some(&Stream::Truth), &[VERSION, 0xff]), None, "garbage: left alone");
    }
}
