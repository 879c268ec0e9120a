//! The binary's command line (also makes `cargo test` build the binary the
//! end-to-end tests in `tests/` run).

#[test]
fn help_and_version() {
    let exe = env!("CARGO_BIN_EXE_agent");
    let out = std::process::Command::new(exe).arg("--help").output().expect("run");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for kind in protocol::KINDS.iter().map(|k| k.name) {
        assert!(text.contains(kind), "--help lists every kind: {kind} missing");
    }
    let out = std::process::Command::new(exe).arg("--version").output().expect("run");
    assert!(String::from_utf8_lossy(&out.stdout).contains(protocol::SOFTWARE_VERSION));
}
