"""An outside zenoh client (the official Python binding) that captures what
the env-server publishes on a world's truth and an agent's observation
keys, attachments and all, and publishes it again later, as it was: a
replay, through a router with no access control.

    python replayer.py ENDPOINT WORLD AGENT CAPTURE_SECONDS REPLAY_SECONDS

Prints {"captured": n, "replayed": m} as JSON.
"""

import json
import sys
import time

import zenoh


def main() -> int:
    endpoint, world, agent = sys.argv[1], sys.argv[2], sys.argv[3]
    capture, replay = float(sys.argv[4]), float(sys.argv[5])
    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    captured = []

    def keep(sample):
        att = sample.attachment.to_bytes() if sample.attachment is not None else None
        captured.append((str(sample.key_expr), sample.payload.to_bytes(), att))

    replayed = 0
    with zenoh.open(conf) as session:
        subs = [
            session.declare_subscriber(f"empathy/{world}/truth", keep),
            session.declare_subscriber(f"empathy/{world}/obs/{agent}", keep),
        ]
        time.sleep(capture)
        for s in subs:
            s.undeclare()
        kept = list(captured)
        until = time.time() + replay
        while time.time() < until and kept:
            for key, payload, att in kept:
                session.put(key, payload, attachment=att)
                replayed += 1
            time.sleep(0.05)
    print(json.dumps({"captured": len(kept), "replayed": replayed}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
