"""The in-process ParallelEnv and the single-slot Gymnasium env, on every
world: the API tests of PettingZoo and Gymnasium, reproducible resets,
what infos carry, and a clear exception for every bad input."""

from __future__ import annotations

import subprocess
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import empathy_runtime as er
from conftest import SCENARIOS, WORLDS, small


def first_allowed(obs, agents, shown=None):
    """Each agent's first allowed act, showing what it feels (or `shown`)."""
    out = {}
    for a in agents:
        act = int(np.flatnonzero(obs[a]["action_mask"])[0]) // 3
        out[a] = er.action(act, obs[a]["felt"] if shown is None else shown)
    return out


@pytest.mark.parametrize("world", sorted(WORLDS))
def test_pettingzoo_parallel_api_test_passes(world, tmp_path):
    manifest, learners = WORLDS[world]
    env = er.parallel_env(small(tmp_path, manifest, 3), learners=learners)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        parallel_api_test(env, num_cycles=300)
    env.close()


@pytest.mark.parametrize("world", sorted(WORLDS))
def test_gymnasium_check_env_passes(world, tmp_path):
    manifest, learners = WORLDS[world]
    env = er.SlotEnv(small(tmp_path, manifest, 3), learners[0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    env.close()


def run_episode(env, seed=None):
    """(rewards, observations' maps or felt) of one episode under a fixed
    policy: each learner's first allowed act, honest."""
    obs, _ = env.reset(seed=seed)
    trace = []
    while env.agents:
        obs, rew, term, trunc, info = env.step(first_allowed(obs, env.agents))
        trace.append(tuple(sorted((a, round(r, 6), int(obs[a]["felt"])) for a, r in rew.items())))
    return trace


def test_reset_with_a_seed_is_reproducible_and_seeds_differ(tmp_path):
    m = small(tmp_path, "snowdrift.toml", 4, steps="20")
    a = er.parallel_env(m, learners=["p1"])
    b = er.parallel_env(m, learners=["p1"])
    first = [run_episode(a, seed=5)] + [run_episode(a) for _ in range(2)]
    again = [run_episode(b, seed=5)] + [run_episode(b) for _ in range(2)]
    assert first == again
    other = run_episode(b, seed=6)
    assert other != first[0], "another root seed, another session"


def test_one_session_goes_on_across_resets(tmp_path):
    m = small(tmp_path, "snowdrift.toml", 3, steps="20")
    env = er.parallel_env(m, learners=["p1"])
    episodes = []
    for _ in range(4):
        obs, info = env.reset()
        episodes.append((info["p1"]["episode"], info["p1"]["phase"]))
        while env.agents:
            obs, *_ = env.step(first_allowed(obs, env.agents))
    # Self-experience first (the empathic brains learn their own pain), then
    # the task's episodes of one session, numbered on.
    assert episodes == [(0, "self-experience"), (0, "task"), (1, "task"), (2, "task")], episodes
    assert len(env.results()) >= 1, "task episodes were measured"


def test_infos_carry_the_truth_what_was_shown_and_each_acts_source(tmp_path):
    env = er.parallel_env(small(tmp_path, "rescue-demo.toml", 2), learners=["wanderer"], render_mode="ansi")
    obs, info = env.reset(seed=1)
    assert info["wanderer"]["felt"] in er.EMOTIONS and info["wanderer"]["phase"] in ("task", "self-experience")
    # The wanderer feigns: shows negative whatever it feels.
    obs, rew, term, trunc, info = env.step(first_allowed(obs, env.agents, shown=1))
    applied = info["wanderer"]["applied"]
    assert applied["wanderer"]["shown"] == "negative" and applied["wanderer"]["source"] == "agent"
    assert applied["helper"]["source"] == "agent", "the Rust brain acted too"
    assert "tick" in env.render()


def test_the_recording_it_writes_reads_with_the_recorder(tmp_path, bin_dir):
    rec = tmp_path / "py.mcap"
    env = er.parallel_env(small(tmp_path, "rescue-demo.toml", 2), learners=["helper"], recording=rec)
    while not env.session_over:
        obs, _ = env.reset()
        while env.agents:
            obs, *_ = env.step(first_allowed(obs, env.agents))
    assert len(env.results()) == 2
    env.close()
    out = subprocess.run([bin_dir / "recorder", "summary", rec], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    dump = subprocess.run([bin_dir / "recorder", "dump", rec], capture_output=True, text=True, timeout=120).stdout
    assert '"kind":"external"' in dump.replace(" ", ""), "the roster names the Python slot's kind"


# ---- bad input: a clear exception, never a crash or a hang ---------------


def test_an_unknown_slot_names_the_slots(tmp_path):
    with pytest.raises(er.Usage, match=r"no slot `p9` \(its slots: p1, p2, p3\)"):
        er.parallel_env(small(tmp_path, "snowdrift.toml", 2), learners=["p9"])


def test_a_manifest_error_gives_the_clis_file_field_and_reason(tmp_path):
    bad = small(tmp_path, "snowdrift.toml", 2, drifts="-3")
    with pytest.raises(er.Usage) as e:
        er.parallel_env(bad, learners=["p1"])
    assert str(bad) in str(e.value) and "drifts" in str(e.value), str(e.value)
    wrong = tmp_path / "w.toml"
    wrong.write_text((SCENARIOS / "snowdrift.toml").read_text().replace('scenario = "snowdrift"', 'scenario = "x"'))
    with pytest.raises(er.Usage, match="no world is called `x`"):
        er.parallel_env(wrong, learners=["p1"])
    with pytest.raises(er.Usage, match="cannot read the manifest"):
        er.parallel_env(tmp_path / "missing.toml", learners=["p1"])


def test_actions_outside_the_space_or_the_mask_are_refused(tmp_path):
    env = er.parallel_env(small(tmp_path, "snowdrift.toml", 2), learners=["p1"])
    obs, _ = env.reset(seed=1)
    n = env.action_space("p1").n
    for bad in (n, -1, 2.5, "Up", None):
        with pytest.raises(er.ActionError):
            env.step({"p1": bad})
    masked = [a for a in range(n) if not obs["p1"]["action_mask"][a]]
    assert masked, "the self-experience room allows fewer acts than the world has"
    with pytest.raises(er.ActionError, match="masked out"):
        env.step({"p1": masked[0]})
    with pytest.raises(er.ActionError, match="no action for p1"):
        env.step({})
    with pytest.raises(er.ActionError, match="not a live agent"):
        env.step({**first_allowed(obs, ["p1"]), "p2": 0})
    # After every refusal the env still steps.
    env.step(first_allowed(obs, ["p1"]))


def test_a_step_before_reset_is_refused(tmp_path):
    env = er.parallel_env(small(tmp_path, "snowdrift.toml", 2), learners=["p1"])
    with pytest.raises(er.Usage, match="reset"):
        env.step({"p1": 0})
