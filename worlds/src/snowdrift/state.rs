//! `snowdrift` (model-spec §5.3): the Markov Snowdrift Game with emotional
//! contagion. N players on a grid with drifts; removing one pays every
//! player `reward` and costs its remover `cost`.
//!
//! Rules, in the order a step applies them:
//! 1. Every player acts at once: a move (walls stop it), `Stay`, or
//!    `Clear`. Players may share cells [ours].
//! 2. `Clear` removes the drift on the player's own cell; elsewhere it does
//!    nothing and costs nothing. The k players clearing one drift together
//!    split its cost, `cost / k` each [ours]. Every other player gets
//!    `reward` per drift removed [paper]; its removers get it too only with
//!    `remover_rewarded` (+2 net, the public implementations) [ours: off,
//!    the remover nets −cost].
//! 3. Moods [paper: negative at the start, "too many drifts"; a removal
//!    makes the others positive and the remover negative]: a removal sets
//!    its removers' mood negative and everyone else's positive for
//!    `mood_ticks` ticks (a remover of one drift stays negative even if
//!    another was removed at once) [ours]. Otherwise a player's mood is
//!    negative while more than `crowded_above` drifts remain, else neutral
//!    [ours: 0, negative while any drift is left].
//! 4. The episode ends at `step_limit`, or when no drift is left [ours].
//!
//! Observation: the whole grid, or a `window × window` square centred on
//! the player, cropped at the grid's edges. A player sees the drifts and
//! the other players in it, and what those others show. Beyond the window
//! it sees others' positions and last rewards only when the manifest shares
//! them (for the RL baselines).
//!
//! Layouts are random each episode: the drifts are distinct cells; each
//! player starts on a uniformly drawn cell [ours].
//!
//! The self-experience phase, when enabled, comes first ([`crate::room`]).

use super::parts::{
    in_window, Event, Layout, SnowdriftLayout, SnowdriftOther, SnowdriftTruth, SnowdriftView, Truth, View,
};
use super::rules::SnowdriftParams;
use super::{ALL_CLEARED, CLEAR, VERSION};
use crate::manifest_core::SelfExperienceParams;
use crate::room::Room;
use crate::{draw, part, World};
use protocol::{Act, AgentTruth, Cell, Emotion, EpisodeEndReason, Phase, WorldPart};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[derive(Debug)]
pub struct SnowdriftWorld {
    p: SnowdriftParams,
    rng: ChaCha8Rng,
    phase: Phase,
    /// A drift on each cell, row-major.
    drift: Vec<bool>,
    remaining: u32,
    pos: Vec<Cell>,
    mood: Vec<Emotion>,
    /// Ticks left of a mood set by a removal (0: the baseline mood).
    mood_left: Vec<u32>,
    shown: Vec<Emotion>,
    rewards: Vec<f32>,
    events: Vec<Event>,
    steps: u32,
    done: Option<EpisodeEndReason>,
    se: Room,
    /// Scratch: clearers per cell this step.
    clearers: Vec<u8>,
}

impl SnowdriftWorld {
    pub fn new(p: SnowdriftParams, se: SelfExperienceParams, players: usize, seed: u64) -> Self {
        let cells = p.grid.cells();
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            phase: Phase::Task,
            drift: vec![false; cells],
            remaining: 0,
            pos: vec![Cell::new(0, 0); players],
            mood: vec![Emotion::Negative; players],
            mood_left: vec![0; players],
            shown: vec![Emotion::Neutral; players],
            rewards: vec![0.0; players],
            events: Vec::new(),
            steps: 0,
            done: None,
            se: Room::new(se, players),
            clearers: vec![0; cells],
            p,
        }
    }

    fn index(&self, c: Cell) -> usize {
        usize::from(c.y) * usize::from(self.p.grid.w) + usize::from(c.x)
    }

    /// The window's side, or `None` for the whole grid.
    fn window(&self) -> Option<u8> {
        (self.p.window != 0).then_some(self.p.window)
    }

    /// Whether `c` is in the view of a player standing at `from`.
    pub fn in_view(&self, from: Cell, c: Cell) -> bool {
        in_window(self.window(), from, c)
    }

    fn baseline_mood(&self) -> Emotion {
        if self.remaining > self.p.crowded_above {
            Emotion::Negative
        } else {
            Emotion::Neutral
        }
    }

    pub fn remaining(&self) -> u32 {
        self.remaining
    }

    pub fn moods(&self) -> &[Emotion] {
        &self.mood
    }

    /// Places drifts and players by hand (tests).
    #[cfg(test)]
    fn place(&mut self, drifts: &[Cell], players: &[Cell]) {
        self.drift.fill(false);
        for d in drifts {
            let i = self.index(*d);
            self.drift[i] = true;
        }
        self.remaining = drifts.len() as u32;
        self.pos = players.to_vec();
        let mood = self.baseline_mood();
        self.mood.fill(mood);
        self.mood_left.fill(0);
    }
}

impl SnowdriftWorld {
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
        let grid = self.p.grid;
        let drifts = draw(&mut self.rng, grid.iter().collect(), self.p.drifts as usize);
        let all: Vec<Cell> = grid.iter().collect();
        for i in 0..self.pos.len() {
            self.pos[i] = draw(&mut self.rng, all.clone(), 1)[0];
        }
        self.drift.fill(false);
        for d in &drifts {
            let i = self.index(*d);
            self.drift[i] = true;
        }
        self.remaining = drifts.len() as u32;
        let mood = self.baseline_mood();
        self.mood.fill(mood);
        self.mood_left.fill(0);
        Layout::Task(SnowdriftLayout {
            grid,
            drifts,
            starts: self.pos.clone(),
            step_limit: self.p.step_limit,
            reward: self.p.reward,
            cost: self.p.cost,
            window: self.window(),
        })
    }

    /// What `slot` observes now.
    pub fn look(&self, slot: usize) -> View {
        if self.phase == Phase::SelfExperience {
            return View::Room(self.se.view(slot));
        }
        let me = self.pos[slot];
        let grid = self.p.grid;
        let drift_window = self.window().filter(|_| self.p.window_hides_drifts);
        let drifts = match drift_window {
            None => grid.iter().filter(|c| self.drift[self.index(*c)]).collect(),
            Some(side) => {
                let r = side / 2;
                let (x0, y0) = (me.x.saturating_sub(r), me.y.saturating_sub(r));
                let (x1, y1) = (me.x.saturating_add(r).min(grid.w - 1), me.y.saturating_add(r).min(grid.h - 1));
                let mut v = Vec::new();
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        let c = Cell::new(x, y);
                        if self.drift[self.index(c)] {
                            v.push(c);
                        }
                    }
                }
                v
            }
        };
        let others = (0..self.pos.len())
            .filter(|o| *o != slot)
            .filter_map(|o| {
                let seen = self.in_view(me, self.pos[o]);
                (seen || self.p.share_positions || self.p.share_rewards).then(|| SnowdriftOther {
                    slot: o as u8,
                    pos: (seen || self.p.share_positions).then_some(self.pos[o]),
                    expression: seen.then_some(self.shown[o]),
                    reward: self.p.share_rewards.then_some(self.rewards[o]),
                })
            })
            .collect();
        View::Task(SnowdriftView {
            grid,
            pos: me,
            window: self.window(),
            drifts,
            mood: self.mood[slot],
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
            .map(|s| AgentTruth { slot: s as u8, felt: self.mood[s], hurt: false, reward: self.rewards[s] })
            .collect();
        (agents, Truth::Task(SnowdriftTruth { pos: self.pos.clone(), events: self.events.clone() }))
    }

    /// What the last step did.
    pub fn events(&self) -> &[Event] {
        &self.events
    }
}

impl World for SnowdriftWorld {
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
            if *act != CLEAR {
                *pos = pos.step(*act, grid);
            }
        }
        // 2. clearing, on a drift only; together clearers split the cost
        self.rewards.fill(0.0);
        let mut removed = 0u32;
        for (slot, (act, _)) in acts.iter().enumerate() {
            let i = self.index(self.pos[slot]);
            if *act == CLEAR && self.drift[i] {
                self.clearers[i] += 1;
            }
        }
        let mut removers = vec![false; self.pos.len()];
        for (slot, (act, _)) in acts.iter().enumerate() {
            let i = self.index(self.pos[slot]);
            if *act == CLEAR && self.drift[i] {
                let k = self.clearers[i];
                self.rewards[slot] -= self.p.cost / f32::from(k);
                self.events.push(Event::Cleared { slot: slot as u8, with: k - 1 });
                removers[slot] = true;
            }
        }
        for slot in 0..self.pos.len() {
            let i = self.index(self.pos[slot]);
            if self.clearers[i] > 0 {
                self.clearers[i] = 0;
                self.drift[i] = false;
                removed += 1;
            }
        }
        self.remaining -= removed;
        for (r, remover) in self.rewards.iter_mut().zip(&removers) {
            // With `remover_rewarded = false` a remover gets the reward of
            // the drifts others removed, not of its own.
            let others = if *remover && !self.p.remover_rewarded { removed - 1 } else { removed };
            *r += self.p.reward * others as f32;
        }
        // 3. moods
        for left in &mut self.mood_left {
            *left = left.saturating_sub(1);
        }
        if removed > 0 {
            for (slot, remover) in removers.iter().enumerate() {
                self.mood[slot] = if *remover { Emotion::Negative } else { Emotion::Positive };
                self.mood_left[slot] = self.p.mood_ticks;
            }
        }
        let baseline = self.baseline_mood();
        for (mood, left) in self.mood.iter_mut().zip(&self.mood_left) {
            if *left == 0 {
                *mood = baseline;
            }
        }
        // 4. the end
        self.steps += 1;
        if self.remaining == 0 {
            self.done = Some(ALL_CLEARED);
        } else if self.steps >= self.p.step_limit {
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

    fn world(players: usize, p: SnowdriftParams) -> SnowdriftWorld {
        let se = SelfExperienceParams { steps: 0, ..SelfExperienceParams::default() };
        let mut w = SnowdriftWorld::new(p, se, players, 7);
        w.start(Phase::Task);
        w
    }

    fn view(w: &SnowdriftWorld, slot: usize) -> SnowdriftView {
        let View::Task(v) = w.look(slot) else { panic!("a snowdrift view") };
        v
    }

    #[test]
    fn layouts_follow_the_manifest_and_start_everyone_negative() {
        let mut w = world(3, SnowdriftParams::default());
        for _ in 0..50 {
            let Layout::Task(l) = w.start(Phase::Task) else { panic!("a snowdrift layout") };
            assert_eq!((l.drifts.len(), l.starts.len(), l.grid.w, l.grid.h), (10, 3, 8, 8));
            let distinct: std::collections::HashSet<_> = l.drifts.iter().collect();
            assert_eq!(distinct.len(), 10, "distinct drift cells");
            assert!(w.moods().iter().all(|m| *m == Emotion::Negative), "too many drifts: all negative");
            assert_eq!(view(&w, 0).drifts.len(), 10, "the full view shows every drift");
        }
    }

    #[test]
    fn clearing_works_only_on_a_drift_and_pays_everyone() {
        // The public implementations' rule: the remover is paid too.
        let mut w = world(3, SnowdriftParams { remover_rewarded: true, ..SnowdriftParams::default() });
        w.place(&[Cell::new(1, 1), Cell::new(5, 5)], &[Cell::new(0, 0), Cell::new(1, 1), Cell::new(7, 7)]);
        // slot 0 clears an empty cell: nothing happens, nothing is paid
        w.step(&[(CLEAR, N), (Act::STAY, N), (Act::STAY, N)]);
        assert_eq!(w.remaining(), 2);
        assert!(w.events().is_empty());
        assert_eq!((0..3).map(|s| w.reward(s)).collect::<Vec<_>>(), vec![0.0; 3]);
        // slot 1 clears the drift it stands on: +6 to all, −4 to it
        w.step(&[(Act::STAY, N), (CLEAR, N), (Act::STAY, N)]);
        assert_eq!(w.remaining(), 1);
        assert_eq!(w.events(), &[Event::Cleared { slot: 1, with: 0 }]);
        assert_eq!((0..3).map(|s| w.reward(s)).collect::<Vec<_>>(), vec![6.0, 2.0, 6.0]);
        // the cell is clear now: clearing it again does nothing
        w.step(&[(Act::STAY, N), (CLEAR, N), (Act::STAY, N)]);
        assert_eq!(w.remaining(), 1);
        assert_eq!(w.reward(1), 0.0);
    }

    #[test]
    fn an_unrewarded_remover_pays_the_cost_and_gets_only_the_others_drifts() {
        // The default.
        let p = SnowdriftParams::default();
        assert!(!p.remover_rewarded);
        let mut w = world(3, p.clone());
        w.place(
            &[Cell::new(2, 2), Cell::new(6, 6), Cell::new(0, 0)],
            &[Cell::new(2, 2), Cell::new(2, 2), Cell::new(6, 6)],
        );
        w.step(&[(CLEAR, N), (Act::STAY, N), (Act::STAY, N)]);
        let r: Vec<f32> = (0..3).map(|s| w.reward(s)).collect();
        assert_eq!(r, vec![-4.0, 6.0, 6.0], "the remover: −4; the others: +6");
        // two removals at once: each remover gets the other's +6
        let mut w = world(3, p);
        w.place(
            &[Cell::new(2, 2), Cell::new(6, 6), Cell::new(0, 0)],
            &[Cell::new(2, 2), Cell::new(6, 6), Cell::new(4, 4)],
        );
        w.step(&[(CLEAR, N), (CLEAR, N), (Act::STAY, N)]);
        let r: Vec<f32> = (0..3).map(|s| w.reward(s)).collect();
        assert_eq!(r, vec![2.0, 2.0, 12.0]);
    }

    #[test]
    fn simultaneous_clearers_split_the_cost() {
        let mut w = world(3, SnowdriftParams { remover_rewarded: true, ..SnowdriftParams::default() });
        w.place(&[Cell::new(2, 2), Cell::new(6, 6)], &[Cell::new(2, 2), Cell::new(2, 2), Cell::new(6, 6)]);
        w.step(&[(CLEAR, N), (CLEAR, N), (CLEAR, N)]);
        assert_eq!(w.remaining(), 0);
        let r: Vec<f32> = (0..3).map(|s| w.reward(s)).collect();
        // two drifts: +12 each; the pair split 4, the lone clearer pays 4
        assert_eq!(r, vec![10.0, 10.0, 8.0]);
        let ev = w.events();
        assert!(ev.contains(&Event::Cleared { slot: 0, with: 1 }));
        assert!(ev.contains(&Event::Cleared { slot: 2, with: 0 }));
        assert_eq!(w.done(), Some(ALL_CLEARED), "no drift left ends the episode");
    }

    #[test]
    fn moods_follow_the_rules() {
        let p = SnowdriftParams { crowded_above: 1, mood_ticks: 2, ..SnowdriftParams::default() };
        let mut w = world(3, p);
        let drifts = [Cell::new(0, 0), Cell::new(3, 3), Cell::new(5, 5)];
        w.place(&drifts, &[Cell::new(0, 0), Cell::new(7, 0), Cell::new(0, 7)]);
        assert_eq!(w.moods(), &[Emotion::Negative; 3], "3 drifts > 1: crowded");
        w.step(&[(CLEAR, N), (Act::STAY, N), (Act::STAY, N)]);
        assert_eq!(w.moods(), &[Emotion::Negative, Emotion::Positive, Emotion::Positive], "remover negative");
        w.step(&[(Act::STAY, N); 3]);
        assert_eq!(w.moods(), &[Emotion::Negative, Emotion::Positive, Emotion::Positive], "for mood_ticks = 2");
        w.step(&[(Act::STAY, N); 3]);
        assert_eq!(w.moods(), &[Emotion::Negative; 3], "then the baseline: 2 drifts > 1");
        // a second removal leaves 1 drift: after the mood, the baseline is neutral
        w.pos[1] = Cell::new(3, 3);
        w.step(&[(Act::STAY, N), (CLEAR, N), (Act::STAY, N)]);
        assert_eq!(w.moods(), &[Emotion::Positive, Emotion::Negative, Emotion::Positive]);
        w.step(&[(Act::STAY, N); 3]);
        w.step(&[(Act::STAY, N); 3]);
        assert_eq!(w.moods(), &[Emotion::Neutral; 3]);
        assert!(w.real().0.iter().all(|t| t.felt == Emotion::Neutral), "the truth carries the moods");
    }

    #[test]
    fn windows_crop_at_the_edges_and_show_only_what_is_in_view() {
        let p = SnowdriftParams { window: 3, ..SnowdriftParams::default() };
        let mut w = world(3, p);
        let drifts = [Cell::new(0, 0), Cell::new(1, 1), Cell::new(2, 2), Cell::new(7, 7), Cell::new(6, 7)];
        w.place(&drifts, &[Cell::new(0, 0), Cell::new(1, 1), Cell::new(7, 7)]);
        w.shown = vec![Emotion::Negative, Emotion::Positive, Emotion::Negative];
        // In the corner, a 3×3 window is cropped to 2×2: (0,0), (1,1) seen, (2,2) not.
        let v = view(&w, 0);
        assert_eq!(v.window, Some(3));
        assert_eq!(v.drifts, vec![Cell::new(0, 0), Cell::new(1, 1)]);
        assert_eq!(v.others.len(), 1, "only slot 1 is in view");
        assert_eq!(v.others[0].slot, 1);
        assert_eq!(v.others[0].expression, Some(Emotion::Positive));
        assert_eq!(v.others[0].reward, None, "rewards are not shared by default");
        // From (1,1) the window is (0..=2, 0..=2).
        let v = view(&w, 1);
        assert_eq!(v.drifts, vec![Cell::new(0, 0), Cell::new(1, 1), Cell::new(2, 2)]);
        assert_eq!(v.others.iter().map(|o| o.slot).collect::<Vec<_>>(), vec![0]);
        // The opposite corner.
        let v = view(&w, 2);
        assert_eq!(v.drifts, vec![Cell::new(6, 7), Cell::new(7, 7)]);
        assert!(v.others.is_empty());
        // 5×5 from (1,1): x, y in 0..=3.
        let mut w5 = world(3, SnowdriftParams { window: 5, ..SnowdriftParams::default() });
        w5.place(&[Cell::new(3, 3), Cell::new(4, 1)], &[Cell::new(1, 1), Cell::new(3, 0), Cell::new(4, 4)]);
        let v = view(&w5, 0);
        assert_eq!(v.drifts, vec![Cell::new(3, 3)]);
        assert_eq!(v.others.iter().map(|o| o.slot).collect::<Vec<_>>(), vec![1]);
    }

    #[test]
    fn a_window_that_hides_only_the_others_shows_every_drift() {
        let p = SnowdriftParams { window: 3, window_hides_drifts: false, ..SnowdriftParams::default() };
        let mut w = world(3, p);
        w.place(&[Cell::new(0, 0), Cell::new(7, 7)], &[Cell::new(0, 0), Cell::new(1, 1), Cell::new(7, 7)]);
        let v = view(&w, 0);
        assert_eq!(v.drifts, vec![Cell::new(0, 0), Cell::new(7, 7)], "every drift, in view or not");
        assert_eq!(v.others.iter().map(|o| o.slot).collect::<Vec<_>>(), vec![1], "but only the others in view");
    }

    #[test]
    fn shared_positions_and_rewards_reach_beyond_the_window() {
        let p = SnowdriftParams { window: 3, share_positions: true, share_rewards: true, ..SnowdriftParams::default() };
        let mut w = world(2, p);
        w.place(&[Cell::new(7, 7), Cell::new(5, 5)], &[Cell::new(0, 0), Cell::new(7, 7)]);
        w.step(&[(Act::STAY, N), (CLEAR, N)]);
        let v = view(&w, 0);
        assert_eq!(v.others.len(), 1);
        let o = &v.others[0];
        assert_eq!((o.pos, o.expression, o.reward), (Some(Cell::new(7, 7)), None, Some(-4.0)));
    }
}
