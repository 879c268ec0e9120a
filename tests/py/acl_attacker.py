"""An outside zenoh client (the official Python binding) with agent OWN's
own credentials, connected through the access-controlled router,
that tries what the ACL must deny: acting for another agent, publishing on
the env-server's keys, presenting itself as the env-server, answering
joins. As a control it also sends garbage on its own action key, which the
ACL lets through (and the env-server counts as malformed). Prints what it
sent as JSON.

    python acl_attacker.py CONFIG_FILE ENDPOINT WORLD OWN VICTIM PROTOCOL_VERSION
"""

import json
import sys
import time

import zenoh
from intruder import forged_action


def main() -> int:
    path, endpoint, world, own, victim, version = sys.argv[1:7]
    version = int(version)
    conf = zenoh.Config.from_file(path)
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    sent = {"own_garbage": 0, "victim_forged": 0, "server_keys": 0}
    w = f"empathy/{world}"
    with zenoh.open(conf) as session:
        time.sleep(0.5)  # let the link and declarations settle
        token = session.liveliness().declare_token(f"{w}/alive/server")
        queryable = session.declare_queryable(f"{w}/join", lambda q: q.reply(q.key_expr, b"\x00garbage"))
        for _ in range(4):
            session.put(f"{w}/act/{own}", bytes([version]) + b"\xff\xff\xff garbage")
            sent["own_garbage"] += 1
        for tick in range(3):
            session.put(f"{w}/act/{victim}", forged_action(version, tick))
            sent["victim_forged"] += 1
        for key in ["truth", "session", "roster", "episode", f"obs/{victim}", f"notice/{victim}",
                    f"shown/{victim}", f"brain/{victim}"]:
            session.put(f"{w}/{key}", bytes([version]) + b"forged")
            sent["server_keys"] += 1
        session.put(f"empathy-view/{world}", b"forged view")
        time.sleep(1.0)
        queryable.undeclare()
        token.undeclare()
    print(json.dumps(sent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
