"""A Python agent's tick over zenoh against a Rust agent's, in the same
world and the same run: rescue (scripted helper) with its wanderer played
once by the Rust `random` kind and once by a Python policy drawing the
same way, each session timed by the env-server (its session_end event:
ticks/s and the tick latency median).

    python python/bench/zenoh_tick.py --bin-dir target/release [--episodes 200]
"""

from __future__ import annotations

import argparse
import json
import re
import socket
import subprocess
import sys
import tempfile
import uuid
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
# A policy that costs next to nothing (the legal actions in turn): what is
# measured is the crossing, not a policy's own cost.
POLICY = '''
import numpy as np
k = 0
def policy(obs, info):
    global k
    if info["done"]:
        return 0
    k += 1
    legal = np.flatnonzero(obs["action_mask"])
    return int(legal[k % len(legal)])
'''


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def session(bin_dir: Path, tmp: Path, episodes: int, python: bool) -> dict:
    wid, port = f"bench-{uuid.uuid4().hex[:8]}", free_port()
    ep = f"tcp/127.0.0.1:{port}"
    text = (REPO / "scenarios" / "rescue-demo.toml").read_text()
    text = re.sub(r"(?m)^episodes\s*=.*$", f"episodes = {episodes}", text, count=1)
    text = re.sub(r"(?m)^endpoint\s*=.*$", f'endpoint = "{ep}"', text, count=1)
    text = re.sub(r"(?m)^required\s*=.*$", "required = false", text, count=1)
    text = text.replace("[world]\n", f'[world]\nid = "{wid}"\n', 1)
    m = tmp / f"{wid}.toml"
    m.write_text(text)
    (tmp / "bench_policy.py").write_text(POLICY)
    server = subprocess.Popen([bin_dir / "env-server", "serve", m, "--log-format", "json"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    helper = subprocess.Popen([bin_dir / "agent", "--world", wid, "--slot", "helper", "--connect", ep],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if python:
        wanderer = subprocess.Popen([sys.executable, "-m", "empathy_runtime", "agent", "--world", wid, "--slot",
                                     "wanderer", "--connect", ep, "--policy", "bench_policy:policy"],
                                    cwd=tmp, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    else:
        wanderer = subprocess.Popen([bin_dir / "agent", "--world", wid, "--slot", "wanderer", "--connect", ep,
                                     "random"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, err = server.communicate(timeout=600)
    helper.wait(60)
    wanderer.wait(60)
    for line in err.splitlines():
        try:
            ev = json.loads(line)
        except json.JSONDecodeError:
            continue
        if ev.get("event") == "session_end":
            msg = ev.get("message", "")
            median = re.search(r"median (\d+) µs", msg)
            return {"ticks_per_s": ev["ticks_per_s"], "median_us": float(median.group(1)) if median else float("nan")}
    raise RuntimeError(f"no session_end from the env-server:\n{err[-2000:]}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin-dir", default=str(REPO / "target" / "release"))
    p.add_argument("--episodes", type=int, default=200)
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        rows = [(name, session(Path(a.bin_dir), Path(d), a.episodes, py))
                for name, py in [("Rust `random` wanderer", False), ("Python wanderer (legal actions in turn)", True),
                                 ("Rust `random` wanderer (again)", False), ("Python wanderer (again)", True)]]
    print("| wanderer | ticks/s | tick latency median (µs) |")
    print("|---|---:|---:|")
    for name, r in rows:
        print(f"| {name} | {r['ticks_per_s']:,.0f} | {r['median_us']:.0f} |")
    rust = (rows[0][1]["median_us"] + rows[2][1]["median_us"]) / 2
    py = (rows[1][1]["median_us"] + rows[3][1]["median_us"]) / 2
    print(f"\nPython / Rust tick latency median: {py / rust:.2f}x (goal <= 1.3)")


if __name__ == "__main__":
    sys.exit(main())
