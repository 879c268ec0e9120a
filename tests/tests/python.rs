//! The Python package (`python/`), in a test binary of its own (it loads
//! both cores): its extension built by cargo into this workspace's target
//! directory, with the features `cargo test --workspace` resolved, and put
//! beside the package's Python sources (where `maturin develop` puts it),
//! then its pytest suite — the in-process PettingZoo and Gymnasium envs on
//! every world with their API tests, a Python agent over zenoh recording
//! what the in-process env records (`recorder diff`), a Python deceiver
//! injected with --replace, and a named exception for each bad input —
//! and the learner example, which must beat a learner that does not learn.

use integration_tests::*;
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

/// The tests' Python with numpy, Gymnasium, PettingZoo and pytest (pinned),
/// and `empathy_runtime`'s extension built from this checkout.
fn python_with_bindings() -> std::path::PathBuf {
    static PY: OnceLock<std::path::PathBuf> = OnceLock::new();
    PY.get_or_init(|| {
        let py = python();
        let venv = py.parent().and_then(|b| b.parent()).expect("the venv").to_path_buf();
        let marker = venv.join(".ready-numpy-2.2.6-gymnasium-1.2.0-pettingzoo-1.25.0-pytest-8.4.2");
        if !marker.exists() {
            let ok = Command::new(&py)
                .args(["-m", "pip", "install", "-q"])
                .args(["numpy==2.2.6", "gymnasium==1.2.0", "pettingzoo==1.25.0", "pytest==8.4.2"])
                .status()
                .expect("pip")
                .success();
            assert!(ok, "cannot install numpy, gymnasium, pettingzoo and pytest from PyPI");
            std::fs::write(&marker, "").expect("marker");
        }
        build_extension();
        py
    })
    .clone()
}

/// Builds the extension (`lib_native.so`) and copies it to
/// `python/empathy_runtime/_native.abi3.so`, the file `maturin develop`
/// writes. Not maturin: it builds the crate alone, whose features differ
/// from the workspace's (nix turns on libc's `extra_traits`), and so
/// compiled zenoh and everything under it a second time (about 4 minutes
/// of CI). Selecting the whole workspace with a test target resolves the
/// features as `cargo test --workspace` did, so only pyo3 and the crate
/// itself are compiled here.
fn build_extension() {
    let dir = target_dir();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut c = Command::new("nice");
    // At the lowest priority, as a cold build beside other work.
    c.args(["-n", "19"]).arg(cargo).args(["build", "-q", "--workspace", "--lib", "--test", "python"]);
    if dir.file_name().is_some_and(|n| n == "release") {
        c.arg("--release");
    }
    let out = c.current_dir(repo()).env("CARGO_TARGET_DIR", dir.parent().expect("target/")).output().expect("cargo");
    assert!(
        out.status.success(),
        "building the extension failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let to = repo().join("python/empathy_runtime/_native.abi3.so");
    // A new file, not written over the old: a Python that has the old one
    // loaded keeps its mapping.
    let tmp = to.with_extension("so.new");
    std::fs::copy(dir.join("lib_native.so"), &tmp).expect("copy the extension");
    std::fs::rename(&tmp, &to).expect("install the extension");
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
        // The package from its sources, as `maturin develop` installs it.
        .env("PYTHONPATH", repo().join("python"))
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
