"""A single-slot Gymnasium environment over the in-process engine."""

from __future__ import annotations

import gymnasium as gym

from .env import EmpathyParallelEnv


class SlotEnv(gym.Env):
    """One slot of `manifest` played from Python; every other slot is its
    manifest's Rust brain.

    Gymnasium has no action masks, and its learners sample the whole
    action space: by default (``masked="world"``) an act masked out in the
    current phase goes to the world, which records it as ``invalid`` and
    applies Stay, as for any agent's; ``masked="raise"`` raises ActionError
    instead."""

    metadata = {"render_modes": ["ansi"]}

    def __init__(self, manifest, slot, recording=None, render_mode=None, masked="world"):
        self._par = EmpathyParallelEnv(manifest, [slot], recording=recording, render_mode=render_mode, masked=masked)
        self.slot = slot
        self.render_mode = render_mode
        self.observation_space = self._par.observation_space(slot)
        self.action_space = self._par.action_space(slot)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs, infos = self._par.reset(seed=seed, options=options)
        return obs[self.slot], infos[self.slot]

    def step(self, action):
        obs, rew, term, trunc, info = self._par.step({self.slot: action})
        s = self.slot
        return obs[s], rew[s], term[s], trunc[s], info[s]

    def render(self):
        return self._par.render()

    def close(self):
        self._par.close()
