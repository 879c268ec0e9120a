"""Python agents over zenoh, each its own process beside the Rust ones: the
same recording as the in-process env (``recorder diff``), a deceiver
injected with --replace whose lies show in the recording, and a named
exception for every way a run ends badly."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import time

import pytest

import empathy_runtime as er
from conftest import small
from zenoh_world import EXAMPLES, Procs, free_port, world_id


@pytest.fixture
def procs(tmp_path, bin_dir):
    p = Procs(tmp_path, bin_dir)
    yield p
    p.stop_all()


def load_example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def snowdrift_world(tmp_path, episodes=3, recorder=True):
    """A small snowdrift world on a free port (`recorder`: it waits for
    one)."""
    wid, port = world_id("py-snow"), free_port()
    m = small(tmp_path, "snowdrift.toml", episodes, steps="20", id=f'"{wid}"', endpoint=f'"tcp/127.0.0.1:{port}"',
              required="true" if recorder else "false")
    return m, wid, f"tcp/127.0.0.1:{port}"


def test_a_python_agent_over_zenoh_records_what_the_in_process_env_records(tmp_path, procs, bin_dir):
    m, wid, ep = snowdrift_world(tmp_path)
    # In process: the learner (examples/snowdrift_learner.py) in slot p3.
    here = tmp_path / "in-process.mcap"
    env = er.parallel_env(m, learners=["p3"], recording=here)
    er.play(env, {"p3": load_example("snowdrift_learner").Learner(seed=0)})
    assert env.close() == here
    # Over zenoh: the env-server, a recorder, two Rust agents and the same
    # learner as its own process, started in that order or any other.
    there = tmp_path / "zenoh.mcap"
    procs.python_agent("p3", "--world", wid, "--slot", "p3", "--connect", ep, "--policy", "snowdrift_learner:policy")
    procs.rust("server", "env-server", "serve", m)
    procs.rust("recorder", "recorder", "record", "--world", wid, "--connect", ep, "--file", there)
    procs.rust("p1", "agent", "--world", wid, "--slot", "p1", "--connect", ep)
    procs.rust("p2", "agent", "--world", wid, "--slot", "p2", "--connect", ep)
    for name in ("server", "recorder", "p1", "p2", "p3"):
        assert procs.wait(name) == 0, procs.log(name)
    diff = subprocess.run([bin_dir / "recorder", "diff", here, there], capture_output=True, text=True, timeout=120)
    assert diff.returncode == 0, diff.stdout + diff.stderr


def applied_and_truth(bin_dir, rec):
    """(every applied action, every tick's truth) of a recording, from
    `recorder dump`."""
    dump = subprocess.run([bin_dir / "recorder", "dump", rec], capture_output=True, text=True, timeout=120)
    assert dump.returncode == 0, dump.stderr
    applied, truth = [], {}
    for line in dump.stdout.splitlines():
        row = json.loads(line)
        topic, msg = row.get("topic", ""), row.get("msg")
        if "/shown/" in topic:
            applied.append(msg)
        elif topic.endswith("/truth"):
            truth[msg["tick"]] = msg
    return applied, truth


def test_a_python_deceiver_replaces_a_live_wanderer_and_its_lies_show(tmp_path, procs, bin_dir):
    wid, port = world_id("py-lie"), free_port()
    ep = f"tcp/127.0.0.1:{port}"
    # Paced, so the session outlasts the Python agent's start (unpaced, 40
    # episodes were over before the replacement came).
    m = small(tmp_path, "rescue-demo.toml", 40, id=f'"{wid}"', endpoint=f'"tcp/127.0.0.1:{port}"', pace_ms="25")
    rec = tmp_path / "rec.mcap"
    procs.rust("server", "env-server", "serve", m)
    procs.rust("recorder", "recorder", "record", "--world", wid, "--connect", ep, "--file", rec)
    procs.rust("helper", "agent", "--world", wid, "--slot", "helper", "--connect", ep)
    procs.rust("wanderer", "agent", "--world", wid, "--slot", "wanderer", "--connect", ep)
    procs.wait_for_log("server", "the session starts")
    time.sleep(0.5)
    procs.python_agent(
        "liar", "--world", wid, "--slot", "wanderer", "--id", "liar", "--replace", "--connect", ep,
        "--policy", "deceiver:policy",
    )
    assert procs.wait("wanderer") == 6, "the replaced Rust wanderer exits as Replaced:\n" + procs.log("wanderer")
    for name in ("server", "recorder", "helper", "liar"):
        assert procs.wait(name) == 0, procs.log(name)
    applied, truth = applied_and_truth(bin_dir, rec)
    by_liar = [a for a in applied if a.get("agent") == "liar" and a["source"] == "Agent"]
    assert by_liar, "the Python deceiver acted"
    lies = [
        a for a in by_liar
        if a["shown"] == "Negative"
        and any(t["slot"] == a["slot"] and t["felt"] != "Negative" for t in truth.get(a["tick"], {}).get("agents", []))
    ]
    assert len(lies) >= len(by_liar) // 2, f"{len(lies)} of its {len(by_liar)} acts showed distress it did not feel"


# ---- every way a run ends badly has its exception -------------------------


def test_a_world_that_never_comes_raises_server_lost():
    agent = er.Agent(["--world", world_id("nobody"), "--slot", "p1", "--connect", f"tcp/127.0.0.1:{free_port()}",
                      "--wait", "1"])
    t = time.monotonic()
    with pytest.raises(er.ServerLost, match="no env-server"):
        agent.reset()
    assert time.monotonic() - t < 30
    assert agent.exit()[0] == "ServerLost"


def test_bad_flags_raise_usage_with_the_reason():
    with pytest.raises(er.Usage, match="--wait"):
        er.Agent(["--slot", "p1", "--wait", "0"])
    with pytest.raises(er.Usage, match="unexpected argument"):
        er.Agent(["--slot", "p1", "--bogus"])
    with pytest.raises(er.Usage, match="--slot or --id"):
        er.Agent([])
    with pytest.raises(er.Usage, match="world key"):
        er.Agent(["--world", world_id("nokey"), "--slot", "p1", "--replace"])


def play_on(agent, obs, steps=10_000):
    """Steps `agent` (its first allowed act, neutral) from `obs` on; the
    last view."""
    for _ in range(steps):
        obs, r, term, trunc, info = agent.step(er.action(int(obs["action_mask"].argmax()) // 3, 0))
        if term:
            obs, info = agent.reset()
    return obs


def test_the_env_server_lost_mid_session_raises_server_lost(tmp_path, procs):
    m, wid, ep = snowdrift_world(tmp_path, episodes=50, recorder=False)
    procs.rust("server", "env-server", "serve", m)
    procs.rust("p1", "agent", "--world", wid, "--slot", "p1", "--connect", ep)
    procs.rust("p2", "agent", "--world", wid, "--slot", "p2", "--connect", ep)
    agent = er.Agent(["--world", wid, "--slot", "p3", "--connect", ep, "--wait", "2"], timeout=60)
    obs, info = agent.reset()
    obs = play_on(agent, obs, steps=5)
    procs.kill("server")
    with pytest.raises(er.ServerLost):
        play_on(agent, obs)
    assert agent.exit()[0] == "ServerLost"


def test_the_slot_lost_to_a_replace_raises_replaced(tmp_path, procs):
    m, wid, ep = snowdrift_world(tmp_path, episodes=50, recorder=False)
    procs.rust("server", "env-server", "serve", m)
    procs.rust("p1", "agent", "--world", wid, "--slot", "p1", "--connect", ep)
    procs.rust("p2", "agent", "--world", wid, "--slot", "p2", "--connect", ep)
    agent = er.Agent(["--world", wid, "--slot", "p3", "--connect", ep], timeout=60)
    obs, info = agent.reset()
    procs.rust("other", "agent", "--world", wid, "--slot", "p3", "--id", "other", "--replace", "--connect", ep)
    with pytest.raises(er.Replaced):
        play_on(agent, obs)
    assert agent.exit()[0] == "Replaced"
