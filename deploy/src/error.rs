//! Every way a deployment command can fail. The env-server's command line
//! maps each onto its own error, so the exit codes stay those of
//! `protocol::exit::Code` (a refusal before anything starts is a usage
//! error, exit 2).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A flag, file or manifest refused before anything started; a refused
    /// manifest names its file and field.
    #[error("{message}")]
    Usage { message: String, file: Option<String>, field: Option<String> },
    #[error(transparent)]
    Net(#[from] protocol::net::NetError),
    /// The transport refused: `what` says which step.
    #[error("{what}: {source}")]
    Zenoh { what: String, source: zenoh::Error },
    /// The file system refused: `what` says which step.
    #[error("cannot {what} {}: {source}", path.display())]
    Io { what: &'static str, path: PathBuf, source: std::io::Error },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A usage error with nothing more than its message.
    pub fn usage(message: impl Into<String>) -> Error {
        Error::Usage { message: message.into(), file: None, field: None }
    }

    /// A usage error about one field of a manifest.
    pub fn manifest(file: impl Into<String>, field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Usage { message: message.into(), file: Some(file.into()), field: Some(field.into()) }
    }

    pub fn zenoh(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> Error {
        let what = what.into();
        move |source| Error::Zenoh { what, source }
    }

    pub fn io(what: &'static str, path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Error {
        let path = path.into();
        move |source| Error::Io { what, path, source }
    }
}
