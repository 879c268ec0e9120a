"""An outside zenoh client (the official Python binding) that misbehaves in
a running world: garbage on an agent's action key, a forged action (right
shape, wrong signature), an action for an agent that holds no slot, and a
join request that is not a join. It prints what it sent as JSON.

    python intruder.py ENDPOINT WORLD VICTIM_AGENT PROTOCOL_VERSION
"""

import json
import sys
import time

import zenoh
from peer import peer_config, varint


def forged_action(version: int, tick: int) -> bytes:
    # version | AgentBody::Action (1) | tick varint | Act::Up (1) |
    # Emotion::Negative (1) | telemetry: 0 values | a 16-byte zero "signature"
    return bytes([version, 1]) + varint(tick) + bytes([1, 1, 0]) + bytes(16)


def main() -> int:
    endpoint, world, victim, version = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    conf = peer_config(endpoint)
    sent = {"garbage": 0, "forged": 0, "stranger": 0, "bad_join_replies": []}
    with zenoh.open(conf) as session:
        time.sleep(0.5)  # let the link and declarations settle
        for i in range(5):
            session.put(f"empathy/{world}/act/{victim}", bytes([version]) + b"\xff\xff\xff garbage")
            sent["garbage"] += 1
        for tick in range(3):
            session.put(f"empathy/{world}/act/{victim}", forged_action(version, tick))
            sent["forged"] += 1
        for _ in range(2):
            session.put(f"empathy/{world}/act/nobody-{int(time.time())}", forged_action(version, 0))
            sent["stranger"] += 1
        for reply in session.get(f"empathy/{world}/join", payload=bytes([version]) + b"not a join", timeout=5.0):
            if reply.ok is not None:
                sent["bad_join_replies"].append(reply.ok.payload.to_bytes().hex())
        time.sleep(0.5)
    print(json.dumps(sent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
