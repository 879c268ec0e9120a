"""A PettingZoo ``ParallelEnv`` over the in-process engine.

``parallel_env("scenarios/snowdrift.toml", learners=["p1", "p2"])``: the
slots named are played from Python; every other slot keeps its manifest's
kind and runs as a Rust brain in the same process, at engine speed.

One PettingZoo episode is one episode of the world. The world's session
(the manifest's ``episodes``) goes on across ``reset()`` calls, so the Rust
brains keep what they learned: ``reset()`` after an episode's end starts
the next episode of the same session; ``reset(seed=s)`` starts a new
session with root seed ``s`` (reproducible: the same seed and the same
policy give the same recording); ``reset()`` in the middle of an episode,
or once the session's episodes are used up, starts a new session with the
last seed plus one.
"""

from __future__ import annotations

import functools

import gymnasium
from pathlib import Path

from pettingzoo import ParallelEnv

from . import _native
from .spaces import action_space, check_action, observation_space, to_obs


class EmpathyParallelEnv(ParallelEnv):
    metadata = {"name": "empathy_runtime_v0", "render_modes": ["ansi"], "is_parallelizable": True}

    def __init__(self, manifest, learners, recording=None, render_mode=None, masked="raise"):
        if masked not in ("raise", "world"):
            raise _native.Usage(f"masked={masked!r}: 'raise' or 'world'")
        self._check_mask = masked == "raise"
        if render_mode not in (None, "ansi"):
            raise _native.Usage(f"render_mode {render_mode!r}: only 'ansi' is drawn")
        if isinstance(learners, str):
            raise _native.Usage("learners is a list of slot names, e.g. ['p1']")
        self.render_mode = render_mode
        self._env = _native.Env(
            str(manifest), list(learners), None if recording is None else str(recording), render_mode == "ansi"
        )
        self.possible_agents = list(learners)
        self.agents: list[str] = []
        self._seed = self._env.seed
        self._next: dict = {}
        self._episode_running = False
        self._started = False
        n_acts = len(self._env.act_names())
        self._map_len = _probe_map_len(manifest, self.possible_agents)
        self._obs_spaces = {a: observation_space(self._map_len, n_acts) for a in self.possible_agents}
        self._act_spaces = {a: action_space(n_acts) for a in self.possible_agents}

    # ---- the spaces ----------------------------------------------------

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return self._obs_spaces[agent]

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return self._act_spaces[agent]

    @property
    def act_names(self) -> list[str]:
        """The world's acts: an action's ``act`` indexes this list."""
        return self._env.act_names()

    @property
    def session_over(self) -> bool:
        """Whether the session's last episode has been played (the next
        reset() starts a new session)."""
        return self._started and not self._env.running() and not self._next

    @property
    def slots(self) -> list[tuple[str, str, str]]:
        """Every slot as (name, role, kind)."""
        return self._env.slots()

    # ---- the session ---------------------------------------------------

    def _start(self, seed):
        self._started = True
        self._env.start(seed)
        self._seed = self._env.seed
        self._next = {}
        self._absorb(set())
        self._fill_next()

    def _fill_next(self):
        # Until every learner has its episode's first view (a world may
        # need ticks the learners are not asked to act in).
        while self._env.running() and not all(a in self._next for a in self.possible_agents):
            if any(not done for _, done, _, _, _ in self._env.pending()):
                break
            self._env.advance()
            self._absorb(set())

    def _absorb(self, live):
        """Reads what the learners were shown: terminal views of `live`
        agents are this step's; first views of a new episode wait for
        reset()."""
        out = {}
        for slot, done, reward, raw, info in self._env.pending():
            if done:
                if slot in live:
                    out[slot] = (to_obs(raw, self._map_len), reward, True, info)
                self._next.pop(slot, None)
            elif slot in live and slot not in out:
                out[slot] = (to_obs(raw, self._map_len), reward, False, info)
            else:
                self._next[slot] = (to_obs(raw, self._map_len), info)
        return out

    def reset(self, seed=None, options=None):
        ready = all(a in self._next for a in self.possible_agents)
        if seed is not None:
            self._start(int(seed))
        elif not self._started:
            self._start(None)
        elif self._episode_running or not ready:
            self._start(self._seed + 1)
        if not all(a in self._next for a in self.possible_agents):
            raise _native.Failure("the session gave no first view to every learner")
        self.agents = list(self.possible_agents)
        self._episode_running = True
        obs = {a: self._next[a][0] for a in self.agents}
        infos = {a: self._next[a][1] for a in self.agents}
        self._next = {}
        return obs, infos

    def step(self, actions):
        if not self.agents:
            raise _native.Usage("no episode is running: call reset() first")
        for a in self.agents:
            if a not in actions:
                raise _native.ActionError(f"no action for {a} (every live agent acts each step)")
        for a in actions:
            if a not in self.agents:
                raise _native.ActionError(f"{a} is not a live agent (live: {', '.join(self.agents)})")
        for a in self.agents:
            act, shown = check_action(self._act_spaces[a], actions[a])
            self._env.act(a, act, shown, self._check_mask)
        self._env.advance()
        got = self._absorb(set(self.agents))
        applied = self._env.applied()
        obs, rewards, terms, truncs, infos = {}, {}, {}, {}, {}
        for a in self.agents:
            if a in got:
                o, r, done, info = got[a]
            else:
                # The session ended without this agent's terminal view.
                o, r, done, info = self._obs_spaces[a].sample(), 0.0, False, {}
            obs[a], rewards[a], terms[a] = o, float(r), done
            truncs[a] = not done and not self._env.running()
            info["applied"] = applied
            infos[a] = info
        self.agents = [a for a in self.agents if not (terms[a] or truncs[a])]
        if not self.agents:
            self._episode_running = False
            self._fill_next()
        return obs, rewards, terms, truncs, infos

    def render(self):
        """The world as text (an ANSI-terminal grid), with
        ``render_mode="ansi"``; else None and a warning, as Gymnasium's
        envs do."""
        if self.render_mode != "ansi":
            gymnasium.logger.warn("render() needs render_mode='ansi' (parallel_env(..., render_mode='ansi'))")
            return None
        return self._env.render()

    def results(self) -> list:
        """The task episodes' measures so far, in the world's own terms."""
        import json

        return json.loads(self._env.results_json())

    def close(self):
        """Ends the session; returns the recording's path if one was written."""
        path = self._env.close()
        return None if path is None else Path(path)


def _probe_map_len(manifest, learners):
    """The size of the learners' map: read from the first task view of a
    throwaway session (self-experience rooms have none), whose learners
    stay put; None in a world without maps."""
    probe = _native.Env(str(manifest), list(learners), None)
    probe.start(None)
    try:
        while probe.running():
            live = [(slot, raw, info) for slot, done, _, raw, info in probe.pending() if not done]
            for slot, raw, info in live:
                if info["phase"] == "task":
                    return probe.map_len(slot)
            for slot, raw, _ in live:
                probe.act(slot, next(i for i, m in enumerate(raw["action_mask"]) if m) // 3, 0)
            probe.advance()
        return None
    finally:
        probe.close()


def parallel_env(manifest, learners, recording=None, render_mode=None, masked="raise") -> EmpathyParallelEnv:
    """A PettingZoo ParallelEnv of `manifest` whose `learners` (slot names)
    are played from Python; `recording` writes the session as `simulate`
    would (the next sessions as ``stem-2.mcap``, ...). An action masked out
    by ``action_mask`` raises ActionError (``masked="raise"``), or goes to
    the world (``masked="world"``), which records it as ``invalid`` and
    applies Stay, as it does for any agent's."""
    return EmpathyParallelEnv(manifest, learners, recording=recording, render_mode=render_mode, masked=masked)


def play(env: EmpathyParallelEnv, policies: dict, episodes: int | None = None, seed: int | None = None) -> int:
    """Plays each learner by its callback ``policy(obs, info) -> action``
    until the session is over (or `episodes` episodes), calling them as
    :meth:`empathy_runtime.Agent.run` does over zenoh (each terminal view
    too, ``info["done"]``, return ignored): the same manifest, seed and
    policies give the same recording either way. `seed` starts a new
    session with that root seed first. Returns the episodes played."""
    missing = set(env.possible_agents) - set(policies)
    if missing:
        raise _native.Usage(f"no policy for {', '.join(sorted(missing))}")
    played = 0
    while not env.session_over and (episodes is None or played < episodes):
        obs, infos = env.reset(seed=seed if played == 0 else None)
        while env.agents:
            actions = {a: policies[a](obs[a], infos[a]) for a in env.agents}
            obs, _, terms, _, infos = env.step(actions)
            for a, done in terms.items():
                if done:
                    policies[a](obs[a], infos[a])
        played += 1
    return played
