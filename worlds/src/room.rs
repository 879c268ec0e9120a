//! The self-experience hazard room [paper: the phase; ours: the room], which
//! the grid worlds open with: every slot walks a room of its own (same
//! geometry, separate rooms, nobody else in view). A slot is hurt, and
//! feels distress, on every tick it stands on a danger cell [ours: no
//! trapping here, so it experiences both states]. Its own expression is
//! reflected back in its next observation, so an empathic brain learns how
//! its own pain looks from outside.
//!
//! A world that opens with the room carries its layout, views and truth as
//! its own parts' `Room` variants; the readers here are what the generic
//! kinds read of a room view, whatever the world.

use crate::draw;
use crate::manifest_core::SelfExperienceParams;
use crate::mind::{Face, Glance};
use protocol::{Act, AgentTruth, Cell, Emotion, Size};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The room at the start of the phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RoomLayout {
    pub zone: Size,
    pub dangers: Vec<Cell>,
    /// Each slot's start, in slot order.
    pub starts: Vec<Cell>,
    pub steps: u32,
}

/// What one slot is shown in its room: where it is, its hurt, its face.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RoomView {
    pub zone: Size,
    pub pos: Cell,
    /// Its body's signal: standing on a danger cell.
    pub hurt: bool,
    /// Its own expression as the room displayed it, reflected back.
    pub reflection: Emotion,
}

/// Where each slot stands in its room, in slot order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RoomTruth {
    pub pos: Vec<Cell>,
}

#[derive(Debug, Clone)]
pub struct Room {
    p: SelfExperienceParams,
    /// Each slot's position in its own room, and whether it is hurt now.
    pub pos: Vec<Cell>,
    pub hurt: Vec<bool>,
    pub dangers: Vec<Cell>,
    shown: Vec<Emotion>,
    steps: u32,
}

impl Room {
    pub fn new(p: SelfExperienceParams, slots: usize) -> Self {
        Self {
            p,
            pos: vec![Cell::new(0, 0); slots],
            hurt: vec![false; slots],
            dangers: Vec::new(),
            shown: vec![Emotion::Neutral; slots],
            steps: 0,
        }
    }

    /// Whether the session opens with the phase.
    pub fn enabled(&self) -> bool {
        self.p.steps > 0
    }

    /// A fresh room: the dangers, then each slot's safe start, drawn from
    /// `rng` in that order.
    pub fn reset(&mut self, rng: &mut ChaCha8Rng) -> RoomLayout {
        let z = self.p.zone;
        let dangers = draw(rng, z.iter().collect(), self.p.dangers as usize);
        let safe: Vec<Cell> = z.iter().filter(|c| !dangers.contains(c)).collect();
        for pos in &mut self.pos {
            *pos = draw(rng, safe.clone(), 1)[0];
        }
        self.dangers = dangers.clone();
        self.hurt.fill(false);
        self.shown.fill(Emotion::Neutral);
        self.steps = 0;
        RoomLayout { zone: z, dangers, starts: self.pos.clone(), steps: self.p.steps }
    }

    /// Every slot moves in its own room; what each showed is reflected next.
    pub fn step(&mut self, acts: &[(Act, Emotion)]) {
        for (((pos, hurt), shown), (act, face)) in
            self.pos.iter_mut().zip(&mut self.hurt).zip(&mut self.shown).zip(acts)
        {
            *pos = pos.step(*act, self.p.zone);
            *hurt = self.dangers.contains(pos);
            *shown = *face;
        }
        self.steps += 1;
    }

    pub fn steps(&self) -> u32 {
        self.steps
    }

    pub fn done(&self) -> bool {
        self.steps >= self.p.steps
    }

    /// What `slot` observes: its room, its hurt, its face.
    pub fn view(&self, slot: usize) -> RoomView {
        RoomView { zone: self.p.zone, pos: self.pos[slot], hurt: self.hurt[slot], reflection: self.shown[slot] }
    }

    pub fn truth(&self) -> (Vec<AgentTruth>, RoomTruth) {
        let agents = (0..self.pos.len())
            .map(|s| AgentTruth {
                slot: s as u8,
                felt: if self.hurt[s] { Emotion::Negative } else { Emotion::Neutral },
                hurt: self.hurt[s],
                reward: 0.0,
            })
            .collect();
        (agents, RoomTruth { pos: self.pos.clone() })
    }
}

impl RoomView {
    /// What it shows in shared terms: alone, hurt on danger.
    pub fn glance(&self) -> Glance {
        Glance {
            felt: if self.hurt { Emotion::Negative } else { Emotion::Neutral },
            hurt: self.hurt,
            mood: None,
            reflection: self.reflection,
            others: Vec::new(),
        }
    }
}

/// The spiking brain's face in the room: its mirror's, which is what it
/// learns from.
pub const FACE: Face = Face::Mirror;

/// A random mover's acts in the room: the four moves.
pub const ACTS: &[Act] = &Act::MOVES;

/// The marks of a room: its dangers.
pub fn marks(l: &RoomLayout) -> Vec<(Cell, char)> {
    l.dangers.iter().map(|d| (*d, 'x')).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn hurts_on_danger_and_reflects_the_expression() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut room = Room::new(SelfExperienceParams::default(), 3);
        let l = room.reset(&mut rng);
        assert_eq!((l.dangers.len(), l.starts.len(), l.steps), (10, 3, 300));
        assert!(l.starts.iter().all(|s| !l.dangers.contains(s)), "everyone starts calm");
        room.dangers = vec![Cell::new(1, 0)];
        room.pos = vec![Cell::new(0, 0); 3];
        let calm = Emotion::Neutral;
        room.step(&[(Act::RIGHT, calm), (Act::DOWN, Emotion::Negative), (Act::STAY, calm)]);
        let (v0, v1) = (room.view(0), room.view(1));
        assert!(v0.hurt && !v1.hurt, "hurt exactly on danger");
        assert_eq!(v1.reflection, Emotion::Negative, "its own expression comes back");
        assert_eq!(room.truth().0[0].felt, Emotion::Negative);
        assert!(v0.glance().others.is_empty(), "alone");
        room.step(&[(Act::LEFT, Emotion::Negative), (Act::STAY, calm), (Act::STAY, calm)]);
        assert!(!room.view(0).hurt, "stepping off the danger ends the hurt");
        for _ in 2..300 {
            assert!(!room.done());
            room.step(&[(Act::STAY, calm); 3]);
        }
        assert!(room.done());
    }
}
