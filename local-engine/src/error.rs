//! Why an in-process session could not run: one error for the session and
//! its recording's writing thread.

/// Why an in-process session could not run.
#[derive(Debug, thiserror::Error)]
pub enum LocalError {
    #[error("slot {slot}: {source}")]
    Id { slot: String, source: protocol::IdError },
    #[error("slot {slot} refused its agent: {reason:?}: {detail}")]
    Refused { slot: String, reason: protocol::RefusalReason, detail: String },
    #[error("load_brain {}: {source}", path.display())]
    ReadBrain { path: std::path::PathBuf, source: std::io::Error },
    #[error("load_brain {}: {source}", path.display())]
    Restore { path: std::path::PathBuf, source: brain::RestoreError },
    #[error("slot {slot}: {source}")]
    Build { slot: String, source: brain::BuildError },
    #[error("slots not ready: {0}")]
    NotReady(String),
    #[error("the engine published an observation that does not decode: {0}")]
    Decode(#[from] protocol::DecodeError),
    #[error("an in-process agent did not act at tick {0}")]
    NoAction(u64),
    #[error("no slot `{slot}` in this manifest (its slots: {slots})")]
    NoSuchSlot { slot: String, slots: String },
    #[error("slot {slot} is not waiting for an action at tick {tick} (not an outside slot, or it acted already this tick, or its episode is over)")]
    NotAwaited { slot: String, tick: u64 },
    #[error("{} exists already: a recording is never overwritten", .0.display())]
    Exists(std::path::PathBuf),
    #[error(transparent)]
    Recording(#[from] recording::error::Error),
    #[error("cannot write {}: {source}", path.display())]
    Write { path: std::path::PathBuf, source: std::io::Error },
    #[error("the recording's writing thread stopped without saying why (it panicked)")]
    WriterGone,
}
