"""An outside client that opens connections to a TLS tunnel end from one
source address and never speaks, to crowd out everyone else. It opens N,
waits a moment, and prints {"open": k, "closed": m} (how many the end kept
and how many it closed at once), then holds the open ones for HOLD seconds.

    python tunnel_squatter.py HOST PORT SOURCE_ADDRESS N HOLD
"""

import json
import socket
import sys
import time


def main() -> int:
    host, port, source, n, hold = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
    conns = [socket.create_connection((host, port), timeout=5, source_address=(source, 0)) for _ in range(n)]
    time.sleep(0.5)
    closed = 0
    for c in conns:
        c.settimeout(0.2)
        try:
            if c.recv(1) == b"":
                closed += 1
        except socket.timeout:
            pass
        except OSError:
            closed += 1
    print(json.dumps({"open": n - closed, "closed": closed}), flush=True)
    time.sleep(hold)
    return 0


if __name__ == "__main__":
    sys.exit(main())
