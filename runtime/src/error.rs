//! Every way an env-server command can fail, by kind, and the exit code of
//! each ([`Error::code`]): the one place the env-server maps errors to
//! codes.

use protocol::exit::Code;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A flag, manifest, endpoint or binary directory refused before
    /// anything started; a refused manifest names its file and field.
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
    /// A sweep's `--param` or `--set` refused.
    #[error(transparent)]
    Param(#[from] crate::sweep::param::ParamError),
    #[error(transparent)]
    Path(#[from] params::toml_path::PathError),
    #[error(transparent)]
    Recording(#[from] recording::error::Error),
    #[error(transparent)]
    WorldKey(protocol::world_key::KeyError),
    #[error(transparent)]
    Local(#[from] local_engine::LocalError),
    /// The world did not fill in time (`--start-timeout`).
    #[error("world {world}: not everyone arrived within {waited:?}; still waiting for {missing}")]
    StartTimeout { world: String, waited: std::time::Duration, missing: String },
    /// A launched process failed, so the others were stopped.
    #[error("{process} {how}; stopped the others")]
    ChildFailed { process: String, how: String },
    /// A sweep run (its name), failed.
    #[error("run {run}: {source}")]
    Run { run: String, source: Box<Error> },
    /// A twin over zenoh did not run through.
    #[error("the twin over zenoh of {run}: {how}")]
    Twin { run: String, how: String },
    /// Ctrl-C or SIGTERM ended the command before it was done.
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// A worker thread died (a panic in a brain or the engine).
    #[error("{0} failed: {1}")]
    Worker(&'static str, String),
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

    /// The exit code of a command that failed this way.
    pub fn code(&self) -> Code {
        match self {
            Error::Usage { .. } | Error::Param(_) | Error::Path(_) => Code::Usage,
            Error::Net(protocol::net::NetError::Open { .. } | protocol::net::NetError::Config { .. }) => Code::Failure,
            Error::Net(_) => Code::Usage,
            Error::Interrupted(_) => Code::Interrupted,
            Error::Run { source, .. } => match source.code() {
                Code::Usage => Code::Usage,
                _ => Code::Failure,
            },
            _ => Code::Failure,
        }
    }
}

impl From<tokio::task::JoinError> for Error {
    fn from(e: tokio::task::JoinError) -> Error {
        Error::Worker("a worker thread", e.to_string())
    }
}

impl From<worlds::manifest::ManifestError> for Error {
    fn from(e: worlds::manifest::ManifestError) -> Error {
        Error::Usage { message: e.to_string(), file: Some(e.file.clone()), field: Some(e.field.clone()) }
    }
}
