"""A zenoh router (the official Python binding, in router mode) that every
process of a world connects to, and that is hostile: while the world runs
it publishes forged messages through itself to everyone, on the keys an
agent and a recorder act on. It prints what it sent as JSON.

    python hostile_router.py LISTEN_ENDPOINT WORLD SECONDS KEY=HEX [KEY=HEX ...]

Each KEY=HEX is a key (below empathy/WORLD/) and the payload to forge there.
It forges for SECONDS, then goes on routing until it is killed (the world's
processes depend on it). join=HEX answers every join query instead of
being published; answered=FILE keeps the number of answers; ready=FILE is
written once the router listens.
"""

import json
import sys
import time

import zenoh


def main() -> int:
    endpoint, world, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
    forgeries = [a.split("=", 1) for a in sys.argv[4:]]
    # join=HEX is not published: it answers every join query instead;
    # answered=FILE is where the number of answers is kept.
    join_reply = dict(forgeries).pop("join", None)
    answered_file = dict(forgeries).pop("answered", None)
    # ready=FILE is written once the router listens (what the test waits on).
    ready_file = dict(forgeries).pop("ready", None)
    forgeries = [(k, v) for k, v in forgeries if k not in ("join", "answered", "ready")]
    answered = [0]

    def answer(q):
        q.reply(q.key_expr, bytes.fromhex(join_reply))
        answered[0] += 1
        if answered_file:
            with open(answered_file, "w") as f:
                f.write(str(answered[0]))
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([endpoint]))
    conf.insert_json5("connect/endpoints", "[]")
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    sent = {}
    with zenoh.open(conf) as session:
        if ready_file:
            with open(ready_file, "w") as f:
                f.write("listening")
        queryable = None  # kept: an undeclared queryable answers nothing
        if join_reply is not None:
            queryable = session.declare_queryable(f"empathy/{world}/join", answer)
        until = time.time() + seconds
        while time.time() < until:
            for key, payload in forgeries:
                session.put(f"empathy/{world}/{key}", bytes.fromhex(payload))
                sent[key] = sent.get(key, 0) + 1
            time.sleep(0.05)
        print(json.dumps(sent), flush=True)
        assert queryable is not None or join_reply is None
        while True:
            time.sleep(1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
