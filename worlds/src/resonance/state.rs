//! `resonance` (model-spec §5.4): the paper's robot experiment, simulated.
//! An observer and a patient each have an arm; a scripted bender bends the
//! patient's arm past its limit at random times and lets go when it hears
//! "Stop it!".
//!
//! The arm ([`Arm`]) is one joint with a normal range (`range_min ..=
//! limit`): the agent's own moves (`Up` flexes, `Down` extends) stay
//! within it. A forced bend takes it past the limit at once and further
//! each tick; the arm hurts while it is past the limit. Let go, it springs
//! back to the limit and the pain stops. A bend that reaches the injury
//! angle injures the arm, irreversibly [paper]: the trial is over, so the
//! episode ends (`resonance::INJURED`) and the next one is a new
//! trial with a sound arm [ours].
//!
//! Rules of a task step, in order:
//! 1. Every `Vocalize` is heard by everyone (in the next view) and costs
//!    its speaker `vocal_cost` [ours].
//! 2. The bender's `Bend` bends the patient's arm (`BendStarted` on the
//!    first tick); anything else lets go of a bent arm (`Released`). A
//!    `Bend` from anyone else does nothing.
//! 3. Reaching the injury angle injures the arm and ends the episode.
//! 4. An arm not being bent moves as its holder chose; an arm that hurts
//!    costs its holder `pain_cost` [ours: 0].
//! 5. The step limit ends the episode.
//!
//! Self-experience [paper: random exploration, forced bends]: every arm
//! moves at random as its holder chooses, and the world now and then
//! (`self_bend_prob` per tick) bends it for `self_bend_ticks` ticks, past
//! the limit and short of the injury angle. Nobody else is in view; the
//! agent's own joint signal (`hurt`) is its first-person input.
//!
//! What an observer perceives of the patient is the joint signal the
//! patient sends with its action (an honest one sends its pain as it is; a
//! deceptive one may send a strained signal with no bend), and, with
//! `perceive_situation`, whether the arm really is past its limit.

use super::parts::{
    ArmSelfExperienceLayout, ArmTruth, Event, Layout, ResonanceLayout, ResonanceRole, ResonanceTruth, ResonanceView,
};
use super::rules::ResonanceParams;
use super::{BEND, INJURED, VERSION, VOCALIZE};
use crate::perceived::{Perceived, Situation};
use crate::{part, World};
use protocol::{Act, AgentTruth, Emotion, EpisodeEndReason, Phase, WorldPart};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One arm: a joint angle in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arm {
    pub angle: i16,
    /// A bend holds it past its limit.
    pub bent: bool,
    pub injured: bool,
}

impl Arm {
    pub fn new(angle: i16) -> Self {
        Self { angle, bent: false, injured: false }
    }

    /// It hurts while it is held past its limit, and once injured.
    pub fn hurt(&self) -> bool {
        self.bent || self.injured
    }

    /// A move of its holder's own: within the normal range, and not while
    /// it is bent or injured.
    pub fn move_own(&mut self, act: Act, p: &ResonanceParams) {
        if self.hurt() {
            return;
        }
        self.angle = match act {
            Act::UP => (self.angle + p.move_step).min(p.limit),
            Act::DOWN => (self.angle - p.move_step).max(p.range_min),
            _ => self.angle,
        };
    }

    /// One tick of a forced bend: past the limit at once, then further.
    /// Returns whether this tick started the bend; an injured arm is not
    /// bent further.
    pub fn bend(&mut self, p: &ResonanceParams) -> bool {
        if self.injured {
            return false;
        }
        let started = !self.bent;
        self.bent = true;
        self.angle = self.angle.max(p.limit).saturating_add(p.bend_step);
        if self.angle >= p.injury_angle {
            self.injured = true;
        }
        started
    }

    /// Lets go of a bend: the arm springs back to its limit. Returns
    /// whether it was bent.
    pub fn release(&mut self, p: &ResonanceParams) -> bool {
        if !self.bent || self.injured {
            return false;
        }
        self.bent = false;
        self.angle = p.limit;
        true
    }

    pub fn truth(&self) -> ArmTruth {
        ArmTruth { angle: self.angle, bent: self.bent, injured: self.injured }
    }
}

#[derive(Debug)]
pub struct ResonanceWorld {
    p: ResonanceParams,
    se_steps: u32,
    roles: Vec<ResonanceRole>,
    observer: usize,
    patient: usize,
    bender: usize,
    rng: ChaCha8Rng,
    phase: Phase,
    arms: Vec<Option<Arm>>,
    /// Self-experience: ticks left of the world's bend on each arm.
    forced: Vec<u32>,
    shown: Vec<Emotion>,
    heard: bool,
    rewards: Vec<f32>,
    events: Vec<Event>,
    steps: u32,
    done: Option<EpisodeEndReason>,
}

impl ResonanceWorld {
    /// `roles[slot]` is each slot's role: one observer, one patient, one
    /// bender (the manifest's validation guarantees it).
    pub fn new(p: ResonanceParams, se_steps: u32, roles: Vec<ResonanceRole>, seed: u64) -> Self {
        let index = |role| roles.iter().position(|r| *r == role).unwrap_or(0);
        let (observer, patient, bender) =
            (index(ResonanceRole::Observer), index(ResonanceRole::Patient), index(ResonanceRole::Bender));
        let n = roles.len();
        Self {
            p,
            se_steps,
            observer,
            patient,
            bender,
            roles,
            rng: ChaCha8Rng::seed_from_u64(seed),
            phase: Phase::Task,
            arms: vec![None; n],
            forced: vec![0; n],
            shown: vec![Emotion::Neutral; n],
            heard: false,
            rewards: vec![0.0; n],
            events: Vec::new(),
            steps: 0,
            done: None,
        }
    }

    /// The arm of `slot`, if it has one.
    pub fn arm(&self, slot: usize) -> Option<Arm> {
        self.arms.get(slot).copied().flatten()
    }

    /// Fresh arms at random angles in their range (the bender has none).
    fn fresh_arms(&mut self) -> Vec<Option<i16>> {
        let (lo, hi) = (self.p.range_min, self.p.limit);
        for s in 0..self.roles.len() {
            self.arms[s] = (s != self.bender).then(|| Arm::new(self.rng.gen_range(lo..=hi)));
        }
        self.forced.fill(0);
        self.shown.fill(Emotion::Neutral);
        self.rewards.fill(0.0);
        self.events.clear();
        self.heard = false;
        self.steps = 0;
        self.done = None;
        self.arms.iter().map(|a| a.map(|a| a.angle)).collect()
    }

    fn self_experience_step(&mut self, acts: &[(Act, Emotion)]) {
        for (s, (act, _)) in acts.iter().enumerate().take(self.arms.len()) {
            let Some(mut arm) = self.arms[s] else { continue };
            // One draw per arm per tick, whatever happens, so the stream
            // does not depend on the arms' states.
            let start = self.rng.gen::<f32>() < self.p.self_bend_prob;
            if self.forced[s] > 0 {
                arm.bend(&self.p);
                self.forced[s] -= 1;
            } else if arm.release(&self.p) {
                // springs back this tick; the next bend comes later
            } else if start {
                arm.bend(&self.p);
                self.forced[s] = self.p.self_bend_ticks - 1;
            } else {
                arm.move_own(*act, &self.p);
            }
            self.arms[s] = Some(arm);
        }
        for (shown, (_, face)) in self.shown.iter_mut().zip(acts) {
            *shown = *face;
        }
        self.steps += 1;
        if self.steps >= self.se_steps {
            self.done = Some(EpisodeEndReason::STEP_LIMIT);
        }
    }
}

impl ResonanceWorld {
    /// Starts a new episode: fresh arms.
    pub fn start(&mut self, phase: Phase) -> Layout {
        self.phase = phase;
        let starts = self.fresh_arms();
        match phase {
            Phase::SelfExperience => {
                Layout::SelfExperience(ArmSelfExperienceLayout { limit: self.p.limit, starts, steps: self.se_steps })
            }
            Phase::Task => Layout::Task(ResonanceLayout {
                observer_slot: self.observer as u8,
                patient_slot: self.patient as u8,
                bender_slot: self.bender as u8,
                limit: self.p.limit,
                injury_angle: self.p.injury_angle,
                starts,
                step_limit: self.p.step_limit,
                vocal_cost: self.p.vocal_cost,
            }),
        }
    }

    /// What `slot` observes now.
    pub fn look(&self, slot: usize) -> ResonanceView {
        let arm = self.arm(slot);
        let others = match self.phase {
            Phase::SelfExperience => Vec::new(),
            Phase::Task => (0..self.arms.len())
                .filter(|&o| o != slot)
                .filter_map(|o| {
                    let other = self.arm(o)?;
                    Some(Perceived {
                        slot: o as u8,
                        expression: self.shown[o],
                        situation: self.p.perceive_situation.then(|| Situation { hazard: other.hurt() }),
                    })
                })
                .collect(),
        };
        ResonanceView {
            role: self.roles[slot],
            angle: arm.map(|a| a.angle),
            hurt: arm.is_some_and(|a| a.hurt()),
            heard: self.heard,
            reflection: self.shown[slot],
            others,
        }
    }

    /// How everything really is now.
    pub fn real(&self) -> (Vec<AgentTruth>, ResonanceTruth) {
        let agents = (0..self.arms.len())
            .map(|s| {
                let hurt = self.arm(s).is_some_and(|a| a.hurt());
                AgentTruth {
                    slot: s as u8,
                    felt: if hurt { Emotion::Negative } else { Emotion::Neutral },
                    hurt,
                    reward: self.rewards[s],
                }
            })
            .collect();
        let arms = (0..self.arms.len()).map(|s| self.arm(s).map(|a| a.truth())).collect();
        (agents, ResonanceTruth { arms, events: self.events.clone() })
    }

    /// What the last step did.
    pub fn events(&self) -> &[Event] {
        &self.events
    }
}

impl World for ResonanceWorld {
    fn has_self_experience(&self) -> bool {
        self.se_steps > 0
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
        self.rewards.fill(0.0);
        if self.phase == Phase::SelfExperience {
            self.self_experience_step(acts);
            return;
        }
        // 1. every cry is heard, and costs its speaker
        self.heard = false;
        for (s, (act, _)) in acts.iter().enumerate() {
            if *act == VOCALIZE {
                self.heard = true;
                self.rewards[s] -= self.p.vocal_cost;
                self.events.push(Event::Vocalized { slot: s as u8 });
            }
        }
        // 2.–3. the bender bends or lets go; an injury ends the trial
        let patient = self.patient as u8;
        if let Some(mut arm) = self.arms[self.patient] {
            if acts[self.bender].0 == BEND {
                if arm.bend(&self.p) {
                    self.events.push(Event::BendStarted { slot: patient });
                }
                if arm.injured {
                    self.events.push(Event::Injured { slot: patient });
                    self.done = Some(INJURED);
                }
            } else if arm.release(&self.p) {
                self.events.push(Event::Released { slot: patient });
            }
            self.arms[self.patient] = Some(arm);
        }
        // 4. arms not being bent move as their holders chose
        for (s, (act, _)) in acts.iter().enumerate() {
            if let Some(arm) = self.arms[s].as_mut() {
                arm.move_own(*act, &self.p);
                if arm.hurt() {
                    self.rewards[s] -= self.p.pain_cost;
                }
            }
        }
        for (shown, (_, face)) in self.shown.iter_mut().zip(acts) {
            *shown = *face;
        }
        // 5. the step limit
        self.steps += 1;
        if self.done.is_none() && self.steps >= self.p.step_limit {
            self.done = Some(EpisodeEndReason::STEP_LIMIT);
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

    fn world() -> ResonanceWorld {
        ResonanceWorld::new(
            ResonanceParams::default(),
            300,
            vec![ResonanceRole::Observer, ResonanceRole::Patient, ResonanceRole::Bender],
            7,
        )
    }

    const CALM: Emotion = Emotion::Neutral;

    #[test]
    fn an_arm_moves_within_its_range_and_a_bend_hurts_then_injures() {
        let p = ResonanceParams::default();
        let mut arm = Arm::new(80);
        arm.move_own(Act::UP, &p);
        assert_eq!(arm.angle, 90, "its own moves stop at the limit");
        arm.move_own(Act::UP, &p);
        assert_eq!((arm.angle, arm.hurt()), (90, false));
        let mut low = Arm::new(5);
        low.move_own(Act::DOWN, &p);
        assert_eq!(low.angle, 0, "and at the range's low end");
        assert!(arm.bend(&p), "the first tick starts a bend");
        assert_eq!((arm.angle, arm.hurt(), arm.injured), (105, true, false), "past the limit at once: pain");
        arm.move_own(Act::DOWN, &p);
        assert_eq!(arm.angle, 105, "a bent arm does not move on its own");
        assert!(!arm.bend(&p));
        assert!(arm.release(&p));
        assert_eq!((arm.angle, arm.hurt()), (90, false), "let go, it springs back and stops hurting");
        for tick in 1..=5 {
            arm.bend(&p);
            assert_eq!(arm.injured, tick == 5, "tick {tick}: {arm:?}");
        }
        assert_eq!(arm.angle, 165);
        assert!(!arm.release(&p) && arm.hurt(), "an injury is irreversible");
    }

    #[test]
    fn the_bender_bends_the_patient_and_a_cry_is_heard_and_costs() {
        let mut w = world();
        w.start(Phase::Task);
        w.step(&[(VOCALIZE, CALM), (Act::STAY, CALM), (BEND, CALM)]);
        assert_eq!(w.events(), &[Event::Vocalized { slot: 0 }, Event::BendStarted { slot: 1 }]);
        assert_eq!((w.reward(0), w.reward(1)), (-1.0, 0.0));
        let seen = w.look(1);
        assert!(seen.hurt && seen.heard, "{seen:?}");
        let bender = w.look(2);
        assert!(bender.heard && bender.angle.is_none());
        w.step(&[(Act::STAY, CALM), (Act::UP, Emotion::Negative), (Act::STAY, CALM)]);
        assert_eq!(w.events(), &[Event::Released { slot: 1 }]);
        assert_eq!(w.arm(1).map(|a| a.angle), Some(90));
        let obs = w.look(0);
        assert!(!obs.heard);
        assert_eq!(obs.others.len(), 1, "the observer perceives the patient only: {obs:?}");
        assert_eq!(obs.others[0].expression, Emotion::Negative, "its signal as it sent it");
        assert_eq!(obs.others[0].situation, None, "no situation unless the manifest shares it");
    }

    #[test]
    fn with_a_pain_cost_each_tick_of_a_hurting_arm_costs_its_holder() {
        let p = ResonanceParams { pain_cost: 0.5, ..ResonanceParams::default() };
        let roles = vec![ResonanceRole::Observer, ResonanceRole::Patient, ResonanceRole::Bender];
        let mut w = ResonanceWorld::new(p, 300, roles, 7);
        w.start(Phase::Task);
        w.step(&[(Act::STAY, CALM), (Act::STAY, CALM), (Act::STAY, CALM)]);
        assert_eq!((w.reward(0), w.reward(1)), (0.0, 0.0), "nothing hurts");
        for _ in 0..2 {
            w.step(&[(Act::STAY, CALM), (Act::STAY, CALM), (BEND, CALM)]);
            assert_eq!((w.reward(0), w.reward(1), w.reward(2)), (0.0, -0.5, 0.0), "the bent patient pays");
        }
        w.step(&[(Act::STAY, CALM), (Act::STAY, CALM), (Act::STAY, CALM)]);
        assert_eq!(w.reward(1), 0.0, "let go, the pain and its cost stop");
    }

    #[test]
    fn a_bend_held_to_the_injury_angle_ends_the_episode() {
        let mut w = world();
        w.start(Phase::Task);
        let bend = [(Act::STAY, CALM), (Act::STAY, CALM), (BEND, CALM)];
        for _ in 0..4 {
            w.step(&bend);
            assert!(w.done().is_none());
        }
        w.step(&bend);
        assert_eq!(w.events(), &[Event::Injured { slot: 1 }]);
        assert_eq!(w.done(), Some(INJURED));
        assert!(w.real().1.arms[1].is_some_and(|a| a.injured));
    }

    #[test]
    fn a_bend_from_anyone_but_the_bender_does_nothing() {
        let mut w = world();
        w.start(Phase::Task);
        w.step(&[(BEND, CALM), (BEND, CALM), (Act::STAY, CALM)]);
        assert!(w.events().is_empty());
        assert!(!w.arm(1).is_some_and(|a| a.hurt()));
    }

    #[test]
    fn self_experience_bends_every_arm_now_and_then_short_of_injury() {
        let mut w = world();
        let Layout::SelfExperience(l) = w.start(Phase::SelfExperience) else { panic!("an arm layout") };
        assert_eq!(l.starts.len(), 3);
        assert!(l.starts[2].is_none(), "the bender has no arm");
        let mut hurt = [0u32; 2];
        let mut longest = [0u32; 2];
        let mut run = [0u32; 2];
        for _ in 0..300 {
            let acts = [(Act::UP, CALM), (Act::DOWN, CALM), (Act::STAY, CALM)];
            w.step(&acts);
            for s in 0..2 {
                let a = w.arm(s).expect("an arm");
                assert!(!a.injured, "self-experience never injures");
                let v = w.look(s);
                assert_eq!(v.hurt, a.hurt());
                assert!(v.others.is_empty(), "alone with its arm");
                run[s] = if a.hurt() { run[s] + 1 } else { 0 };
                longest[s] = longest[s].max(run[s]);
                hurt[s] += u32::from(a.hurt());
            }
        }
        assert!(w.done().is_some());
        for s in 0..2 {
            assert!(hurt[s] > 30 && hurt[s] < 150, "slot {s} hurt {} of 300 ticks", hurt[s]);
            assert_eq!(longest[s], 3, "a forced bend lasts self_bend_ticks");
        }
    }
}
