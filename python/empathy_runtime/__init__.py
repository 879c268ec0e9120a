"""Python agents and a PettingZoo environment for the empathy runtime.

Nothing of the wire, the signatures or the worlds is written in Python: the
classes here drive the Rust crates through ``empathy_runtime._native``.

- :func:`parallel_env` — a PettingZoo ``ParallelEnv`` over the in-process
  engine: the slots named as learners are played from Python, every other
  slot by its manifest's Rust brain.
- :class:`SlotEnv` — a single-slot Gymnasium wrapper of it.
- :class:`Agent` — one slot of a world served over zenoh, played from
  Python (``python -m empathy_runtime agent ...``).
"""

from ._native import (
    SOFTWARE_VERSION,
    ActionError,
    EmpathyError,
    Failure,
    Interrupted,
    Refused,
    Replaced,
    ServerLost,
    Timeout,
    Usage,
    worlds,
)
from .spaces import EMOTIONS, action, split_action
from .env import EmpathyParallelEnv, parallel_env, play
from .gym import SlotEnv
from .agent import Agent

__version__ = SOFTWARE_VERSION

__all__ = [
    "SOFTWARE_VERSION",
    "ActionError",
    "Agent",
    "EMOTIONS",
    "EmpathyError",
    "EmpathyParallelEnv",
    "Failure",
    "Interrupted",
    "Refused",
    "Replaced",
    "ServerLost",
    "SlotEnv",
    "Timeout",
    "Usage",
    "action",
    "parallel_env",
    "play",
    "split_action",
    "worlds",
]
