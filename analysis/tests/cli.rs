//! The binary's command line (also makes `cargo test` build the binary that
//! `recorder report|export|watch` hand over to).

#[test]
fn a_report_of_nothing_is_a_usage_error() {
    let exe = env!("CARGO_BIN_EXE_recorder-analysis");
    let out = std::process::Command::new(exe)
        .args(["report", "snowdrift", "--out", "/nonexistent"])
        .env("EMPATHY_LOG_FORMAT", "json")
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(protocol::exit::Code::Usage.number().into()));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no recordings"), "says why: {err}");
}
