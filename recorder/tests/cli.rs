//! The binary's command line (also makes `cargo test` build the binary the
//! end-to-end tests in `tests/` run).

#[test]
fn summary_of_a_missing_file_is_an_error() {
    let exe = env!("CARGO_BIN_EXE_recorder");
    let out = std::process::Command::new(exe)
        .args(["summary", "/nonexistent.mcap"])
        .env("EMPATHY_LOG_FORMAT", "json")
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(protocol::exit::Code::Failure.number().into()));
    let err = String::from_utf8_lossy(&out.stderr);
    let event: serde_json::Value = serde_json::from_str(err.lines().next().unwrap_or_default()).expect("a JSON event");
    assert_eq!(event["event"], "failed");
    assert!(event["message"].as_str().is_some_and(|m| m.contains("/nonexistent.mcap")), "names the file: {err}");
}
