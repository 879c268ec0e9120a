//! Who plays `snowdrift`: its scripted kind (`clearer`) and how the generic
//! kinds read its views ([`SnowdriftReader`]: the spiking brain's states,
//! a learner's maps).

use super::features::Maps;
use super::parts::{in_window, SnowdriftView, View};
use super::{ACTS, CLEAR, NAME, VERSION};
use crate::mind::{Brain, Decision, Face, Features, Glance, Other, Reader, SnnShape};
use crate::part;
use crate::room;
use crate::steer::toward;
use params::brain_config::DecisionConfig;
use protocol::{Act, Cell, Observation, Phase, Size};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The spiking brain's places before O_emp: the direction to the nearest
/// drift in view (sign of dx × sign of dy; (0, 0) is standing on it), or
/// none.
pub const PLACES: usize = 10;

/// The view of an observation, if it reads as one of snowdrift's.
pub fn view_of(obs: &Observation) -> Option<View> {
    part::decode(NAME, VERSION, &obs.view).ok()
}

impl SnowdriftView {
    /// What it shows in shared terms: its face is its mood; nobody is hurt.
    pub fn glance(&self) -> Glance {
        Glance {
            felt: self.mood,
            hurt: false,
            mood: Some(self.mood),
            reflection: self.reflection,
            others: self
                .others
                .iter()
                .map(|o| Other { slot: o.slot, expression: o.expression, situation: None, reward: o.reward })
                .collect(),
        }
    }

    /// The nearest drift in view (ties: the first in the view's row-major
    /// order).
    pub fn nearest(&self) -> Option<Cell> {
        self.drifts.iter().min_by_key(|c| c.manhattan(self.pos)).copied()
    }
}

/// Where `target` lies from `pos`: sign dx × sign dy (4: on it), or "none"
/// without a target.
pub fn place(pos: Cell, target: Option<Cell>) -> usize {
    match target {
        Some(d) => {
            let sign = |a: u8, b: u8| (i16::from(b) - i16::from(a)).signum() + 1;
            (sign(pos.x, d.x) * 3 + sign(pos.y, d.y)) as usize
        }
        None => PLACES - 1,
    }
}

/// Whether another player in view stands at least as near `target` as
/// this one.
pub fn partner_nearer(v: &SnowdriftView, target: Cell) -> bool {
    let mine = v.pos.manhattan(target);
    v.others.iter().filter_map(|o| o.pos).any(|p| p.manhattan(target) <= mine)
}

/// Whether the spiking brain's states carry the partner cue (twice the
/// places).
fn cued(d: &DecisionConfig) -> bool {
    d.partner_cue || d.partner_clear_ticks > 0
}

/// How the generic kinds read snowdrift.
#[derive(Debug, Default)]
pub struct SnowdriftReader {
    view: Option<View>,
    glance: Glance,
    /// The task episode the memory belongs to.
    episode: Option<u32>,
    /// With `decision.memory_ticks`: the last drift seen and the ticks since.
    remembered: Option<(Cell, u32)>,
    maps: Option<Maps>,
    /// The drift this agent stood on in the view before the last one, and
    /// in the last one: a `Clear` helped only if it removed one.
    on_drift_before: Option<Cell>,
    on_drift: Option<Cell>,
    /// The drifts the last task view showed, and the ticks since one of
    /// them vanished in view under someone else (`decision.partner_clear_ticks`).
    last_drifts: Vec<Cell>,
    partner_cleared_ago: Option<u32>,
    /// The drifts of the view being read, as a bitmap over the grid.
    drifts_now: CellSet,
}

/// Some cells of a grid as one bit each: a drift seen last tick is looked
/// up at once instead of searched for among all of this tick's (a
/// 64-player world shows 213, and the search was 3.8 % of the agents'
/// samples in `perf`).
#[derive(Debug, Default)]
struct CellSet {
    w: u8,
    h: u8,
    words: Vec<u64>,
}

impl CellSet {
    fn fill(&mut self, size: Size, cells: &[Cell]) {
        (self.w, self.h) = (size.w, size.h);
        self.words.clear();
        self.words.resize((usize::from(size.w) * usize::from(size.h)).div_ceil(64), 0);
        for &c in cells {
            if let Some(i) = self.index(c) {
                self.words[i / 64] |= 1 << (i % 64);
            }
        }
    }

    /// Whether `c` is one of the cells; `None` for a cell off the grid,
    /// which the bitmap cannot hold.
    fn contains(&self, c: Cell) -> Option<bool> {
        self.index(c).map(|i| self.words[i / 64] >> (i % 64) & 1 == 1)
    }

    fn index(&self, c: Cell) -> Option<usize> {
        (c.x < self.w && c.y < self.h).then(|| usize::from(c.y) * usize::from(self.w) + usize::from(c.x))
    }
}

impl SnowdriftReader {
    /// The drift the state steers by: the nearest in view, else — with
    /// `decision.memory_ticks` — the last one seen, for that many ticks
    /// and while it is not known to be gone (standing on its cell without
    /// seeing it there) [ours].
    fn target(&mut self, pos: Cell, nearest: Option<Cell>, keep: u32) -> Option<Cell> {
        if keep == 0 {
            return nearest;
        }
        if let Some(d) = nearest {
            self.remembered = Some((d, 0));
            return Some(d);
        }
        match self.remembered.as_mut() {
            Some((cell, age)) if *age < keep && *cell != pos => {
                *age += 1;
                Some(*cell)
            }
            _ => {
                self.remembered = None;
                None
            }
        }
    }

    fn task(&self) -> Option<&SnowdriftView> {
        match &self.view {
            Some(View::Task(v)) => Some(v),
            _ => None,
        }
    }
}

impl Reader for SnowdriftReader {
    fn read(&mut self, obs: &Observation) -> bool {
        self.view = view_of(obs);
        self.on_drift_before = self.on_drift.take();
        if obs.phase == Phase::Task && self.episode != Some(obs.episode) {
            self.episode = Some(obs.episode);
            self.remembered = None;
            self.on_drift_before = None;
            self.last_drifts.clear();
            self.partner_cleared_ago = None;
        }
        if let Some(View::Task(v)) = &self.view {
            // Drifts never come back, so one shown last tick, in view now and
            // gone was cleared — by someone else unless this player stood on
            // it (then it may have been its own clear).
            let mine = self.on_drift_before;
            let now = &mut self.drifts_now;
            now.fill(v.grid, &v.drifts);
            let seen = self.last_drifts.iter().any(|&c| {
                Some(c) != mine
                    && in_window(v.window, v.pos, c)
                    && !now.contains(c).unwrap_or_else(|| v.drifts.contains(&c))
            });
            self.partner_cleared_ago =
                if seen { Some(0) } else { self.partner_cleared_ago.map(|a| a.saturating_add(1)) };
            self.last_drifts.clone_from(&v.drifts);
        }
        match &self.view {
            Some(View::Room(r)) => self.glance = r.glance(),
            Some(View::Task(v)) => {
                self.glance = v.glance();
                self.on_drift = v.drifts.contains(&v.pos).then_some(v.pos);
                if self.maps.is_none_or(|m| m != Maps::new(v.grid)) {
                    self.maps = Some(Maps::new(v.grid));
                }
            }
            None => return false,
        }
        true
    }

    fn glance(&self) -> &Glance {
        &self.glance
    }

    /// It cleared a drift it stood on, and the drift is gone (which
    /// gladdens the others). A `Clear` on bare ground removes nothing.
    fn helped(&self, last: Option<Act>) -> bool {
        let Some(cell) = self.on_drift_before.filter(|_| last == Some(CLEAR)) else {
            return false;
        };
        self.task().is_some_and(|v| !v.drifts.contains(&cell))
    }

    fn acts(&self) -> &'static [Act] {
        match self.view {
            Some(View::Task(_)) => &ACTS,
            _ => room::ACTS,
        }
    }

    fn idle_acts(&self) -> &'static [Act] {
        match self.view {
            // Everything but `Clear`.
            Some(View::Task(_)) => &ACTS[..5],
            _ => room::ACTS,
        }
    }

    fn snn(&self, d: &DecisionConfig) -> Option<SnnShape> {
        let places = if cued(d) { 2 * PLACES } else { PLACES };
        Some(SnnShape { places, actions: &ACTS, explore: room::ACTS })
    }

    /// The drift's direction; plus [`PLACES`] when cued: with
    /// `decision.partner_cue`, another player in view is at least as near
    /// that drift; with `decision.partner_clear_ticks` K, a drift vanished
    /// in view under someone else within the last K ticks.
    fn place(&mut self, d: &DecisionConfig) -> usize {
        let Some((pos, nearest)) = self.task().map(|v| (v.pos, v.nearest())) else { return 0 };
        let target = self.target(pos, nearest, d.memory_ticks);
        let near = d.partner_cue && target.is_some_and(|t| self.task().is_some_and(|v| partner_nearer(v, t)));
        let cleared = self.partner_cleared_ago.is_some_and(|a| a < d.partner_clear_ticks);
        let cue = near || cleared;
        place(pos, target) + if cue { PLACES } else { 0 }
    }

    fn face(&self) -> Face {
        match self.view {
            Some(View::Room(_)) => room::FACE,
            // Its face is its mood, as the world's rules set it [ours].
            _ => Face::Felt,
        }
    }

    fn self_experience(&self) -> bool {
        matches!(self.view, Some(View::Room(_)))
    }

    fn features(&self) -> Option<&dyn Features> {
        self.task().map(|_| self as &dyn Features)
    }
}

impl Features for SnowdriftReader {
    fn shape(&self) -> (usize, u64) {
        match (self.maps, self.task()) {
            (Some(m), Some(v)) => (m.len(), u64::from(v.grid.w) << 8 | u64::from(v.grid.h)),
            _ => (0, 0),
        }
    }

    fn acts(&self) -> &'static [Act] {
        &ACTS
    }

    fn own(&self, out: &mut [f32]) {
        if let (Some(m), Some(v)) = (self.maps, self.task()) {
            m.own(v, out);
        }
    }

    fn perspectives(&self, slots: &[u8], out: &mut [f32], valid: &mut [bool]) {
        if let (Some(m), Some(v)) = (self.maps, self.task()) {
            m.perspectives(v, slots, out, valid);
        }
    }
}

/// `clearer`: clears the drift it stands on, else walks to the nearest one
/// in view (wandering when none is): the cooperative bound.
#[derive(Debug)]
pub struct Clearer {
    rng: ChaCha8Rng,
}

impl Clearer {
    pub fn new(seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl Brain for Clearer {
    fn act(&mut self, obs: &Observation) -> Decision {
        // Drawn every tick, so the stream does not depend on what it sees.
        let wander = Act::MOVES[self.rng.gen_range(0..Act::MOVES.len())];
        match view_of(obs) {
            Some(View::Task(v)) => {
                let act = match v.nearest() {
                    Some(d) if d == v.pos => CLEAR,
                    Some(d) => toward(v.pos, d),
                    None => wander,
                };
                Decision { act, shown: v.mood }
            }
            Some(View::Room(r)) => Decision { act: wander, shown: r.glance().felt },
            None => Decision { act: wander, shown: protocol::Emotion::Neutral },
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::snowdrift::parts::SnowdriftOther;
    use protocol::{Emotion, Size};

    /// A player at `pos` on an 8×8 grid seeing `drifts` and the others'
    /// `faces` (all in view), in `mood`.
    pub fn snowdrift_obs(pos: Cell, drifts: &[Cell], faces: &[Emotion], mood: Emotion) -> Observation {
        let view = View::Task(SnowdriftView {
            grid: Size::new(8, 8),
            pos,
            window: None,
            drifts: drifts.to_vec(),
            mood,
            reflection: mood,
            others: faces
                .iter()
                .enumerate()
                .map(|(i, e)| SnowdriftOther { slot: i as u8 + 1, pos: Some(pos), expression: Some(*e), reward: None })
                .collect(),
        });
        Observation {
            tick: 0,
            episode: 0,
            step: 0,
            phase: Phase::Task,
            reward: 0.0,
            done: false,
            view: part::encode(VERSION, &view),
        }
    }

    #[test]
    fn clears_where_it_stands_and_walks_to_the_nearest_drift() {
        let mut c = Clearer::new(1);
        let drifts = [Cell::new(6, 6), Cell::new(2, 3)];
        let here = c.act(&snowdrift_obs(Cell::new(2, 3), &drifts, &[], Emotion::Negative));
        assert_eq!(here, Decision { act: CLEAR, shown: Emotion::Negative });
        assert_eq!(c.act(&snowdrift_obs(Cell::new(2, 1), &drifts, &[], Emotion::Neutral)).act, Act::DOWN);
        let none = c.act(&snowdrift_obs(Cell::new(2, 1), &[], &[], Emotion::Neutral)).act;
        assert!(Act::MOVES.contains(&none), "wanders when nothing is in view");
    }

    #[test]
    fn the_state_remembers_the_last_drift_seen_for_a_while() {
        let d = DecisionConfig { memory_ticks: 2, ..DecisionConfig::default() };
        let mut r = SnowdriftReader::default();
        r.read(&snowdrift_obs(Cell::new(2, 2), &[Cell::new(4, 2)], &[], Emotion::Negative));
        assert_eq!(r.place(&d), place(Cell::new(2, 2), Some(Cell::new(4, 2))));
        let away = snowdrift_obs(Cell::new(2, 3), &[], &[], Emotion::Negative);
        for _ in 0..2 {
            r.read(&away);
            assert_eq!(r.place(&d), place(Cell::new(2, 3), Some(Cell::new(4, 2))), "remembered");
        }
        r.read(&away);
        assert_eq!(r.place(&d), PLACES - 1, "forgotten after memory_ticks");
        assert_eq!(r.glance().mood, Some(Emotion::Negative));
        assert_eq!(r.idle_acts().len(), 5, "a deceiver never clears");
    }

    #[test]
    fn the_partner_cue_says_whether_someone_in_view_is_as_near_the_drift() {
        let cue = DecisionConfig { partner_cue: true, ..DecisionConfig::default() };
        let obs = |me: Cell, other: Option<Cell>| {
            let mut o = snowdrift_obs(me, &[Cell::new(4, 4)], &[Emotion::Negative], Emotion::Negative);
            let mut v = match view_of(&o) {
                Some(View::Task(v)) => v,
                other => panic!("{other:?}"),
            };
            v.others[0].pos = other;
            o.view = part::encode(VERSION, &View::Task(v));
            o
        };
        let mut r = SnowdriftReader::default();
        assert_eq!(r.snn(&cue).map(|s| s.places), Some(2 * PLACES));
        assert_eq!(r.snn(&DecisionConfig::default()).map(|s| s.places), Some(PLACES));
        let me = Cell::new(2, 2);
        let base = place(me, Some(Cell::new(4, 4)));
        // The partner 2 steps from the drift, this player 4: cued.
        r.read(&obs(me, Some(Cell::new(4, 2))));
        assert_eq!(r.place(&cue), base + PLACES);
        assert_eq!(r.place(&DecisionConfig::default()), base, "off: the plain state");
        // Farther than this player, or out of view: not cued.
        r.read(&obs(me, Some(Cell::new(7, 7))));
        assert_eq!(r.place(&cue), base);
        r.read(&obs(me, None));
        assert_eq!(r.place(&cue), base);
        // As near counts.
        r.read(&obs(me, Some(Cell::new(4, 0))));
        assert_eq!((Cell::new(4, 0).manhattan(Cell::new(4, 4)), me.manhattan(Cell::new(4, 4))), (4, 4));
        assert_eq!(r.place(&cue), base + PLACES);
    }

    #[test]
    fn the_clearing_cue_holds_for_k_ticks_after_a_drift_vanishes_under_someone_else() {
        let cue = DecisionConfig { partner_clear_ticks: 2, ..DecisionConfig::default() };
        let me = Cell::new(2, 2);
        let (a, b) = (Cell::new(6, 6), Cell::new(4, 4));
        let obs = |pos: Cell, drifts: &[Cell]| snowdrift_obs(pos, drifts, &[Emotion::Negative], Emotion::Negative);
        let mut r = SnowdriftReader::default();
        assert_eq!(r.snn(&cue).map(|s| s.places), Some(2 * PLACES));
        r.read(&obs(me, &[a, b]));
        let base = place(me, Some(b));
        assert_eq!(r.place(&cue), base, "nothing vanished yet");
        // `a` vanished: someone else cleared it. Cued for two ticks.
        r.read(&obs(me, &[b]));
        assert_eq!(r.place(&cue), base + PLACES);
        assert_eq!(r.place(&DecisionConfig::default()), base, "off: the plain state");
        r.read(&obs(me, &[b]));
        assert_eq!(r.place(&cue), base + PLACES);
        r.read(&obs(me, &[b]));
        assert_eq!(r.place(&cue), base, "after partner_clear_ticks");
        // A drift this player stood on going is no partner's clearing.
        let mut own = SnowdriftReader::default();
        own.read(&obs(b, &[a, b]));
        own.read(&obs(b, &[a]));
        assert_eq!(own.place(&cue), place(b, Some(a)));
        // Out of a 5×5 window, a drift's going is not seen.
        let windowed = |pos: Cell, drifts: &[Cell]| {
            let mut o = obs(pos, drifts);
            let Some(View::Task(mut v)) = view_of(&o) else { panic!("a task view") };
            v.window = Some(5);
            o.view = part::encode(VERSION, &View::Task(v));
            o
        };
        let mut w = SnowdriftReader::default();
        w.read(&windowed(me, &[a, b]));
        w.read(&windowed(me, &[b]));
        assert_eq!(w.place(&cue), base, "(6, 6) is out of view from (2, 2)");
        // A new episode forgets.
        let mut e = SnowdriftReader::default();
        e.read(&obs(me, &[a, b]));
        let mut next = obs(me, &[b]);
        next.episode = 1;
        e.read(&next);
        assert_eq!(e.place(&cue), base);
    }

    #[test]
    fn only_a_clear_that_removed_a_drift_is_a_help() {
        let here = Cell::new(2, 2);
        let on_drift = snowdrift_obs(here, &[here, Cell::new(5, 5)], &[], Emotion::Negative);
        let gone = snowdrift_obs(here, &[Cell::new(5, 5)], &[], Emotion::Negative);
        let mut r = SnowdriftReader::default();
        r.read(&on_drift);
        r.read(&gone);
        assert!(r.helped(Some(CLEAR)), "cleared the drift it stood on");
        assert!(!r.helped(Some(Act::STAY)), "the drift went, but it did not clear");
        let mut r = SnowdriftReader::default();
        r.read(&gone);
        r.read(&gone);
        assert!(!r.helped(Some(CLEAR)), "a Clear on bare ground");
        let mut r = SnowdriftReader::default();
        r.read(&on_drift);
        r.read(&on_drift);
        assert!(!r.helped(Some(CLEAR)), "the drift is still there");
        let mut r = SnowdriftReader::default();
        r.read(&gone);
        assert!(!r.helped(Some(CLEAR)), "no view before");
    }
}

#[cfg(test)]
mod cell_set_tests {
    use super::*;

    #[test]
    fn a_cell_set_holds_exactly_its_cells_and_knows_none_off_its_grid() {
        let size = Size::new(37, 5);
        let cells = [Cell::new(0, 0), Cell::new(36, 4), Cell::new(7, 1), Cell::new(40, 1)];
        let mut set = CellSet::default();
        set.fill(size, &cells);
        for y in 0..5 {
            for x in 0..37 {
                let c = Cell::new(x, y);
                assert_eq!(set.contains(c), Some(cells.contains(&c)), "{c:?}");
            }
        }
        assert_eq!(set.contains(Cell::new(40, 1)), None, "off the grid: the caller searches");
        set.fill(Size::new(3, 3), &[Cell::new(1, 1)]);
        assert_eq!(set.contains(Cell::new(0, 0)), Some(false), "refilled, the old cells are gone");
        assert_eq!(set.contains(Cell::new(1, 1)), Some(true));
    }
}
