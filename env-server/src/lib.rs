//! `env-server`'s command line ([`cli`]): the runtime's commands (crate
//! `runtime`: serve, check, launch, simulate, sweep), and as subcommands
//! the benchmarks (crate `bench`) and the deployment tools (crate
//! `deploy`), so every command stays where users find it.

pub mod cli;
