//! The Python exceptions: one base, and one per way a run can end badly,
//! named as the exit-code table names them (`protocol::exit::Code`).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(_native, EmpathyError, PyException, "Base of every error empathy_runtime raises.");
create_exception!(
    _native,
    Usage,
    EmpathyError,
    "A bad manifest, flag or argument, refused before anything started (exit code 2)."
);
create_exception!(_native, ActionError, EmpathyError, "An action outside the action space or its mask.");
create_exception!(
    _native,
    Failure,
    EmpathyError,
    "A runtime failure: I/O, the transport, a file that does not read (exit code 1)."
);
create_exception!(
    _native,
    ServerLost,
    EmpathyError,
    "The env-server was lost, or never came within the wait (exit code 3)."
);
create_exception!(_native, Refused, EmpathyError, "The env-server refused the join (exit code 4).");
create_exception!(
    _native,
    Replaced,
    EmpathyError,
    "The slot was lost: replaced with the world key, or vacated as unresponsive (exit code 6)."
);
create_exception!(
    _native,
    Interrupted,
    EmpathyError,
    "Closed or interrupted before the session ended (exit code 130)."
);
create_exception!(_native, Timeout, EmpathyError, "Nothing came within the time asked for.");

/// An action refused before it reached the world.
#[derive(Debug)]
pub struct BadAction(pub String);

impl From<BadAction> for PyErr {
    fn from(e: BadAction) -> PyErr {
        ActionError::new_err(e.0)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("EmpathyError", py.get_type::<EmpathyError>())?;
    m.add("Usage", py.get_type::<Usage>())?;
    m.add("ActionError", py.get_type::<ActionError>())?;
    m.add("Failure", py.get_type::<Failure>())?;
    m.add("ServerLost", py.get_type::<ServerLost>())?;
    m.add("Refused", py.get_type::<Refused>())?;
    m.add("Replaced", py.get_type::<Replaced>())?;
    m.add("Interrupted", py.get_type::<Interrupted>())?;
    m.add("Timeout", py.get_type::<Timeout>())?;
    Ok(())
}
