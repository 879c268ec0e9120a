//! What plays a slot, as a world sees it: the [`Brain`] every kind
//! implements, and the [`Reader`] through which the generic kinds (random,
//! spiking, deceiver, learner; crate `brain`) read one world's views without
//! knowing its types. A world's module writes its own scripted kinds as
//! `Brain`s and one `Reader` per role; the generic brains are written once.

use params::brain_config::DecisionConfig;
use protocol::{Act, Emotion, Observation};

/// What a brain decides at one tick: the act, and the expression it shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decision {
    pub act: Act,
    pub shown: Emotion,
}

/// One agent's mind.
pub trait Brain: Send {
    /// Decides for an observation that expects an action (`done == false`).
    fn act(&mut self, obs: &Observation) -> Decision;

    /// The episode is over (`done == true`): learn from the final reward.
    fn end_episode(&mut self, _obs: &Observation) {}

    /// Names of the values [`Brain::telemetry`] writes, in order.
    fn telemetry_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Internals of the last decision, for the recording.
    fn telemetry(&self, _out: &mut Vec<f32>) {}

    /// What it learned, to be restored later (`None`: nothing to save).
    fn checkpoint(&self) -> Option<Vec<u8>> {
        None
    }
}

/// Another agent as one view shows it, in the terms every world shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Other {
    pub slot: u8,
    /// Its face (or signal), when it is in view.
    pub expression: Option<Emotion>,
    /// Whether its situation is hazardous, when the world shows situations.
    pub situation: Option<bool>,
    /// Its last reward, when the world shares rewards.
    pub reward: Option<f32>,
}

/// What any kind can read of one view, whatever the world.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Glance {
    /// What an honest agent shows now: what it feels.
    pub felt: Emotion,
    /// Its own body hurts (trapped, bent, …): it does not move.
    pub hurt: bool,
    /// The mood its world's rules give it, in a world with moods.
    pub mood: Option<Emotion>,
    /// Its own expression as the world displayed it, reflected back.
    pub reflection: Emotion,
    /// The others it perceives (in view, or shared by the manifest).
    pub others: Vec<Other>,
}

/// Which face the spiking brain shows in a phase of a world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Face {
    /// What its mirror neurons produce (rescue's face, the hazard room's).
    Mirror,
    /// What it feels, as it is: a joint signal is physical, a mood is the
    /// world's rules' (resonance, snowdrift).
    Felt,
}

/// How the generic kinds read one world's views, for one role: made by the
/// world's module for each brain (it may remember what it saw, e.g. the
/// last drift in view). [`Reader::read`] decodes one observation; the other
/// calls are about the last one read.
pub trait Reader: Send {
    /// Reads one observation; `false` when its view is not this world's
    /// (then nothing else is about it).
    fn read(&mut self, obs: &Observation) -> bool;

    /// What the last view read shows, in shared terms.
    fn glance(&self) -> &Glance;

    /// The acts a random mover draws from in this role and phase.
    fn acts(&self) -> &'static [Act];

    /// The acts of one who never cooperates (a deceiver): the role's acts
    /// without its world's cooperative one.
    fn idle_acts(&self) -> &'static [Act] {
        self.acts()
    }

    /// The spiking brain's states before O_emp (each is split in two by
    /// O_emp) and its action populations, for this role (`None`: the
    /// spiking brain cannot play it).
    fn snn(&self, _d: &DecisionConfig) -> Option<SnnShape> {
        None
    }

    /// The spiking brain's state before O_emp for the last view read
    /// (asked once per decision, so a reader may remember across ticks).
    fn place(&mut self, _d: &DecisionConfig) -> usize {
        0
    }

    /// The face the spiking brain shows in the last view's phase.
    fn face(&self) -> Face {
        Face::Felt
    }

    /// Whether the last view is a self-experience view the brain learns
    /// from (its reflection and its hurt).
    fn self_experience(&self) -> bool {
        false
    }

    /// Whether the last view shows that this agent's last act (`last`)
    /// was one that relieves another's distress in this world (rescue: it
    /// stands on H; snowdrift: it cleared; resonance: it cried "Stop it!"):
    /// what learned trust watches the outcome of. `false` where nothing
    /// relieves anyone.
    fn helped(&self, _last: Option<Act>) -> bool {
        false
    }

    /// The observation features of a learner (`None`: no learner plays
    /// here).
    fn features(&self) -> Option<&dyn Features> {
        None
    }
}

/// The spiking brain's view of a role.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SnnShape {
    /// States before O_emp.
    pub places: usize,
    /// Its action populations' acts, in population order.
    pub actions: &'static [Act],
    /// The acts it explores with in self-experience.
    pub explore: &'static [Act],
}

/// What a learner reads of the last view: fixed-size input maps, its own
/// and as seen from another player's position (empathic DQN).
pub trait Features {
    /// Inputs per state, and a key that changes when the shape of the
    /// inputs does (a new grid): the learner starts over then.
    fn shape(&self) -> (usize, u64);

    /// The acts its outputs are, in order.
    fn acts(&self) -> &'static [Act];

    /// The agent's own inputs (`shape().0` values).
    fn own(&self, out: &mut [f32]);

    /// The inputs seen from the position of each other in `slots`, back to
    /// back; `valid[k]` false (and its inputs zero) where that one cannot
    /// be located.
    fn perspectives(&self, slots: &[u8], out: &mut [f32], valid: &mut [bool]);
}
