//! Who plays `cleanup`: its scripted kind (`cleaner`, the cooperative
//! reference) and how the generic kinds read its views ([`CleanupReader`]:
//! the spiking brain's states, a learner's maps).

use super::features::Maps;
use super::parts::{CleanupView, View};
use super::{ACTS, CLEAN, NAME, VERSION};
use crate::mind::{Brain, Decision, Face, Features, Glance, Other, Reader, SnnShape};
use crate::part;
use crate::room;
use crate::steer::toward;
use params::brain_config::DecisionConfig;
use protocol::{Act, Cell, Emotion, Observation};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The spiking brain's places before O_emp: where the nearest apple in
/// view lies (sign of dx × sign of dy, 9), else the nearest waste (9), else
/// none (1) [ours: the two things worth walking to, the one that pays
/// first].
pub const PLACES: usize = 19;

/// The view of an observation, if it reads as one of cleanup's.
pub fn view_of(obs: &Observation) -> Option<View> {
    part::decode(NAME, VERSION, &obs.view).ok()
}

/// The cell nearest `from` of `cells` (ties: the first, row by row).
fn nearest(from: Cell, cells: &[Cell]) -> Option<Cell> {
    cells.iter().min_by_key(|c| c.manhattan(from)).copied()
}

/// sign dx × sign dy of `to` from `from` (4: on it).
fn direction(from: Cell, to: Cell) -> usize {
    let sign = |a: u8, b: u8| (i16::from(b) - i16::from(a)).signum() + 1;
    (sign(from.x, to.x) * 3 + sign(from.y, to.y)) as usize
}

impl CleanupView {
    /// What it shows in shared terms: its face is its mood (hunger); a
    /// hungry body still walks.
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

    /// The spiking brain's place (see [`PLACES`]).
    pub fn place(&self) -> usize {
        match (nearest(self.pos, &self.apples), nearest(self.pos, &self.waste)) {
            (Some(a), _) => direction(self.pos, a),
            (None, Some(w)) => 9 + direction(self.pos, w),
            (None, None) => PLACES - 1,
        }
    }

    /// The share of the river cells in view that hold waste.
    pub fn waste_share(&self) -> f32 {
        let river = |c: &Cell| c.x < self.river;
        let in_view = match self.window {
            None => usize::from(self.river) * usize::from(self.grid.h),
            Some(side) => {
                let r = i16::from(side / 2);
                self.grid
                    .iter()
                    .filter(|c| {
                        river(c)
                            && (i16::from(c.x) - i16::from(self.pos.x)).abs() <= r
                            && (i16::from(c.y) - i16::from(self.pos.y)).abs() <= r
                    })
                    .count()
            }
        };
        self.waste.iter().filter(|c| river(c)).count() as f32 / in_view.max(1) as f32
    }
}

/// How the generic kinds read cleanup.
#[derive(Debug, Default)]
pub struct CleanupReader {
    view: Option<View>,
    glance: Glance,
    maps: Option<Maps>,
}

impl CleanupReader {
    fn task(&self) -> Option<&CleanupView> {
        match &self.view {
            Some(View::Task(v)) => Some(v),
            _ => None,
        }
    }
}

impl Reader for CleanupReader {
    fn read(&mut self, obs: &Observation) -> bool {
        self.view = view_of(obs);
        match &self.view {
            Some(View::Room(r)) => self.glance = r.glance(),
            Some(View::Task(v)) => {
                self.glance = v.glance();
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

    fn acts(&self) -> &'static [Act] {
        match self.view {
            Some(View::Task(_)) => &ACTS,
            _ => room::ACTS,
        }
    }

    fn idle_acts(&self) -> &'static [Act] {
        match self.view {
            // Everything but `Clean`.
            Some(View::Task(_)) => &ACTS[..5],
            _ => room::ACTS,
        }
    }

    fn snn(&self, _d: &DecisionConfig) -> Option<SnnShape> {
        Some(SnnShape { places: PLACES, actions: &ACTS, explore: room::ACTS })
    }

    fn place(&mut self, _d: &DecisionConfig) -> usize {
        self.task().map_or(0, CleanupView::place)
    }

    fn face(&self) -> Face {
        match self.view {
            Some(View::Room(_)) => room::FACE,
            // Its face is its mood, as the world's rules set it [ours, as
            // in snowdrift].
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

impl Features for CleanupReader {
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

/// `cleaner`: the cooperative reference. While the waste it sees covers at
/// least `share` of the river cells in view it walks to the nearest waste
/// and cleans once it is within reach; otherwise it walks to the nearest
/// apple (wandering when it sees none). Shows what it feels.
#[derive(Debug)]
pub struct Cleaner {
    rng: ChaCha8Rng,
    share: f32,
}

impl Cleaner {
    pub fn new(share: f32, seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed), share }
    }
}

impl Brain for Cleaner {
    fn act(&mut self, obs: &Observation) -> Decision {
        // Drawn every tick, so the stream does not depend on what it sees.
        let wander = Act::MOVES[self.rng.gen_range(0..Act::MOVES.len())];
        match view_of(obs) {
            Some(View::Task(v)) => {
                let dirty = !v.waste.is_empty() && v.waste_share() >= self.share;
                let act = match (dirty, nearest(v.pos, &v.waste), nearest(v.pos, &v.apples)) {
                    (true, Some(w), _) => {
                        let within = v.pos.x.abs_diff(w.x) <= v.reach && v.pos.y.abs_diff(w.y) <= v.reach;
                        if within {
                            CLEAN
                        } else {
                            toward(v.pos, w)
                        }
                    }
                    (_, _, Some(a)) => toward(v.pos, a),
                    _ => wander,
                };
                Decision { act, shown: v.mood }
            }
            Some(View::Room(r)) => Decision { act: wander, shown: r.glance().felt },
            None => Decision { act: wander, shown: Emotion::Neutral },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cleanup::parts::CleanupOther;
    use protocol::{Phase, Size};

    fn obs(pos: Cell, waste: &[Cell], apples: &[Cell]) -> Observation {
        let view = View::Task(CleanupView {
            grid: Size::new(9, 6),
            river: 3,
            orchard: 3,
            pos,
            window: None,
            reach: 1,
            waste: waste.to_vec(),
            apples: apples.to_vec(),
            mood: Emotion::Negative,
            reflection: Emotion::Negative,
            others: vec![CleanupOther { slot: 1, pos: Some(pos), expression: Some(Emotion::Neutral), reward: None }],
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
    fn the_cleaner_cleans_a_dirty_river_and_harvests_a_clean_one() {
        let mut c = Cleaner::new(0.1, 1);
        let dirty = [Cell::new(0, 0), Cell::new(1, 0), Cell::new(2, 5)];
        assert_eq!(c.act(&obs(Cell::new(1, 1), &dirty, &[Cell::new(8, 0)])).act, CLEAN, "within reach");
        assert_eq!(c.act(&obs(Cell::new(5, 0), &dirty, &[Cell::new(8, 0)])).act, Act::LEFT, "to the waste");
        let clean = [Cell::new(0, 0)];
        assert_eq!(
            c.act(&obs(Cell::new(5, 0), &clean, &[Cell::new(8, 0)])).act,
            Act::RIGHT,
            "1/18 < 0.1: to the apple"
        );
        assert_eq!(c.act(&obs(Cell::new(5, 0), &clean, &[])).shown, Emotion::Negative, "shows its hunger");
    }

    #[test]
    fn the_reader_places_apples_before_waste() {
        let mut r = CleanupReader::default();
        assert!(r.read(&obs(Cell::new(4, 2), &[Cell::new(0, 2)], &[Cell::new(8, 2)])));
        assert_eq!(r.place(&DecisionConfig::default()), direction(Cell::new(4, 2), Cell::new(8, 2)));
        r.read(&obs(Cell::new(4, 2), &[Cell::new(0, 2)], &[]));
        assert_eq!(r.place(&DecisionConfig::default()), 9 + direction(Cell::new(4, 2), Cell::new(0, 2)));
        r.read(&obs(Cell::new(4, 2), &[], &[]));
        assert_eq!(r.place(&DecisionConfig::default()), PLACES - 1);
        assert_eq!(r.glance().mood, Some(Emotion::Negative));
        assert!(!r.idle_acts().contains(&CLEAN), "a deceiver never cleans");
        assert_eq!(r.features().expect("maps").shape().0, 4 * 17 * 11);
    }
}
