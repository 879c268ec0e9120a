"""An outside TLS client (Python's own ssl module, OpenSSL) against an
`env-server tunnel accept` end whose far side echoes: it sends a message
and says whether the echo came back, i.e. whether the tunnel carried it.
With a certificate of the tunnel's authority it should; with another
authority's, with none, or speaking plain TCP, it must not. Prints
{"handshake": bool, "echoed": bool, "error": str}.

    python tls_client.py HOST PORT SERVER_NAME CA CERT KEY   # a client certificate
    python tls_client.py HOST PORT SERVER_NAME CA            # none
    python tls_client.py HOST PORT plain                     # no TLS at all
"""

import json
import socket
import ssl
import sys

MESSAGE = b"through the tunnel\n"


def main() -> int:
    host, port, name = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    out = {"handshake": False, "echoed": False, "error": ""}
    sock = socket.create_connection((host, port), timeout=5)
    try:
        if name == "plain":
            conn = sock
        else:
            ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
            ctx.load_verify_locations(sys.argv[4])
            if len(sys.argv) > 6:
                ctx.load_cert_chain(sys.argv[5], sys.argv[6])
            conn = ctx.wrap_socket(sock, server_hostname=name)
            # In TLS 1.3 the client's handshake ends before the server has
            # checked the client's certificate: a refusal shows up below.
            out["handshake"] = True
        conn.sendall(MESSAGE)
        got = b""
        while len(got) < len(MESSAGE):
            chunk = conn.recv(4096)
            if not chunk:
                break
            got += chunk
        out["echoed"] = got == MESSAGE
    except (OSError, ssl.SSLError) as e:
        out["error"] = f"{type(e).__name__}: {e}"
    finally:
        sock.close()
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
