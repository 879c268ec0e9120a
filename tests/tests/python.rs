//! The Python package (`python/`), in a test binary of its own (it loads
//! both cores): its extension, built by `cargo test --workspace` with the
//! other tests' features (a dev-dependency of this crate), put beside the
//! package's Python sources (where `maturin develop` puts it),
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
        install_extension();
        py
    })
    .clone()
}

/// Copies the extension (`lib_native.so`) to
/// `python/empathy_runtime/_native.abi3.so`, the file `maturin develop`
/// writes. cargo has built it, with the workspace's features, for this very
/// test binary: it is a dev-dependency of this crate (tests/Cargo.toml),
/// and so it comes out of the same `cargo test --workspace` build as the
/// binaries the tests run. (Built alone, by maturin or `-p`, the crate
/// resolves other features, and zenoh and everything under it compiled a
/// second time: about 4 minutes of CI.)
fn install_extension() {
    let built = target_dir().join("deps/lib_native.so");
    assert!(
        built.is_file(),
        "{} is missing: run the tests with `cargo test --workspace` (or `-p integration-tests`), which builds it",
        built.display()
    );
    let to = repo().join("python/empathy_runtime/_native.abi3.so");
    // A new file, not written over the old: a Python that has the old one
    // loaded keeps its mapping.
    let tmp = to.with_extension("so.new");
    std::fs::copy(&built, &tmp).expect("copy the extension");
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
