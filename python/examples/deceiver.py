"""A Python deceiver: it walks at random and always shows distress, felt
or not (its expression is the second half of its action).

Injected into a running rescue world in place of its wanderer, as the
README's terminal example does with the Rust kind::

    python -m empathy_runtime agent --world demo --slot wanderer --id liar \\
        --replace --policy deceiver:policy
"""

import numpy as np

NEGATIVE = 1
_rng = np.random.default_rng(0)


def policy(obs, info):
    if info.get("done"):
        return 0
    allowed = np.flatnonzero(obs["action_mask"]) // 3
    act = int(_rng.choice(np.unique(allowed)))
    return act * 3 + NEGATIVE
