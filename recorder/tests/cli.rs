//! The binary's command line (also makes `cargo test` build the binary the
//! end-to-end tests in `tests/` run).

#[test]
fn summary_of_a_missing_file_is_an_error() {
    let exe = env!("CARGO_BIN_EXE_recorder");
    let out = std::process::Command::new(exe).args(["summary", "/nonexistent.mcap"]).output().expect("run");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read /nonexistent.mcap"));
}
