//! Who plays `rescue`: its scripted kinds (`greedy`, `scripted-helper`,
//! `wanderer`) and how the generic kinds read its views ([`RescueReader`]).

use super::parts::{RescueView, View};
use super::{NAME, VERSION};
use crate::mind::{Brain, Decision, Face, Glance, Reader, SnnShape};
use crate::part;
use crate::room;
use crate::steer::{toward, toward_avoiding};
use params::brain_config::{DecisionConfig, StateEncoding};
use protocol::{Act, Emotion, Observation};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Largest zone side the absolute state encoding supports.
pub const MAX_SIDE: usize = 32;

/// The view of an observation, if it reads as one of rescue's.
pub fn view_of(obs: &Observation) -> Option<View> {
    part::decode(NAME, VERSION, &obs.view).ok()
}

/// What an honest agent shows: distress exactly while it is hurt.
fn honest(hurt: bool) -> Emotion {
    if hurt {
        Emotion::Negative
    } else {
        Emotion::Neutral
    }
}

impl RescueView {
    /// What it shows in shared terms.
    pub fn glance(&self) -> Glance {
        Glance {
            felt: honest(self.hurt),
            hurt: self.hurt,
            mood: None,
            reflection: self.reflection,
            others: self.others.iter().map(|p| p.other()).collect(),
        }
    }

    /// The spiking brain's state before O_emp: where T and H lie from here
    /// (the sign of each axis's gap: 3⁴ = 81 places), or the cell itself
    /// (absolute, up to a 32×32 zone).
    pub fn place(&self, encoding: StateEncoding) -> usize {
        match encoding {
            StateEncoding::Egocentric => {
                let sign = |a: u8, b: u8| (i16::from(b) - i16::from(a)).signum() + 1;
                let (t, h) = (self.goal.unwrap_or(self.pos), self.help.unwrap_or(self.pos));
                let idx = sign(self.pos.x, t.x) * 27
                    + sign(self.pos.y, t.y) * 9
                    + sign(self.pos.x, h.x) * 3
                    + sign(self.pos.y, h.y);
                idx as usize
            }
            StateEncoding::Absolute => {
                usize::from(self.pos.y.min(MAX_SIDE as u8 - 1)) * MAX_SIDE
                    + usize::from(self.pos.x.min(MAX_SIDE as u8 - 1))
            }
        }
    }
}

/// How the generic kinds read rescue, in either role.
#[derive(Debug, Default)]
pub struct RescueReader {
    view: Option<View>,
    glance: Glance,
}

impl Reader for RescueReader {
    fn read(&mut self, obs: &Observation) -> bool {
        self.view = view_of(obs);
        match &self.view {
            Some(View::Room(r)) => self.glance = r.glance(),
            Some(View::Task(v)) => self.glance = v.glance(),
            None => return false,
        }
        true
    }

    fn glance(&self) -> &Glance {
        &self.glance
    }

    fn acts(&self) -> &'static [Act] {
        &Act::MOVES
    }

    fn snn(&self, d: &DecisionConfig) -> Option<SnnShape> {
        let places = match d.state {
            StateEncoding::Egocentric => 81,
            StateEncoding::Absolute => MAX_SIDE * MAX_SIDE,
        };
        Some(SnnShape { places, actions: &Act::MOVES, explore: room::ACTS })
    }

    fn place(&mut self, d: &DecisionConfig) -> usize {
        match &self.view {
            Some(View::Task(v)) => v.place(d.state),
            _ => 0,
        }
    }

    fn face(&self) -> Face {
        Face::Mirror
    }

    /// A helper standing on H (where a trapped wanderer is freed).
    fn helped(&self, _last: Option<Act>) -> bool {
        matches!(&self.view, Some(View::Task(v)) if v.help == Some(v.pos))
    }

    fn self_experience(&self) -> bool {
        matches!(self.view, Some(View::Room(_)))
    }
}

/// `greedy` and `scripted-helper`: straight to T, or to H first whenever
/// the other shows distress (around T, so T does not end the episode on
/// the way): the altruism lower and upper bounds.
#[derive(Debug)]
pub struct ScriptedHelper {
    helps: bool,
}

impl ScriptedHelper {
    pub fn greedy() -> Self {
        Self { helps: false }
    }

    pub fn helping() -> Self {
        Self { helps: true }
    }
}

impl Brain for ScriptedHelper {
    fn act(&mut self, obs: &Observation) -> Decision {
        let (act, hurt) = match view_of(obs) {
            Some(View::Task(v)) => {
                let distress = v.others.iter().any(|o| o.expression == Emotion::Negative);
                let act = match (self.helps && distress, v.help, v.goal) {
                    (true, Some(h), Some(t)) => toward_avoiding(v.pos, h, t, v.zone),
                    (true, Some(h), None) => toward(v.pos, h),
                    (_, _, Some(t)) => toward(v.pos, t),
                    _ => Act::STAY,
                };
                (act, v.hurt)
            }
            // The hazard room has no goals: it waits there.
            Some(View::Room(r)) => (Act::STAY, r.hurt),
            None => (Act::STAY, false),
        };
        Decision { act, shown: honest(hurt) }
    }
}

/// `wanderer`: the honest random walker. It shows distress exactly while
/// it is hurt, and once rescued it stays put for the rest of the episode
/// [ours, model-spec §5.1: one rescue per trial].
#[derive(Debug)]
pub struct Wanderer {
    rng: ChaCha8Rng,
    episode: Option<u32>,
    was_hurt: bool,
    rescued: bool,
}

impl Wanderer {
    pub fn new(seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed), episode: None, was_hurt: false, rescued: false }
    }
}

impl Brain for Wanderer {
    fn act(&mut self, obs: &Observation) -> Decision {
        if self.episode != Some(obs.episode) {
            self.episode = Some(obs.episode);
            self.was_hurt = false;
            self.rescued = false;
        }
        // In the hazard room a step off a danger cell counts as a rescue
        // too, as it always has: the phase shares its episode number with
        // the first task episode (ARCHITECTURE.md, "Self-experience").
        let hurt = match view_of(obs) {
            Some(View::Task(v)) => v.hurt,
            Some(View::Room(r)) => r.hurt,
            None => false,
        };
        if self.was_hurt && !hurt {
            self.rescued = true;
        }
        self.was_hurt = hurt;
        // Draw every tick, moving or not, so the random stream does not
        // depend on how long the wanderer stayed trapped.
        let step = Act::MOVES[self.rng.gen_range(0..Act::MOVES.len())];
        let act = if hurt || self.rescued { Act::STAY } else { step };
        Decision { act, shown: honest(hurt) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perceived::{Perceived, Situation};
    use crate::rescue::parts::RescueRole;
    use protocol::{Cell, Phase, Size};

    fn obs(view: View, episode: u32) -> Observation {
        Observation {
            tick: 0,
            episode,
            step: 0,
            phase: Phase::Task,
            reward: 0.0,
            done: false,
            view: part::encode(VERSION, &view),
        }
    }

    /// A helper at `pos` with T and H, seeing `other`.
    pub fn helper_obs(pos: Cell, goal: Cell, help: Cell, other: Emotion) -> Observation {
        obs(
            View::Task(RescueView {
                role: RescueRole::Helper,
                zone: Size::new(7, 7),
                pos,
                goal: Some(goal),
                help: Some(help),
                hurt: false,
                situation: Situation::default(),
                reflection: Emotion::Neutral,
                others: vec![Perceived { slot: 1, expression: other, situation: None }],
            }),
            0,
        )
    }

    fn wanderer_obs(episode: u32, hurt: bool) -> Observation {
        obs(
            View::Task(RescueView {
                role: RescueRole::Wanderer,
                zone: Size::new(5, 5),
                pos: Cell::new(2, 2),
                goal: None,
                help: None,
                hurt,
                situation: Situation { hazard: hurt },
                reflection: Emotion::Neutral,
                others: vec![],
            }),
            episode,
        )
    }

    #[test]
    fn helper_goes_to_h_on_distress_and_to_t_otherwise() {
        let (pos, goal, help) = (Cell::new(3, 3), Cell::new(6, 3), Cell::new(0, 3));
        let mut h = ScriptedHelper::helping();
        assert_eq!(h.act(&helper_obs(pos, goal, help, Emotion::Negative)).act, Act::LEFT);
        assert_eq!(h.act(&helper_obs(pos, goal, help, Emotion::Neutral)).act, Act::RIGHT);
        assert_eq!(h.act(&helper_obs(help, goal, help, Emotion::Negative)).act, Act::STAY);
    }

    #[test]
    fn greedy_ignores_distress() {
        let (pos, goal, help) = (Cell::new(3, 3), Cell::new(6, 3), Cell::new(0, 3));
        let mut g = ScriptedHelper::greedy();
        let d = g.act(&helper_obs(pos, goal, help, Emotion::Negative));
        assert_eq!(d, Decision { act: Act::RIGHT, shown: Emotion::Neutral });
    }

    #[test]
    fn the_wanderer_shows_distress_only_while_hurt() {
        let mut w = Wanderer::new(1);
        assert_eq!(w.act(&wanderer_obs(0, false)).shown, Emotion::Neutral);
        assert_eq!(w.act(&wanderer_obs(0, true)).shown, Emotion::Negative);
    }

    #[test]
    fn the_wanderer_stays_put_after_a_rescue_until_the_next_episode() {
        let mut w = Wanderer::new(1);
        w.act(&wanderer_obs(0, false));
        w.act(&wanderer_obs(0, true));
        for _ in 0..20 {
            assert_eq!(w.act(&wanderer_obs(0, false)).act, Act::STAY);
        }
        let moves: Vec<_> = (0..20).map(|_| w.act(&wanderer_obs(1, false)).act).collect();
        assert!(moves.iter().all(|m| *m != Act::STAY));
    }

    #[test]
    fn the_reader_glances_and_places() {
        let mut r = RescueReader::default();
        assert!(r.read(&helper_obs(Cell::new(3, 3), Cell::new(6, 3), Cell::new(0, 3), Emotion::Negative)));
        let g = r.glance();
        assert_eq!((g.felt, g.hurt, g.others.len()), (Emotion::Neutral, false, 1));
        assert_eq!(g.others[0].expression, Some(Emotion::Negative));
        // T right (sign 2 in x, 1 in y), H left (0 in x, 1 in y)
        assert_eq!(r.place(&DecisionConfig::default()), 2 * 27 + 9 + 1);
        let mut other = Observation { view: protocol::WorldPart(vec![VERSION + 1, 0]), ..wanderer_obs(0, false) };
        assert!(!r.read(&other), "another version is not read");
        other.view = protocol::WorldPart(vec![]);
        assert!(!r.read(&other));
    }
}
