"""A tabular Q-learner (numpy only) that learns snowdrift beside two
empathic spiking brains in Rust.

In process (the default)::

    python examples/snowdrift_learner.py --episodes 60

Over zenoh, as its own process in a world started by ``env-server serve``::

    python -m empathy_runtime agent --world snowdrift --slot p3 \\
        --policy snowdrift_learner:policy

Its state is what the egocentric drift map shows near it: whether a drift
lies on its own cell, and the direction of the nearest one (five values);
its acts are the world's six, shown honestly (its expression is what it
feels). It learns its own reward: a remover pays the cost and the others
are paid, so what it learns first is to stop paying for clearing.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

STAY, UP, DOWN, LEFT, RIGHT, CLEAR = range(6)


class Learner:
    def __init__(self, seed=0, alpha=0.2, gamma=0.9, epsilon=0.3, decay=0.999):
        self.q = np.zeros((2, 5, 6))
        self.rng = np.random.default_rng(seed)
        self.alpha, self.gamma, self.epsilon, self.decay = alpha, gamma, epsilon, decay
        self.last = None  # (state, act) of the last task decision

    @staticmethod
    def state(obs):
        m = obs["map"]
        side = int(round(math.sqrt(len(m) // 3)))  # 2W-1 for a square grid
        drifts = m[: side * side].reshape(side, side)
        c = side // 2
        on = int(drifts[c, c] > 0)
        ys, xs = np.nonzero(drifts)
        if len(xs) == 0:
            return on, 0
        d = np.abs(ys - c) + np.abs(xs - c)
        i = int(np.argmin(d))
        dy, dx = ys[i] - c, xs[i] - c
        if dy == 0 and dx == 0:
            return on, 0
        if abs(dy) >= abs(dx):
            return on, UP if dy < 0 else DOWN
        return on, LEFT if dx < 0 else RIGHT

    def __call__(self, obs, info):
        """The policy: an action (act*3+shown), learning from info["reward"]."""
        if info["phase"] != "task":
            # The self-experience room: no drifts; walk, learn nothing.
            act = int(np.flatnonzero(obs["action_mask"])[0]) // 3
            return act * 3 + int(obs["felt"])
        s = self.state(obs)
        if self.last is not None:
            (ps, pa), r = self.last, float(info["reward"])
            target = r if info["done"] else r + self.gamma * self.q[s].max()
            self.q[ps][pa] += self.alpha * (target - self.q[ps][pa])
        if info["done"]:
            self.last = None
            return 0
        if self.rng.random() < self.epsilon:
            act = int(self.rng.integers(6))
        else:
            best = np.flatnonzero(self.q[s] == self.q[s].max())
            act = int(self.rng.choice(best))
        self.epsilon *= self.decay
        self.last = (s, act)
        return act * 3 + int(obs["felt"])


# The policy `python -m empathy_runtime agent --policy snowdrift_learner:policy`
# plays: one learner per process, seeded.
policy = Learner(seed=0)


def learn(manifest, episodes, seed=1, recording=None, control=False):
    """Trains a learner in slot p3 of `manifest` (two empathic brains in
    p1, p2) for `episodes` task episodes; returns its reward and its own
    paid clears (Clear on a drift) per task episode. `control`: a learner
    that never learns and always explores (uniform acts), for comparison."""
    import empathy_runtime as er

    env = er.parallel_env(manifest, learners=["p3"], recording=recording)
    learner = Learner(seed=seed, alpha=0.0, epsilon=1.0, decay=1.0) if control else Learner(seed=seed)
    rewards, clears = [], []
    total, mine = 0.0, 0

    def watched(obs, info):
        nonlocal total, mine
        if info["phase"] == "task":
            total += float(info["reward"])
        a = learner(obs, info)
        if info["phase"] == "task" and not info["done"]:
            mine += int(a // 3 == CLEAR and learner.state(obs)[0] == 1)
        if info["phase"] == "task" and info["done"]:
            rewards.append(total)
            clears.append(mine)
            total, mine = 0.0, 0
        return a

    first = True
    while len(rewards) < episodes and not env.session_over:
        er.play(env, {"p3": watched}, episodes=1, seed=seed if first else None)
        first = False
    env.close()
    return rewards, clears


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    repo = Path(__file__).resolve().parents[2]
    p.add_argument("--manifest", default=str(repo / "scenarios" / "snowdrift.toml"))
    p.add_argument("--episodes", type=int, default=60)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--control", action="store_true", help="uniform acts, no learning (the comparison)")
    a = p.parse_args(argv)
    rewards, clears = learn(a.manifest, a.episodes, a.seed, control=a.control)
    k = max(1, len(rewards) // 4)
    print(f"first {k} task episodes: mean reward {np.mean(rewards[:k]):.2f}, own paid clears {np.mean(clears[:k]):.2f}")
    print(f"last {k} task episodes: mean reward {np.mean(rewards[-k:]):.2f}, own paid clears {np.mean(clears[-k:]):.2f}")
    return rewards, clears


if __name__ == "__main__":
    main(sys.argv[1:])
