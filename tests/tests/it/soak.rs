//! The soak's one-minute version (the long one is a command:
//! `cargo run --release -p integration-tests --bin soak -- --minutes 30`,
//! figures in docs/benchmarks.md): both worlds under the seeded faults,
//! every invariant checked.

use integration_tests::soak::{run, SoakConfig};
use integration_tests::Scratch;
use std::time::Duration;

#[test]
fn a_minute_of_faults_loses_nothing_outside_their_windows() {
    let s = Scratch::new("soak-1min");
    let report = run(&SoakConfig { duration: Duration::from_secs(60), seed: 7 }, &s);
    report.print();
    assert!(!report.faults.is_empty(), "the schedule ran");
    assert!(report.recordings >= 2, "both worlds recorded");
    assert!(report.violations.is_empty(), "{:?}", report.violations);
}
