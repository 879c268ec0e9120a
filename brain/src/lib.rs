//! The generic kinds' brains: pure, seeded, `act(observation) -> decision`,
//! each reading its world through the world's own [`worlds::mind::Reader`]
//! — the spiking brain ([`snn`]), the RL learners ([`rl`]), `random` and
//! `deceptive` — and [`build`], which makes the brain an [`AgentSpec`] asks
//! for in a world (a world's scripted kinds come from its own module).
//!
//! Architecture invariant: nothing here does I/O, reads a clock or knows
//! the transport, and nothing here names a world. The agent process feeds
//! observations in and publishes the decisions; tests and in-process
//! drivers can do the same without zenoh.

mod deceptive;
mod deceptive_learner;
mod random;
pub mod rl;
pub mod snn;

pub use worlds::mind::{Brain, Decision};

use protocol::{AgentSpec, Class};
use worlds::WorldDef;

/// Why a saved brain could not be restored.
#[derive(Debug, thiserror::Error)]
pub enum RestoreError {
    #[error("not a brain checkpoint (no EMPBRAIN header)")]
    NotACheckpoint,
    #[error("truncated checkpoint")]
    Truncated,
    #[error("the checkpoint is damaged (its checksum does not match)")]
    Damaged,
    #[error("checkpoint format {found}, this build reads {reads}")]
    Format { found: u16, reads: u16 },
    #[error("malformed checkpoint: {0}")]
    Malformed(#[source] postcard::Error),
    #[error("{0} trailing bytes after the checkpoint")]
    Trailing(usize),
    #[error("the checkpoint was trained as {trained} with other parameters than this slot asks for ({asked})")]
    Mismatch { trained: String, asked: String },
    #[error("the checkpoint has {found} {what}, this brain {expected}")]
    Shape { what: &'static str, found: usize, expected: usize },
    #[error("{source}: was it trained in another scenario than `{scenario}`?")]
    Scenario { scenario: String, source: Box<RestoreError> },
    #[error("kind {0} cannot restore a saved brain (only empathic, baseline and deceptive-learner can)")]
    CannotRestore(&'static str),
    #[error(transparent)]
    Build(#[from] BuildError),
}

impl From<snn::CannotRead> for RestoreError {
    fn from(e: snn::CannotRead) -> Self {
        RestoreError::Build(BuildError::CannotRead(e))
    }
}

/// Why no brain of a kind could be made for a role of a world.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    UnknownWorld(#[from] worlds::UnknownWorld),
    #[error("kind `{kind}` cannot play role `{role}` of `{world}`")]
    CannotPlay { kind: &'static str, role: String, world: &'static str },
    #[error(transparent)]
    CannotRead(#[from] snn::CannotRead),
    #[error("kind `external` is played from outside the runtime (a Python policy: python -m empathy_runtime agent); no brain here plays it")]
    External,
    #[error("kind `human` is a person at a terminal (agent human --world W --slot S); no brain here plays it, so it cannot run in-process")]
    Human,
}

/// Whether `bytes` are a whole, undamaged checkpoint of this build's
/// format (whether it fits a slot is known only with its spec).
pub fn check_checkpoint(bytes: &[u8]) -> Result<(), RestoreError> {
    snn::checkpoint::decode(bytes).map(|_| ())
}

/// Rebuilds the brain `spec` asks for, for `role` of `world`, from a
/// checkpoint of it.
pub fn restore(
    spec: &AgentSpec,
    world: &'static dyn WorldDef,
    role: &str,
    seed: u64,
    bytes: &[u8],
) -> Result<Box<dyn Brain>, RestoreError> {
    match spec {
        AgentSpec::Empathic { empathy, defence, trust, snn } => Ok(Box::new(
            snn::SpikingBrain::restore(snn, Some(*empathy), *defence, world, role, seed, bytes)?.learning_trust(*trust),
        )),
        AgentSpec::Baseline { snn } => {
            Ok(Box::new(snn::SpikingBrain::restore(snn, None, false, world, role, seed, bytes)?))
        }
        AgentSpec::DeceptiveLearner { baseline, snn } => {
            Ok(Box::new(deceptive_learner::DeceptiveLearner::restore(snn, *baseline, world.reader(role), seed, bytes)?))
        }
        other => Err(RestoreError::CannotRestore(other.kind())),
    }
}

/// Builds the brain `spec` asks for, to play `role` of `world`, seeded with
/// `seed`: a generic kind reads the world through the world's reader, a
/// scripted kind is the world's own.
pub fn build(
    spec: &AgentSpec,
    world: &'static dyn WorldDef,
    role: &str,
    seed: u64,
) -> Result<Box<dyn Brain>, BuildError> {
    let cannot = || BuildError::CannotPlay { kind: spec.kind(), role: role.to_string(), world: world.name() };
    Ok(match spec {
        AgentSpec::Random {} => Box::new(random::RandomBrain::new(world.reader(role), seed)),
        AgentSpec::Empathic { empathy, defence, trust, snn } => {
            Box::new(snn::SpikingBrain::new(snn, Some(*empathy), *defence, world, role, seed)?.learning_trust(*trust))
        }
        AgentSpec::Baseline { snn } => Box::new(snn::SpikingBrain::new(snn, None, false, world, role, seed)?),
        AgentSpec::Deceptive { deception } => Box::new(deceptive::Deceptive::new(*deception, world.reader(role), seed)),
        AgentSpec::DeceptiveLearner { baseline, snn } => {
            Box::new(deceptive_learner::DeceptiveLearner::new(snn, *baseline, world.reader(role), seed))
        }
        AgentSpec::External {} => return Err(BuildError::External),
        AgentSpec::Human { .. } => return Err(BuildError::Human),
        spec if spec.class() == Class::Learner => match rl::RlBrain::new(spec, world.reader(role), seed) {
            Some(b) => Box::new(b),
            None => return Err(cannot()),
        },
        // A world's own scripted kinds.
        spec => world.scripted(spec, role, seed).ok_or_else(cannot)?,
    })
}

/// The brain a Welcome tells an agent to be, for its world and role.
pub fn for_welcome(w: &protocol::Welcome) -> Result<Box<dyn Brain>, BuildError> {
    build(&w.spec, worlds::lookup(&w.scenario)?, w.role.as_str(), w.seed)
}

/// [`for_welcome`], restored from a checkpoint.
pub fn restore_for_welcome(w: &protocol::Welcome, bytes: &[u8]) -> Result<Box<dyn Brain>, RestoreError> {
    let world = worlds::lookup(&w.scenario).map_err(BuildError::from)?;
    restore(&w.spec, world, w.role.as_str(), w.seed, bytes)
}

/// Why the brain a Welcome names could not be had.
#[derive(Debug, thiserror::Error)]
pub enum WelcomeBrainError {
    #[error(transparent)]
    Build(#[from] BuildError),
    #[error(transparent)]
    Restore(#[from] RestoreError),
}

/// The brain a Welcome names: restored from `checkpoint` when there is
/// one, else built fresh. The one choice the agent process and the
/// in-process engine both make.
pub fn for_welcome_or_restored(
    w: &protocol::Welcome,
    checkpoint: Option<&[u8]>,
) -> Result<Box<dyn Brain>, WelcomeBrainError> {
    Ok(match checkpoint {
        Some(bytes) => restore_for_welcome(w, bytes)?,
        None => for_welcome(w)?,
    })
}

#[cfg(test)]
pub(crate) mod test_support {
    use protocol::{Cell, Emotion, Observation, Phase, Size, WorldPart};
    use worlds::perceived::Situation;
    use worlds::rescue::parts::{RescueRole, RescueView, View};

    /// An observation of `view` (a world's part) in the task phase.
    pub fn obs(view: WorldPart, episode: u32) -> Observation {
        Observation { tick: 0, episode, step: 0, phase: Phase::Task, reward: 0.0, done: false, view }
    }

    /// A rescue wanderer's task view, alone in the middle of its zone,
    /// hurt (in the hazard) or not, seeing `reflection` on its own face.
    pub fn wanderer_obs(episode: u32, hurt: bool, reflection: Emotion) -> Observation {
        let view = View::Task(RescueView {
            role: RescueRole::Wanderer,
            zone: Size::new(5, 5),
            pos: Cell::new(2, 2),
            goal: None,
            help: None,
            hurt,
            situation: Situation { hazard: hurt },
            reflection,
            others: vec![],
        });
        obs(worlds::part::encode(worlds::rescue::VERSION, &view), episode)
    }
}
