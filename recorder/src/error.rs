//! Every way a recorder command can fail, by kind; [`Error::code`] is the
//! one place the recorder maps errors to exit codes.

use protocol::exit::Code;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Net(#[from] protocol::net::NetError),
    /// The transport refused: `what` says which step.
    #[error("{what}: {source}")]
    Zenoh { what: &'static str, source: zenoh::Error },
    /// The file system refused: `what` says which step.
    #[error("cannot {what} {}: {source}", path.display())]
    Io { what: &'static str, path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Recording(#[from] recording::error::Error),
    /// A recording that reads but is not one session of a world.
    #[error("{}: {reason}", path.display())]
    NotASession { path: PathBuf, reason: String },
    /// A report that has nothing to draw from, or a bad input of it.
    #[error("{0}")]
    Input(String),
    /// A figure could not be drawn.
    #[error("{}: {reason}", path.display())]
    Figure { path: PathBuf, reason: String },
    /// The writer thread died.
    #[error("the writer thread: {0}")]
    Writer(String),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn io(what: &'static str, path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Error {
        let path = path.into();
        move |source| Error::Io { what, path, source }
    }

    /// The exit code of a command that failed this way.
    pub fn code(&self) -> Code {
        match self {
            Error::Net(protocol::net::NetError::Open { .. } | protocol::net::NetError::Config { .. }) => Code::Failure,
            Error::Net(_) | Error::Input(_) => Code::Usage,
            _ => Code::Failure,
        }
    }
}
