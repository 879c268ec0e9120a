//! `random`: uniformly random acts among its role's (its world says which:
//! the moves in rescue; every act, `Stay` and `Clear` too, in snowdrift; an
//! observer's voice or an arm's moves in resonance); shows what it feels.

use crate::{Brain, Decision};
use protocol::{Act, Emotion, Observation};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use worlds::mind::Reader;

pub struct RandomBrain {
    reader: Box<dyn Reader>,
    rng: ChaCha8Rng,
}

impl std::fmt::Debug for RandomBrain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("RandomBrain")
    }
}

impl RandomBrain {
    pub fn new(reader: Box<dyn Reader>, seed: u64) -> Self {
        Self { reader, rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl Brain for RandomBrain {
    fn act(&mut self, obs: &Observation) -> Decision {
        if !self.reader.read(obs) {
            return Decision { act: Act::STAY, shown: Emotion::Neutral };
        }
        let acts = self.reader.acts();
        Decision { act: acts[self.rng.gen_range(0..acts.len())], shown: self.reader.glance().felt }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_runs_repeat_and_use_every_move() {
        let o = crate::test_support::wanderer_obs(0, false, Emotion::Neutral);
        let run = |seed| {
            let mut b = RandomBrain::new(worlds::WorldDef::reader(&worlds::rescue::Rescue, "wanderer"), seed);
            (0..200).map(|_| b.act(&o).act).collect::<Vec<_>>()
        };
        assert_eq!(run(1), run(1));
        assert_ne!(run(1), run(2));
        for m in Act::MOVES {
            assert!(run(1).contains(&m));
        }
    }
}
