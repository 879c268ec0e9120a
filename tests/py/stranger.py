"""An outside zenoh client (the official Python binding) that is no agent
and no recorder, yet tries to pass for one:

    python stranger.py join ENDPOINT WORLD AGENT SLOT VERSION SECONDS
        one raw join for SLOT under AGENT, with no liveliness token and
        never a Ready; prints {"welcomed": bool}; stays connected SECONDS.
    python stranger.py token ENDPOINT KEY SECONDS READY_FILE
        declares a liveliness token on KEY (e.g. a killed recorder's or
        agent's), writes READY_FILE, and holds the token SECONDS.
"""

import json
import os
import sys
import time

import zenoh
from peer import peer_config, varint


def string(s: str) -> bytes:
    b = s.encode()
    return varint(len(b)) + b


def raw_join(version: int, agent: str, slot: str) -> bytes:
    # postcard: Join { agent, slot: Some, spec: None, replace: false,
    # authority: None, software, nonce }
    body = string(agent) + b"\x01" + string(slot) + b"\x00" + b"\x00" + b"\x00"
    body += string("stranger-1.0") + os.urandom(16)
    return bytes([version]) + body


def join(endpoint: str, world: str, agent: str, slot: str, version: int, seconds: float) -> int:
    with zenoh.open(peer_config(endpoint)) as session:
        time.sleep(0.5)
        replies = [
            r.ok.payload.to_bytes()
            for r in session.get(f"empathy/{world}/join", payload=raw_join(version, agent, slot), timeout=5.0)
            if r.ok is not None
        ]
        # version | JoinReply::Welcome (0) | ...
        welcomed = any(len(r) > 1 and r[1] == 0 for r in replies)
        print(json.dumps({"welcomed": welcomed}), flush=True)
        time.sleep(seconds)
    return 0


def token(endpoint: str, key: str, seconds: float, ready_file: str) -> int:
    with zenoh.open(peer_config(endpoint)) as session:
        t = session.liveliness().declare_token(key)
        time.sleep(0.5)
        with open(ready_file, "w") as f:
            f.write("declared")
        time.sleep(seconds)
        t.undeclare()
    print(json.dumps({"held": seconds}))
    return 0


def main() -> int:
    what, args = sys.argv[1], sys.argv[2:]
    if what == "join":
        endpoint, world, agent, slot, version, seconds = args
        return join(endpoint, world, agent, slot, int(version), float(seconds))
    if what == "token":
        endpoint, key, seconds, ready_file = args
        return token(endpoint, key, float(seconds), ready_file)
    print(f"unknown command {what}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
