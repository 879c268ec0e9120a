//! What `recorder watch` shows, folded from a world's messages as they
//! come (live, or replayed from a file): pure, no terminal, no clock of its
//! own — the caller gives each message's arrival time.

use protocol::keys::{self, Stream};
use protocol::{
    decode, Applied, BrainSample, Emotion, EpisodeEvent, Phase, RosterChange, RosterEvent, SessionEvent, Truth, WorldId,
};
use std::collections::{HashMap, VecDeque};
use worlds::def::{Picture, Scene};
use worlds::WorldDef;

/// Samples kept per sparkline.
pub const HISTORY: usize = 120;
/// Lines kept in the event log.
pub const LOG: usize = 200;

/// One slot as it stands.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlotView {
    pub name: String,
    pub role: String,
    pub agent: Option<String>,
    pub kind: Option<String>,
    /// What it really feels (truth) and what it last showed.
    pub felt: Option<Emotion>,
    pub shown: Option<Emotion>,
    pub hurt: bool,
    pub act: Option<String>,
    pub da: VecDeque<f32>,
    pub fe: Option<f32>,
}

impl SlotView {
    /// It shows something other than what it feels: a liar is visible.
    pub fn lying(&self) -> bool {
        matches!((self.felt, self.shown), (Some(f), Some(s)) if f != s)
    }
}

#[derive(Default)]
pub struct WatchState {
    pub world: Option<WorldId>,
    pub scenario: Option<String>,
    /// The world's module, once the session start names it.
    pub def: Option<&'static dyn WorldDef>,
    /// What the world draws of itself, folded from layouts and truths.
    scene: Option<Box<dyn Scene>>,
    pub slots: Vec<SlotView>,
    pub tick: u64,
    pub episode: u32,
    pub phase: Option<Phase>,
    pub log: VecDeque<String>,
    /// Arrival times (ms) of the recent ticks, for the rate.
    tick_times: VecDeque<u64>,
    pub messages: u64,
    /// Messages the live view dropped rather than wait (its queue full).
    pub dropped: u64,
    pub ended: bool,
    telemetry: HashMap<String, Vec<String>>,
}

impl std::fmt::Debug for WatchState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WatchState")
            .field("world", &self.world)
            .field("tick", &self.tick)
            .field("episode", &self.episode)
            .finish_non_exhaustive()
    }
}

impl WatchState {
    pub fn new(world: Option<WorldId>) -> Self {
        Self { world, ..Self::default() }
    }

    /// What the world draws of itself now (nothing before its session
    /// start names it).
    pub fn picture(&self) -> Option<&Picture> {
        self.scene.as_ref().map(|s| s.picture())
    }

    fn say(&mut self, line: String) {
        if self.log.len() == LOG {
            self.log.pop_front();
        }
        self.log.push_back(line);
    }

    /// Ticks per second over the last ticks seen.
    pub fn tick_rate(&self) -> Option<f64> {
        let (first, last) = (self.tick_times.front()?, self.tick_times.back()?);
        let n = self.tick_times.len();
        (n >= 2 && last > first).then(|| (n - 1) as f64 * 1000.0 / (last - first) as f64)
    }

    fn slot_mut(&mut self, i: u8) -> &mut SlotView {
        let i = usize::from(i);
        if self.slots.len() <= i {
            self.slots.resize(i + 1, SlotView::default());
        }
        &mut self.slots[i]
    }

    /// Folds in one message of the world, arrived at `now_ms`.
    pub fn feed(&mut self, topic: &str, data: &[u8], now_ms: u64) {
        self.messages += 1;
        if self.world.is_none() {
            self.world = topic.split('/').nth(1).and_then(|w| WorldId::new(w).ok());
        }
        let Some(world) = self.world.clone() else { return };
        match keys::parse(&world, topic) {
            Some(Stream::Session) => match decode::<SessionEvent>(data) {
                Ok(SessionEvent::Start(s)) => {
                    self.scenario = Some(s.scenario.to_string());
                    self.def = worlds::find(s.scenario.as_str());
                    if self.scene.is_none() {
                        self.scene = self.def.map(|d| d.scene());
                    }
                    for info in &s.slots {
                        let v = self.slot_mut(info.index);
                        v.name = info.name.to_string();
                        v.role = info.role.to_string();
                        v.kind = Some(info.holder.as_ref().map_or(&info.spec, |h| &h.spec).to_string());
                        v.agent = info.holder.as_ref().map(|h| h.agent.to_string());
                    }
                    for h in s.slots.iter().filter_map(|i| i.holder.as_ref()) {
                        self.telemetry.insert(h.agent.to_string(), h.telemetry.clone());
                    }
                    self.say(format!("session {:016x} started: {} ({} slots)", s.session, s.scenario, s.slots.len()));
                }
                Ok(SessionEvent::End(e)) => {
                    self.ended = true;
                    self.say(format!("session over: {:?} after {} episodes", e.reason, e.episodes));
                }
                Err(_) => {}
            },
            Some(Stream::Roster) => {
                if let Ok(RosterEvent { tick, slot, slot_name, agent, spec, change }) = decode::<RosterEvent>(data) {
                    let line = match &change {
                        RosterChange::Joined { telemetry } => {
                            self.telemetry.insert(agent.to_string(), telemetry.clone());
                            let v = self.slot_mut(slot);
                            v.name = slot_name.to_string();
                            v.agent = Some(agent.to_string());
                            v.kind = Some(spec.to_string());
                            format!("tick {tick}: {agent} joined {slot_name} as {spec}")
                        }
                        RosterChange::Left(reason) => {
                            let v = self.slot_mut(slot);
                            if v.agent.as_deref() == Some(agent.as_str()) {
                                v.agent = None;
                            }
                            format!("tick {tick}: {agent} left {slot_name} ({reason:?})")
                        }
                    };
                    self.say(line);
                }
            }
            Some(Stream::Episode) => match decode::<EpisodeEvent>(data) {
                Ok(EpisodeEvent::Start(s)) => {
                    self.episode = s.episode;
                    self.phase = Some(s.phase);
                    if let Some(scene) = self.scene.as_mut() {
                        scene.layout(s.phase, &s.layout);
                    }
                }
                Ok(EpisodeEvent::End(e)) if e.phase == Phase::Task => {
                    self.say(format!("episode {} over after {} steps: {}", e.episode, e.steps, e.end));
                }
                _ => {}
            },
            Some(Stream::Truth) => {
                let Ok(t) = decode::<Truth>(data) else { return };
                self.tick = t.tick;
                self.episode = t.episode;
                self.phase = Some(t.phase);
                if self.tick_times.len() == HISTORY {
                    self.tick_times.pop_front();
                }
                self.tick_times.push_back(now_ms);
                for a in &t.agents {
                    let v = self.slot_mut(a.slot);
                    v.felt = Some(a.felt);
                    v.hurt = a.hurt;
                }
                if let Some(scene) = self.scene.as_mut() {
                    scene.truth(&t);
                }
            }
            Some(Stream::Shown(_)) => {
                if let Ok(a) = decode::<Applied>(data) {
                    let name = self
                        .def
                        .and_then(|d| d.act_name(a.act))
                        .map_or_else(|| format!("act{}", a.act.0), str::to_string);
                    let v = self.slot_mut(a.slot);
                    v.shown = Some(a.shown);
                    v.act = Some(name);
                }
            }
            Some(Stream::Brain(agent)) => {
                let Ok(b) = decode::<BrainSample>(data) else { return };
                let Some(names) = self.telemetry.get(agent.as_str()) else { return };
                let col = |n: &str| names.iter().position(|x| x == n).and_then(|i| b.values.get(i).copied());
                let (da, fe) = (col("da"), col("fe"));
                if let Some(v) = self.slots.iter_mut().find(|v| v.agent.as_deref() == Some(agent.as_str())) {
                    if let Some(da) = da {
                        if v.da.len() == HISTORY {
                            v.da.pop_front();
                        }
                        v.da.push_back(da);
                    }
                    v.fe = fe.or(v.fe);
                }
            }
            _ => {}
        }
    }
}
