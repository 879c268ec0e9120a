"""Shared fixtures: the repository's scenarios, small manifests written for
a test (few episodes), and the Rust binaries (EMPATHY_BIN_DIR, set by the
integration test that runs this suite; the zenoh tests skip without it)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"

# Every world, with a manifest and the slots a test plays from Python.
WORLDS = {
    "rescue": ("rescue-demo.toml", ["helper"]),
    "snowdrift": ("snowdrift.toml", ["p1", "p2"]),
    "resonance": ("resonance.toml", ["observer"]),
    "cleanup": ("cleanup.toml", ["p1"]),
}


def small(tmp_path: Path, name: str, episodes: int, **replace: str) -> Path:
    """A copy of scenarios/`name` with `episodes` episodes (and any other
    `key = value` lines replaced)."""
    text = (SCENARIOS / name).read_text()
    text = re.sub(r"(?m)^episodes\s*=.*$", f"episodes = {episodes}", text, count=1)
    for k, v in replace.items():
        text, n = re.subn(rf"(?m)^{k}\s*=.*$", f"{k} = {v}", text, count=1)
        if n == 0 and k == "id":
            text = text.replace("[world]\n", f"[world]\nid = {v}\n", 1)
        elif n == 0:
            raise KeyError(f"{name} has no line `{k} = ...`")
    out = tmp_path / name
    out.write_text(text)
    return out


@pytest.fixture
def bin_dir() -> Path:
    d = os.environ.get("EMPATHY_BIN_DIR")
    if not d:
        pytest.skip("EMPATHY_BIN_DIR (the Rust binaries) is not set")
    return Path(d)
