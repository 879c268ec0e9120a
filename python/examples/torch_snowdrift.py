"""The snowdrift learner of snowdrift_learner.py as a small PyTorch DQN:
an MLP over the egocentric maps and the emotions seen, in slot p3 beside
two empathic spiking brains (in process). Not run by CI (PyTorch is
large); how it was run and what it printed: python/README.md.

    python examples/torch_snowdrift.py --episodes 40 --seed 1
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

import numpy as np
import torch
from torch import nn

import empathy_runtime as er

CLEAR = 5


def features(obs) -> np.ndarray:
    felt = np.eye(3, dtype=np.float32)[int(obs["felt"])]
    return np.concatenate([obs["map"], felt, np.asarray(obs["faces"], dtype=np.float32) / 3.0])


class Dqn:
    def __init__(self, n_in, n_acts, seed, lr=1e-3, gamma=0.9, epsilon=0.3, decay=0.999):
        torch.manual_seed(seed)
        self.rng = random.Random(seed)
        self.q = nn.Sequential(nn.Linear(n_in, 64), nn.ReLU(), nn.Linear(64, n_acts))
        self.opt = torch.optim.Adam(self.q.parameters(), lr=lr)
        self.gamma, self.epsilon, self.decay, self.n_acts = gamma, epsilon, decay, n_acts
        self.last = None

    def __call__(self, obs, info):
        if info["phase"] != "task":
            return int(np.flatnonzero(obs["action_mask"])[0])
        x = torch.from_numpy(features(obs))
        if self.last is not None:
            px, pa = self.last
            with torch.no_grad():
                target = info["reward"] + (0.0 if info["done"] else self.gamma * self.q(x).max().item())
            loss = (self.q(px)[pa] - target) ** 2
            self.opt.zero_grad()
            loss.backward()
            self.opt.step()
        if info["done"]:
            self.last = None
            return 0
        if self.rng.random() < self.epsilon:
            act = self.rng.randrange(self.n_acts)
        else:
            with torch.no_grad():
                act = int(self.q(x).argmax())
        self.epsilon *= self.decay
        self.last = (x, act)
        return er.action(act, int(obs["felt"]))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    repo = Path(__file__).resolve().parents[2]
    p.add_argument("--manifest", default=str(repo / "scenarios" / "snowdrift.toml"))
    p.add_argument("--episodes", type=int, default=40)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    env = er.parallel_env(a.manifest, learners=["p3"])
    n_in = env.observation_space("p3")["map"].shape[0] + 6
    dqn = Dqn(n_in, len(env.act_names), a.seed)
    rewards, total = [], 0.0

    def watched(obs, info):
        nonlocal total
        if info["phase"] == "task":
            total += info["reward"]
            if info["done"]:
                rewards.append(total)
                total = 0.0
        return dqn(obs, info)

    first = True
    while len(rewards) < a.episodes and not env.session_over:
        er.play(env, {"p3": watched}, episodes=1, seed=a.seed if first else None)
        first = False
    k = max(1, len(rewards) // 4)
    print(f"torch {torch.__version__}: first {k} task episodes mean reward {np.mean(rewards[:k]):.2f}, "
          f"last {k} {np.mean(rewards[-k:]):.2f}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
