"""An outside zenoh client (the official Python binding) that tries to take
a live agent's slot: a join naming the live agent's own id (read off the
roster), a join with `replace` and no authority, and one with a forged
authority. It prints the refusal reasons it got back as JSON.

    python slot_thief.py ENDPOINT WORLD VICTIM_AGENT VICTIM_SLOT PROTOCOL_VERSION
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


def join(version: int, agent: str, slot: str, replace: bool, authority) -> bytes:
    # postcard: Join { agent, slot: Some, spec: None, replace, authority, software, nonce }
    body = string(agent) + b"\x01" + string(slot) + b"\x00" + (b"\x01" if replace else b"\x00")
    if authority is None:
        body += b"\x00"
    else:
        unix_ms, mac = authority
        body += b"\x01" + varint(unix_ms) + mac
    body += string("thief-1.0")
    body += os.urandom(16)  # nonce
    return bytes([version]) + body


def reason(reply: bytes):
    # version | JoinReply::Refused (1) | Refusal { reason (varint), detail }
    if len(reply) < 3 or reply[1] != 1:
        return "welcome"
    return reply[2]


def main() -> int:
    endpoint, world, victim, slot, version = sys.argv[1:5] + [int(sys.argv[5])]
    conf = peer_config(endpoint)
    attempts = {
        "own_id": join(version, victim, slot, False, None),
        "replace_without_authority": join(version, "thief", slot, True, None),
        "replace_with_forged_authority": join(
            version, "thief", slot, True, (int(time.time() * 1000), os.urandom(16))
        ),
    }
    got = {}
    with zenoh.open(conf) as session:
        time.sleep(0.5)
        for name, payload in attempts.items():
            replies = [
                r.ok.payload.to_bytes()
                for r in session.get(f"empathy/{world}/join", payload=payload, timeout=5.0)
                if r.ok is not None
            ]
            got[name] = [reason(r) for r in replies]
    print(json.dumps(got))
    return 0


if __name__ == "__main__":
    sys.exit(main())
