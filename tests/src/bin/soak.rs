//! `soak [--minutes N] [--seed S]`: two worlds under a seeded schedule of
//! faults for N minutes (default 30), then the invariants checked and
//! printed (see `integration_tests::soak`). Exit 1 if one broke. Run from
//! `cargo run --release -p integration-tests --bin soak`, after
//! `cargo build --release --workspace` (it starts the release binaries
//! beside it). KEEP_SCRATCH=1 keeps the logs and recordings.

use integration_tests::soak::{run, SoakConfig};
use integration_tests::Scratch;
use std::time::Duration;

fn main() -> std::process::ExitCode {
    let mut minutes = 30.0_f64;
    let mut seed = 1_u64;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let value = it.next();
        let parsed = match (a.as_str(), value) {
            ("--minutes", Some(v)) => v.parse().map(|m| minutes = m).is_ok(),
            ("--seed", Some(v)) => v.parse().map(|s| seed = s).is_ok(),
            _ => false,
        };
        if !parsed {
            eprintln!("usage: soak [--minutes N] [--seed S]   (got {a:?})");
            return std::process::ExitCode::from(2);
        }
    }
    if !(minutes.is_finite() && minutes > 0.0) {
        eprintln!("--minutes must be a positive number of minutes");
        return std::process::ExitCode::from(2);
    }
    let s = Scratch::new("soak");
    eprintln!("soak: {minutes} minutes, seed {seed}, in {}", s.0.display());
    let report = run(&SoakConfig { duration: Duration::from_secs_f64(minutes * 60.0), seed }, &s);
    report.print();
    if report.violations.is_empty() {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    }
}
