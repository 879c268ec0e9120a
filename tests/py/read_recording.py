"""Reads an empathy-runtime recording with the reference MCAP reader (the
`mcap` package) and prints what it found as JSON: messages per topic, the
schema of each topic, metadata record names, and whether every payload
starts with the protocol version byte.

    python read_recording.py FILE [--allow-truncated]

A recording cut short by `kill -9` has no footer; with --allow-truncated the
file is read record by record until it ends.
"""

import json
import sys

from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader


def main() -> int:
    path = sys.argv[1]
    allow_truncated = "--allow-truncated" in sys.argv[2:]
    topics: dict[str, int] = {}
    schemas: dict[str, str] = {}
    metadata: list[str] = []
    version_bytes: set[int] = set()
    truncated = False
    with open(path, "rb") as f:
        reader = NonSeekingReader(f) if allow_truncated else make_reader(f)
        try:
            # Streamed in file order: sorting by time would read everything
            # before yielding anything, and a cut file raises at its end.
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                topics[channel.topic] = topics.get(channel.topic, 0) + 1
                schemas[channel.topic] = schema.name if schema else ""
                if message.data:
                    version_bytes.add(message.data[0])
        except (McapError, EOFError, ValueError) as e:  # noqa: PERF203
            if not allow_truncated:
                raise
            truncated = True
            print(f"read_recording: stopped at {type(e).__name__}: {e}", file=sys.stderr)
    with open(path, "rb") as f:
        reader = NonSeekingReader(f)
        try:
            for record in reader.iter_metadata():
                metadata.append(record.name)
        except (McapError, EOFError, ValueError):
            truncated = True
    print(
        json.dumps(
            {
                "topics": topics,
                "schemas": schemas,
                "metadata": metadata,
                "version_bytes": sorted(version_bytes),
                "truncated": truncated,
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
