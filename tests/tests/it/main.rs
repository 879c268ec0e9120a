//! End-to-end tests: real processes, real zenoh on loopback, a unique world
//! and port per test, a timeout on every wait. One binary, made of modules.

mod acl;
mod analysis;
mod architecture;
mod bad_input;
mod by_hand;
mod cleanup;
mod deception;
mod deception_learning;
mod determinism;
mod export;
mod faults;
mod fidelity;
mod human;
mod launch;
mod local_engine;
mod old_recordings;
mod outside_clients;
mod rescue_pipeline;
mod resonance;
mod restarts;
mod routers;
mod shards;
mod snowdrift;
mod soak;
mod strangers;
mod tunnel;
mod watch;
mod zenoh_threads;
