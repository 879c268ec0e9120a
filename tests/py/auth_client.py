"""An outside zenoh client (the official Python binding) that tries to open
a session through an authenticating router with the configuration file it
is given (a wrong password, an unknown user, no credentials). Prints
{"opened": bool, "error": str}.

    python auth_client.py CONFIG_FILE ENDPOINT
"""

import json
import sys

import zenoh


def main() -> int:
    path, endpoint = sys.argv[1], sys.argv[2]
    conf = zenoh.Config.from_file(path)
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    # Give up instead of retrying for ever: the point is whether it can.
    conf.insert_json5("connect/timeout_ms", "3000")
    conf.insert_json5("connect/exit_on_failure", "true")
    out = {"opened": False, "error": ""}
    try:
        with zenoh.open(conf):
            out["opened"] = True
    except Exception as e:  # zenoh raises ZError; any failure to open counts
        out["error"] = str(e)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
