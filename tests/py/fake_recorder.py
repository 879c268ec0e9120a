"""An outside zenoh client (the official Python binding) that declares a
recorder's liveliness token without being a recorder, and holds it for a
while, hoping a world that requires a recorder starts on it.

    python fake_recorder.py ENDPOINT WORLD SECONDS
"""

import json
import sys
import time

import zenoh


def main() -> int:
    endpoint, world, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    with zenoh.open(conf) as session:
        token = session.liveliness().declare_token(f"empathy/{world}/alive/recorder/main")
        time.sleep(seconds)
        token.undeclare()
    print(json.dumps({"held": seconds}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
