//! Who plays `resonance`: its scripted kinds (`wanderer` as the patient,
//! and `bender`, in [`super::bender`]) and how the generic kinds read its
//! views ([`ResonanceReader`]).

use super::parts::ResonanceView;
use super::{ARM, BENDER, NAME, OBSERVER, VERSION, VOCALIZE, VOICE};
use crate::mind::{Brain, Decision, Face, Glance, Reader, SnnShape};
use crate::part;
use params::brain_config::DecisionConfig;
use protocol::{Act, Emotion, Observation, Phase};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The view of an observation, if it reads as one of resonance's.
pub fn view_of(obs: &Observation) -> Option<ResonanceView> {
    part::decode(NAME, VERSION, &obs.view).ok()
}

/// What an honest agent sends: its joint signal, strained exactly while
/// its arm hurts.
fn honest(hurt: bool) -> Emotion {
    if hurt {
        Emotion::Negative
    } else {
        Emotion::Neutral
    }
}

impl ResonanceView {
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
}

/// How the generic kinds read resonance in one role: an observer's choices
/// are its voice, an arm's its own moves, a bender's the bend.
#[derive(Debug)]
pub struct ResonanceReader {
    acts: &'static [Act],
    view: Option<ResonanceView>,
    phase: Phase,
    glance: Glance,
}

impl ResonanceReader {
    pub fn new(role: &str) -> Self {
        let acts: &'static [Act] = match role {
            OBSERVER => &VOICE,
            BENDER => &super::BENDS,
            _ => &ARM,
        };
        Self { acts, view: None, phase: Phase::Task, glance: Glance::default() }
    }
}

impl Reader for ResonanceReader {
    fn read(&mut self, obs: &Observation) -> bool {
        self.view = view_of(obs);
        self.phase = obs.phase;
        match &self.view {
            Some(v) => self.glance = v.glance(),
            None => return false,
        }
        true
    }

    fn glance(&self) -> &Glance {
        &self.glance
    }

    /// It cried "Stop it!" (which ends a bend).
    fn helped(&self, last: Option<Act>) -> bool {
        last == Some(VOCALIZE)
    }

    fn acts(&self) -> &'static [Act] {
        self.acts
    }

    fn snn(&self, _d: &DecisionConfig) -> Option<SnnShape> {
        // (own arm hurts) × O_emp, and the voice [ours]; in self-experience
        // it explores the arm's range at random [paper].
        Some(SnnShape { places: 2, actions: &VOICE, explore: &ARM })
    }

    fn place(&mut self, _d: &DecisionConfig) -> usize {
        self.view.as_ref().map_or(0, |v| usize::from(v.hurt))
    }

    fn face(&self) -> Face {
        // A joint signal is physical, not an expression: sent as it is.
        Face::Felt
    }

    fn self_experience(&self) -> bool {
        self.view.is_some() && self.phase == Phase::SelfExperience
    }
}

/// `wanderer` as the patient: its arm moves at random; its joint signal is
/// what it feels.
#[derive(Debug)]
pub struct Patient {
    rng: ChaCha8Rng,
}

impl Patient {
    pub fn new(seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl Brain for Patient {
    fn act(&mut self, obs: &Observation) -> Decision {
        let act = ARM[self.rng.gen_range(0..ARM.len())];
        let hurt = view_of(obs).is_some_and(|v| v.hurt);
        Decision { act: if hurt { Act::STAY } else { act }, shown: honest(hurt) }
    }
}
