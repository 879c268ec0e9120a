//! How zenoh's own threads are laid out in our processes.
//!
//! zenoh 1.10.2 runs five tokio runtimes of its own: `rx` (two workers),
//! `tx`, `app`, `acc` and `net` (one each). A message read on the `rx`
//! pool whose callback puts an answer hands the answer's batch to the `tx`
//! pool's thread: one more thread wake per hop than the link needs. Handed
//! over to one pool, zenoh runs on one thread per process and the answer's
//! batch goes out from the same thread after the callback returns.
//! Measured (docs/benchmarks.md, "Latency and scale, round five"): a bare
//! zenoh round trip costs the answering process less than half the CPU
//! (33-35 against 77-85 µs), and the 64-player world is faster.
//!
//! Only the agent uses it (and `env-server bench-pong`, which stands for
//! an agent in the benchmarks). The processes that hold many links and
//! must outlive a dead one (the env-server, the recorder, the routers)
//! keep zenoh's own layout: on one pool, or on one `rx` worker with
//! zenoh's acceptor on it, the env-server's `close` hung behind a dead
//! link, and zenoh's own source warns that its readers on `tx` deadlock
//! (docs/benchmarks.md, rounds five and six, has the measurements and
//! where the close waits). An agent has one link and, playing in
//! lockstep, sends only when the env-server has just sent to it, so its
//! queue fills only if the env-server stops reading for long, and then
//! the world is stalled anyway. It listens on nothing (unless given
//! `--listen` or a zenoh file that listens), so the listener's hang
//! cannot reach it.
//!
//! zenoh reads the layout from `ZENOH_RUNTIME` once, at its first use, and
//! offers no other way to set it. So the agent calls [`one_pool`] first
//! thing in `main`, before any thread starts (setting the environment is
//! only sound then). A `ZENOH_RUNTIME` already set is left alone, so a
//! measurement can run zenoh's own layout (`()`) or another.

/// The environment variable zenoh reads its runtimes' layout from.
pub const ZENOH_RUNTIME_ENV: &str = "ZENOH_RUNTIME";

/// Every zenoh pool handed over to `tx` (one worker thread).
pub const ONE_POOL: &str = "(rx: (handover: tx), app: (handover: tx), acc: (handover: tx), net: (handover: tx))";

/// Sets [`ONE_POOL`] unless `ZENOH_RUNTIME` is already set. Call it before
/// the process starts any thread.
pub fn one_pool() {
    if std::env::var_os(ZENOH_RUNTIME_ENV).is_none() {
        std::env::set_var(ZENOH_RUNTIME_ENV, ONE_POOL);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // One test touches the variable, so no other test of this crate races it.
    #[test]
    fn one_pool_sets_the_layout_once_and_leaves_a_chosen_one_alone() {
        std::env::remove_var(ZENOH_RUNTIME_ENV);
        one_pool();
        assert_eq!(std::env::var(ZENOH_RUNTIME_ENV).as_deref(), Ok(ONE_POOL));
        std::env::set_var(ZENOH_RUNTIME_ENV, "()");
        one_pool();
        assert_eq!(std::env::var(ZENOH_RUNTIME_ENV).as_deref(), Ok("()"));
        std::env::remove_var(ZENOH_RUNTIME_ENV);
    }
}
