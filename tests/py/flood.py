"""An outside zenoh client (the official Python binding) that floods a
running world for a while: forged actions on a live agent's key, actions
far over the size limit, and a stream of bogus joins. It prints what it
sent as JSON.

    python flood.py ENDPOINT WORLD VICTIM_AGENT PROTOCOL_VERSION SECONDS
"""

import json
import os
import sys
import time

import zenoh
from peer import peer_config, varint


def main() -> int:
    endpoint, world, victim = sys.argv[1:4]
    version, seconds = int(sys.argv[4]), float(sys.argv[5])
    conf = peer_config(endpoint)
    # version | Action | tick 0 | Up | Neutral | no telemetry | a zero "signature"
    forged = bytes([version, 1, 0, 1, 0, 0]) + bytes(16)
    big = bytes([version]) + os.urandom(1 << 20)  # 1 MiB: over the action limit
    huge = bytes([version]) + bytes(8 << 20)  # 8 MiB: over the transport's limit
    sent = {"forged": 0, "big": 0, "huge": 0, "joins": 0}
    with zenoh.open(conf) as session:
        time.sleep(0.5)
        act = session.declare_publisher(f"empathy/{world}/act/{victim}")
        until = time.time() + seconds
        i = 0
        while time.time() < until:
            for _ in range(200):
                act.put(forged)
                sent["forged"] += 1
            act.put(big)
            sent["big"] += 1
            if i % 20 == 0:
                act.put(huge)
                sent["huge"] += 1
            # A bogus join that is not waited for.
            session.get(f"empathy/{world}/join", payload=bytes([version]) + b"flood", timeout=0.1)
            sent["joins"] += 1
            i += 1
        time.sleep(0.5)
    print(json.dumps(sent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
