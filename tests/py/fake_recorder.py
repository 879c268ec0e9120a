"""An outside zenoh client (the official Python binding) that declares a
recorder's liveliness token without being a recorder, and holds it for a
while, hoping a world that requires a recorder starts on it.

    python fake_recorder.py ENDPOINT WORLD SECONDS
"""

import json
import sys
import time

import zenoh
from peer import peer_config, varint


def main() -> int:
    endpoint, world, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
    conf = peer_config(endpoint)
    with zenoh.open(conf) as session:
        token = session.liveliness().declare_token(f"empathy/{world}/alive/recorder/main")
        time.sleep(seconds)
        token.undeclare()
    print(json.dumps({"held": seconds}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
