//! The sizes every process holds others to, in one place: no input from the
//! network may make a process grow without bound.

/// The largest message zenoh reassembles for us (its own default is 1 GiB):
/// a larger one is dropped by the transport before it reaches any of our
/// code. A session start of a 64-player world is about 0.2 MiB.
pub const MAX_MESSAGE_BYTES: usize = 4 << 20;

/// The largest payload accepted on an `act` key, checked before decoding.
/// An action with the spiking brain's telemetry is a few hundred bytes.
pub const MAX_ACTION_BYTES: usize = 64 << 10;

/// The largest join request, checked before decoding (a spec with every
/// brain parameter is a few KiB of TOML).
pub const MAX_JOIN_BYTES: usize = 256 << 10;

/// Actions queued per agent between two reads of the env-server's loop: a
/// sender past it loses its own surplus, never another agent's actions.
pub const ACTIONS_PER_AGENT: usize = 32;

/// Joins, queries and liveliness changes queued at once.
pub const CONTROL_QUEUE: usize = 1024;

/// How often a recorder proves itself to the env-server with the world key
/// while that server is up (ms). A liveliness token proves nothing (anyone
/// may declare one under any id), so presence counts only with a proof
/// this recent: see [`RECORDER_PROOF_FRESH_MS`].
pub const RECORDER_PROOF_EVERY_MS: u64 = 2_000;

/// How recent a recorder's last proof must be for the env-server to count
/// it (three missed proofs and it is not there).
pub const RECORDER_PROOF_FRESH_MS: u64 = 3 * RECORDER_PROOF_EVERY_MS;

/// How often an agent that has nothing else to say repeats its signed
/// `Ready` (ms): before the start, while the world waits, in a stall. Its
/// actions prove it alive at every tick; this proves it between them.
pub const AGENT_HEARTBEAT_MS: u64 = 1_000;

/// How long a holder may be silent (no signed message) before a new
/// process under its id takes its slot (ms). A liveliness token proves
/// nothing (anyone can declare one on `alive/agent/<id>`, and keep a dead
/// agent's slot held with it); a signed message does.
pub const HOLDER_SILENT_MS: u64 = 3 * AGENT_HEARTBEAT_MS;

/// The largest manifest read (bytes). Its text travels in the session
/// start, which must stay under [`MAX_MESSAGE_BYTES`] with every slot's
/// description; the largest shipped manifest is a few KiB.
pub const MAX_MANIFEST_BYTES: usize = 1 << 20;

/// The most slots a world may have: a slot's index is one byte on the wire.
pub const MAX_SLOTS: usize = 256;
