"""How much the Python crossing costs: steps per second of snowdrift with
three slots (one Python, two empathic Rust brains) through the ParallelEnv,
against the in-process engine alone (the same world with the third slot a
Rust `random`), and against a pure-Python PettingZoo environment from the
registry (pettingzoo's generated_agents_parallel_v0), in one run.

    python python/bench/steps.py [--steps 20000]

Prints one markdown table (docs/benchmarks.md keeps the results).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import empathy_runtime as er
from empathy_runtime import _native

REPO = Path(__file__).resolve().parents[2]


def manifest(tmp: Path, p3_kind: str) -> Path:
    text = (REPO / "scenarios" / "snowdrift.toml").read_text()
    text = re.sub(r"(?m)^episodes\s*=.*$", "episodes = 100000", text, count=1)
    head, p3 = text.split('name = "p3"')
    p3 = re.sub(r"agent = \{[^}]*\}", f'agent = {{ kind = "{p3_kind}" }}', p3, count=1)
    out = tmp / f"snowdrift-{p3_kind}.toml"
    out.write_text(head + 'name = "p3"' + p3)
    return out


def engine_alone(m: Path, steps: int) -> float:
    env = _native.Env(str(m), [], None)
    env.start(None)
    t = time.perf_counter()
    for _ in range(steps):
        env.advance()
    dt = time.perf_counter() - t
    env.close()
    return steps / dt


def parallel(m: Path, steps: int) -> float:
    env = er.parallel_env(m, learners=["p3"])
    obs, _ = env.reset(seed=1)
    t = time.perf_counter()
    for k in range(steps):
        # A policy that costs next to nothing: the legal actions in turn.
        legal = np.flatnonzero(obs["p3"]["action_mask"])
        obs, _, _, _, _ = env.step({"p3": int(legal[k % len(legal)])})
        if not env.agents:
            obs, _ = env.reset()
    dt = time.perf_counter() - t
    env.close()
    return steps / dt


def pure_python(steps: int) -> float:
    from pettingzoo.test.example_envs import generated_agents_parallel_v0

    env = generated_agents_parallel_v0.parallel_env()
    obs, _ = env.reset(seed=1)
    t = time.perf_counter()
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step({a: env.action_space(a).sample() for a in env.agents})
        if not env.agents:
            obs, _ = env.reset()
    return steps / (time.perf_counter() - t)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20000)
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        alone = engine_alone(manifest(tmp, "random"), a.steps)
        par = parallel(manifest(tmp, "external"), a.steps)
        pure = pure_python(a.steps)
    print("| what | steps/s | µs/step |")
    print("|---|---:|---:|")
    for name, v in [
        ("in-process engine alone (p1, p2 empathic, p3 Rust random)", alone),
        ("ParallelEnv (p1, p2 empathic, p3 Python: the legal actions in turn)", par),
        ("pettingzoo generated_agents_parallel_v0 (pure Python, random actions)", pure),
    ]:
        print(f"| {name} | {v:,.0f} | {1e6 / v:.1f} |")
    print(f"\nParallelEnv / engine alone: {alone / par:.2f}x the time per step (goal <= 2)")


if __name__ == "__main__":
    sys.exit(main())
