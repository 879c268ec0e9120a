//! How zenoh's own threads are laid out in each of our processes.
//!
//! zenoh 1.10.2 runs five tokio runtimes of its own: `rx` (two workers),
//! `tx`, `app`, `acc` and `net` (one each). Every hop between them is one
//! more thread wake per message. Each of our binaries picks the layout its
//! role needs, first thing in `main` ([`set`]); docs/benchmarks.md
//! (rounds five to seven of issue 28) has the measurements.
//!
//! - [`Layout::Agent`]: every pool handed over to `tx`, one thread. An
//!   agent's answer leaves from the thread that read the question. It has
//!   one link and, playing in lockstep, sends only when the env-server has
//!   just sent to it, so a full queue means the world is stalled anyway.
//! - [`Layout::Hub`], the world's process (`env-server serve` and the
//!   benchmarks that host a world): one `rx` worker, with `app`, `acc` and
//!   `net` on it and `tx` apart. The acceptor matters: tokio registers an
//!   accepted socket with the runtime that accepted it, so with zenoh's
//!   own layout every agent's link gets its readiness from the acceptor's
//!   thread, which then wakes the reader. `rx` and `tx` stay apart, as
//!   zenoh's source requires ("If this is on ZRuntime::TX, a deadlock
//!   would occur", `zenoh-transport`, `start_rx`).
//! - [`Layout::Zenoh`], zenoh's own, for the processes that are not on the
//!   tick's path (the recorder, the routers, the launcher, the tools).
//!
//! One `rx` worker means that whatever blocks it stops every link's
//! reading. zenoh blocks it in two places: a link reader that routes into
//! a full queue waits up to `wait_before_close` (5 s for a peer), and a
//! dropped TCP link blocks in `close(2)` for zenoh's `SO_LINGER` (10 s by
//! default, which made the hub's session close time out behind a dead
//! link). The second is cut to 1 s at build time (`.cargo/config.toml`,
//! `TCP_LINGER_TIMEOUT`). The first needs routing, and the world's process
//! routes nothing in our modes: as a `peer` it forwards nothing for other
//! peers (zenoh's peers do not), and as a `client` its router does the
//! routing. Its own callbacks never block (`runtime::server`'s inbox
//! drops and counts on a full lane). A zenoh file that made it a router
//! would bring the wait back.
//!
//! zenoh reads the layout from `ZENOH_RUNTIME` once, at its first use, and
//! offers no other way to set it; setting the environment is only sound
//! before any thread starts, hence first thing in `main`. A child process
//! inherits its parent's variable, so a value that is one of ours is taken
//! as inherited and replaced by the child's own; any other value is the
//! user's (`ZENOH_RUNTIME='()'` runs zenoh's own layout everywhere) and is
//! left alone.

/// The environment variable zenoh reads its runtimes' layout from.
pub use zenoh_runtime::ZENOH_RUNTIME_ENV;

/// Every zenoh pool handed over to `tx` (one worker thread).
pub const ONE_POOL: &str = "(rx: (handover: tx), app: (handover: tx), acc: (handover: tx), net: (handover: tx))";

/// One `rx` worker holding `app`, `acc` and `net`; `tx` apart.
pub const HUB: &str = "(app: (handover: rx), acc: (handover: rx), net: (handover: rx), rx: (worker_threads: 1))";

/// Which layout a process runs, by its role.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// One thread for all of zenoh ([`ONE_POOL`]).
    Agent,
    /// The world's process ([`HUB`]).
    Hub,
    /// zenoh's own.
    Zenoh,
}

impl Layout {
    /// The `ZENOH_RUNTIME` value, `None` for zenoh's own (the variable unset).
    pub fn ron(self) -> Option<&'static str> {
        match self {
            Layout::Agent => Some(ONE_POOL),
            Layout::Hub => Some(HUB),
            Layout::Zenoh => None,
        }
    }
}

/// What [`set`] does to `ZENOH_RUNTIME`.
#[derive(Debug, PartialEq, Eq)]
enum Change {
    Set(&'static str),
    /// zenoh's own layout: no variable.
    Unset,
    /// The user's own value.
    Keep,
}

/// What `ZENOH_RUNTIME` should become for `layout`, given its value now
/// (one of ours is inherited from a parent; any other is the user's).
fn choose(layout: Layout, now: Option<&str>) -> Change {
    match (now, layout.ron()) {
        (Some(v), _) if v != ONE_POOL && v != HUB => Change::Keep,
        (_, Some(v)) => Change::Set(v),
        (_, None) => Change::Unset,
    }
}

/// Sets `ZENOH_RUNTIME` for `layout`, unless the user set a layout of
/// their own. Call it before the process starts any thread.
pub fn set(layout: Layout) {
    let now = std::env::var(ZENOH_RUNTIME_ENV).ok();
    match choose(layout, now.as_deref()) {
        Change::Keep => {}
        Change::Set(v) => std::env::set_var(ZENOH_RUNTIME_ENV, v),
        Change::Unset => std::env::remove_var(ZENOH_RUNTIME_ENV),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_role_takes_its_layout_over_an_inherited_one() {
        for inherited in [None, Some(ONE_POOL), Some(HUB)] {
            assert_eq!(choose(Layout::Agent, inherited), Change::Set(ONE_POOL));
            assert_eq!(choose(Layout::Hub, inherited), Change::Set(HUB));
            assert_eq!(choose(Layout::Zenoh, inherited), Change::Unset);
        }
    }

    #[test]
    fn a_layout_the_user_chose_is_left_alone() {
        for layout in [Layout::Agent, Layout::Hub, Layout::Zenoh] {
            assert_eq!(choose(layout, Some("()")), Change::Keep);
            assert_eq!(choose(layout, Some("(rx: (worker_threads: 4))")), Change::Keep);
        }
    }

    // The one test that touches the variable, so no other test of this
    // crate races it.
    #[test]
    fn set_writes_the_variable_zenoh_reads() {
        std::env::remove_var(ZENOH_RUNTIME_ENV);
        set(Layout::Hub);
        assert_eq!(std::env::var(ZENOH_RUNTIME_ENV).as_deref(), Ok(HUB));
        set(Layout::Agent);
        assert_eq!(std::env::var(ZENOH_RUNTIME_ENV).as_deref(), Ok(ONE_POOL));
        set(Layout::Zenoh);
        assert!(std::env::var_os(ZENOH_RUNTIME_ENV).is_none());
        std::env::set_var(ZENOH_RUNTIME_ENV, "()");
        set(Layout::Agent);
        assert_eq!(std::env::var(ZENOH_RUNTIME_ENV).as_deref(), Ok("()"));
        std::env::remove_var(ZENOH_RUNTIME_ENV);
    }
}
