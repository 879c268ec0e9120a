//! `cleanup`'s state machine: the public-goods game of Hughes et al. 2018
//! (their Cleanup; Melting Pot's `clean_up`) on our grid. The land's
//! leftmost columns are a river that fills with waste, its rightmost an
//! orchard where apples grow at a rate that falls as the river's waste
//! rises; eating an apple pays, cleaning pays nothing and takes a step.
//!
//! Rules, in the order a step applies them:
//! 1. Every player acts at once: a move (walls stop it), `Stay`, or
//!    `Clean`. Players may share cells [ours].
//! 2. `Clean` removes the waste within `clean_radius` of the cleaner (the
//!    river's cells in that square); what several cleaners reach at once
//!    is credited to the first in slot order [ours].
//! 3. A player on an apple eats it and earns `apple_reward`; players who
//!    step on one apple at once share it, `apple_reward / k` each [ours].
//! 4. Hunger: a player that has eaten nothing for `hunger_steps` steps is
//!    hungry (its mood negative) until it eats [ours].
//! 5. The river's waste share d sets the growth [SSD, MP]: at d ≥
//!    `depletion` nothing grows and no waste comes; otherwise each empty
//!    orchard cell without a player grows an apple with probability
//!    `apple_growth`·(1 − (d − restoration)/(depletion − restoration))
//!    (the full rate at d ≤ `restoration`), and with probability
//!    `waste_spawn` one clean river cell fills with waste.
//! 6. The episode ends at `step_limit`.
//!
//! Layouts are random each episode: `initial_waste` of the river's cells
//! start polluted, the orchard empty [SSD's map], each player on a
//! uniformly drawn cell [ours].
//!
//! The self-experience phase, when enabled, comes first ([`crate::room`]).

use super::parts::{CleanupLayout, CleanupOther, CleanupTruth, CleanupView, Event, Layout, Truth, View};
use super::rules::CleanupParams;
use super::{CLEAN, VERSION};
use crate::manifest_core::SelfExperienceParams;
use crate::room::Room;
use crate::{draw, part, World};
use protocol::{Act, AgentTruth, Cell, Emotion, EpisodeEndReason, Phase, WorldPart};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Debug)]
pub struct CleanupWorld {
    p: CleanupParams,
    rng: ChaCha8Rng,
    phase: Phase,
    /// Waste and apples on each cell, row-major.
    waste: Vec<bool>,
    apples: Vec<bool>,
    river: Vec<Cell>,
    orchard: Vec<Cell>,
    pos: Vec<Cell>,
    /// Steps since each player last ate.
    since_ate: Vec<u32>,
    shown: Vec<Emotion>,
    rewards: Vec<f32>,
    events: Vec<Event>,
    steps: u32,
    done: Option<EpisodeEndReason>,
    se: Room,
    /// Scratch: players per cell this step.
    on: Vec<u8>,
}

impl CleanupWorld {
    pub fn new(p: CleanupParams, se: SelfExperienceParams, players: usize, seed: u64) -> Self {
        let cells = p.grid.cells();
        let river = p.grid.iter().filter(|c| c.x < p.river).collect();
        let orchard = p.grid.iter().filter(|c| c.x >= p.grid.w - p.orchard).collect();
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            phase: Phase::Task,
            waste: vec![false; cells],
            apples: vec![false; cells],
            river,
            orchard,
            pos: vec![Cell::new(0, 0); players],
            since_ate: vec![0; players],
            shown: vec![Emotion::Neutral; players],
            rewards: vec![0.0; players],
            events: Vec::new(),
            steps: 0,
            done: None,
            se: Room::new(se, players),
            on: vec![0; cells],
            p,
        }
    }

    fn index(&self, c: Cell) -> usize {
        usize::from(c.y) * usize::from(self.p.grid.w) + usize::from(c.x)
    }

    /// The window's side, or `None` for the whole land.
    fn window(&self) -> Option<u8> {
        (self.p.window != 0).then_some(self.p.window)
    }

    /// Whether `c` is in the view of a player standing at `from`.
    fn in_view(&self, from: Cell, c: Cell) -> bool {
        match self.window() {
            None => true,
            Some(side) => {
                let r = i16::from(side / 2);
                (i16::from(c.x) - i16::from(from.x)).abs() <= r && (i16::from(c.y) - i16::from(from.y)).abs() <= r
            }
        }
    }

    /// The river's share of waste.
    pub fn density(&self) -> f32 {
        let dirty = self.river.iter().filter(|c| self.waste[self.index(**c)]).count();
        dirty as f32 / self.river.len().max(1) as f32
    }

    /// The chance an empty orchard cell grows an apple this step.
    pub fn growth(&self) -> f32 {
        let d = self.density();
        let (lo, hi) = (self.p.restoration, self.p.depletion);
        if d >= hi {
            0.0
        } else if d <= lo {
            self.p.apple_growth
        } else {
            self.p.apple_growth * (1.0 - (d - lo) / (hi - lo))
        }
    }

    fn hungry(&self, slot: usize) -> bool {
        self.since_ate[slot] >= self.p.hunger_steps
    }

    fn mood(&self, slot: usize) -> Emotion {
        if self.hungry(slot) {
            Emotion::Negative
        } else {
            Emotion::Neutral
        }
    }

    fn cells(&self, of: &[bool]) -> Vec<Cell> {
        self.p.grid.iter().filter(|c| of[self.index(*c)]).collect()
    }

    /// Places waste, apples and players by hand (tests).
    #[cfg(test)]
    pub(crate) fn place(&mut self, waste: &[Cell], apples: &[Cell], players: &[Cell]) {
        self.waste.fill(false);
        self.apples.fill(false);
        for c in waste {
            let i = self.index(*c);
            self.waste[i] = true;
        }
        for c in apples {
            let i = self.index(*c);
            self.apples[i] = true;
        }
        self.pos = players.to_vec();
    }

    /// What the last step did.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Starts a new episode with a fresh random layout.
    pub fn start(&mut self, phase: Phase) -> Layout {
        self.phase = phase;
        self.rewards.fill(0.0);
        self.events.clear();
        self.steps = 0;
        self.done = None;
        self.shown.fill(Emotion::Neutral);
        if phase == Phase::SelfExperience {
            return Layout::Room(self.se.reset(&mut self.rng));
        }
        let n = (self.p.initial_waste * self.river.len() as f32).round() as usize;
        let waste = draw(&mut self.rng, self.river.clone(), n.min(self.river.len()));
        let all: Vec<Cell> = self.p.grid.iter().collect();
        for i in 0..self.pos.len() {
            self.pos[i] = draw(&mut self.rng, all.clone(), 1)[0];
        }
        self.waste.fill(false);
        self.apples.fill(false);
        for c in &waste {
            let i = self.index(*c);
            self.waste[i] = true;
        }
        self.since_ate.fill(0);
        Layout::Task(CleanupLayout {
            grid: self.p.grid,
            river: self.p.river,
            orchard: self.p.orchard,
            waste: self.cells(&self.waste),
            starts: self.pos.clone(),
            step_limit: self.p.step_limit,
            window: self.window(),
        })
    }

    /// What `slot` observes now.
    pub fn look(&self, slot: usize) -> View {
        if self.phase == Phase::SelfExperience {
            return View::Room(self.se.view(slot));
        }
        let me = self.pos[slot];
        let seen = |of: &[bool]| self.p.grid.iter().filter(|c| of[self.index(*c)] && self.in_view(me, *c)).collect();
        let others = (0..self.pos.len())
            .filter(|o| *o != slot)
            .filter_map(|o| {
                let seen = self.in_view(me, self.pos[o]);
                (seen || self.p.share_positions || self.p.share_rewards).then(|| CleanupOther {
                    slot: o as u8,
                    pos: (seen || self.p.share_positions).then_some(self.pos[o]),
                    expression: seen.then_some(self.shown[o]),
                    reward: self.p.share_rewards.then_some(self.rewards[o]),
                })
            })
            .collect();
        View::Task(CleanupView {
            grid: self.p.grid,
            river: self.p.river,
            orchard: self.p.orchard,
            pos: me,
            window: self.window(),
            reach: self.p.clean_radius,
            waste: seen(&self.waste),
            apples: seen(&self.apples),
            mood: self.mood(slot),
            reflection: self.shown[slot],
            others,
        })
    }

    /// How everything really is now.
    pub fn real(&self) -> (Vec<AgentTruth>, Truth) {
        if self.phase == Phase::SelfExperience {
            let (agents, room) = self.se.truth();
            return (agents, Truth::Room(room));
        }
        let agents = (0..self.pos.len())
            .map(|s| AgentTruth { slot: s as u8, felt: self.mood(s), hurt: false, reward: self.rewards[s] })
            .collect();
        let truth = CleanupTruth {
            pos: self.pos.clone(),
            waste: self.cells(&self.waste),
            apples: self.cells(&self.apples),
            events: self.events.clone(),
        };
        (agents, Truth::Task(truth))
    }

    /// Step 5: apples grow and waste comes, by the river's waste share.
    fn grow(&mut self) {
        let p_apple = self.growth();
        let growing = self.density() < self.p.depletion;
        let mut grew = 0u8;
        // One draw per orchard cell, whatever is on it, so the stream does
        // not depend on where the players stand.
        for k in 0..self.orchard.len() {
            let c = self.orchard[k];
            let i = self.index(c);
            let roll = self.rng.gen::<f32>();
            if roll < p_apple && !self.apples[i] && self.on[i] == 0 {
                self.apples[i] = true;
                grew = grew.saturating_add(1);
            }
        }
        if grew > 0 {
            self.events.push(Event::Grew { count: grew });
        }
        let roll = self.rng.gen::<f32>();
        if growing && roll < self.p.waste_spawn {
            let clean: Vec<Cell> = self.river.iter().copied().filter(|c| !self.waste[self.index(*c)]).collect();
            if !clean.is_empty() {
                let c = clean[self.rng.gen_range(0..clean.len())];
                let i = self.index(c);
                self.waste[i] = true;
                self.events.push(Event::Polluted { cell: c });
            }
        }
    }
}

impl World for CleanupWorld {
    fn has_self_experience(&self) -> bool {
        self.se.enabled()
    }

    fn reset(&mut self, phase: Phase) -> WorldPart {
        part::encode(VERSION, &self.start(phase))
    }

    fn allows(&self, act: Act) -> bool {
        super::ACTS.contains(&act)
    }

    fn step(&mut self, acts: &[(Act, Emotion)]) {
        debug_assert!(self.done.is_none(), "stepping a finished episode");
        self.events.clear();
        if self.phase == Phase::SelfExperience {
            self.se.step(acts);
            self.steps = self.se.steps();
            if self.se.done() {
                self.done = Some(EpisodeEndReason::STEP_LIMIT);
            }
            return;
        }
        let grid = self.p.grid;
        // 1. everyone moves at once
        for (pos, (act, _)) in self.pos.iter_mut().zip(acts) {
            if *act != CLEAN {
                *pos = pos.step(*act, grid);
            }
        }
        self.rewards.fill(0.0);
        // 2. cleaning: the waste within reach, credited in slot order
        let r = i16::from(self.p.clean_radius);
        for (slot, (act, _)) in acts.iter().enumerate().take(self.pos.len()) {
            if *act != CLEAN {
                continue;
            }
            let me = self.pos[slot];
            let mut removed = 0u8;
            for k in 0..self.river.len() {
                let c = self.river[k];
                let near =
                    (i16::from(c.x) - i16::from(me.x)).abs() <= r && (i16::from(c.y) - i16::from(me.y)).abs() <= r;
                let i = self.index(c);
                if near && self.waste[i] {
                    self.waste[i] = false;
                    removed = removed.saturating_add(1);
                }
            }
            self.events.push(Event::Cleaned { slot: slot as u8, removed });
        }
        // 3. eating: who stands on an apple eats (a share of) it
        for slot in 0..self.pos.len() {
            let i = self.index(self.pos[slot]);
            self.on[i] += 1;
        }
        for slot in 0..self.pos.len() {
            let i = self.index(self.pos[slot]);
            let k = self.on[i];
            if self.apples[i] {
                self.rewards[slot] += self.p.apple_reward / f32::from(k);
                self.events.push(Event::Ate { slot: slot as u8, with: k - 1 });
            }
        }
        let mut ate = vec![false; self.pos.len()];
        for e in &self.events {
            if let Event::Ate { slot, .. } = e {
                ate[usize::from(*slot)] = true;
            }
        }
        for (slot, ate) in ate.iter().enumerate() {
            let i = self.index(self.pos[slot]);
            self.apples[i] &= !ate;
        }
        // 4. hunger
        for (since, ate) in self.since_ate.iter_mut().zip(&ate) {
            *since = if *ate { 0 } else { since.saturating_add(1) };
        }
        // 5. growth, where no player stands
        self.grow();
        for slot in 0..self.pos.len() {
            let i = self.index(self.pos[slot]);
            self.on[i] = 0;
        }
        // 6. the end
        self.steps += 1;
        if self.steps >= self.p.step_limit {
            self.done = Some(EpisodeEndReason::STEP_LIMIT);
        }
        for (shown, (_, face)) in self.shown.iter_mut().zip(acts) {
            *shown = *face;
        }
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

    const N: Emotion = Emotion::Neutral;

    fn world(players: usize, p: CleanupParams) -> CleanupWorld {
        let se = SelfExperienceParams { steps: 0, ..SelfExperienceParams::default() };
        let mut w = CleanupWorld::new(p, se, players, 7);
        w.start(Phase::Task);
        w
    }

    fn view(w: &CleanupWorld, slot: usize) -> CleanupView {
        let View::Task(v) = w.look(slot) else { panic!("a cleanup view") };
        v
    }

    #[test]
    fn the_river_starts_polluted_past_depletion_and_nothing_grows_until_it_is_cleaned() {
        let mut w = world(2, CleanupParams::default());
        for _ in 0..20 {
            let Layout::Task(l) = w.start(Phase::Task) else { panic!("a cleanup layout") };
            assert_eq!(l.waste.len(), 9, "half the 18 river cells");
            assert!(l.waste.iter().all(|c| c.x < 3), "waste lies in the river");
            assert!(w.density() >= 0.4 && w.growth() == 0.0);
        }
        // Standing still for a whole episode: no apple, no new waste.
        for _ in 0..100 {
            w.step(&[(Act::STAY, N), (Act::STAY, N)]);
        }
        assert_eq!(w.done(), Some(EpisodeEndReason::STEP_LIMIT));
        assert!(view(&w, 0).apples.is_empty() && view(&w, 0).waste.len() == 9);
        assert_eq!(w.real().0[0].felt, Emotion::Negative, "hungry after hunger_steps without an apple");
    }

    #[test]
    fn cleaning_removes_the_waste_within_reach_and_pays_nothing() {
        let mut w = world(2, CleanupParams::default());
        let waste = [Cell::new(0, 0), Cell::new(1, 1), Cell::new(2, 2), Cell::new(0, 5)];
        w.place(&waste, &[], &[Cell::new(1, 1), Cell::new(5, 5)]);
        w.step(&[(CLEAN, N), (Act::STAY, N)]);
        assert!(w.events().contains(&Event::Cleaned { slot: 0, removed: 3 }), "{:?}", w.events());
        assert_eq!(w.reward(0), 0.0, "cleaning earns nothing");
        let left: Vec<Cell> = view(&w, 1).waste.into_iter().filter(|c| *c == Cell::new(0, 5)).collect();
        assert_eq!(left, [Cell::new(0, 5)], "out of reach stays");
        assert_eq!(w.real().0[0].felt, N);
    }

    #[test]
    fn a_clean_river_grows_apples_and_eating_pays_and_ends_hunger() {
        let p = CleanupParams { apple_growth: 1.0, waste_spawn: 0.0, hunger_steps: 2, ..CleanupParams::default() };
        let mut w = world(2, p);
        w.place(&[], &[], &[Cell::new(4, 0), Cell::new(4, 1)]);
        w.step(&[(Act::STAY, N), (Act::STAY, N)]);
        assert_eq!(view(&w, 0).apples.len(), 18, "every orchard cell, at rate 1 with a clean river");
        w.step(&[(Act::STAY, N), (Act::STAY, N)]);
        assert_eq!(w.real().0[0].felt, Emotion::Negative, "hungry after 2 steps");
        // both step onto the same apple: they share it
        w.pos = vec![Cell::new(5, 3), Cell::new(5, 3)];
        w.step(&[(Act::RIGHT, N), (Act::RIGHT, N)]);
        assert_eq!((w.reward(0), w.reward(1)), (0.5, 0.5));
        assert!(w.events().contains(&Event::Ate { slot: 0, with: 1 }));
        assert_eq!(w.real().0[0].felt, N, "fed");
    }

    #[test]
    fn growth_falls_linearly_with_the_waste_and_stops_at_depletion() {
        let mut w = world(1, CleanupParams::default());
        let river: Vec<Cell> = w.river.clone();
        for (n, expected) in [(0usize, 0.05f32), (2, 0.05 * (1.0 - (2.0 / 18.0) / 0.4)), (8, 0.0)] {
            w.place(&river[..n], &[], &[Cell::new(4, 0)]);
            assert!((w.growth() - expected).abs() < 1e-6, "{n} waste cells: {}", w.growth());
        }
    }

    #[test]
    fn windows_hide_what_is_far() {
        let p = CleanupParams { window: 3, ..CleanupParams::default() };
        let mut w = world(2, p);
        w.place(&[Cell::new(0, 0), Cell::new(2, 5)], &[Cell::new(8, 5)], &[Cell::new(1, 1), Cell::new(8, 5)]);
        let v = view(&w, 0);
        assert_eq!((v.waste.clone(), v.apples.len(), v.others.len()), (vec![Cell::new(0, 0)], 0, 0));
        assert_eq!(view(&w, 1).apples, [Cell::new(8, 5)]);
    }

    #[test]
    fn same_seed_same_episodes() {
        let run = |seed| {
            let se = SelfExperienceParams { steps: 0, ..SelfExperienceParams::default() };
            let mut w = CleanupWorld::new(CleanupParams::default(), se, 3, seed);
            let mut all = vec![format!("{:?}", w.start(Phase::Task))];
            for t in 0..100 {
                let act = if t % 3 == 0 { CLEAN } else { Act::MOVES[t % 4] };
                w.step(&[(act, N), (Act::RIGHT, N), (Act::STAY, N)]);
                all.push(format!("{:?}", w.real()));
            }
            all
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
