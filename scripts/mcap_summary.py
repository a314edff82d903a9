#!/usr/bin/env python3
"""List the channels of MCAP recordings with the official reader: topic, schema, message
count, rate; and decode the first message of each channel with the official ROS 2 decoder
(checks that the CDR bytes match the schema text).

    pip install mcap mcap-ros2-support
    python3 scripts/mcap_summary.py DIR_OR_FILE...
"""
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def summarize(path: Path) -> None:
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        stats = summary.statistics
        duration = (stats.message_end_time - stats.message_start_time) / 1e9
        print(f"{path}  ({stats.message_count} messages, {duration:.2f} s, profile {reader.get_header().profile!r})")
        first = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            if channel.id not in first:
                first[channel.id] = decoded
            if len(first) == len(summary.channels):
                break
        for cid, channel in sorted(summary.channels.items()):
            schema = summary.schemas[channel.schema_id]
            count = stats.channel_message_counts.get(cid, 0)
            rate = (count - 1) / duration if duration > 0 and count > 1 else 0.0
            fields = ", ".join(n for n in dir(first[cid]) if not n.startswith("_"))
            print(f"  {channel.topic:<24} {schema.name:<34} {count:>7} msgs {rate:8.1f} Hz  [{fields}]")


def main() -> None:
    paths = []
    for arg in sys.argv[1:] or ["."]:
        p = Path(arg)
        paths.extend(sorted(p.rglob("*.mcap")) if p.is_dir() else [p])
    if not paths:
        sys.exit("no .mcap files found")
    for p in paths:
        summarize(p)


if __name__ == "__main__":
    main()
