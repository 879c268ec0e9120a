//! What can go wrong reading or writing a recording, by kind, so a caller
//! can tell a missing file from a file that is not a recording.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file system refused: `what` says which step.
    #[error("cannot {what} {}: {source}", path.display())]
    Io { what: &'static str, path: PathBuf, source: std::io::Error },
    /// The MCAP layer refused while writing (or reading a file it
    /// could open). A full disk is said as such (mcap words it as an I/O
    /// error of a compression stream).
    #[error("{}: {}", path.display(), describe_mcap(source))]
    Mcap { path: PathBuf, source: mcap::McapError },
    /// The bytes are not a recording (wrong magic, another format, a
    /// message on a channel never declared).
    #[error("{} is not a readable MCAP recording: {reason}", path.display())]
    NotARecording { path: PathBuf, reason: String },
    /// A sweep directory's index is missing or malformed.
    #[error("{}: {reason}", path.display())]
    SweepIndex { path: PathBuf, reason: String },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The mcap error, with the I/O error under it named when it is the disk's.
fn describe_mcap(e: &mcap::McapError) -> String {
    if let mcap::McapError::Io(io) = e {
        if io.kind() == std::io::ErrorKind::StorageFull {
            return format!("the disk is full ({io}): the recording ends at its last flush");
        }
        return format!("{e}: {io}");
    }
    e.to_string()
}
