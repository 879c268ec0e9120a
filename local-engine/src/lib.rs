//! The lab bench: a whole session — the world, the session engine and one
//! brain per slot — in one process, with no transport.
//!
//! It runs the same engine (`worlds`) and the same brains (`brain`) the
//! runtime runs over zenoh, feeds them the same bytes in the same order, and
//! writes the recording `recorder record` would have written
//! ([`recording::session_file`]). It is trusted only as far as it is proven
//! identical: `env-server sweep --engine local` runs a sample of its
//! sessions over zenoh too and diffs the recordings (`recorder diff`).
//!
//! Architecture invariant: no zenoh and no tokio here (`cargo tree -p
//! local-engine`); the env-server links brains only through this crate.

pub mod error;
pub mod estimate;
pub mod file_thread;
pub mod session;

pub use error::LocalError;
pub use estimate::{recording_size, SizeEstimate};
pub use session::{run, simulate, simulate_with_brains, LocalConfig, LocalReport, SavedBrain, SlotBrain, Stepper};
