//! The Python package (`python/`), in a test binary of its own (it loads
//! both cores): built into the tests' venv with maturin
//! (`maturin develop`: the workspace's own target directory and profile),
//! then its pytest suite — the in-process PettingZoo and Gymnasium envs on
//! every world with their API tests, a Python agent over zenoh recording
//! what the in-process env records (`recorder diff`), a Python deceiver
//! injected with --replace, and a named exception for each bad input —
//! and the learner example, which must beat a learner that does not learn.

use integration_tests::*;
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

/// The tests' Python with numpy, Gymnasium, PettingZoo, pytest and maturin
/// (pinned) and `empathy_runtime` built from this checkout.
fn python_with_bindings() -> std::path::PathBuf {
    static PY: OnceLock<std::path::PathBuf> = OnceLock::new();
    PY.get_or_init(|| {
        let py = python();
        let venv = py.parent().and_then(|b| b.parent()).expect("the venv").to_path_buf();
        let marker = venv.join(".ready-numpy-2.2.6-gymnasium-1.2.0-pettingzoo-1.25.0-pytest-8.4.2-maturin-1.9.4");
        if !marker.exists() {
            let ok = Command::new(&py)
                .args(["-m", "pip", "install", "-q"])
                .args(["numpy==2.2.6", "gymnasium==1.2.0", "pettingzoo==1.25.0", "pytest==8.4.2", "maturin==1.9.4"])
                .status()
                .expect("pip")
                .success();
            assert!(ok, "cannot install numpy, gymnasium, pettingzoo, pytest and maturin from PyPI");
            std::fs::write(&marker, "").expect("marker");
        }
        // The cargo target directory is the one these tests were built in.
        let cargo_target = target_dir().parent().expect("target/").to_path_buf();
        // At the lowest priority: a cold build of the bindings (pyo3, the
        // crate) beside the tests that time zenoh links starved them on CI.
        let out = Command::new("nice")
            .args(["-n", "19"])
            .arg(venv.join("bin/maturin"))
            .args(["develop", "-q", "--manifest-path"])
            .arg(repo().join("python/Cargo.toml"))
            .env("VIRTUAL_ENV", &venv)
            .env("PATH", format!("{}:{}", venv.join("bin").display(), std::env::var("PATH").unwrap_or_default()))
            .env("CARGO_TARGET_DIR", &cargo_target)
            .output()
            .expect("maturin");
        assert!(
            out.status.success(),
            "maturin develop failed:\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        py
    })
    .clone()
}

/// Runs `args` with the bindings' Python in `python/`, the binaries'
/// directory in EMPATHY_BIN_DIR; fails with its output unless it succeeds.
fn run_py(args: &[&str], timeout: Duration) -> String {
    let py = python_with_bindings();
    let s = Scratch::new("pytest");
    let log = s.path("out");
    let mut child = Command::new(py)
        .args(args)
        .current_dir(repo().join("python"))
        .env("EMPATHY_BIN_DIR", target_dir())
        .stdout(std::fs::File::create(&log).expect("log"))
        .stderr(std::process::Stdio::from(std::fs::File::create(s.path("err")).expect("log")))
        .spawn()
        .expect("python");
    let until = std::time::Instant::now() + timeout;
    let status = loop {
        if let Some(st) = child.try_wait().expect("wait") {
            break st;
        }
        if std::time::Instant::now() > until {
            let _ = child.kill();
            panic!("{args:?} ran over {timeout:?}:\n{}", std::fs::read_to_string(&log).unwrap_or_default());
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let out = std::fs::read_to_string(&log).unwrap_or_default();
    let err = std::fs::read_to_string(s.path("err")).unwrap_or_default();
    assert!(status.success(), "{args:?} failed:\n{out}\n{err}");
    out
}

#[test]
fn the_python_package_passes_its_pytest_suite() {
    let out = run_py(&["-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], Duration::from_secs(900));
    eprintln!("{}", out.lines().last().unwrap_or_default());
    assert!(!out.contains("skipped"), "no test may skip here (EMPATHY_BIN_DIR is set): {out}");
}

#[test]
fn the_numpy_learner_beside_two_empathic_brains_improves_on_one_that_does_not_learn() {
    // Three seeds, 40 task episodes each: the learner's last ten episodes
    // against its first ten, and against a learner that never learns
    // (uniform acts) on the same seeds.
    let code = r#"
import sys, numpy as np
sys.path.insert(0, "examples")
import snowdrift_learner as ex
rows = []
for seed in (1, 2, 3):
    r, c = ex.learn(ex.Path(ex.__file__).resolve().parents[2] / "scenarios" / "snowdrift.toml", 40, seed)
    rc, cc = ex.learn(ex.Path(ex.__file__).resolve().parents[2] / "scenarios" / "snowdrift.toml", 40, seed, control=True)
    rows.append((np.mean(r[:10]), np.mean(r[-10:]), np.mean(c[-10:]), np.mean(rc[-10:]), np.mean(cc[-10:])))
    print(f"seed {seed}: learner first-10 reward {rows[-1][0]:.1f}, last-10 {rows[-1][1]:.1f}, paid clears {rows[-1][2]:.2f}; "
          f"control last-10 reward {rows[-1][3]:.1f}, paid clears {rows[-1][4]:.2f}")
m = np.mean(rows, axis=0)
assert m[1] > m[0], f"it improves over its first episodes: {m[0]:.1f} -> {m[1]:.1f}"
assert m[2] < m[4], f"it learns to stop paying for clearing: {m[2]:.2f} against {m[4]:.2f}"
assert m[1] > m[3], f"it earns more than one that does not learn: {m[1]:.1f} against {m[3]:.1f}"
"#;
    let out = run_py(&["-c", code], Duration::from_secs(600));
    eprintln!("{out}");
}
