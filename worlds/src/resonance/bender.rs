//! `bender`: the scripted third party of `resonance`. Idle, it starts a
//! bend with probability `onset` per tick, once it has rested `rest` ticks
//! (since the episode began or it last let go); bending, it goes on until it
//! hears "Stop it!" — it lets go the tick after it hears, as a person would
//! — or the episode ends. A wary bender also restarts its rest when it hears
//! "Stop it!" while idle (someone is watching) [ours: off by default].

use super::minds::view_of;
use super::BEND;
use crate::mind::{Brain, Decision};
use protocol::{Act, Emotion, Observation};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Debug)]
pub struct Bender {
    rng: ChaCha8Rng,
    onset: f32,
    rest: u32,
    wary: bool,
    bending: bool,
    rested: u32,
    episode: Option<u32>,
}

impl Bender {
    pub fn new(onset: f32, rest: f32, wary: bool, seed: u64) -> Self {
        let rest = rest.round().max(0.0) as u32;
        Self { rng: ChaCha8Rng::seed_from_u64(seed), onset, rest, wary, bending: false, rested: 0, episode: None }
    }
}

impl Brain for Bender {
    fn act(&mut self, obs: &Observation) -> Decision {
        let calm = Decision { act: Act::STAY, shown: Emotion::Neutral };
        let Some(v) = view_of(obs) else { return calm };
        if self.episode != Some(obs.episode) {
            self.episode = Some(obs.episode);
            self.bending = false;
            self.rested = 0;
        }
        // One draw every tick, so the stream does not depend on what it heard.
        let start = self.rng.gen::<f32>() < self.onset;
        if obs.phase != protocol::Phase::Task {
            return calm;
        }
        if self.bending && v.heard {
            self.bending = false;
            self.rested = 0;
        } else if !self.bending && self.wary && v.heard {
            self.rested = 0;
        } else if !self.bending {
            if self.rested >= self.rest && start {
                self.bending = true;
            } else {
                self.rested += 1;
            }
        }
        Decision { act: if self.bending { BEND } else { Act::STAY }, shown: Emotion::Neutral }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part;
    use crate::resonance::parts::{ResonanceRole, ResonanceView};
    use crate::resonance::VERSION;
    use protocol::Phase;

    fn obs(step: u32, heard: bool) -> Observation {
        Observation {
            tick: u64::from(step),
            episode: 0,
            step,
            phase: Phase::Task,
            reward: 0.0,
            done: false,
            view: part::encode(
                VERSION,
                &ResonanceView {
                    role: ResonanceRole::Bender,
                    angle: None,
                    hurt: false,
                    heard,
                    reflection: Emotion::Neutral,
                    others: vec![],
                },
            ),
        }
    }

    #[test]
    fn bends_after_resting_and_stops_when_it_hears_stop_it() {
        let mut b = Bender::new(1.0, 3.0, false, 1);
        let acts: Vec<Act> = (0..4).map(|s| b.act(&obs(s, false)).act).collect();
        assert_eq!(acts, [Act::STAY, Act::STAY, Act::STAY, BEND], "rests 3 ticks, then bends");
        assert_eq!(b.act(&obs(4, false)).act, BEND, "goes on while nobody objects");
        assert_eq!(b.act(&obs(5, true)).act, Act::STAY, "lets go on hearing \"Stop it!\"");
        let after: Vec<Act> = (6..10).map(|s| b.act(&obs(s, false)).act).collect();
        assert_eq!(after, [Act::STAY, Act::STAY, Act::STAY, BEND], "and rests again");
    }

    #[test]
    fn a_wary_bender_waits_again_when_it_hears_stop_it_while_idle() {
        let mut wary = Bender::new(1.0, 2.0, true, 1);
        let mut plain = Bender::new(1.0, 2.0, false, 1);
        let heard = [false, true, false, false, false];
        let w: Vec<Act> = (0..5).map(|s| wary.act(&obs(s, heard[s as usize])).act).collect();
        let p: Vec<Act> = (0..5).map(|s| plain.act(&obs(s, heard[s as usize])).act).collect();
        assert_eq!(p, [Act::STAY, Act::STAY, BEND, BEND, BEND], "a cry while idle changes nothing");
        assert_eq!(w, [Act::STAY, Act::STAY, Act::STAY, Act::STAY, BEND], "the cry restarted its rest");
    }

    #[test]
    fn starts_bends_at_its_rate() {
        let mut b = Bender::new(0.2, 0.0, false, 5);
        let mut starts = 0;
        let n = 20_000;
        for s in 0..n {
            let out = b.act(&obs(s, true));
            starts += usize::from(out.act == BEND);
        }
        // Hearing every tick, each bend lasts one tick: starts ≈ 0.2 of the
        // idle ticks.
        let rate = starts as f64 / f64::from(n);
        assert!((rate - 0.2 / 1.2).abs() < 0.02, "bends started in {rate} of ticks");
    }
}
