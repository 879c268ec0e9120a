"""What maturin reads, checked against the crate it builds. The tests build
the extension with cargo (a dev-dependency of the tests crate), not with
maturin, so nothing else would notice `pyproject.toml` drifting from
`Cargo.toml`: a module name the crate does not export, a package directory
that moved, a feature the crate lost."""

from __future__ import annotations

import tomllib
from pathlib import Path

import empathy_runtime

PYTHON = Path(__file__).resolve().parents[1]


def _load(name: str) -> dict:
    with open(PYTHON / name, "rb") as f:
        return tomllib.load(f)


def test_pyproject_names_the_module_the_crate_builds() -> None:
    maturin = _load("pyproject.toml")["tool"]["maturin"]
    lib = _load("Cargo.toml")["lib"]
    package, _, module = maturin["module-name"].rpartition(".")
    assert module == lib["name"], f"maturin builds {maturin['module-name']}, the crate's lib is {lib['name']}"
    assert "cdylib" in lib["crate-type"], "maturin needs the crate's cdylib"
    # The package beside the extension is where python-source points.
    source = PYTHON / maturin["python-source"] / package.replace(".", "/")
    assert (source / "__init__.py").is_file(), f"no package at {source}"
    assert (source / f"{module}.pyi").is_file(), "the extension's stubs ship beside it"
    assert Path(empathy_runtime.__file__).resolve().parent == source.resolve()


def test_pyproject_asks_only_for_features_the_crate_has() -> None:
    features = set(_load("Cargo.toml").get("features", {}))
    for f in _load("pyproject.toml")["tool"]["maturin"].get("features", []):
        assert f in features, f"pyproject.toml asks maturin for feature {f!r}, which the crate does not have"


def test_the_extension_loaded_is_the_package_s_own() -> None:
    from empathy_runtime import _native

    assert Path(_native.__file__).resolve().parent == Path(empathy_runtime.__file__).resolve().parent
