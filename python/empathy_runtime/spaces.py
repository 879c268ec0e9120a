"""The observation and action spaces, the same for every world.

An observation is a dict:

- ``map`` (worlds with maps: snowdrift, cleanup): the egocentric maps the
  RL baselines read, float32 in [0, 1], flattened;
- ``felt``: what the agent feels (0 neutral, 1 negative, 2 positive);
- ``hurt``: 1 while its own body hurts (trapped, bent, ...);
- ``reflection``: its own expression as the world displayed it;
- ``faces``: how many others it sees showing neutral, negative, positive;
- ``action_mask``: 1 for each action allowed now.

An action is one integer ``act * 3 + shown``: the act (an index into the
world's act names) and the expression shown (0 neutral, 1 negative,
2 positive), so a policy can feign. :func:`action` and
:func:`split_action` convert.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

EMOTIONS = ("neutral", "negative", "positive")

# More others than any world holds (snowdrift's 255 slots).
_MAX_OTHERS = 255


def action(act: int, shown: int) -> int:
    """The action index of an act index and an expression index."""
    return int(act) * 3 + int(shown)


def split_action(a: int) -> tuple[int, int]:
    """(act index, expression index) of an action."""
    a = int(a)
    return a // 3, a % 3


def observation_space(map_len: int | None, n_acts: int) -> spaces.Dict:
    parts: dict[str, spaces.Space] = {}
    if map_len is not None:
        parts["map"] = spaces.Box(0.0, 1.0, shape=(map_len,), dtype=np.float32)
    parts["felt"] = spaces.Discrete(3)
    parts["hurt"] = spaces.Discrete(2)
    parts["reflection"] = spaces.Discrete(3)
    parts["faces"] = spaces.Box(0, _MAX_OTHERS, shape=(3,), dtype=np.int64)
    parts["action_mask"] = spaces.MultiBinary(3 * n_acts)
    return spaces.Dict(parts)


def action_space(n_acts: int) -> spaces.Discrete:
    return spaces.Discrete(3 * n_acts)


def to_obs(raw: dict, map_len: int | None) -> dict:
    """A native observation dict as numpy arrays in the space above (a
    view without a map, such as a self-experience room, shows zeros)."""
    obs = {}
    if map_len is not None:
        if "map" in raw:
            # A read-only view of the bytes (no copy); copy it to change it.
            obs["map"] = np.frombuffer(raw["map"], dtype="<f4")
        else:
            obs["map"] = np.zeros(map_len, dtype=np.float32)
    obs["felt"] = raw["felt"]
    obs["hurt"] = raw["hurt"]
    obs["reflection"] = raw["reflection"]
    obs["faces"] = np.asarray(raw["faces"], dtype=np.int64)
    obs["action_mask"] = np.frombuffer(raw["action_mask"], dtype=np.int8)
    return obs


def check_action(space: spaces.Discrete, a) -> tuple[int, int]:
    """(act, shown) of an action in ``space``, or a TypeError/ActionError."""
    from ._native import ActionError

    if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)):
        raise ActionError(f"an action is one integer act*3+shown in {space}, not {a!r}")
    a = int(a)
    if not 0 <= a < space.n:
        raise ActionError(f"action {a} is outside the action space {space}")
    return a // 3, a % 3
