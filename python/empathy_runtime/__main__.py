"""``python -m empathy_runtime agent --world W --slot p3 --policy module:function [agent flags]``

Joins a world over zenoh as one slot played by a Python policy (kind
``external``), as the Rust ``agent`` does: the same flags (see ``--help``),
the same join, signed actions, notices and exit codes.
The policy is ``function(obs, info) -> action`` (an int ``act*3+shown``),
or any callable object; ``module`` is imported from the current directory
or the Python path. Exit codes are the Rust agent's (0 done, 1 failure,
2 usage, 3 server lost, 4 refused, 6 replaced, 130 interrupted).
"""

from __future__ import annotations

import importlib
import os
import sys

# The exit-code table (protocol::exit::Code).
CODES = {"Done": 0, "Failure": 1, "Usage": 2, "ServerLost": 3, "Refused": 4, "Replaced": 6, "Interrupted": 130}


def load_policy(spec: str):
    if ":" not in spec:
        raise ValueError(f"--policy {spec}: give MODULE:FUNCTION")
    mod, name = spec.split(":", 1)
    sys.path.insert(0, os.getcwd())
    f = getattr(importlib.import_module(mod), name)
    return f


def main(argv=None) -> int:
    from . import _native
    from .agent import Agent

    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] != "agent":
        print(__doc__.strip(), file=sys.stderr)
        return CODES["Usage"]
    args = argv[1:]
    policy_spec = None
    if "--policy" in args:
        i = args.index("--policy")
        if i + 1 >= len(args):
            print("error: --policy needs MODULE:FUNCTION", file=sys.stderr)
            return CODES["Usage"]
        policy_spec = args[i + 1]
        del args[i : i + 2]
    if "--help" in args or "-h" in args:
        try:
            _native.AgentLink(["--help"])
        except _native.Usage as e:
            print(e)
            print("  --policy MODULE:FUNCTION\n          The policy: FUNCTION(obs, info) -> action (act*3+shown), imported from MODULE")
        return 0
    if policy_spec is None:
        print("error: --policy MODULE:FUNCTION is required", file=sys.stderr)
        return CODES["Usage"]
    try:
        policy = load_policy(policy_spec)
    except (ValueError, ImportError, AttributeError) as e:
        print(f"error: --policy {policy_spec}: {e}", file=sys.stderr)
        return CODES["Usage"]
    try:
        agent = Agent(args)
    except _native.Usage as e:
        print(f"error: {e}", file=sys.stderr)
        return CODES["Usage"]
    try:
        agent.run(policy)
        return CODES["Done"]
    except KeyboardInterrupt:
        agent.close()
        return CODES["Interrupted"]
    except _native.EmpathyError as e:
        print(f"error: {type(e).__name__}: {e}", file=sys.stderr)
        return CODES.get(type(e).__name__, 1)


if __name__ == "__main__":
    sys.exit(main())
