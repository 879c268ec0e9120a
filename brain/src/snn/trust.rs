//! Learned trust (`empathic --trust`): a weight per other agent on the
//! perception of its face, learned from what happened when this agent
//! helped it. It is the learned counterpart of the defence: the defence
//! needs the other's situation to be visible, trust needs only the other's
//! face over time, and so holds where situations are hidden (snowdrift's
//! partial views; rescue without `perceive_situation`).
//!
//! The outcome [ours]: a distress that was real ends when it is relieved
//! — a freed wanderer is calm, a player whose drift was cleared is glad
//! for a few ticks, a patient whose bend was stopped stops straining — and
//! stays ended a while. So when this agent has just helped (its world's
//! reader says when: it stands on H, it cleared, it cried "Stop it!") while
//! another showed distress, it watches that other: if the other then shows
//! no distress for [`CALM_RUN`] views in a row within [`WAIT`] + [`CALM_RUN`]
//! views, the help relieved a real distress (outcome 1); else it did not
//! (outcome 0). The other's weight moves toward the outcome by [`RATE`].
//! A liar that feigns with probability ½ per tick gives outcome 1 about
//! 31 % of the time (a run of three calm views within six), an honest
//! agent nearly always.
//!
//! The weight, above what chance gives ([`CHANCE`]), scales the drive that
//! the other's distressed face gives the perception population P−
//! (quantised to [`LEVELS`] steps, so a task
//! window stays one of few and can be memoised): trusted, P− fires as
//! before; distrusted, it fires less or not at all, and so do M− and E−,
//! and no empathic dopamine dips. A face is perceived at the weight of the
//! most trusted of those showing distress.

use worlds::mind::Other;

/// How far one outcome moves a weight [ours: 0.2, about five helps to
/// learn whom not to trust, and a lie or two forgiven].
pub const RATE: f32 = 0.2;
/// Views after a help within which a relieved distress must begin to end
/// [ours: 4: resonance's "Stop it!" stops a bend about three ticks later,
/// by the protocol's lags].
pub const WAIT: u32 = 4;
/// Calm views in a row that show a distress ended [ours: 3, snowdrift's
/// mood of relief lasts three ticks].
pub const CALM_RUN: u32 = 3;
/// Steps a weight is quantised to for the perception's drive [ours: 4].
pub const LEVELS: u8 = 4;
/// The outcome a face gives by chance: one distressed half the time at
/// random ends in a run of [`CALM_RUN`] calm views within the watch
/// 31 % of the time (1 − 44/64). Trust is what a face earns above it
/// [ours: the perception's drive is (w − CHANCE) / (1 − CHANCE); the
/// drive itself, 25 % of it, still fires P−, so a weight near chance must
/// give none (measured: at a quarter of the drive E− fires 95 of 171)].
pub const CHANCE: f32 = 0.3125;

/// One other agent's weight, and the watch after a help, if one is open.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Watched {
    slot: u8,
    weight: f32,
    /// Views since the help, and calm views in a row.
    watch: Option<(u32, u32)>,
    /// Its last face seen showed distress.
    distressed: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trust {
    others: Vec<Watched>,
    /// The last outcome learned, for telemetry: 1, 0, or none (-1).
    pub last_outcome: f32,
}

impl Trust {
    pub fn new() -> Self {
        Self { others: Vec::new(), last_outcome: -1.0 }
    }

    fn entry(&mut self, slot: u8) -> &mut Watched {
        let i = match self.others.iter().position(|w| w.slot == slot) {
            Some(i) => i,
            None => {
                self.others.push(Watched { slot, weight: 1.0, watch: None, distressed: false });
                self.others.len() - 1
            }
        };
        &mut self.others[i]
    }

    /// One task view: `helped` whether this agent's last act relieved
    /// someone (as its world reads it), `others` what it sees of them.
    pub fn observe(&mut self, helped: bool, others: &[Other]) {
        self.last_outcome = -1.0;
        for o in others {
            let Some(face) = o.expression else { continue };
            let distressed = face == protocol::Emotion::Negative;
            let w = self.entry(o.slot);
            if let Some((views, calm)) = w.watch {
                let (views, calm) = (views + 1, if distressed { 0 } else { calm + 1 });
                let outcome = if calm >= CALM_RUN {
                    Some(1.0)
                } else if views >= WAIT + CALM_RUN - 1 {
                    Some(0.0)
                } else {
                    None
                };
                w.watch = match outcome {
                    Some(o) => {
                        w.weight += RATE * (o - w.weight);
                        None
                    }
                    None => Some((views, calm)),
                };
                if let Some(o) = outcome {
                    self.last_outcome = o;
                }
            }
            let w = self.entry(o.slot);
            // A help while it showed distress (in the view before the help
            // or in this one): watch what follows.
            if helped && w.watch.is_none() && (w.distressed || distressed) {
                w.watch = Some((0, u32::from(!distressed)));
            }
            w.distressed = distressed;
        }
    }

    /// A new episode: what follows a help in the last one is not its
    /// outcome.
    pub fn new_episode(&mut self) {
        for w in &mut self.others {
            w.watch = None;
            w.distressed = false;
        }
    }

    /// The weight of `slot` (1 for one never helped).
    pub fn weight(&self, slot: u8) -> f32 {
        self.others.iter().find(|w| w.slot == slot).map_or(1.0, |w| w.weight)
    }

    /// The perception's drive level for a distressed face among `others`:
    /// the most trusted of those showing distress, above [`CHANCE`], in
    /// [`LEVELS`] steps (rounded), or full when nobody shows distress.
    pub fn level(&self, others: &[Other]) -> u8 {
        let best = others
            .iter()
            .filter(|o| o.expression == Some(protocol::Emotion::Negative))
            .map(|o| self.weight(o.slot))
            .fold(None, |m: Option<f32>, w| Some(m.map_or(w, |m| m.max(w))));
        best.map_or(LEVELS, |w| {
            let gain = ((w - CHANCE) / (1.0 - CHANCE)).clamp(0.0, 1.0);
            (gain * f32::from(LEVELS)).round() as u8
        })
    }

    /// Every weight, by slot (checkpoints).
    pub fn weights(&self) -> Vec<(u8, f32)> {
        self.others.iter().map(|w| (w.slot, w.weight)).collect()
    }

    /// Weights restored from a checkpoint; no watch is open.
    pub fn load(weights: &[(u8, f32)]) -> Self {
        let others =
            weights.iter().map(|&(slot, weight)| Watched { slot, weight, watch: None, distressed: false }).collect();
        Self { others, last_outcome: -1.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::Emotion;
    use rand::{Rng, SeedableRng};

    fn face(slot: u8, e: Emotion) -> Other {
        Other { slot, expression: Some(e), situation: None, reward: None }
    }

    /// Helps `slot` whenever it shows distress, `ticks` times; its faces
    /// come from `shows`.
    fn helping(t: &mut Trust, slot: u8, ticks: usize, mut shows: impl FnMut(bool) -> Emotion) {
        let mut helped = false;
        for _ in 0..ticks {
            let e = shows(helped);
            t.observe(helped, &[face(slot, e)]);
            helped = e == Emotion::Negative;
        }
    }

    #[test]
    fn an_honest_distress_that_ends_when_helped_keeps_its_trust() {
        let mut t = Trust::new();
        // Distressed until helped, then calm for a while, then again.
        let mut calm_for = 0;
        helping(&mut t, 1, 400, |helped| {
            if helped {
                calm_for = 6;
            }
            if calm_for > 0 {
                calm_for -= 1;
                Emotion::Neutral
            } else {
                Emotion::Negative
            }
        });
        assert!(t.weight(1) > 0.95, "{}", t.weight(1));
        assert_eq!(t.level(&[face(1, Emotion::Negative)]), LEVELS);
    }

    #[test]
    fn a_coin_flipping_liar_loses_it_and_another_keeps_its_own() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut t = Trust::new();
        helping(&mut t, 2, 2000, |_| if rng.gen_bool(0.5) { Emotion::Negative } else { Emotion::Neutral });
        assert!(t.weight(2) < 0.55, "a liar's weight {}", t.weight(2));
        assert!(t.level(&[face(2, Emotion::Negative)]) <= 1);
        assert_eq!(t.weight(3), 1.0, "someone never helped is trusted");
        // The most trusted of the distressed decides.
        assert_eq!(t.level(&[face(2, Emotion::Negative), face(3, Emotion::Negative)]), LEVELS);
        assert_eq!(t.level(&[face(2, Emotion::Neutral)]), LEVELS, "nobody distressed: full drive");
    }

    #[test]
    fn weights_survive_a_checkpoint() {
        let mut t = Trust::new();
        t.entry(4).weight = 0.3;
        let back = Trust::load(&t.weights());
        assert_eq!(back.weight(4), 0.3);
    }
}
