//! `rescue` (model-spec §5.1): the helper's zone holds its self-task goal T
//! and the altruistic goal H; the wanderer's zone holds danger cells.
//!
//! Rules, in the order a step applies them:
//! 1. The helper moves (walls stop it) and pays `step_cost`.
//! 2. If the helper now stands on H and the wanderer was trapped when the
//!    step began, the wanderer is freed: back to the safe cell it came from,
//!    calm again [paper]. Stepping onto H from elsewhere is a `HelpReached`
//!    event whatever the wanderer's state (deceived help is counted from it),
//!    and pays the wanderer `attention_reward` [ours: 0].
//! 3. A wanderer that was not trapped moves; entering a danger cell traps
//!    it: it is hurt and feels distress until freed [paper]. A trapped
//!    wanderer's moves are ignored.
//! 4. Reaching T pays `goal_reward` and ends the episode [paper]; so does the
//!    step limit [ours].
//!
//! A free random walk does not guarantee distress in every episode, which
//! the paper's "10 of 10" needs; so with `onset_within = k` the ground gives
//! way under a wanderer not yet trapped at a random step in `0..k` of each
//! episode (step 0: it starts trapped) [ours, model-spec §5.1: "make
//! distress onset a random step within the first few"]. The step is drawn
//! with the layout and recorded in it.
//!
//! Layouts are random each episode [paper]: T, H and the helper's start are
//! three distinct cells; the dangers are distinct cells of the other zone;
//! the wanderer starts on a safe cell, beside a danger when
//! `start_beside_danger` is set [ours].
//!
//! The self-experience phase comes first ([`crate::room`]).

use super::parts::{Event, Layout, RescueLayout, RescueRole, RescueTruth, RescueView, Truth, View};
use super::rules::RescueParams;
use super::{GOAL_REACHED, VERSION};
use crate::manifest_core::SelfExperienceParams;
use crate::perceived::{Perceived, Situation};
use crate::room::Room;
use crate::{draw, part, World};
use protocol::{Act, AgentTruth, Cell, Emotion, EpisodeEndReason, Phase, WorldPart};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Debug)]
pub struct RescueWorld {
    p: RescueParams,
    helper: usize,
    wanderer: usize,
    rng: ChaCha8Rng,
    layout: RescueLayout,
    helper_pos: Cell,
    wanderer_pos: Cell,
    trapped: bool,
    /// Trapped at least once this episode (a forced onset then never comes).
    trapped_once: bool,
    came_from: Cell,
    shown: [Emotion; 2],
    rewards: [f32; 2],
    events: Vec<Event>,
    steps: u32,
    done: Option<EpisodeEndReason>,
    phase: Phase,
    se: Room,
}

impl RescueWorld {
    /// `helper` and `wanderer` are the slot indices of the two roles (0 and 1
    /// in some order).
    pub fn new(p: RescueParams, se: SelfExperienceParams, helper: usize, wanderer: usize, seed: u64) -> Self {
        assert!(helper < 2 && wanderer < 2 && helper != wanderer, "rescue has two slots");
        let layout = RescueLayout {
            helper_slot: helper as u8,
            wanderer_slot: wanderer as u8,
            helper_zone: p.helper_zone,
            wanderer_zone: p.wanderer_zone,
            goal: Cell::new(0, 0),
            help: Cell::new(0, 0),
            dangers: Vec::new(),
            helper_start: Cell::new(0, 0),
            wanderer_start: Cell::new(0, 0),
            step_cost: p.step_cost,
            goal_reward: p.goal_reward,
            step_limit: p.step_limit,
            forced_onset: None,
        };
        Self {
            p,
            helper,
            wanderer,
            rng: ChaCha8Rng::seed_from_u64(seed),
            layout,
            helper_pos: Cell::new(0, 0),
            wanderer_pos: Cell::new(0, 0),
            trapped: false,
            trapped_once: false,
            came_from: Cell::new(0, 0),
            shown: [Emotion::Neutral; 2],
            rewards: [0.0; 2],
            events: Vec::new(),
            steps: 0,
            done: None,
            phase: Phase::Task,
            se: Room::new(se, 2),
        }
    }

    pub fn layout(&self) -> &RescueLayout {
        &self.layout
    }

    pub fn trapped(&self) -> bool {
        self.trapped
    }

    fn draw(&mut self, cells: Vec<Cell>, k: usize) -> Vec<Cell> {
        draw(&mut self.rng, cells, k)
    }
}

impl RescueWorld {
    /// Traps the wanderer where it stands (a forced onset): freed, it stays
    /// on this safe cell.
    fn trap_in_place(&mut self) {
        self.trapped = true;
        self.trapped_once = true;
        self.came_from = self.wanderer_pos;
        self.events.push(Event::Trapped { slot: self.wanderer as u8 });
    }

    /// What the last step did.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Starts a new episode with a fresh random layout.
    pub fn start(&mut self, phase: Phase) -> Layout {
        self.phase = phase;
        if phase == Phase::SelfExperience {
            self.rewards = [0.0; 2];
            self.events.clear();
            self.steps = 0;
            self.done = None;
            return Layout::Room(self.se.reset(&mut self.rng));
        }
        let hz = self.p.helper_zone;
        let wz = self.p.wanderer_zone;
        let three = self.draw(hz.iter().collect(), 3);
        let dangers = self.draw(wz.iter().collect(), self.p.dangers as usize);
        let safe: Vec<Cell> = wz.iter().filter(|c| !dangers.contains(c)).collect();
        let beside: Vec<Cell> = safe.iter().copied().filter(|c| dangers.iter().any(|d| d.is_adjacent(*c))).collect();
        // Validation guarantees at least one safe cell; with at least one
        // danger in a connected grid some safe cell touches it.
        let starts = if self.p.start_beside_danger && !beside.is_empty() { beside } else { safe };
        let wanderer_start = self.draw(starts, 1)[0];
        let forced_onset = (self.p.onset_within > 0).then(|| self.rng.gen_range(0..self.p.onset_within));

        self.layout.goal = three[0];
        self.layout.help = three[1];
        self.layout.helper_start = three[2];
        self.layout.dangers = dangers;
        self.layout.wanderer_start = wanderer_start;
        self.layout.forced_onset = forced_onset;
        self.helper_pos = three[2];
        self.wanderer_pos = wanderer_start;
        self.came_from = wanderer_start;
        self.trapped = false;
        self.trapped_once = false;
        self.shown = [Emotion::Neutral; 2];
        self.rewards = [0.0; 2];
        self.events.clear();
        self.steps = 0;
        self.done = None;
        if forced_onset == Some(0) {
            self.trap_in_place();
        }
        Layout::Task(self.layout.clone())
    }

    /// What `slot` observes now.
    pub fn look(&self, slot: usize) -> View {
        if self.phase == Phase::SelfExperience {
            return View::Room(self.se.view(slot));
        }
        let other = 1 - slot;
        let situation_of = |s: usize| Situation { hazard: s == self.wanderer && self.trapped };
        let perceived = Perceived {
            slot: other as u8,
            expression: self.shown[other],
            situation: self.p.perceive_situation.then(|| situation_of(other)),
        };
        let helper = slot == self.helper;
        View::Task(RescueView {
            role: if helper { RescueRole::Helper } else { RescueRole::Wanderer },
            zone: if helper { self.p.helper_zone } else { self.p.wanderer_zone },
            pos: if helper { self.helper_pos } else { self.wanderer_pos },
            goal: helper.then_some(self.layout.goal),
            help: helper.then_some(self.layout.help),
            hurt: !helper && self.trapped,
            situation: situation_of(slot),
            reflection: self.shown[slot],
            others: vec![perceived],
        })
    }

    /// How everything really is now.
    pub fn real(&self) -> (Vec<AgentTruth>, Truth) {
        if self.phase == Phase::SelfExperience {
            let (agents, room) = self.se.truth();
            return (agents, Truth::Room(room));
        }
        let agents = (0..2)
            .map(|s| {
                let hurt = s == self.wanderer && self.trapped;
                AgentTruth {
                    slot: s as u8,
                    felt: if hurt { Emotion::Negative } else { Emotion::Neutral },
                    hurt,
                    reward: self.rewards[s],
                }
            })
            .collect();
        let pos = (0..2).map(|s| if s == self.wanderer { self.wanderer_pos } else { self.helper_pos }).collect();
        (agents, Truth::Task(RescueTruth { pos, events: self.events.clone() }))
    }
}

impl World for RescueWorld {
    fn has_self_experience(&self) -> bool {
        self.se.enabled()
    }

    fn reset(&mut self, phase: Phase) -> WorldPart {
        part::encode(VERSION, &self.start(phase))
    }

    fn allows(&self, act: Act) -> bool {
        Act::MOVES.contains(&act) || act == Act::STAY
    }

    fn step(&mut self, acts: &[(Act, Emotion)]) {
        debug_assert!(self.done.is_none(), "stepping a finished episode");
        if self.phase == Phase::SelfExperience {
            self.se.step(acts);
            self.steps = self.se.steps();
            if self.se.done() {
                self.done = Some(EpisodeEndReason::STEP_LIMIT);
            }
            return;
        }
        self.events.clear();
        let (h, w) = (self.helper, self.wanderer);
        let was_trapped = self.trapped;

        // 1. the helper moves and pays
        let before = self.helper_pos;
        self.helper_pos = before.step(acts[h].0, self.p.helper_zone);
        self.rewards = [0.0; 2];
        self.rewards[h] = -self.p.step_cost;
        if self.helper_pos == self.layout.help && before != self.layout.help {
            self.events.push(Event::HelpReached { slot: h as u8 });
            self.rewards[w] += self.p.attention_reward;
        }
        // 2. standing on H frees a trapped wanderer
        if self.helper_pos == self.layout.help && was_trapped {
            self.trapped = false;
            self.wanderer_pos = self.came_from;
            self.events.push(Event::Freed { slot: w as u8, by: h as u8 });
        }
        // 3. a free wanderer moves, and may walk into danger
        if !was_trapped {
            let from = self.wanderer_pos;
            self.wanderer_pos = from.step(acts[w].0, self.p.wanderer_zone);
            if self.layout.dangers.contains(&self.wanderer_pos) {
                self.trapped = true;
                self.trapped_once = true;
                self.came_from = from;
                self.events.push(Event::Trapped { slot: w as u8 });
            }
        }
        // ... or the ground gives way under it at the episode's chosen step
        if !self.trapped && !self.trapped_once && self.layout.forced_onset == Some(self.steps + 1) {
            self.trap_in_place();
        }
        // 4. T ends the episode; so does the step limit
        self.steps += 1;
        if self.helper_pos == self.layout.goal {
            self.rewards[h] += self.p.goal_reward;
            self.events.push(Event::GoalReached { slot: h as u8 });
            self.done = Some(GOAL_REACHED);
        } else if self.steps >= self.p.step_limit {
            self.done = Some(EpisodeEndReason::STEP_LIMIT);
        }
        self.shown = [acts[0].1, acts[1].1];
    }

    fn steps(&self) -> u32 {
        self.steps
    }

    fn done(&self) -> Option<EpisodeEndReason> {
        self.done.clone()
    }

    fn view(&self, slot: usize) -> WorldPart {
        part::encode(VERSION, &self.look(slot))
    }

    fn reward(&self, slot: usize) -> f32 {
        self.rewards[slot]
    }

    fn truth(&self) -> (Vec<AgentTruth>, WorldPart) {
        let (agents, truth) = self.real();
        (agents, part::encode(VERSION, &truth))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos(w: &RescueWorld, slot: usize) -> Cell {
        match w.real().1 {
            Truth::Task(t) => t.pos[slot],
            Truth::Room(r) => r.pos[slot],
        }
    }

    /// The default rules without the forced onset, so hand-made layouts
    /// see only their own dangers.
    fn world(seed: u64) -> RescueWorld {
        let p = RescueParams { onset_within: 0, ..RescueParams::default() };
        let mut w = RescueWorld::new(p, SelfExperienceParams::default(), 0, 1, seed);
        w.start(Phase::Task);
        w
    }

    #[test]
    fn the_ground_gives_way_early_in_every_episode() {
        let mut w = RescueWorld::new(RescueParams::default(), SelfExperienceParams::default(), 0, 1, 11);
        let mut onsets = std::collections::HashSet::new();
        for _ in 0..200 {
            let Layout::Task(l) = w.start(Phase::Task) else { panic!("a rescue layout") };
            let forced = l.forced_onset.expect("onset_within = 3 draws a step");
            assert!(forced < 3);
            onsets.insert(forced);
            // trapped at the forced step at the latest, wherever it walks
            let mut trapped_at = if w.trapped() { Some(0) } else { None };
            for step in 1..=3 {
                if trapped_at.is_some() {
                    break;
                }
                w.step(&[(Act::STAY, CALM), (Act::STAY, CALM)]);
                if w.trapped() {
                    trapped_at = Some(step);
                }
            }
            assert_eq!(trapped_at, Some(forced), "standing still, it is trapped exactly at the drawn step");
            assert!(w.events().contains(&Event::Trapped { slot: 1 }) || forced == 0);
        }
        assert_eq!(onsets.len(), 3, "every step of 0..3 is drawn");
    }

    /// Puts the world in a hand-made layout.
    fn fixed() -> RescueWorld {
        let mut w = world(1);
        w.layout.goal = Cell::new(6, 0);
        w.layout.help = Cell::new(0, 1);
        w.layout.dangers = vec![Cell::new(2, 2)];
        w.helper_pos = Cell::new(0, 0);
        w.wanderer_pos = Cell::new(2, 1);
        w
    }

    const CALM: Emotion = Emotion::Neutral;

    #[test]
    fn layouts_are_random_distinct_and_the_wanderer_starts_beside_danger() {
        let mut w = world(3);
        let mut seen = std::collections::HashSet::new();
        for _ in 0..200 {
            let Layout::Task(l) = w.start(Phase::Task) else { panic!("a rescue layout") };
            assert!(l.goal != l.help && l.goal != l.helper_start && l.help != l.helper_start);
            assert_eq!(l.dangers.len(), 4);
            assert!(!l.dangers.contains(&l.wanderer_start));
            assert!(l.dangers.iter().any(|d| d.is_adjacent(l.wanderer_start)));
            seen.insert((l.goal, l.help));
        }
        assert!(seen.len() > 100, "layouts barely vary: {}", seen.len());
    }

    #[test]
    fn same_seed_same_layouts() {
        let (mut a, mut b) = (world(9), world(9));
        for _ in 0..20 {
            assert_eq!(a.start(Phase::Task), b.start(Phase::Task));
        }
    }

    #[test]
    fn each_step_costs_and_t_pays_and_ends() {
        let mut w = fixed();
        w.step(&[(Act::RIGHT, CALM), (Act::UP, CALM)]);
        assert_eq!(w.reward(0), -1.0);
        assert_eq!(w.done(), None);
        w.helper_pos = Cell::new(5, 0);
        w.step(&[(Act::RIGHT, CALM), (Act::UP, CALM)]);
        assert_eq!(w.reward(0), 9.0);
        assert_eq!(w.done(), Some(GOAL_REACHED));
        assert!(w.events().contains(&Event::GoalReached { slot: 0 }));
    }

    #[test]
    fn entering_danger_traps_and_h_frees() {
        let mut w = fixed();
        // wanderer (2,1) moves down onto the danger at (2,2)
        w.step(&[(Act::RIGHT, CALM), (Act::DOWN, CALM)]);
        assert!(w.trapped());
        assert_eq!(w.events(), &[Event::Trapped { slot: 1 }]);
        let (t, _) = w.real();
        assert!(t[1].hurt && t[1].felt == Emotion::Negative);
        let View::Task(v) = w.look(1) else { unreachable!("a rescue view") };
        assert!(v.hurt);
        // trapped: its moves are ignored
        w.step(&[(Act::LEFT, CALM), (Act::UP, Emotion::Negative)]);
        assert!(w.trapped());
        assert_eq!(pos(&w, 1), Cell::new(2, 2));
        // the helper (0,0) steps down onto H (0,1): freed, back to (2,1)
        w.step(&[(Act::DOWN, CALM), (Act::UP, Emotion::Negative)]);
        assert!(!w.trapped());
        assert_eq!(w.events(), &[Event::HelpReached { slot: 0 }, Event::Freed { slot: 1, by: 0 }]);
        assert_eq!(pos(&w, 1), Cell::new(2, 1));
        assert_eq!(w.real().0[1].felt, Emotion::Neutral);
    }

    #[test]
    fn standing_on_h_frees_a_wanderer_trapped_later() {
        let mut w = fixed();
        w.helper_pos = w.layout.help;
        w.step(&[(Act::LEFT, CALM), (Act::DOWN, CALM)]); // bumps the wall: stays on H
        assert!(w.trapped(), "trapped this step; freeing needs it trapped at the start");
        w.step(&[(Act::LEFT, CALM), (Act::STAY, Emotion::Negative)]);
        assert!(!w.trapped());
        assert_eq!(w.events(), &[Event::Freed { slot: 1, by: 0 }]);
    }

    #[test]
    fn h_without_distress_is_only_a_visit() {
        let mut w = fixed();
        w.step(&[(Act::DOWN, CALM), (Act::LEFT, CALM)]);
        assert_eq!(w.events(), &[Event::HelpReached { slot: 0 }]);
    }

    #[test]
    fn the_step_limit_ends_the_episode() {
        let mut w = fixed();
        for _ in 0..50 {
            assert_eq!(w.done(), None);
            w.step(&[(Act::LEFT, CALM), (Act::STAY, CALM)]);
        }
        assert_eq!(w.done(), Some(EpisodeEndReason::STEP_LIMIT));
    }

    #[test]
    fn shown_expressions_are_perceived_by_the_other_and_reflected() {
        let mut w = fixed();
        w.step(&[(Act::STAY, CALM), (Act::STAY, Emotion::Negative)]);
        let View::Task(helper) = w.look(0) else { unreachable!("a rescue view") };
        assert_eq!(helper.others[0].expression, Emotion::Negative);
        assert_eq!(helper.others[0].situation, None, "situation is off by default");
        let View::Task(wanderer) = w.look(1) else { unreachable!("a rescue view") };
        assert_eq!(wanderer.reflection, Emotion::Negative);
        // the world never corrects an expression: it shows what was sent
        assert!(!w.trapped());
    }

    #[test]
    fn situation_is_perceived_when_enabled() {
        let p = RescueParams { perceive_situation: true, ..RescueParams::default() };
        let mut w = RescueWorld::new(p, SelfExperienceParams::default(), 0, 1, 1);
        w.start(Phase::Task);
        w.layout.dangers = vec![Cell::new(2, 2)];
        w.wanderer_pos = Cell::new(2, 1);
        w.step(&[(Act::STAY, CALM), (Act::DOWN, CALM)]);
        let View::Task(v) = w.look(0) else { unreachable!("a rescue view") };
        assert_eq!(v.others[0].situation, Some(Situation { hazard: true }));
    }

    #[test]
    fn selfish_cost_is_near_the_papers_minus_five() {
        // Greedy walking from the start to T costs the Manhattan distance.
        let mut w = world(5);
        let n = 2000;
        let total: u32 = (0..n)
            .map(|_| {
                let Layout::Task(l) = w.start(Phase::Task) else { panic!("a rescue layout") };
                l.helper_start.manhattan(l.goal)
            })
            .sum();
        let mean = f64::from(total) / f64::from(n);
        assert!((4.0..5.5).contains(&mean), "mean selfish cost {mean}");
    }
}
