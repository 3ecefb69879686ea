"""Read a flight.mcap back with the `mcap` reader and say what is in it, and how long reading took:

    python tools/mcap_stats.py runs/X/flight.mcap

One line per channel (topic, schema, messages, first and last log time), then the file size and
the wall time to iterate over every message (undecoded: what a viewer pays to index the file).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path


def main(argv: list[str]) -> int:
    from mcap.reader import make_reader

    path = Path(argv[0])
    t0 = time.perf_counter()
    first: dict[str, int] = {}
    last: dict[str, int] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for _, channel, message in reader.iter_messages():
            first.setdefault(channel.topic, message.log_time)
            last[channel.topic] = message.log_time
    wall = time.perf_counter() - t0
    counts = summary.statistics.channel_message_counts
    for cid, ch in sorted(summary.channels.items(), key=lambda kv: kv[1].topic):
        schema = summary.schemas[ch.schema_id].name if ch.schema_id else "-"
        span = f"{first[ch.topic] / 1e9:7.2f}-{last[ch.topic] / 1e9:7.2f} s" if ch.topic in first else "-"
        print(f"{ch.topic:22s} {schema:28s} {counts.get(cid, 0):6d} messages  {span}")
    print(f"{path}: {path.stat().st_size / 1e6:.1f} MB, {summary.statistics.message_count} messages read in {wall:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
